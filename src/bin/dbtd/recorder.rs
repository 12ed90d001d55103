//! A writer between `simulate` and the CSV: it passes the time series on to the file (or
//! stdout) and reads back what a figure needs, so that `simulate --plot` draws from the
//! same rows as `dbtd plot run.csv`, and a failed run knows when it stopped.

use dbtd::plot::RunReader;
use dbtd::run::Series;
use std::io::Write;

/// The rows kept and the time of the last one.
pub struct Recorded {
    /// The figure's columns of every row (empty unless asked for).
    pub series: Series,
    /// Time of the last row, s (0 before any).
    pub last_time: f64,
}

/// Passes rows on and reads them back.
pub struct Recorder {
    out: Option<Box<dyn Write>>,
    reader: RunReader,
    line: Vec<u8>,
}

impl Recorder {
    /// Writes to `out` if given; keeps the figure's columns if `keep`.
    pub fn new(out: Option<Box<dyn Write>>, keep: bool) -> Recorder {
        Recorder {
            out,
            reader: RunReader::new(keep),
            line: Vec::new(),
        }
    }

    /// Flushes the output; the rows read and the flush error, if any.
    pub fn finish(mut self) -> (Recorded, Option<String>) {
        let error = self
            .out
            .as_mut()
            .and_then(|w| w.flush().err())
            .map(|e| e.to_string());
        let last_time = self.reader.last_time();
        (
            Recorded {
                series: self.reader.finish(),
                last_time,
            },
            error,
        )
    }
}

impl Write for Recorder {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if let Some(w) = self.out.as_mut() {
            w.write_all(buf)?;
        }
        for &b in buf {
            if b == b'\n' {
                let text = String::from_utf8_lossy(&self.line);
                // The rows come from `simulate` itself: a row it cannot read back is a bug.
                self.reader
                    .line(&text)
                    .map_err(|e| std::io::Error::other(format!("reading back a row: {e}")))?;
                self.line.clear();
            } else {
                self.line.push(b);
            }
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self.out.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}
