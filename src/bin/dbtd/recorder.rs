//! What `dbtd simulate` records of a run besides its summary: the time series streamed to
//! the CSV (or stdout) through a buffer, the figure's columns if a figure is asked for
//! (the values the CSV reads back as, so `simulate --plot` draws what `dbtd plot run.csv`
//! draws), and the time of the last sample, so that a failed run knows when it stopped.

use dbtd::model::{Model, Params};
use dbtd::run::{CsvRecorder, Series};
use std::io::Write;

/// The rows kept and the time of the last one.
pub struct Recorded {
    /// The figure's columns of every row (empty unless asked for).
    pub series: Series,
    /// Time of the last row, s (0 before any).
    pub last_time: f64,
}

/// Streams rows out and keeps what the figure needs.
pub struct Recorder {
    csv: Option<CsvRecorder<Box<dyn Write>>>,
    keep: bool,
    series: Series,
    last_time: f64,
    /// The first error of the output, reported once the run is over.
    error: Option<String>,
}

impl Recorder {
    /// Writes to `out` if given; keeps the figure's columns if `keep`.
    pub fn new(out: Option<Box<dyn Write>>, keep: bool) -> Recorder {
        Recorder {
            csv: out.map(CsvRecorder::new),
            keep,
            series: Series::default(),
            last_time: 0.0,
            error: None,
        }
    }

    /// The rows kept and the output's error, if any.
    pub fn finish(self) -> (Recorded, Option<String>) {
        (
            Recorded {
                series: self.series.with_mean_interval(),
                last_time: self.last_time,
            },
            self.error,
        )
    }

    fn note(&mut self, r: std::io::Result<()>) -> std::io::Result<()> {
        if let Err(e) = &r {
            self.error.get_or_insert_with(|| e.to_string());
        }
        r
    }
}

impl dbtd::run::Recorder for Recorder {
    fn start(&mut self, params: &Params) -> std::io::Result<()> {
        let r = match self.csv.as_mut() {
            Some(csv) => csv.start(params),
            None => Ok(()),
        };
        self.note(r)
    }

    fn sample(&mut self, model: &Model) -> std::io::Result<()> {
        self.last_time = model.time();
        if self.csv.is_none() && !self.keep {
            return Ok(());
        }
        let o = model.outputs();
        if self.keep {
            self.series.push(&o);
        }
        let r = match self.csv.as_mut() {
            Some(csv) => csv.row(&o),
            None => Ok(()),
        };
        self.note(r)
    }

    fn wants_samples(&self) -> bool {
        self.csv.is_some() || self.keep
    }

    fn last_sample(&mut self, time: f64) {
        self.last_time = time;
    }

    fn finish(&mut self) -> std::io::Result<()> {
        let r = match self.csv.as_mut() {
            Some(csv) => dbtd::run::Recorder::finish(csv),
            None => Ok(()),
        };
        self.note(r)
    }
}
