//! Simulation runs: step a [`Model`], sample its outputs, and summarise a run the way the
//! command-line tool, the sweeps and the tests report it.

use crate::model::indices::{self, Cycles, Transforms, Whirl};
use crate::model::num::{Num, short};
use crate::model::spectrum::StreamingSpectrum;
use crate::model::stepper::MAX_STEPS_PER_RUN;
use crate::model::{
    AxialDrive, Contact, Kinematics, M_PER_H, MAX_BLADES, Model, ModelError, ModelKind, Outputs,
    Params,
};
use serde::Serialize;
use std::cell::RefCell;
use std::io::Write;
use std::rc::Rc;

/// How a run is carried out.
#[derive(Clone, Copy, Debug)]
pub struct RunConfig {
    /// Simulated duration, s.
    pub duration: f64,
    /// Output sample interval, s (a whole number of internal steps).
    pub sample_interval: f64,
    /// Start of the window over which the summary is taken, s.
    pub window_start: f64,
    /// End of the summary window, s (clipped to the run).
    pub window_end: f64,
    /// The window was chosen by the caller rather than by the default rule.
    pub window_given: bool,
}

/// Fraction of the run before the default summary window: the window is the second half,
/// which leaves the start-up transient out as long as the oscillation settles within the
/// first half (the summary warns when it does not).
pub const DEFAULT_WINDOW_FRACTION: f64 = 0.5;

/// Length of the blocks whose mean angular speed gives the torsional spectrum, s.
pub const SPECTRUM_BLOCK: f64 = 0.01;

/// Most blocks of running extremes of the angular speed kept (2^18, 4 MiB for the two
/// series): windows of more internal steps use blocks of several steps.
pub const MAX_EXTREME_BLOCKS: u64 = 1 << 18;

impl RunConfig {
    /// Sampling at 1 kHz and the default window: the second half of the run.
    pub fn new(duration: f64) -> RunConfig {
        RunConfig {
            duration,
            sample_interval: 1e-3,
            window_start: DEFAULT_WINDOW_FRACTION * duration,
            window_end: duration,
            window_given: false,
        }
    }

    /// The same with the summary window `start..end` (s).
    pub fn with_window(mut self, start: f64, end: f64) -> RunConfig {
        self.window_start = start;
        self.window_end = end;
        self.window_given = true;
        self
    }
}

/// Sampled series of a run (the columns a run figure draws), as `dbtd plot` reads them
/// back from a run CSV and `dbtd simulate --plot` records them.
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

impl Series {
    /// Appends one sample: the same values a CSV row of `o` reads back as (every number
    /// is written in its shortest round-trip form; a lateral depth without wall is NaN).
    pub fn push(&mut self, o: &Outputs) {
        self.t.push(o.time);
        self.omega.push(o.kin.omega);
        self.vx.push(o.kin.vx);
        self.rpm.push(o.rpm);
        self.vz.push(o.kin.vz);
        self.d_a.push(o.d_a[0]);
        self.d_l.push(if o.d_l[0].is_finite() {
            o.d_l[0]
        } else {
            f64::NAN
        });
        self.x.push(o.kin.x);
        self.y.push(o.kin.y);
    }

    /// Sets the sample interval from the first and last times (1 s for fewer than two).
    pub fn with_mean_interval(mut self) -> Series {
        let n = self.t.len();
        self.dt = if n > 1 {
            (self.t[n - 1] - self.t[0]) / (n - 1) as f64
        } else {
            1.0
        };
        self
    }
}

/// The window's samples the summary's axial and lateral spectra are taken over, streamed
/// into estimators of bounded memory (all the summary keeps per sample).
struct WindowSamples {
    /// Axial speed, m/s.
    vz: StreamingSpectrum,
    /// Lateral speed, m/s.
    vx: StreamingSpectrum,
}

/// The summary of a run (the keys of `dbtd simulate --summary`). Every index except the
/// axial and lateral frequencies is a running statistic over every internal step of the
/// window, so it does not depend on the output sampling.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// "dbtd" or "rgd".
    pub model: String,
    /// "rop" (imposed hook speed, Eq. 1) or "wob" (imposed weight on bit).
    pub axial_drive: String,
    /// Top-drive speed, r/min.
    pub rpm_input: f64,
    /// Hook speed v0, m/h (not used by the imposed-WOB drive).
    pub rop_input_m_per_h: f64,
    /// Weight on bit W0, N: the static weight at t = 0 (imposed ROP) or the weight held on
    /// the bit (imposed WOB).
    pub wob_input_n: f64,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Start of the summary window, s.
    pub window_start_s: f64,
    /// End of the summary window, s.
    pub window_end_s: f64,
    /// How the window was chosen: "second half of the run" or "given".
    pub window_rule: String,
    /// The stick-slip amplitude is the same in both halves of the window (SSI within 10 %
    /// plus 0.01), and the window holds at least six torsional cycles.
    pub window_settled: bool,
    /// Time of the first stuck step of the run, s (none if it never sticks).
    pub first_stick_s: Option<f64>,
    /// Mean bit axial speed over the window, m/h.
    pub mean_rop_m_per_h: f64,
    /// Mean bit speed over the window, r/min.
    pub mean_rpm: f64,
    /// Mean weight on bit taken by the rock (F_z) over the window, kN.
    pub mean_wob_kn: f64,
    /// Mean torque on bit (T_b) over the window, kN m.
    pub mean_tob_knm: f64,
    /// Teale's mechanical specific energy from the window means, MPa:
    /// WOB / A + T omega / (A ROP), A = pi r^2 (none if the bit does not advance).
    pub mse_mpa: Option<f64>,
    /// Mean penetration per revolution of the bit over the window, mm.
    pub mean_doc_mm_per_rev: Option<f64>,
    /// Non-vibrating depth of cut per blade at the nominal inputs, mm: 2 pi v0 / (N
    /// omega0) with the imposed ROP, the depth that carries W0 with the imposed WOB.
    pub steady_depth_mm: f64,
    /// Mean axial depth of cut of blade 1 over the window, mm.
    pub mean_depth_mm: f64,
    /// Fraction of the window's steps with the rotation stuck.
    pub stick_fraction: f64,
    /// Fraction of the window's steps with the lateral motion stuck (option
    /// `lateral_stick`: the bit centre at rest with a blade at its lateral cutting limit;
    /// 0 without the option).
    pub lateral_stick_fraction: f64,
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
    /// Whirl: forward, backward, mixed or none (see [`indices::Winding::classify`]).
    pub whirl: Whirl,
    /// Net winding rate of the bit centre about the hole axis over the window, turns per
    /// second (positive counter-clockwise, the direction of rotation).
    pub whirl_rate_turns_per_s: f64,
    /// Net turns of the bit centre about the hole axis in the window.
    pub whirl_turns: f64,
    /// Largest distance of the bit centre from the hole axis in the window, mm.
    pub max_lateral_mm: f64,
    /// What the reader should know about the window (not settled, too short).
    pub warnings: Vec<String>,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Internal steps taken.
    pub steps: u64,
}

/// A completed run: its final model and the summary.
pub struct Run {
    /// The model at the end of the run.
    pub model: Model,
    /// Bytes the summary's running statistics held at the end of the window (sampled
    /// series and blocks, by allocated capacity): bounded whatever the duration.
    pub summary_memory_bytes: usize,
    /// The summary.
    pub summary: Summary,
}

/// Column names and units of the CSV time series.
pub fn csv_header(n_blades: usize) -> String {
    let mut h = String::from(
        "time [s],x [m],y [m],z [m],theta [rad],vx [m/s],vy [m/s],vz [m/s],omega [rad/s],rpm [r/min],\
         fx [N],fy [N],wob [N],tob [N.m],top_torque [N.m],stuck [-],stuck_lateral [-],contact_events [-]",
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
    let mut row = Vec::new();
    write_csv_row(&mut row, o, n_blades).expect("writing to memory");
    String::from_utf8(row).expect("numbers are ASCII")
}

/// Writes one CSV row of outputs and its newline to `w` (the text of [`csv_row`]),
/// without building a string per number.
pub fn write_csv_row(w: &mut impl Write, o: &Outputs, n_blades: usize) -> std::io::Result<()> {
    let k = &o.kin;
    write!(
        w,
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
        o.stuck_lateral as u8,
        o.contact_events
    )?;
    for d in &o.d_a[..n_blades.min(MAX_BLADES)] {
        write!(w, ",{d}")?;
    }
    for d in &o.d_l[..n_blades.min(MAX_BLADES)] {
        if d.is_finite() {
            write!(w, ",{d}")?;
        } else {
            w.write_all(b",")?;
        }
    }
    w.write_all(b"\n")
}

/// Where a run's output samples go besides its summary: [`simulate_into`] hands it the
/// model at every sample instant (the start included, every `sample_interval`).
pub trait Recorder {
    /// Before the first sample (a CSV writes its header here).
    fn start(&mut self, _params: &Params) -> std::io::Result<()> {
        Ok(())
    }

    /// At a sample instant.
    fn sample(&mut self, model: &Model) -> std::io::Result<()>;

    /// Whether [`Recorder::sample`] is to be called at the sample instants (asked once,
    /// before the first). One that keeps nothing of the samples answers false and is told
    /// the last one's time only ([`Recorder::last_sample`]).
    fn wants_samples(&self) -> bool {
        true
    }

    /// The time of the last sample instant the run reached, s, once it has ended or
    /// failed (before [`Recorder::finish`]; not called if it reached none).
    fn last_sample(&mut self, _time: f64) {}

    /// After the last sample, also when a step failed (a buffered writer flushes here).
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Records nothing.
pub struct NoRecord;

impl Recorder for NoRecord {
    fn sample(&mut self, _model: &Model) -> std::io::Result<()> {
        Ok(())
    }

    fn wants_samples(&self) -> bool {
        false
    }
}

/// Streams the samples to a CSV (header with units, then one row per sample) through a
/// buffer: nothing of the series is kept in memory.
pub struct CsvRecorder<W: Write> {
    out: std::io::BufWriter<W>,
    n_blades: usize,
}

impl<W: Write> CsvRecorder<W> {
    /// A recorder writing to `out`.
    pub fn new(out: W) -> CsvRecorder<W> {
        CsvRecorder {
            out: std::io::BufWriter::with_capacity(1 << 16, out),
            n_blades: 0,
        }
    }

    /// Writes one sample of outputs.
    pub fn row(&mut self, o: &Outputs) -> std::io::Result<()> {
        write_csv_row(&mut self.out, o, self.n_blades)
    }
}

impl<W: Write> Recorder for CsvRecorder<W> {
    fn start(&mut self, params: &Params) -> std::io::Result<()> {
        self.n_blades = params.n_blades as usize;
        writeln!(self.out, "{}", csv_header(self.n_blades))
    }

    fn sample(&mut self, model: &Model) -> std::io::Result<()> {
        self.row(&model.outputs())
    }

    fn finish(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Running statistics over the window, fed at every internal step. (In declaration
/// order: the sums of the axial force and of the torque lie apart, so that they are added
/// as two numbers, not as one pair loaded at once from the two that the step has just
/// stored, which the processor cannot forward from its store buffer.)
#[repr(C)]
struct WindowStats {
    /// Sum of the axial force over the window's steps, N.
    fz: f64,
    /// Steps per block of running extremes.
    extreme_steps: u64,
    /// Steps per block of the torsional spectrum.
    spectrum_steps: u64,
    /// Block maxima and minima of the angular speed, rad/s. With blocks of one step a
    /// block's maximum and minimum are that step's speed: it is kept once, in `max`, and
    /// `min` stays empty (see [`WindowStats::extremes`]).
    max: Vec<f64>,
    min: Vec<f64>,
    /// Block means of the angular speed, rad/s, streamed into the torsional spectrum.
    mean: StreamingSpectrum,
    block: (f64, f64, u64),
    spectrum: (f64, u64),
    /// Points pushed (the window's steps and its start).
    points: u64,
    stuck: u64,
    stuck_lateral: u64,
    depth: f64,
    r2_max: f64,
    winding: indices::Winding,
    /// Steps whose loads were added (the window's points after its first).
    load_steps: u64,
    /// Time, z, theta and contact events at the window's first point.
    first: Option<(f64, f64, f64, u64)>,
    /// The same at its last point.
    last: Option<(f64, f64, f64, u64)>,
    /// Sum of the torque on bit over the window's steps, N m.
    tb: f64,
}

impl WindowStats {
    fn new(window_points: u64, dt: f64, work: &Rc<RefCell<Transforms>>) -> WindowStats {
        let cap = |steps: u64| (window_points / steps + 2).min(MAX_EXTREME_BLOCKS + 2) as usize;
        let extreme_steps = window_points.div_ceil(MAX_EXTREME_BLOCKS).max(1);
        let spectrum_steps = ((SPECTRUM_BLOCK / dt).round() as u64).max(1);
        let min_cap = if extreme_steps == 1 {
            0
        } else {
            cap(extreme_steps)
        };
        WindowStats {
            fz: 0.0,
            extreme_steps,
            spectrum_steps,
            max: Vec::with_capacity(cap(extreme_steps)),
            min: Vec::with_capacity(min_cap),
            mean: StreamingSpectrum::new(
                spectrum_steps as f64 * dt,
                window_points / spectrum_steps + 2,
            )
            .sharing(work),
            block: (f64::NEG_INFINITY, f64::INFINITY, 0),
            spectrum: (0.0, 0),
            points: 0,
            stuck: 0,
            stuck_lateral: 0,
            depth: 0.0,
            r2_max: 0.0,
            winding: indices::Winding::default(),
            load_steps: 0,
            first: None,
            last: None,
            tb: 0.0,
        }
    }

    /// Bytes held for the blocks and the torsional spectrum (allocated capacity).
    fn memory_bytes(&self) -> usize {
        (self.max.capacity() + self.min.capacity()) * std::mem::size_of::<f64>()
            + self.mean.memory_bytes()
    }

    /// The block maxima and minima (with blocks of one step, the same series twice).
    fn extremes(&self) -> (&[f64], &[f64]) {
        if self.extreme_steps == 1 {
            (&self.max, &self.max)
        } else {
            (&self.max, &self.min)
        }
    }

    /// The model's time, z, theta and contact events at time `t` (s).
    fn point(model: &Model, t: f64) -> (f64, f64, f64, u64) {
        let k = &model.state().kin;
        (t, k.z, k.theta, model.contact_events())
    }

    /// Adds the model's state after a step (or at the start), given as its kinematics
    /// `k` and interaction `c`; `FIRST` at the window's first point (no step of the window
    /// led to it, so its loads are not added), `SINGLE` with blocks of one step, `MOVES`
    /// when the lateral state can move (else it is the first point's throughout, which
    /// alone is added to the offset and the winding: adding it again changes neither);
    /// `lateral` when the lateral motion can stick at all ([`Model::stuck_lateral`] is
    /// false otherwise).
    #[inline(always)]
    fn push<const FIRST: bool, const SINGLE: bool, const MOVES: bool>(
        &mut self,
        model: &Model,
        k: &Kinematics,
        c: &Contact,
        lateral: bool,
    ) {
        if !FIRST {
            let l = model.applied_loads();
            self.fz += l.fz;
            self.tb += l.tb;
        }
        self.stuck += (k.omega == 0.0) as u64;
        if lateral {
            self.stuck_lateral += model.stuck_lateral() as u64;
        }
        // (selects: the depth and the squared offset are never NaN, and a depth of -0
        // adds what +0 does)
        let d = c.d_a[0];
        self.depth += if d > 0.0 { d } else { 0.0 };
        if MOVES || FIRST {
            let r2 = k.x * k.x + k.y * k.y;
            if r2 > self.r2_max {
                self.r2_max = r2;
            }
            self.winding.push(k.x, k.y);
        }
        if SINGLE {
            self.max.push(k.omega);
        } else {
            let b = &mut self.block;
            b.0 = b.0.max(k.omega);
            b.1 = b.1.min(k.omega);
            b.2 += 1;
            if b.2 == self.extreme_steps {
                self.max.push(b.0);
                self.min.push(b.1);
                *b = (f64::NEG_INFINITY, f64::INFINITY, 0);
            }
        }
        let s = &mut self.spectrum;
        s.0 += k.omega;
        s.1 += 1;
        if s.1 == self.spectrum_steps {
            self.mean.push(s.0 / s.1 as f64);
            *s = (0.0, 0);
        }
    }
}

/// The first and last internal steps (counted from the start) whose times lie in the
/// window `w_start..=w_end` (s, with the tolerance `tol`), among `0..=total`; `None` if
/// none does. The model's time at a whole step ([`Model::time_at_step`]) does not
/// decrease with the step, so the steps in the window are consecutive.
fn window_steps(
    model: &Model,
    total: u64,
    (w_start, w_end): (f64, f64),
    tol: f64,
) -> Option<(u64, u64)> {
    let t = |i: u64| model.time_at_step(i);
    // The first step at or after the window's start, then the last one up to its end
    // (binary searches on predicates that hold from, or up to, one step on).
    let first_from = |pred: &dyn Fn(u64) -> bool| {
        let (mut lo, mut hi) = (0u64, total + 1);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if pred(mid) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        lo
    };
    let lo = first_from(&|i| t(i) + tol >= w_start);
    let after = first_from(&|i| t(i) > w_end + tol);
    (lo < after).then(|| (lo, after - 1))
}

/// Runs `params` for `cfg.duration` seconds at the nominal inputs, writing every sample to
/// `csv` if given and calling `progress(fraction)` now and then.
pub fn simulate(
    params: Params,
    cfg: RunConfig,
    csv: Option<&mut dyn Write>,
    progress: impl FnMut(f64),
) -> Result<Run, RunError> {
    match csv {
        Some(w) => simulate_into(params, cfg, &mut CsvRecorder::new(w), progress),
        None => simulate_into(params, cfg, &mut NoRecord, progress),
    }
}

/// [`simulate`] handing every sample to `recorder` (which is finished, flushed, also when
/// a step fails).
pub fn simulate_into(
    params: Params,
    cfg: RunConfig,
    recorder: &mut dyn Recorder,
    progress: impl FnMut(f64),
) -> Result<Run, RunError> {
    let started = std::time::Instant::now();
    let model = Model::new(params)?;
    if !(cfg.duration.is_finite() && cfg.duration > 0.0) {
        return Err(RunError::Model(ModelError::BadDuration {
            value: cfg.duration,
        }));
    }
    let (w_start, w_end) = (cfg.window_start, cfg.window_end.min(cfg.duration));
    if !(w_start.is_finite() && cfg.window_end.is_finite() && w_start >= 0.0 && w_start < w_end) {
        return Err(RunError::Window {
            start: cfg.window_start,
            end: cfg.window_end,
            duration: cfg.duration,
        });
    }
    if cfg.duration / params.dt > MAX_STEPS_PER_RUN {
        return Err(RunError::TooLong {
            duration: cfg.duration,
            dt: params.dt,
        });
    }
    let total = (cfg.duration / params.dt).round() as u64;
    if total == 0 {
        return Err(RunError::NoStep {
            duration: cfg.duration,
            dt: params.dt,
        });
    }
    // The window's first and last points; the means and indices need one step inside it.
    let tol = 1e-6 * params.dt;
    let points = window_steps(&model, total, (w_start, w_end), tol);
    let Some(points) = points.filter(|(first, last)| last > first) else {
        return Err(RunError::WindowTooShort {
            start: w_start,
            end: w_end,
            dt: params.dt,
            given: cfg.window_given,
        });
    };
    let window = ((w_start, w_end), points);
    let stepped = step_and_sample(model, &cfg, total, window, recorder, progress);
    let flushed = recorder.finish();
    let (model, stats, samples, first_stick) = stepped?;
    flushed?;
    let summary_memory_bytes =
        stats.memory_bytes() + samples.vz.memory_bytes() + samples.vx.memory_bytes();
    let summary = summarise(
        &params,
        &cfg,
        &model,
        stats,
        samples,
        first_stick,
        total,
        started,
    );
    Ok(Run {
        model,
        summary_memory_bytes,
        summary,
    })
}

/// The stepping loop of [`simulate_into`]: the final model, the window's statistics and
/// samples, and the first stuck time.
type Stepped = (Model, WindowStats, WindowSamples, Option<f64>);

fn step_and_sample(
    mut model: Model,
    cfg: &RunConfig,
    total: u64,
    ((w_start, w_end), (w_first, w_last)): ((f64, f64), (u64, u64)),
    recorder: &mut dyn Recorder,
    mut progress: impl FnMut(f64),
) -> Result<Stepped, RunError> {
    let params = *model.params();
    let dt = params.dt;
    let every = ((cfg.sample_interval / dt).round() as u64).max(1);
    recorder.start(&params)?;
    let window_points = ((w_end - w_start) / dt).round() as u64 + 1;
    // The three spectra's transforms (as their segments complete and at the end): one
    // planner (plans and twiddles made once a length), one buffer and scratch space.
    let work = Rc::new(RefCell::new(Transforms::new()));
    let mut stats = WindowStats::new(window_points, dt, &work);
    // Room for the window's samples at once, up to the estimators' cap (no regrowth,
    // which would hold two copies).
    let room = window_points / every + 2;
    let sample_dt = every as f64 * dt;
    let mut samples = WindowSamples {
        vz: StreamingSpectrum::new(sample_dt, room).sharing(&work),
        vx: StreamingSpectrum::new(sample_dt, room).sharing(&work),
    };
    drop(work);
    let (lateral, moves) = (model.can_stick_laterally(), model.moves_laterally());
    let mut run = Loop {
        model: &mut model,
        sampling: recorder.wants_samples(),
        recorder,
        every,
        next_sample: 0,
        next_report: 0,
        next_event: 0,
        total,
        first_stick: None,
        lateral,
        last_sample: None,
    };
    let (st, sa, pr) = (&mut stats, &mut samples, &mut progress);
    // The steps before the window (possibly none), in it (at least one) and after it.
    let stepped = (|| {
        run.steps::<false, false, false, false>(0, w_first, st, sa, pr)?;
        let range = (w_first, w_last + 1);
        match (st.extreme_steps == 1, moves) {
            (true, true) => run.window::<true, true>(range, st, sa, pr),
            (true, false) => run.window::<true, false>(range, st, sa, pr),
            (false, true) => run.window::<false, true>(range, st, sa, pr),
            (false, false) => run.window::<false, false>(range, st, sa, pr),
        }?;
        st.last = Some(WindowStats::point(run.model, run.model.time()));
        run.steps::<false, false, false, false>(w_last + 1, total + 1, st, sa, pr)
    })();
    if let Some(i) = run.last_sample {
        run.recorder.last_sample(run.model.time_at_step(i));
    }
    stepped?;
    let first_stick = run.first_stick;
    progress(1.0);
    Ok((model, stats, samples, first_stick))
}

/// The state of the stepping loop of [`step_and_sample`] between its stretches.
struct Loop<'a> {
    model: &'a mut Model,
    recorder: &'a mut dyn Recorder,
    /// The recorder is handed the samples ([`Recorder::wants_samples`]).
    sampling: bool,
    /// The point of the last sample instant reached.
    last_sample: Option<u64>,
    /// Steps between samples.
    every: u64,
    /// The points of the next sample instant and progress report, and the earlier of
    /// the two (one comparison a step).
    next_sample: u64,
    next_report: u64,
    next_event: u64,
    /// Steps of the whole run.
    total: u64,
    /// Time of the first stuck point, s.
    first_stick: Option<f64>,
    /// The lateral motion can stick (option `lateral_stick`, DBTD).
    lateral: bool,
}

/// Steps between progress reports.
const REPORT_STEPS: u64 = 100_000;

impl Loop<'_> {
    /// The window's points `from..to` (at least one): its first point, then the others
    /// (see [`WindowStats::push`] for `SINGLE` and `MOVES`).
    #[inline(always)]
    fn window<const SINGLE: bool, const MOVES: bool>(
        &mut self,
        (from, to): (u64, u64),
        stats: &mut WindowStats,
        samples: &mut WindowSamples,
        progress: &mut impl FnMut(f64),
    ) -> Result<(), RunError> {
        self.steps::<true, true, SINGLE, MOVES>(from, from + 1, stats, samples, progress)?;
        self.steps::<true, false, SINGLE, MOVES>(from + 1, to, stats, samples, progress)?;
        let points = to - from;
        stats.points += points;
        stats.load_steps += points - 1;
        Ok(())
    }

    /// The points `from..to` of the run (point i after the i-th step; point 0, the start,
    /// takes no step), all inside the summary window if `IN` (`FIRST` for its first
    /// point), all outside otherwise.
    #[inline(always)]
    fn steps<const IN: bool, const FIRST: bool, const SINGLE: bool, const MOVES: bool>(
        &mut self,
        from: u64,
        to: u64,
        stats: &mut WindowStats,
        samples: &mut WindowSamples,
        progress: &mut impl FnMut(f64),
    ) -> Result<(), RunError> {
        for i in from..to {
            if i > 0 {
                self.model.step_inlined()?;
            }
            let (s, c) = self.model.current();
            let k = &s.kin;
            if self.first_stick.is_none() && k.omega == 0.0 {
                self.first_stick = Some(self.model.time());
            }
            if IN {
                if FIRST {
                    stats.first = Some(WindowStats::point(self.model, self.model.time()));
                }
                stats.push::<FIRST, SINGLE, MOVES>(self.model, k, c, self.lateral);
            }
            if i == self.next_event {
                if i == self.next_sample {
                    self.next_sample = i + self.every;
                    self.last_sample = Some(i);
                    if self.sampling {
                        self.recorder.sample(self.model)?;
                    }
                    if IN {
                        samples.vz.push(k.vz);
                        samples.vx.push(k.vx);
                    }
                }
                if i == self.next_report {
                    self.next_report = i + REPORT_STEPS;
                    progress(i as f64 / self.total.max(1) as f64);
                }
                self.next_event = self.next_sample.min(self.next_report);
            }
        }
        Ok(())
    }
}

/// The summary from the window's running statistics and sampled series.
#[allow(clippy::too_many_arguments)]
fn summarise(
    params: &Params,
    cfg: &RunConfig,
    model: &Model,
    mut st: WindowStats,
    samples: WindowSamples,
    first_stick_s: Option<f64>,
    steps: u64,
    started: std::time::Instant,
) -> Summary {
    let dt = params.dt;
    if st.block.2 > 0 {
        st.max.push(st.block.0);
        st.min.push(st.block.1);
    }
    let end_k = model.state().kin;
    let end_t = model.time();
    let at_end = (end_t, end_k.z, end_k.theta, model.contact_events());
    let (t0, z0, theta0, events0) = st.first.unwrap_or(at_end);
    let (t1, z1, theta1, events1) = st.last.unwrap_or(at_end);
    let window = t1 - t0;
    let mean = |v: f64| if window > 0.0 { v / window } else { 0.0 };
    let torsional = std::mem::replace(&mut st.mean, StreamingSpectrum::new(1.0, 0));
    // Too few blocks to find a frequency: the indices are 0 for want of cycles.
    let unresolved = torsional.samples() < indices::MIN_SPECTRUM_SAMPLES as u64;
    let f_t = torsional.dominant_frequency();
    let (max, min) = st.extremes();
    let cycles = Cycles::from_extremes(max, min, st.extreme_steps as f64 * dt, f_t);
    let events = events1 - events0;
    let rop = mean(z1 - z0);
    let omega = mean(theta1 - theta0);
    let loads = st.load_steps.max(1) as f64;
    let (wob, tob) = (st.fz / loads, st.tb / loads);
    let area = std::f64::consts::PI * params.r * params.r;
    let mse = (rop > 0.0).then(|| (wob / area + tob * omega / (area * rop)) * 1e-6);
    let doc =
        (theta1 > theta0).then(|| (z1 - z0) / ((theta1 - theta0) / std::f64::consts::TAU) * 1e3);
    let omega0 = params.omega0;
    let (settled, mut warnings) = (true, Vec::new());
    let settled = if unresolved {
        warnings.push(format!(
            "the summary window {}..{} s is shorter than {} blocks of {} s, too short to find a \
             torsional frequency: SSI, SSFI and LVII read 0 for want of cycles, not of \
             vibration; give a longer window",
            short(t0),
            short(t1),
            indices::MIN_SPECTRUM_SAMPLES,
            short(st.spectrum_steps as f64 * dt)
        ));
        false
    } else if f_t <= 0.0 {
        settled
    } else if cycles.n < 6 {
        warnings.push(format!(
            "the summary window {}..{} s holds only {} torsional cycle{}: too short for settled indices; run longer",
            short(t0),
            short(t1),
            cycles.n,
            if cycles.n == 1 { "" } else { "s" }
        ));
        false
    } else {
        let half = cycles.n / 2;
        let (a, b) = (
            cycles.ssi_of(0..half, omega0),
            cycles.ssi_of(half..cycles.n, omega0),
        );
        let ok = (a - b).abs() <= 0.1 * a.max(b) + 0.01;
        if !ok {
            warnings.push(format!(
                "the stick-slip has not settled in the summary window {}..{} s (SSI {a:.3} in its first half, {b:.3} in its second): run longer or choose a later --window",
                short(t0),
                short(t1)
            ));
        }
        ok
    };
    Summary {
        model: match params.model {
            ModelKind::Dbtd => "dbtd".into(),
            ModelKind::Rgd => "rgd".into(),
        },
        axial_drive: match params.axial_drive {
            AxialDrive::Rop => "rop".into(),
            AxialDrive::Wob => "wob".into(),
        },
        rpm_input: omega0 / crate::model::RPM,
        rop_input_m_per_h: params.v0 / M_PER_H,
        wob_input_n: params.w0,
        duration_s: end_t,
        window_start_s: t0,
        window_end_s: t1,
        window_rule: if cfg.window_given {
            "given".into()
        } else {
            "second half of the run".into()
        },
        window_settled: settled,
        first_stick_s,
        mean_rop_m_per_h: rop / M_PER_H,
        mean_rpm: omega / crate::model::RPM,
        mean_wob_kn: wob * 1e-3,
        mean_tob_knm: tob * 1e-3,
        mse_mpa: mse,
        mean_doc_mm_per_rev: doc,
        steady_depth_mm: crate::model::steady_drilling(params).0 * 1e3,
        mean_depth_mm: st.depth / st.points.max(1) as f64 * 1e3,
        stick_fraction: st.stuck as f64 / st.points.max(1) as f64,
        lateral_stick_fraction: st.stuck_lateral as f64 / st.points.max(1) as f64,
        ssi: cycles.ssi(omega0),
        ssfi: cycles.ssfi(),
        ssfi_printed: cycles.ssfi_printed(),
        lvii: indices::lvii(events, window, f_t),
        contact_events: events,
        f_torsional_hz: f_t,
        f_axial_hz: samples.vz.dominant_frequency(),
        f_lateral_hz: samples.vx.dominant_frequency(),
        whirl: st.winding.classify(omega0),
        whirl_rate_turns_per_s: mean(st.winding.turns()),
        whirl_turns: st.winding.turns(),
        max_lateral_mm: st.r2_max.sqrt() * 1e3,
        warnings,
        wall_seconds: started.elapsed().as_secs_f64(),
        steps,
    }
}

/// Why a run failed.
#[derive(Debug)]
pub enum RunError {
    /// The model refused a parameter or failed a step.
    Model(ModelError),
    /// Writing the time series failed.
    Io(std::io::Error),
    /// The summary window is empty or lies outside the run.
    Window { start: f64, end: f64, duration: f64 },
    /// The run would take more internal steps than a run may
    /// ([`crate::model::stepper::MAX_STEPS_PER_RUN`]).
    TooLong { duration: f64, dt: f64 },
    /// The run is too short to take an internal step.
    NoStep { duration: f64, dt: f64 },
    /// The summary window (within the run; `given`, or the run's second half) holds no
    /// internal step, so no mean over it.
    WindowTooShort {
        start: f64,
        end: f64,
        dt: f64,
        given: bool,
    },
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Model(e) => e.fmt(f),
            RunError::Io(e) => write!(f, "writing the time series: {e}"),
            RunError::Window {
                start,
                end,
                duration,
            } => write!(
                f,
                "the summary window {}..{} s must be a non-empty part of the run 0..{} s",
                Num(*start),
                Num(*end),
                Num(*duration)
            ),
            RunError::TooLong { duration, dt } => write!(
                f,
                "a run of {} s at dt = {} s takes {} internal steps, more than the {} (2^40) a \
                 run may take: shorten the run or raise dt",
                Num(*duration),
                Num(*dt),
                short(duration / dt),
                Num(MAX_STEPS_PER_RUN)
            ),
            RunError::NoStep { duration, dt } => write!(
                f,
                "a run of {} s takes no internal step of dt = {} s: run for at least dt",
                Num(*duration),
                Num(*dt)
            ),
            RunError::WindowTooShort {
                start,
                end,
                dt,
                given,
            } => write!(
                f,
                "the summary window {}..{} s{} holds no internal step of dt = {} s, so nothing \
                 to average over: {}",
                Num(*start),
                Num(*end),
                if *given {
                    ""
                } else {
                    " (the second half of the run)"
                },
                Num(*dt),
                if *given {
                    "give a window at least dt long"
                } else {
                    "run for at least 4 dt"
                }
            ),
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
