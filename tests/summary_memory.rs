//! The summary's memory does not grow with the run: its spectra stream into estimators of
//! at most `SPECTRUM_CAP` samples, its stick-slip cycles into at most `MAX_EXTREME_BLOCKS`
//! blocks. A window that fits the cap keeps today's whole-series spectra bit for bit.

use dbtd::model::indices::dominant_frequency;
use dbtd::model::spectrum::{SPECTRUM_CAP, StreamingSpectrum};
use dbtd::model::{Model, ModelKind, Params, RPM};
use dbtd::run::{MAX_EXTREME_BLOCKS, Recorder, RunConfig, simulate, simulate_into};

fn rgd(rpm: f64) -> Params {
    Params {
        model: ModelKind::Rgd,
        omega0: rpm * RPM,
        ..Params::default()
    }
}

#[test]
fn a_ten_times_longer_run_holds_about_the_same_summary_memory() {
    let p = rgd(40.0);
    // Both windows pass the blocks' and the spectra's caps (100 s and 1,000 s of window:
    // blocks of 2 and 20 steps, 100,001 and 1,000,001 samples); a 100 s run, whose
    // 50 s window keeps blocks of one step once, holds less than either.
    let short = simulate(p, RunConfig::new(200.0), None, |_| {}).unwrap();
    let long = simulate(p, RunConfig::new(2000.0), None, |_| {}).unwrap();
    let shorter = simulate(p, RunConfig::new(100.0), None, |_| {}).unwrap();
    // The long run is a stick-slip one whose spectra pass the cap.
    assert!(long.summary.f_axial_hz > 0.0 && long.summary.ssi > 0.1);
    let (a, b) = (short.summary_memory_bytes, long.summary_memory_bytes);
    assert!(a > 0);
    assert!(
        b as f64 <= 1.5 * a as f64,
        "summary bytes: {a} over 200 s, {b} over 2000 s"
    );
    assert!(shorter.summary_memory_bytes <= a);
    // Whatever the duration: the extremes' blocks and three capped spectra.
    let bound = (2 * (MAX_EXTREME_BLOCKS as usize + 2) + 3 * (SPECTRUM_CAP + SPECTRUM_CAP / 2 + 1))
        * std::mem::size_of::<f64>();
    assert!(b <= bound, "{b} > {bound}");
}

/// Keeps the axial and lateral speeds sampled inside the default window, the series the
/// summary's spectra were taken over as a whole.
struct WindowSeries {
    from: f64,
    tol: f64,
    vz: Vec<f64>,
    vx: Vec<f64>,
}

impl Recorder for WindowSeries {
    fn sample(&mut self, m: &Model) -> std::io::Result<()> {
        if m.time() + self.tol >= self.from {
            let k = m.state().kin;
            self.vz.push(k.vz);
            self.vx.push(k.vx);
        }
        Ok(())
    }
}

#[test]
fn a_window_that_fits_the_cap_gives_the_whole_series_frequencies_bitwise() {
    let p = Params {
        omega0: 120.0 * RPM,
        ..Params::default()
    };
    let cfg = RunConfig::new(20.0);
    let mut rec = WindowSeries {
        from: cfg.window_start,
        tol: 1e-6 * p.dt,
        vz: Vec::new(),
        vx: Vec::new(),
    };
    let run = simulate_into(p, cfg, &mut rec, |_| {}).unwrap();
    assert_eq!(rec.vz.len(), 10_001);
    assert!(rec.vz.len() <= SPECTRUM_CAP);
    let dt = ((cfg.sample_interval / p.dt).round()) * p.dt;
    let (fz, fx) = (
        dominant_frequency(&rec.vz, dt),
        dominant_frequency(&rec.vx, dt),
    );
    assert!(fz > 0.0 && fx > 0.0);
    assert_eq!(run.summary.f_axial_hz.to_bits(), fz.to_bits());
    assert_eq!(run.summary.f_lateral_hz.to_bits(), fx.to_bits());
}

#[test]
fn a_sine_streamed_over_several_default_segments_is_found_within_one_bin() {
    let dt = 1e-3;
    let bin = 1.0 / (SPECTRUM_CAP as f64 * dt);
    let n = 3 * SPECTRUM_CAP + SPECTRUM_CAP / 3;
    for f in [0.9, 12.345] {
        let mut s = StreamingSpectrum::new(dt, n as u64);
        for i in 0..n {
            s.push(-1.5 + 0.02 * (std::f64::consts::TAU * f * i as f64 * dt).sin());
        }
        let before = s.memory_bytes();
        let got = s.dominant_frequency();
        assert!((got - f).abs() <= bin, "{f} Hz: found {got}, bin {bin}");
        assert!(before <= (SPECTRUM_CAP + SPECTRUM_CAP / 2 + 1) * 8);
    }
}
