//! The whole model: lumped string (Eq. 1) driven by the top drive, with the bit-rock
//! interaction and its history, stepped at a fixed internal time step.
//!
//! Time stepping. Each step of length h evaluates the interaction at the current state
//! (depths from the committed history), resolves the set-valued switching factors against
//! the string's drive (see [`Contact::resolve`]), then advances velocities and positions by
//! the semi-implicit (symplectic) Euler scheme: v' = v + h a(q, v), q' = q + h v'. The
//! angular and axial speeds are set to exactly zero when they would change sign within a
//! step, and a zero speed stays zero while the drive lies within the static range of the
//! rock's resistance; it is released when the drive leaves that range. There is no
//! regularised friction, so no chattering and no spurious energy. The top-drive angle and
//! hook position are integrated by the trapezoidal rule (exact for inputs that vary
//! linearly within a step). Only after the new state is known to be finite is the history
//! committed: a failed step leaves the model as it was.

use super::bit_node;
use super::bitrock::{BitRock, steady_drilling, steady_rop};
pub use super::bitrock::{CONTACT_THRESHOLD, lateral_contacts};
use super::contact::{Contact, Kinematics, Loads, penalty_damping};
use super::lateral_stick;
use super::num::{Num, short};
use super::params::{AxialDrive, MAX_BLADES, ModelKind, ParamError, Params, StartMode};
use super::rgd_kernel::RgdKernel;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Axial force (down, N) and torque (N m) that the string in state `s` applies to the bit
/// under the inputs (omega0, v0, w0). Axial force with the imposed ROP (Eq. 1):
/// `W0 - c_a (z_dot - v0) - k_a (z - z_hook)`; with the imposed WOB: `W0`.
#[inline(always)]
pub(crate) fn string_drive(
    p: &Params,
    (omega0, v0, w0): (f64, f64, f64),
    s: &BitState,
) -> (f64, f64) {
    let k = &s.kin;
    let f = match p.axial_drive {
        AxialDrive::Rop => w0 - p.c_a * (k.vz - v0) - p.k_a * (k.z - s.z_hook),
        AxialDrive::Wob => w0,
    };
    let t = -p.c_t * (k.omega - omega0) - p.k_t * (k.theta - s.phi);
    (f, t)
}

/// The axial stretch z - z_hook (m) beyond which a step stops the run as an axial runaway
/// (a bit bounce growing without bound): a metre beyond the static stretch of the weight
/// `w0` (N) on the axial stiffness `k_axial` (N/m).
#[inline(always)]
pub(crate) fn runaway_stretch(w0: f64, k_axial: f64) -> f64 {
    1.0 + w0.abs() / k_axial
}

/// Top-drive and hook inputs, possibly varying linearly in time between settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Top-drive speed omega0, rad/s.
    pub omega0: f64,
    /// Hook speed v0, m/s (down).
    pub v0: f64,
    /// Weight on bit W0, N.
    pub w0: f64,
    /// Rates of change of the three inputs (rad/s^2, m/s^2, N/s) from `t_ref` on.
    pub rates: [f64; 3],
    /// Time at which the values hold, s.
    pub t_ref: f64,
}

impl Inputs {
    /// Inputs that hold at `t_ref` (s) and vary from then on at `rates`, or the name and
    /// value of the first that is not finite.
    pub fn with_rates(
        omega0: f64,
        v0: f64,
        w0: f64,
        rates: [f64; 3],
        t_ref: f64,
    ) -> Result<Inputs, (&'static str, f64)> {
        for (name, value) in [
            ("omega0", omega0),
            ("v0", v0),
            ("w0", w0),
            ("omega0 rate", rates[0]),
            ("v0 rate", rates[1]),
            ("w0 rate", rates[2]),
        ] {
            if !value.is_finite() {
                return Err((name, value));
            }
        }
        Ok(Inputs {
            omega0,
            v0,
            w0,
            rates,
            t_ref,
        })
    }

    /// Constant inputs.
    pub fn constant(omega0: f64, v0: f64, w0: f64) -> Inputs {
        Inputs {
            omega0,
            v0,
            w0,
            rates: [0.0; 3],
            t_ref: 0.0,
        }
    }

    /// (omega0, v0, w0) at time t.
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        if self.rates == [0.0; 3] {
            return (self.omega0, self.v0, self.w0);
        }
        let dt = t - self.t_ref;
        (
            self.omega0 + self.rates[0] * dt,
            self.v0 + self.rates[1] * dt,
            self.w0 + self.rates[2] * dt,
        )
    }
}

/// The mechanical state of the string and bit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BitState {
    /// Bit kinematics.
    pub kin: Kinematics,
    /// Top-drive angle, integral of omega0, rad.
    pub phi: f64,
    /// Hook position, integral of v0, m.
    pub z_hook: f64,
}

/// Simulation time kept as whole internal steps from the start time plus a lead into the
/// next step, so that times reached by whole steps are bitwise the same however the steps
/// were grouped, and the time since the start keeps its resolution however large the
/// start time is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// Start time, s.
    pub start: f64,
    /// Whole internal steps taken.
    pub steps: u64,
    /// Time beyond the last whole step, s, in [0, dt): the state there is the partial
    /// step from the last whole step, derived and never committed (see [`Model::advance_to`]).
    pub extra: f64,
}

impl Clock {
    /// Time since the start for the internal step `dt`, s.
    pub fn elapsed(&self, dt: f64) -> f64 {
        self.steps as f64 * dt + self.extra
    }

    /// Current time for the internal step `dt`, s.
    pub fn time(&self, dt: f64) -> f64 {
        self.start + self.elapsed(dt)
    }
}

/// The most internal steps one call (`advance`, `advance_to`, an FMI `fmi2DoStep`, a C API
/// advance) may take: 2^27, about 1.3e8, i.e. 7.5 hours simulated at the default dt and a few
/// minutes of computing at 1-4 us a step. A longer request is refused at once rather than run,
/// so that no single call keeps its host for longer; split it into shorter calls.
pub const MAX_STEPS_PER_CALL: f64 = (1u64 << 27) as f64;

/// The most internal steps one command-line run may take (2^40, about 1.1e12): the run loop
/// steps one at a time and reports progress, so only nonsense durations are refused.
pub const MAX_STEPS_PER_RUN: f64 = (1u64 << 40) as f64;

/// Largest spacing of doubles at the start time, as a fraction of dt: below it the
/// communication points near the start time can still express a step. Beyond it (e.g.
/// start time 1e15 s, where doubles are 0.125 s apart) the start time is refused.
pub const START_TIME_RESOLUTION: f64 = 1e-2;

/// Spacing of doubles at |t| (the unit in the last place), s.
pub fn time_spacing(t: f64) -> f64 {
    let a = t.abs();
    f64::from_bits(a.to_bits() + 1) - a
}

/// Whether the doubles at the time `t` (s) resolve the step `dt` (s): their spacing there
/// is at most [`START_TIME_RESOLUTION`] dt. Where they do not, `t + dt` rounds to within a
/// few steps of `t` or to `t` itself, and a stepping loop that counts time would not end.
pub fn resolves_step(t: f64, dt: f64) -> bool {
    time_spacing(t) <= START_TIME_RESOLUTION * dt
}

/// What can go wrong while stepping.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// The parameters were refused.
    Param(ParamError),
    /// An input is not finite or not allowed.
    BadInput { name: &'static str, value: f64 },
    /// A duration or target time is not finite, or lies in the past.
    BadDuration { value: f64 },
    /// The step produced a non-finite state; the model is left at `time`.
    NonFinite { time: f64, variable: &'static str },
    /// A step would turn the bit too far to record in the history, or leave its range;
    /// the model is left at `time`.
    Commit {
        time: f64,
        error: super::bitrock::CommitError,
    },
    /// A duration needs more internal steps than one call may take.
    TooManySteps { duration: f64, dt: f64 },
    /// At this start time the doubles are too far apart to resolve the step dt.
    StartTime { start: f64, dt: f64 },
    /// At this time (reached by a run, or carried by a restored state) the doubles are too
    /// far apart to resolve the step dt; the model is unchanged.
    ClockResolution { time: f64, dt: f64 },
    /// The bit centre left the hole: its offset exceeds half the bit radius (the lateral
    /// motion is unbounded, as with the literal equations at low speed); the model is left
    /// at `time`.
    LateralRunaway {
        time: f64,
        offset: f64,
        /// What the lateral wall of the parameters in use was.
        wall: LateralWall,
    },
    /// The axial spring stretched by more than a metre beyond its static stretch: a bit
    /// bounce that grows without bound (seen with the single-delay RGD model after a
    /// violent start); the model is left at `time`.
    AxialRunaway { time: f64, stretch: f64 },
}

/// How the lateral motion was bounded when it ran away (for the message).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LateralWall {
    /// The literal elastic penalty collision (zeta_p = 0, no lateral stick).
    Elastic,
    /// The damped penalty collision (zeta_p > 0, no lateral stick).
    DampedPenalty,
    /// The rigid wall of the lateral stick.
    Rigid,
}

impl LateralWall {
    /// The wall the parameters `p` give.
    pub fn of(p: &Params) -> LateralWall {
        if p.lateral_stick {
            LateralWall::Rigid
        } else if p.zeta_p == 0.0 {
            LateralWall::Elastic
        } else {
            LateralWall::DampedPenalty
        }
    }

    /// Why the motion can grow with this wall, and what bounds it.
    fn explanation(self) -> &'static str {
        match self {
            LateralWall::Elastic => {
                "the literal model's elastic collision lets it grow: set zeta_p > 0 or lateral_stick = 1"
            }
            LateralWall::DampedPenalty => {
                "the penalty collision hands energy to the bit where the rotation carries a blade \
                 into wall that stands beyond its cutting limit (the overlap grows by the rotation, \
                 which zeta_p does not damp, and the radial penalty force costs no torque): set \
                 lateral_stick = 1 for a rigid wall"
            }
            LateralWall::Rigid => "even against the rigid wall of the lateral stick",
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Param(e) => e.fmt(f),
            ModelError::BadInput { name, value } => {
                write!(f, "input {name} = {} is not a finite number", Num(*value))
            }
            ModelError::BadDuration { value } => {
                write!(f, "duration {} s must be finite and positive", Num(*value))
            }
            ModelError::NonFinite { time, variable } => {
                write!(
                    f,
                    "the step from t = {} s made {variable} non-finite; the state was kept",
                    Num(*time)
                )
            }
            ModelError::Commit { time, error } => {
                write!(f, "the step from t = {} s was refused: {error}", Num(*time))
            }
            ModelError::TooManySteps { duration, dt } => write!(
                f,
                "advancing {} s at dt = {} s needs {} internal steps, more than the {} one call may take (split it into shorter calls)",
                Num(*duration),
                Num(*dt),
                short(duration / dt),
                Num(MAX_STEPS_PER_CALL)
            ),
            ModelError::StartTime { start, dt } => write!(
                f,
                "start time {} s is too large for dt = {} s: doubles there are {} s apart, more than {START_TIME_RESOLUTION} dt (use a start time nearer zero)",
                Num(*start),
                Num(*dt),
                Num(time_spacing(*start))
            ),
            ModelError::ClockResolution { time, dt } => write!(
                f,
                "time {} s is too large for dt = {} s: doubles there are {} s apart, more than {START_TIME_RESOLUTION} dt, so the clock cannot count the steps (restart from a start time nearer zero)",
                Num(*time),
                Num(*dt),
                Num(time_spacing(*time))
            ),
            ModelError::LateralRunaway { time, offset, wall } => write!(
                f,
                "at t = {} s the bit centre is {:.1} mm off the hole axis, more than half the bit radius: \
                 the lateral motion is unbounded ({})",
                Num(*time),
                Num(offset * 1e3),
                wall.explanation()
            ),
            ModelError::AxialRunaway { time, stretch } => write!(
                f,
                "at t = {} s the axial spring is stretched {:.3} m: the bit bounce grows without bound",
                Num(*time),
                Num(*stretch)
            ),
        }
    }
}

impl std::error::Error for ModelError {}

impl From<ParamError> for ModelError {
    fn from(e: ParamError) -> Self {
        ModelError::Param(e)
    }
}

/// Every output of the model at the current time, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    /// Time, s.
    pub time: f64,
    /// Bit kinematics.
    pub kin: Kinematics,
    /// Bit speed, r/min.
    pub rpm: f64,
    /// Lateral forces of the bit on the rock, N.
    pub fx: f64,
    /// Lateral forces of the bit on the rock, N.
    pub fy: f64,
    /// Weight on bit taken by the rock (F_z), N.
    pub wob: f64,
    /// Torque on bit (T_b), N m.
    pub tob: f64,
    /// Torque the string applies at the top drive, N m.
    pub top_torque: f64,
    /// Axial force of the string's spring and damper on the bit, N (positive down; the
    /// bit also carries W0). Zero with the imposed WOB, where the string delivers W0.
    pub string_force: f64,
    /// Axial depth of cut per blade, m.
    pub d_a: [f64; MAX_BLADES],
    /// Lateral depth of cut per blade, m (minus infinity where no wall or lateral off).
    pub d_l: [f64; MAX_BLADES],
    /// The rotation is stuck.
    pub stuck: bool,
    /// The axial motion is stuck.
    pub stuck_axial: bool,
    /// Lateral contact events so far: a blade out of contact (lateral depth at or below
    /// zero) coming into contact (depth above [`CONTACT_THRESHOLD`]).
    pub contact_events: u64,
    /// Blades currently in lateral contact.
    pub blades_in_contact: u32,
    /// The lateral motion is stuck (option `lateral_stick`): the bit centre is at rest
    /// while the rotation is stuck (held by the face's friction) or against the rigid wall
    /// of a blade at its lateral cutting limit.
    pub stuck_lateral: bool,
}

/// The DBTD (or RGD) model: parameters, state, inputs and history.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Model {
    params: Params,
    state: BitState,
    inputs: Inputs,
    clock: Clock,
    /// The interaction, its history and its record of lateral contacts.
    bit: BitRock,
    /// The contact record where snapshots before format 4 kept it (read from those and
    /// moved into `bit`; never written).
    #[serde(skip_serializing, deserialize_with = "events_until_v4")]
    legacy_events: u64,
    #[serde(skip_serializing, deserialize_with = "mask_until_v4")]
    legacy_mask: u32,
    /// Interaction at the current state (derived from state and history).
    #[serde(skip)]
    contact: Contact,
    /// Loads the last whole step applied (zero before the first step after creation or
    /// a restore); for running statistics.
    #[serde(skip)]
    applied: Loads,
    /// The state at the current time when it lies between whole steps (derived).
    #[serde(skip)]
    view: Option<View>,
    /// The RGD kernel when it applies to the parameters (derived; chosen when the model
    /// is built or restored).
    #[serde(skip)]
    kernel: Option<RgdKernel>,
}

fn events_until_v4<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    super::persist::field_until(d, 4, 0)
}

fn mask_until_v4<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u32, D::Error> {
    super::persist::field_until(d, 4, 0)
}

/// The model between two whole internal steps: the partial step from the last whole step
/// to the current time, with the interaction there. It is what the outputs show; it is
/// never committed to the history, and the next advance starts again from the whole step,
/// so communication points that fall between whole steps change no result of the whole
/// steps (no sticking created or released by a short step).
#[derive(Clone, Copy, Debug)]
struct View {
    state: BitState,
    contact: Contact,
    in_contact: u32,
    contact_events: u64,
}

impl Model {
    /// A model at t = 0 with the parameters' nominal inputs and initial state.
    pub fn new(params: Params) -> Result<Model, ParamError> {
        params.validate()?;
        let p = params;
        let mut state = BitState {
            kin: Kinematics {
                x: p.x0,
                y: p.y0,
                ..Default::default()
            },
            ..Default::default()
        };
        if p.model == ModelKind::Rgd {
            state.kin.x = 0.0;
            state.kin.y = 0.0;
        }
        if p.start == StartMode::Steady && p.omega0 > 0.0 {
            let (depth, fz, tb) = steady_drilling(&p);
            // With the imposed WOB the spring and damper stay at their static stretch,
            // counted as zero; with the imposed ROP the spring carries W0 - F_z.
            state.kin.z = match p.axial_drive {
                AxialDrive::Rop => (p.w0 - fz) / p.k_a,
                AxialDrive::Wob => 0.0,
            };
            // Beyond the runaway limit the first step could only fail (a slow top drive
            // under a fast hook: the depth per revolution, and the force, grow as
            // 1 / omega0); a NaN stretch is out of reach too.
            let limit = runaway_stretch(p.w0, p.k_a);
            if state.kin.z.is_nan() || state.kin.z.abs() > limit {
                return Err(ParamError::SteadyStartOutOfReach {
                    omega0: p.omega0,
                    v0: p.v0,
                    depth,
                    fz,
                    stretch: state.kin.z,
                    limit,
                });
            }
            state.kin.theta = -tb / p.k_t;
            state.kin.vz = steady_rop(&p);
            // The start perturbation: the bit turns omega_kick faster than steady.
            state.kin.omega = p.omega0 + p.omega_kick;
        }
        let bit = BitRock::new(p, state.kin.theta, state.kin.z);
        let mut m = Model {
            params: p,
            state,
            inputs: Inputs::constant(p.omega0, p.v0, p.w0),
            clock: Clock::default(),
            bit,
            legacy_events: 0,
            legacy_mask: 0,
            contact: Contact::default(),
            applied: Loads::default(),
            view: None,
            kernel: RgdKernel::of(&p),
        };
        m.contact = m.bit.evaluate(&m.state.kin);
        m.bit.settle_contacts(&m.contact);
        Ok(m)
    }

    /// Moves the contact record of a snapshot before format 4 into the interaction.
    pub(crate) fn adopt_legacy_record(&mut self) {
        let (e, m) = (
            std::mem::take(&mut self.legacy_events),
            std::mem::take(&mut self.legacy_mask),
        );
        if e != 0 || m != 0 {
            self.bit.adopt_record(e, m);
        }
    }

    /// Recomputes derived data after deserialization.
    pub fn rebuild(&mut self) {
        self.bit.rebuild();
        self.kernel = RgdKernel::of(&self.params);
        self.contact = self.bit.evaluate(&self.state.kin);
        // (a record saved by a commit is settled on that interaction already)
        self.bit.settle_contacts(&self.contact);
        self.view = None;
        if self.clock.extra > 0.0 {
            // A state saved between whole steps: derive the partial step again (it was
            // computed the same way before the save, so it gives the same values).
            match self.partial(self.clock.extra) {
                Ok(v) => self.view = Some(v),
                Err(_) => self.clock.extra = 0.0,
            }
        }
    }

    /// Parameters in use.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Current state (between whole steps, the partial step's).
    pub fn state(&self) -> &BitState {
        self.view.as_ref().map_or(&self.state, |v| &v.state)
    }

    /// The current state and interaction at once ([`Model::state`] and
    /// [`Model::contact`]).
    #[inline]
    pub fn current(&self) -> (&BitState, &Contact) {
        match &self.view {
            Some(v) => (&v.state, &v.contact),
            None => (&self.state, &self.contact),
        }
    }

    /// The bit-rock interaction and its history.
    pub fn bit_rock(&self) -> &BitRock {
        &self.bit
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.clock.time(self.params.dt)
    }

    /// Time at the whole step `steps` counted from the start time, s: what
    /// [`Model::time`] reads there when no lead into the next step is kept. It does not
    /// decrease with `steps`.
    pub fn time_at_step(&self, steps: u64) -> f64 {
        Clock {
            start: self.clock.start,
            steps,
            extra: 0.0,
        }
        .time(self.params.dt)
    }

    /// Time since the start time, s (full resolution whatever the start time).
    pub fn elapsed(&self) -> f64 {
        self.clock.elapsed(self.params.dt)
    }

    /// The start time, s.
    pub fn start_time(&self) -> f64 {
        self.clock.start
    }

    /// Time since the start of the last whole step, s.
    fn grid_elapsed(&self) -> f64 {
        self.clock.steps as f64 * self.params.dt
    }

    /// Sets the start time (before any step), s. Refused where the doubles are too far
    /// apart to resolve the step (their spacing above [`START_TIME_RESOLUTION`] dt).
    pub fn set_start_time(&mut self, t: f64) -> Result<(), ModelError> {
        if !t.is_finite() {
            return Err(ModelError::BadDuration { value: t });
        }
        let dt = self.params.dt;
        if time_spacing(t) > START_TIME_RESOLUTION * dt {
            return Err(ModelError::StartTime { start: t, dt });
        }
        self.clock = Clock {
            start: t,
            steps: 0,
            extra: 0.0,
        };
        self.view = None;
        self.inputs.t_ref = 0.0;
        Ok(())
    }

    /// Current inputs.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// Sets constant inputs from now on: top-drive speed (rad/s), hook speed (m/s) and
    /// weight on bit (N).
    pub fn set_inputs(&mut self, omega0: f64, v0: f64, w0: f64) -> Result<(), ModelError> {
        self.set_inputs_with_rates(omega0, v0, w0, [0.0; 3])
    }

    /// Sets inputs that vary linearly from now on with the given rates (per second).
    /// Between whole steps they act from the last whole step on (at most dt early).
    pub fn set_inputs_with_rates(
        &mut self,
        omega0: f64,
        v0: f64,
        w0: f64,
        rates: [f64; 3],
    ) -> Result<(), ModelError> {
        self.inputs = Inputs::with_rates(omega0, v0, w0, rates, self.elapsed())
            .map_err(|(name, value)| ModelError::BadInput { name, value })?;
        Ok(())
    }

    /// Axial force (down) and torque the string in state `s` applies to the bit at `e`
    /// seconds since the start, N and N m. Axial force with the imposed ROP (Eq. 1):
    /// `W0 - c_a (z_dot - v0) - k_a (z - z_hook)`; with the imposed WOB: `W0`.
    #[inline]
    fn drive(&self, e: f64, s: &BitState) -> (f64, f64) {
        self.drive_at(self.inputs.at(e), s)
    }

    /// [`Model::drive`] for the inputs (omega0, v0, w0) already evaluated.
    #[inline]
    fn drive_at(&self, inputs: (f64, f64, f64), s: &BitState) -> (f64, f64) {
        string_drive(&self.params, inputs, s)
    }

    /// Loads on the rock at the current state and inputs (with the lateral stick, the
    /// wall's reaction the next whole step applies).
    pub fn loads(&self) -> Loads {
        let s = self.state();
        let (f, t) = self.drive(self.elapsed(), s);
        let mut l = self.contact().resolve(s.kin.omega, s.kin.vz, f, t);
        if let Some((_, f_rock)) = self.wall(&s.kin, self.contact(), &l, (f, t), self.params.dt) {
            (l.fx, l.fy) = (f_rock[0], f_rock[1]);
        }
        l
    }

    /// With the lateral stick (option `lateral_stick`, DBTD), the lateral motion over a
    /// step of `h` s from the kinematics `k` with the interaction `c`, its resolved `loads`
    /// and the string's `drive` (N, N m), when a blade meets a rigid wall (at its lateral cutting limit, or in lateral
    /// contact while the rotation is held: a blade cannot cut without turning): the
    /// centre's resolution at the wall (see [`lateral_stick`]) and the lateral force on the
    /// rock with the wall's reaction in place of the blades' penalty forces, N. `None`
    /// when the option is off or no blade meets a rigid wall (the step is the usual one).
    fn wall(
        &self,
        k: &Kinematics,
        c: &Contact,
        loads: &Loads,
        drive: (f64, f64),
        h: f64,
    ) -> Option<(lateral_stick::Resolution, [f64; 2])> {
        if !self.can_stick_laterally() {
            return None;
        }
        let p = &self.params;
        let n = c.n.min(MAX_BLADES);
        let held = loads.held_rotation;
        let rigid = |d: f64| d >= p.d_lc || (held && d > 0.0);
        if !held && !c.d_l[..n].iter().any(|&d| rigid(d)) {
            return None;
        }
        let mut dirs = [[0.0; 2]; MAX_BLADES];
        self.bit.directions(k.theta, &mut dirs);
        let mut normals = [[0.0; 2]; MAX_BLADES];
        let mut m = 0;
        // The interaction without what the wall now supplies: while the rotation is held
        // every factor of a touching blade's gauge force is set-valued (H(v_n), H(theta_dot),
        // sign(r theta_dot + v_t) at rest), so the wall's reaction replaces all of it;
        // while the bit turns, only the penalty of Eq. 9 of a blade at its limit.
        let mut c2 = *c;
        let no_axial = [-1.0; MAX_BLADES];
        let c_pen = penalty_damping(p);
        for (i, &e) in dirs.iter().enumerate().take(n) {
            if !rigid(c.d_l[i]) {
                continue;
            }
            if held {
                let mut d_l = [f64::NEG_INFINITY; MAX_BLADES];
                d_l[0] = c.d_l[i];
                let own = Contact::evaluate(p, k, &[e], &no_axial, &d_l);
                for a in 0..2 {
                    c2.f_fixed[a] -= own.f_fixed[a];
                    c2.f_cut[a] -= own.f_cut[a];
                }
            } else if c.pull[i] > 0.0 {
                let vn = k.vx * e[0] + k.vy * e[1];
                let pen = (p.k_p * c.pull[i] + c_pen * vn).max(0.0);
                for (f, ea) in c2.f_fixed.iter_mut().zip(e) {
                    *f -= pen * ea;
                }
            }
            normals[m] = e;
            m += 1;
        }
        let l2 = c2.resolve(k.omega, k.vz, drive.0, drive.1);
        let f = [l2.fx, l2.fy];
        // The force on the bit without the wall: spring, damper and the rock's other forces.
        let g = [
            -p.c_b * k.vx - p.k_b * k.x - f[0],
            -p.c_b * k.vy - p.k_b * k.y - f[1],
        ];
        // The face's friction while the rotation is held: the law's gamma mu times the axial
        // force of the wear flats (its share H(z_dot) as the axial resolution took it).
        let face = if held {
            p.gamma * p.mu * (loads.fz - c.fz_cut - c.fz_pen).clamp(0.0, c.fz_fric)
        } else {
            0.0
        };
        let res =
            lateral_stick::resolve([k.vx, k.vy], g, p.m, h, &normals[..m], p.gamma * p.mu, face);
        Some((res, [f[0] - res.reaction[0], f[1] - res.reaction[1]]))
    }

    /// Whether the bit centre can move at all: DBTD; RGD keeps it where it starts.
    #[inline]
    pub fn moves_laterally(&self) -> bool {
        self.params.model == ModelKind::Dbtd
    }

    /// Whether the lateral motion can stick ([`Model::stuck_lateral`] is false otherwise):
    /// the option `lateral_stick` on a model whose centre moves.
    #[inline]
    pub fn can_stick_laterally(&self) -> bool {
        self.params.lateral_stick && self.moves_laterally()
    }

    /// The lateral motion is stuck (option `lateral_stick`): the bit centre at rest while
    /// the rotation is stuck (held by the face's friction) or against the rigid wall of a
    /// blade at its lateral cutting limit.
    #[inline]
    pub fn stuck_lateral(&self) -> bool {
        let p = &self.params;
        let k = &self.state().kin;
        let c = self.contact();
        self.can_stick_laterally()
            && k.vx == 0.0
            && k.vy == 0.0
            && (k.omega == 0.0 || c.d_l[..c.n.min(MAX_BLADES)].iter().any(|&d| d >= p.d_lc))
    }

    /// One internal step of length `dt` (the parameter), from the last whole step; a lead
    /// into the next step is kept.
    #[inline]
    pub fn step(&mut self) -> Result<(), ModelError> {
        self.step_inlined()
    }

    /// [`Model::step`], inlined into the caller (for a loop that steps many times in a
    /// row, such as the run loop of [`crate::run`]: no call a step).
    #[inline(always)]
    pub(crate) fn step_inlined(&mut self) -> Result<(), ModelError> {
        if self.clock.extra == 0.0 && self.view.is_none() {
            // On the grid (the usual case): nothing to set aside and restore.
            return self.step_whole();
        }
        self.step_off_grid()
    }

    /// [`Model::step`] from between two whole steps: the whole step from the last one,
    /// then the lead again.
    #[cold]
    #[inline(never)]
    fn step_off_grid(&mut self) -> Result<(), ModelError> {
        let (lead, view) = (self.clock.extra, self.view.take());
        self.clock.extra = 0.0;
        if let Err(e) = self.step_whole() {
            // Nothing was committed: the model stays where it was.
            (self.clock.extra, self.view) = (lead, view);
            return Err(e);
        }
        if lead > 0.0 {
            self.view = Some(self.partial(lead)?);
            self.clock.extra = lead;
        }
        Ok(())
    }

    /// One whole step from the last whole step (no lead).
    #[inline(always)]
    fn step_whole(&mut self) -> Result<(), ModelError> {
        if let Some(kernel) = &mut self.kernel {
            let face = self.contact.face();
            let steps = self.clock.steps;
            if let Some((next, loads)) =
                kernel.trial(&self.params, &self.state, &self.inputs, steps, &face)
            {
                let x = self.bit.commit_rgd(
                    &self.state.kin,
                    &next.kin,
                    &mut self.contact,
                    kernel.n,
                    kernel.guess,
                );
                kernel.guess_next(x, next.kin.omega);
                self.state = next;
                self.applied = loads;
                self.clock.steps += 1;
                return Ok(());
            }
            // A check failed or needs the full test: the general step decides.
        }
        self.step_general()
    }

    /// Whether the steps go through the RGD kernel (for the tests that compare it with
    /// the general step).
    #[cfg(test)]
    pub(crate) fn uses_kernel(&self) -> bool {
        self.kernel.is_some()
    }

    /// This model stepping by the general step only (for the same tests).
    #[cfg(test)]
    pub(crate) fn without_kernel(mut self) -> Model {
        self.kernel = None;
        self
    }

    /// [`Self::step_whole`] by the general step (any model).
    fn step_general(&mut self) -> Result<(), ModelError> {
        let (next, loads) = self.trial(self.params.dt)?;
        let from = self.state.kin;
        self.state = next;
        // `trial` has checked the motion (`BitRock::check_motion`); the interaction at
        // the new state, evaluated in place, sees the history just committed. The contact
        // record is settled on `self.contact` (by the last commit, `new` or `rebuild`).
        self.bit
            .commit_settled(&from, &self.state.kin, &mut self.contact);
        self.applied = loads;
        self.clock.steps += 1;
        Ok(())
    }

    /// The partial step of length `h` (< dt) from the last whole step, with the
    /// interaction at its end against the committed history; nothing is changed.
    fn partial(&self, h: f64) -> Result<View, ModelError> {
        let (state, _) = self.trial(h)?;
        let contact = self.bit.evaluate(&state.kin);
        Ok(View {
            state,
            contact,
            in_contact: self.bit.contacts_at(&contact),
            contact_events: self.bit.events_at(&contact),
        })
    }

    /// The state after a step of length `h` (at most dt) from the last whole step,
    /// checked, and the loads the step applied; nothing is changed.
    #[inline(always)]
    fn trial(&self, h: f64) -> Result<(BitState, Loads), ModelError> {
        let p = &self.params;
        // The step's start, since the start time and as a time (s): read only by inputs
        // that vary and by the errors.
        let e0 = || self.grid_elapsed();
        let time = || self.clock.start + e0();
        // Constant inputs (the usual case) are the same at both ends of the step.
        let constant = self.inputs.rates == [0.0; 3];
        let inputs_a = if constant {
            (self.inputs.omega0, self.inputs.v0, self.inputs.w0)
        } else {
            self.inputs.at(e0())
        };
        let (f_drive, t_drive) = self.drive_at(inputs_a, &self.state);
        let k0 = &self.state.kin;
        let mut loads = self.contact.resolve(k0.omega, k0.vz, f_drive, t_drive);

        // Stuck motion stays stuck; a speed that would change sign is stopped at zero (the
        // bit-node step shared with the drill string).
        let node = bit_node::BitNode {
            mass: p.m,
            inertia: p.j,
            lateral: (p.model == ModelKind::Dbtd).then_some(bit_node::LateralSupport {
                k: p.k_b,
                c: p.c_b,
                mass: p.m,
            }),
        };
        let mut k1 = bit_node::step(
            k0,
            &node,
            &bit_node::NodeLoads::from_loads(&loads, f_drive, t_drive),
            h,
        );
        // The lateral stick (an option): at a blade at its limit the wall is rigid.
        if p.lateral_stick {
            if let Some((res, f_rock)) = self.wall(k0, &self.contact, &loads, (f_drive, t_drive), h)
            {
                (k1.vx, k1.vy) = (res.v[0], res.v[1]);
                k1.x = k0.x + h * k1.vx;
                k1.y = k0.y + h * k1.vy;
                (loads.fx, loads.fy) = (f_rock[0], f_rock[1]);
            }
        }
        let (om_a, v_a, _) = inputs_a;
        let (om_b, v_b, _) = if constant {
            inputs_a
        } else {
            self.inputs.at(e0() + h)
        };
        let phi = self.state.phi + 0.5 * h * (om_a + om_b);
        // Imposed WOB: the hook is released at the bit's speed, the stretch stays as it was.
        let z_hook = match p.axial_drive {
            AxialDrive::Rop => self.state.z_hook + 0.5 * h * (v_a + v_b),
            AxialDrive::Wob => self.state.z_hook + (k1.z - k0.z),
        };

        // A sum of finite values is finite unless it overflows; only then (or for a
        // non-finite value) are the values named one by one.
        let sum = k1.x + k1.y + k1.z + k1.theta + k1.vx + k1.vy + k1.vz + k1.omega + phi + z_hook;
        if !sum.is_finite() {
            let checks = [
                ("x", k1.x),
                ("y", k1.y),
                ("z", k1.z),
                ("theta", k1.theta),
                ("vx", k1.vx),
                ("vy", k1.vy),
                ("vz", k1.vz),
                ("omega", k1.omega),
                ("top-drive angle", phi),
                ("hook position", z_hook),
            ];
            if let Some((variable, _)) = checks.iter().find(|(_, v)| !v.is_finite()) {
                return Err(ModelError::NonFinite {
                    time: time(),
                    variable,
                });
            }
        }
        if k1.x * k1.x + k1.y * k1.y > 0.25 * p.r * p.r {
            let offset = k1.x.hypot(k1.y);
            return Err(ModelError::LateralRunaway {
                time: time(),
                offset,
                wall: LateralWall::of(p),
            });
        }
        let stretch = k1.z - z_hook;
        if stretch.abs() > runaway_stretch(p.w0, p.k_a) {
            return Err(ModelError::AxialRunaway {
                time: time(),
                stretch,
            });
        }
        // Refuse a rotation too large to record (an unstable step) before any loop over
        // the nodes it crosses (the values are finite and the centre is within half the
        // bit radius: tested above).
        self.bit
            .check_rotation(k0, &k1)
            .map_err(|error| ModelError::Commit {
                time: time(),
                error,
            })?;
        Ok((
            BitState {
                kin: k1,
                phi,
                z_hook,
            },
            loads,
        ))
    }

    /// Steps until `t_end` (s): see [`Model::advance_to_elapsed`].
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), ModelError> {
        if !t_end.is_finite() {
            return Err(ModelError::BadDuration { value: t_end });
        }
        self.advance_to_elapsed(t_end - self.clock.start)
    }

    /// Steps until `e_end` seconds after the start time: whole internal steps from the
    /// last whole step, then, for a remainder longer than a millionth of a step, the
    /// partial step to `e_end` as a view of the state there (the next call starts again
    /// from the whole step). A target before the current time, or one needing more than
    /// [`MAX_STEPS_PER_CALL`] steps, is refused.
    pub fn advance_to_elapsed(&mut self, e_end: f64) -> Result<(), ModelError> {
        if !e_end.is_finite() {
            return Err(ModelError::BadDuration { value: e_end });
        }
        let dt = self.params.dt;
        let tol = 1e-6 * dt;
        let now = self.elapsed();
        if e_end < now - tol {
            return Err(ModelError::BadDuration { value: e_end - now });
        }
        if (e_end - self.grid_elapsed()) / dt > MAX_STEPS_PER_CALL {
            return Err(ModelError::TooManySteps {
                duration: e_end - now,
                dt,
            });
        }
        // The loop below counts time in doubles: where they cannot resolve dt it would not
        // end (a restored state is checked for this too; see `check`).
        let t_end = self.clock.start + e_end;
        if !(resolves_step(e_end, dt) && resolves_step(t_end, dt)) {
            return Err(ModelError::ClockResolution { time: t_end, dt });
        }
        let (lead, view, steps) = (self.clock.extra, self.view.take(), self.clock.steps);
        self.clock.extra = 0.0;
        while self.grid_elapsed() + dt <= e_end + tol {
            if let Err(e) = self.step_whole() {
                if self.clock.steps == steps {
                    // The first whole step failed: the model stays where it was.
                    (self.clock.extra, self.view) = (lead, view);
                }
                return Err(e);
            }
        }
        let rest = e_end - self.grid_elapsed();
        if rest > tol {
            self.view = Some(self.partial(rest)?);
            self.clock.extra = rest;
        }
        Ok(())
    }

    /// Steps for `duration` seconds (> 0).
    pub fn advance(&mut self, duration: f64) -> Result<(), ModelError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ModelError::BadDuration { value: duration });
        }
        self.advance_to_elapsed(self.elapsed() + duration)
    }

    /// All outputs at the current time.
    pub fn outputs(&self) -> Outputs {
        let p = &self.params;
        let loads = self.loads();
        let s = self.state();
        let k = s.kin;
        let contact = self.contact();
        let (in_contact, contact_events) = self.view.as_ref().map_or(
            (
                self.bit.contacts_at(&self.contact),
                self.bit.contact_events(),
            ),
            |v| (v.in_contact, v.contact_events),
        );
        let (omega0, v0, _) = self.inputs.at(self.elapsed());
        Outputs {
            time: self.time(),
            kin: k,
            rpm: k.omega * 30.0 / std::f64::consts::PI,
            fx: loads.fx,
            fy: loads.fy,
            wob: loads.fz,
            tob: loads.tb,
            top_torque: p.k_t * (s.phi - k.theta) + p.c_t * (omega0 - k.omega),
            string_force: match p.axial_drive {
                AxialDrive::Rop => p.k_a * (s.z_hook - k.z) + p.c_a * (v0 - k.vz),
                AxialDrive::Wob => 0.0,
            },
            d_a: contact.d_a,
            d_l: contact.d_l,
            stuck: k.omega == 0.0,
            stuck_axial: k.vz == 0.0,
            contact_events,
            blades_in_contact: in_contact.count_ones(),
            stuck_lateral: self.stuck_lateral(),
        }
    }

    /// Loads the last internal step applied to the bit (those of the state it started
    /// from); zero before the first step of a new or restored model.
    pub fn applied_loads(&self) -> &Loads {
        &self.applied
    }

    /// Lateral contact events so far (as [`Outputs::contact_events`]).
    pub fn contact_events(&self) -> u64 {
        self.bit.contact_events()
    }

    /// The interaction at the current state.
    pub fn contact(&self) -> &Contact {
        self.view.as_ref().map_or(&self.contact, |v| &v.contact)
    }

    /// Bytes held by the model's history buffers.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Model>() + self.bit.memory_bytes()
    }

    /// Checks a restored model whose parameters are validated, before anything is
    /// derived from it: the bit-rock interaction against the model's parameters, every
    /// state, input and clock value finite, the rotation angle within the node range, the
    /// bit centre within half the bit radius (as every step leaves it), the contact mask
    /// within the blade count.
    pub(crate) fn check(&self) -> Result<(), String> {
        let p = &self.params;
        self.bit.check(p)?;
        let k = &self.state.kin;
        let values = [
            ("x", k.x),
            ("y", k.y),
            ("z", k.z),
            ("theta", k.theta),
            ("vx", k.vx),
            ("vy", k.vy),
            ("vz", k.vz),
            ("omega", k.omega),
            ("top-drive angle", self.state.phi),
            ("hook position", self.state.z_hook),
            ("input omega0", self.inputs.omega0),
            ("input v0", self.inputs.v0),
            ("input w0", self.inputs.w0),
            ("input omega0 rate", self.inputs.rates[0]),
            ("input v0 rate", self.inputs.rates[1]),
            ("input w0 rate", self.inputs.rates[2]),
            ("input reference time", self.inputs.t_ref),
            ("start time", self.clock.start),
            ("partial steps", self.clock.extra),
            ("time", self.time()),
        ];
        if let Some((name, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
            return Err(format!("{name} is {v}, not a finite number"));
        }
        let nodes = k.theta / (std::f64::consts::TAU / p.angular_nodes as f64);
        if nodes.abs() > super::nodes::MAX_NODE as f64 {
            return Err(format!("rotation angle {} rad is out of range", k.theta));
        }
        if k.x * k.x + k.y * k.y > 0.25 * p.r * p.r {
            return Err(format!(
                "bit centre ({}, {}) m lies beyond half the bit radius",
                k.x, k.y
            ));
        }
        if !(resolves_step(self.elapsed(), p.dt) && resolves_step(self.time(), p.dt)) {
            return Err(format!(
                "time {} s ({} s after the start time) is too large for dt = {} s: the doubles there cannot count its steps",
                self.time(),
                self.elapsed(),
                p.dt
            ));
        }
        if !(0.0..p.dt).contains(&self.clock.extra) {
            return Err(format!(
                "time past the last whole step {} s is outside [0, dt = {} s)",
                self.clock.extra, p.dt
            ));
        }
        Ok(())
    }
}
