//! What a run records besides its summary: the CSV streamed through a buffer and the
//! figure's series taken from the outputs directly must be what the CSV reads back as, and
//! recording must not change the run.

use dbtd::model::{Model, ModelKind, Params, RPM};
use dbtd::plot::RunReader;
use dbtd::run::{CsvRecorder, Recorder, RunConfig, Series, simulate, simulate_into};

/// Streams the CSV and keeps the series, as `dbtd simulate --out F --plot G` does.
struct Both<'a> {
    csv: CsvRecorder<&'a mut Vec<u8>>,
    series: Series,
}

impl Recorder for Both<'_> {
    fn start(&mut self, p: &Params) -> std::io::Result<()> {
        self.csv.start(p)
    }
    fn sample(&mut self, m: &Model) -> std::io::Result<()> {
        self.series.push(&m.outputs());
        self.csv.sample(m)
    }
    fn finish(&mut self) -> std::io::Result<()> {
        self.csv.finish()
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn the_series_taken_from_the_outputs_is_what_the_streamed_csv_reads_back_as() {
    for model in [ModelKind::Dbtd, ModelKind::Rgd] {
        check_read_back(Params {
            model,
            omega0: 120.0 * RPM,
            ..Params::default()
        });
    }
}

fn check_read_back(p: Params) {
    let mut text = Vec::new();
    let series = {
        let mut both = Both {
            csv: CsvRecorder::new(&mut text),
            series: Series::default(),
        };
        let mut cfg = RunConfig::new(0.6);
        cfg.sample_interval = 2e-3;
        simulate_into(p, cfg, &mut both, |_| {}).unwrap();
        both.series
    };
    let direct = series.with_mean_interval();
    let text = String::from_utf8(text).unwrap();
    assert_eq!(text.lines().count(), 1 + 301, "header and one row per 2 ms");
    let mut reader = RunReader::new(true);
    for line in text.lines() {
        reader.line(line).unwrap();
    }
    let read = reader.finish();
    assert_eq!(read.t.len(), 301);
    for (name, a, b) in [
        ("t", &direct.t, &read.t),
        ("omega", &direct.omega, &read.omega),
        ("vz", &direct.vz, &read.vz),
        ("x", &direct.x, &read.x),
        ("y", &direct.y, &read.y),
        ("vx", &direct.vx, &read.vx),
        ("d_a", &direct.d_a, &read.d_a),
        ("d_l", &direct.d_l, &read.d_l),
        ("rpm", &direct.rpm, &read.rpm),
    ] {
        assert_eq!(bits(a), bits(b), "column {name}");
    }
    assert_eq!(direct.dt.to_bits(), read.dt.to_bits());
    // RGD has no lateral depth: its empty cells read back as NaN, as kept.
    if p.model == ModelKind::Rgd {
        assert!(direct.d_l.iter().all(|d| d.is_nan()));
    } else {
        assert!(direct.d_l.iter().all(|d| d.is_finite()));
    }
}

#[test]
fn writing_the_csv_does_not_change_the_summary() {
    let p = Params {
        omega0: 40.0 * RPM,
        ..Params::default()
    };
    let cfg = RunConfig::new(1.0);
    let mut sink = Vec::new();
    let with = simulate(p, cfg, Some(&mut sink), |_| {}).unwrap().summary;
    let without = simulate(p, cfg, None, |_| {}).unwrap().summary;
    let json = |s: &dbtd::run::Summary| {
        let mut v = serde_json::to_value(s).unwrap();
        v.as_object_mut().unwrap().remove("wall_seconds");
        v
    };
    assert_eq!(json(&with), json(&without));
    assert_eq!(
        String::from_utf8(sink).unwrap().lines().count(),
        1 + 1001,
        "header and one row per ms, streamed to the end"
    );
}

/// A writer that fails after `left` bytes.
struct Failing {
    left: usize,
}

impl std::io::Write for Failing {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.left == 0 {
            return Err(std::io::Error::other("disk full"));
        }
        let n = buf.len().min(self.left);
        self.left -= n;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_failing_output_fails_the_run_with_its_error() {
    let mut out = Failing { left: 100_000 };
    let err = simulate(
        Params::default(),
        RunConfig::new(2.0),
        Some(&mut out),
        |_| {},
    )
    .err()
    .expect("the output fails after 100 kB");
    assert!(err.to_string().contains("disk full"), "{err}");
}
