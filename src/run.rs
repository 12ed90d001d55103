//! Simulation runs: step a [`Model`], sample its outputs, and summarise a run the way the
//! command-line tool, the sweeps and the tests report it.

use crate::model::indices::{self, Cycles, Whirl};
use crate::model::{M_PER_H, MAX_BLADES, Model, ModelError, Outputs, Params};
use serde::Serialize;
use std::io::Write;

/// How a run is carried out.
#[derive(Clone, Copy, Debug)]
pub struct RunConfig {
    /// Simulated duration, s.
    pub duration: f64,
    /// Output sample interval, s (a whole number of internal steps).
    pub sample_interval: f64,
    /// Start of the window over which the summary is taken, s.
    pub window_start: f64,
}

impl RunConfig {
    /// Sampling at 1 kHz and the window after the start-up transient: the first quarter
    /// of the run, at most 10 s.
    pub fn new(duration: f64) -> RunConfig {
        RunConfig {
            duration,
            sample_interval: 1e-3,
            window_start: (0.25 * duration).min(10.0),
        }
    }
}

/// Samples kept for the summary (the window only).
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Sample interval, s.
    pub dt: f64,
    /// Time, s.
    pub t: Vec<f64>,
    /// Angular speed, rad/s.
    pub omega: Vec<f64>,
    /// Axial speed, m/s.
    pub vz: Vec<f64>,
    /// Lateral position, m.
    pub x: Vec<f64>,
    /// Lateral position, m.
    pub y: Vec<f64>,
    /// Lateral speed, m/s.
    pub vx: Vec<f64>,
    /// Axial depth of cut of blade 1, m.
    pub d_a: Vec<f64>,
    /// Lateral depth of cut of blade 1, m (NaN where there is no wall).
    pub d_l: Vec<f64>,
    /// Bit speed, r/min.
    pub rpm: Vec<f64>,
}

/// The summary of a run (the keys of `dbtd simulate --summary`).
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// "dbtd" or "rgd".
    pub model: String,
    /// Top-drive speed, r/min.
    pub rpm_input: f64,
    /// Hook speed, m/h.
    pub rop_input_m_per_h: f64,
    /// Weight on bit W0, N.
    pub wob_input_n: f64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Start of the summary window, s.
    pub window_start_s: f64,
    /// Mean bit axial speed over the window, m/h.
    pub mean_rop_m_per_h: f64,
    /// Mean bit speed over the window, r/min.
    pub mean_rpm: f64,
    /// Non-vibrating depth of cut 2 pi v0 / (N omega0), mm.
    pub steady_depth_mm: f64,
    /// Mean axial depth of cut of blade 1 over the window, mm.
    pub mean_depth_mm: f64,
    /// Fraction of the window with the rotation stuck.
    pub stick_fraction: f64,
    /// Stick-slip index (Eq. 17).
    pub ssi: f64,
    /// Stick-slip fluctuation index: coefficient of variation of the cycle maxima.
    pub ssfi: f64,
    /// SSFI as printed in Eq. 18 (sqrt(n) times `ssfi`).
    pub ssfi_printed: f64,
    /// Lateral vibration intensity index (Eq. 19).
    pub lvii: f64,
    /// Lateral contact events in the window.
    pub contact_events: u64,
    /// Dominant torsional frequency, Hz.
    pub f_torsional_hz: f64,
    /// Dominant axial frequency, Hz.
    pub f_axial_hz: f64,
    /// Dominant lateral frequency, Hz.
    pub f_lateral_hz: f64,
    /// Whirl direction: forward, backward or none.
    pub whirl: Whirl,
    /// Net turns of the bit centre about the hole axis in the window.
    pub whirl_turns: f64,
    /// Largest distance of the bit centre from the hole axis in the window, mm.
    pub max_lateral_mm: f64,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Internal steps taken.
    pub steps: u64,
}

/// A completed run: its final model, the window's samples and the summary.
pub struct Run {
    /// The model at the end of the run.
    pub model: Model,
    /// The samples of the summary window.
    pub series: Series,
    /// The summary.
    pub summary: Summary,
}

/// Column names and units of the CSV time series.
pub fn csv_header(n_blades: usize) -> String {
    let mut h = String::from(
        "time [s],x [m],y [m],z [m],theta [rad],vx [m/s],vy [m/s],vz [m/s],omega [rad/s],rpm [r/min],\
         fx [N],fy [N],wob [N],tob [N.m],top_torque [N.m],stuck [-],contact_events [-]",
    );
    for i in 1..=n_blades {
        h.push_str(&format!(",d_a{i} [m]"));
    }
    for i in 1..=n_blades {
        h.push_str(&format!(",d_l{i} [m]"));
    }
    h
}

/// One CSV row of outputs.
pub fn csv_row(o: &Outputs, n_blades: usize) -> String {
    let k = &o.kin;
    let mut s = format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        o.time,
        k.x,
        k.y,
        k.z,
        k.theta,
        k.vx,
        k.vy,
        k.vz,
        k.omega,
        o.rpm,
        o.fx,
        o.fy,
        o.wob,
        o.tob,
        o.top_torque,
        o.stuck as u8,
        o.contact_events
    );
    for d in &o.d_a[..n_blades.min(MAX_BLADES)] {
        s.push_str(&format!(",{d}"));
    }
    for d in &o.d_l[..n_blades.min(MAX_BLADES)] {
        if d.is_finite() {
            s.push_str(&format!(",{d}"));
        } else {
            s.push(',');
        }
    }
    s
}

/// Runs `params` for `cfg.duration` seconds at the nominal inputs, writing every sample to
/// `csv` if given and calling `progress(fraction)` now and then.
pub fn simulate(
    params: Params,
    cfg: RunConfig,
    mut csv: Option<&mut dyn Write>,
    mut progress: impl FnMut(f64),
) -> Result<Run, RunError> {
    let started = std::time::Instant::now();
    let mut model = Model::new(params)?;
    let dt = params.dt;
    if !(cfg.duration.is_finite() && cfg.duration > 0.0) {
        return Err(RunError::Model(ModelError::BadDuration {
            value: cfg.duration,
        }));
    }
    if cfg.duration / dt > crate::model::stepper::MAX_STEPS_PER_CALL {
        return Err(RunError::Model(ModelError::TooManySteps {
            duration: cfg.duration,
            dt,
        }));
    }
    let every = ((cfg.sample_interval / dt).round() as u64).max(1);
    let total = (cfg.duration / dt).round() as u64;
    let n = params.n_blades as usize;
    let mut series = Series {
        dt: every as f64 * dt,
        ..Default::default()
    };
    let mut events_at_window = None;
    let mut stuck = 0u64;
    let mut samples = 0u64;
    if let Some(w) = csv.as_deref_mut() {
        writeln!(w, "{}", csv_header(n))?;
    }
    let mut window_z0 = None;
    let mut window_theta0 = 0.0;
    for i in 0..=total {
        if i > 0 {
            model.step()?;
        }
        if i % every != 0 {
            continue;
        }
        let o = model.outputs();
        if let Some(w) = csv.as_deref_mut() {
            writeln!(w, "{}", csv_row(&o, n))?;
        }
        if o.time + 1e-9 >= cfg.window_start {
            if window_z0.is_none() {
                window_z0 = Some((o.time, o.kin.z));
                window_theta0 = o.kin.theta;
                events_at_window = Some(o.contact_events);
            }
            series.t.push(o.time);
            series.omega.push(o.kin.omega);
            series.vz.push(o.kin.vz);
            series.x.push(o.kin.x);
            series.y.push(o.kin.y);
            series.vx.push(o.kin.vx);
            series.d_a.push(o.d_a[0]);
            series.d_l.push(if o.d_l[0].is_finite() {
                o.d_l[0]
            } else {
                f64::NAN
            });
            series.rpm.push(o.rpm);
            stuck += o.stuck as u64;
            samples += 1;
        }
        if i % 100_000 == 0 {
            progress(i as f64 / total.max(1) as f64);
        }
    }
    progress(1.0);
    let end = model.outputs();
    let (t0, z0) = window_z0.unwrap_or((end.time, end.kin.z));
    let window = end.time - t0;
    let mean = |v: f64| if window > 0.0 { v / window } else { 0.0 };
    let f_t = indices::dominant_frequency(&series.omega, series.dt);
    let cycles = Cycles::new(&series.omega, series.dt, f_t);
    let events = end.contact_events - events_at_window.unwrap_or(end.contact_events);
    let (whirl, whirl_turns) = indices::whirl(&series.x, &series.y, params.omega0);
    let max_lateral = series
        .x
        .iter()
        .zip(&series.y)
        .map(|(x, y)| x.hypot(*y))
        .fold(0.0, f64::max);
    let summary = Summary {
        model: match params.model {
            crate::model::ModelKind::Dbtd => "dbtd".into(),
            crate::model::ModelKind::Rgd => "rgd".into(),
        },
        rpm_input: params.omega0 / crate::model::RPM,
        rop_input_m_per_h: params.v0 / M_PER_H,
        wob_input_n: params.w0,
        duration_s: end.time,
        window_start_s: t0,
        mean_rop_m_per_h: mean(end.kin.z - z0) / M_PER_H,
        mean_rpm: mean(end.kin.theta - window_theta0) / crate::model::RPM,
        steady_depth_mm: crate::model::steady_drilling(&params).0 * 1e3,
        mean_depth_mm: series.d_a.iter().map(|d| d.max(0.0)).sum::<f64>()
            / series.d_a.len().max(1) as f64
            * 1e3,
        stick_fraction: stuck as f64 / samples.max(1) as f64,
        ssi: cycles.ssi(params.omega0),
        ssfi: cycles.ssfi(),
        ssfi_printed: cycles.ssfi_printed(),
        lvii: indices::lvii(events, window, f_t),
        contact_events: events,
        f_torsional_hz: f_t,
        f_axial_hz: indices::dominant_frequency(&series.vz, series.dt),
        f_lateral_hz: indices::dominant_frequency(&series.vx, series.dt),
        whirl,
        whirl_turns,
        max_lateral_mm: max_lateral * 1e3,
        wall_seconds: started.elapsed().as_secs_f64(),
        steps: total,
    };
    Ok(Run {
        model,
        series,
        summary,
    })
}

/// Why a run failed.
#[derive(Debug)]
pub enum RunError {
    /// The model refused a parameter or failed a step.
    Model(ModelError),
    /// Writing the time series failed.
    Io(std::io::Error),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Model(e) => e.fmt(f),
            RunError::Io(e) => write!(f, "writing the time series: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<ModelError> for RunError {
    fn from(e: ModelError) -> Self {
        RunError::Model(e)
    }
}

impl From<crate::model::ParamError> for RunError {
    fn from(e: crate::model::ParamError) -> Self {
        RunError::Model(e.into())
    }
}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> Self {
        RunError::Io(e)
    }
}
