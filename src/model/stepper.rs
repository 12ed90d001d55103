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

use super::bitrock::{BitRock, steady_drilling, steady_rop};
use super::contact::{Contact, Kinematics, Loads};
use super::params::{AxialDrive, MAX_BLADES, ModelKind, ParamError, Params, StartMode};
use serde::{Deserialize, Serialize};
use std::fmt;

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

/// Simulation time kept as whole internal steps plus any partial steps, so that times
/// reached by whole steps are bitwise the same however the steps were grouped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// Start time, s.
    pub start: f64,
    /// Whole internal steps taken.
    pub steps: u64,
    /// Sum of partial steps, s.
    pub extra: f64,
}

impl Clock {
    /// Current time for the internal step `dt`, s.
    pub fn time(&self, dt: f64) -> f64 {
        self.start + self.steps as f64 * dt + self.extra
    }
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
    /// The bit centre left the hole: its offset exceeds half the bit radius (the lateral
    /// motion is unbounded, as with the literal equations at low speed); the model is left
    /// at `time`.
    LateralRunaway { time: f64, offset: f64 },
    /// The axial spring stretched by more than a metre beyond its static stretch: a bit
    /// bounce that grows without bound (seen with the single-delay RGD model after a
    /// violent start); the model is left at `time`.
    AxialRunaway { time: f64, stretch: f64 },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Param(e) => e.fmt(f),
            ModelError::BadInput { name, value } => {
                write!(f, "input {name} = {value} is not a finite number")
            }
            ModelError::BadDuration { value } => {
                write!(f, "duration {value} s must be finite and positive")
            }
            ModelError::NonFinite { time, variable } => {
                write!(
                    f,
                    "the step from t = {time} s made {variable} non-finite; the state was kept"
                )
            }
            ModelError::LateralRunaway { time, offset } => write!(
                f,
                "at t = {time} s the bit centre is {:.1} mm off the hole axis, more than half the bit radius: \
                 the lateral motion is unbounded (the literal model's elastic collision lets it grow: set zeta_p > 0)",
                offset * 1e3
            ),
            ModelError::AxialRunaway { time, stretch } => write!(
                f,
                "at t = {time} s the axial spring is stretched {stretch:.3} m: the bit bounce grows without bound"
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
    /// bit also carries W0).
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
}

/// Lateral depth above which a blade out of contact comes into contact, m. It stays in
/// contact until its depth falls to zero or below (hysteresis: grazing does not count).
pub const CONTACT_THRESHOLD: f64 = 1e-6;

/// Blades in lateral contact (bit i for blade i) at the interaction `c`, given those in
/// contact before: a blade enters above [`CONTACT_THRESHOLD`] and stays in while its depth
/// is positive. The one rule for every stepper (the model, BitRock.fmu), so that they
/// count the same contact events.
pub fn lateral_contacts(c: &Contact, before: u32) -> u32 {
    let mut mask = 0;
    for (i, &d) in c.d_l.iter().enumerate().take(c.n) {
        let was = before & (1 << i) != 0;
        if d > CONTACT_THRESHOLD || (was && d > 0.0) {
            mask |= 1 << i;
        }
    }
    mask
}

/// The DBTD (or RGD) model: parameters, state, inputs and history.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Model {
    params: Params,
    state: BitState,
    inputs: Inputs,
    clock: Clock,
    bit: BitRock,
    contact_events: u64,
    /// Bit i set: blade i in lateral contact.
    in_contact: u32,
    /// Interaction at the current state (derived from state and history).
    #[serde(skip)]
    contact: Contact,
    /// Loads the last step applied (zero before the first step after creation or a
    /// restore); for running statistics.
    #[serde(skip)]
    applied: Loads,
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
            let (_, fz, tb) = steady_drilling(&p);
            // With the imposed WOB the spring and damper stay at their static stretch,
            // counted as zero; with the imposed ROP the spring carries W0 - F_z.
            state.kin.z = match p.axial_drive {
                AxialDrive::Rop => (p.w0 - fz) / p.k_a,
                AxialDrive::Wob => 0.0,
            };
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
            contact_events: 0,
            in_contact: 0,
            contact: Contact::default(),
            applied: Loads::default(),
        };
        m.contact = m.bit.evaluate(&m.state.kin);
        m.in_contact = lateral_contacts(&m.contact, 0);
        Ok(m)
    }

    /// Recomputes derived data after deserialization.
    pub fn rebuild(&mut self) {
        self.bit.rebuild();
        self.contact = self.bit.evaluate(&self.state.kin);
    }

    /// Parameters in use.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Current state.
    pub fn state(&self) -> &BitState {
        &self.state
    }

    /// The bit-rock interaction and its history.
    pub fn bit_rock(&self) -> &BitRock {
        &self.bit
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.clock.time(self.params.dt)
    }

    /// Sets the start time (before any step), s.
    pub fn set_start_time(&mut self, t: f64) -> Result<(), ModelError> {
        if !t.is_finite() {
            return Err(ModelError::BadDuration { value: t });
        }
        self.clock = Clock {
            start: t,
            steps: 0,
            extra: 0.0,
        };
        self.inputs.t_ref = t;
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
    pub fn set_inputs_with_rates(
        &mut self,
        omega0: f64,
        v0: f64,
        w0: f64,
        rates: [f64; 3],
    ) -> Result<(), ModelError> {
        for (name, value) in [("omega0", omega0), ("v0", v0), ("w0", w0)] {
            if !value.is_finite() {
                return Err(ModelError::BadInput { name, value });
            }
        }
        for (name, value) in [
            ("omega0 rate", rates[0]),
            ("v0 rate", rates[1]),
            ("w0 rate", rates[2]),
        ] {
            if !value.is_finite() {
                return Err(ModelError::BadInput { name, value });
            }
        }
        self.inputs = Inputs {
            omega0,
            v0,
            w0,
            rates,
            t_ref: self.time(),
        };
        Ok(())
    }

    /// Axial force (down) and torque the string applies to the bit at time t, N and N m.
    /// Imposed ROP (Eq. 1): `W0 - c_a (z_dot - v0) - k_a (z - z_hook)`; imposed WOB: `W0`.
    #[inline]
    fn drive(&self, t: f64) -> (f64, f64) {
        let p = &self.params;
        let (omega0, v0, w0) = self.inputs.at(t);
        let k = &self.state.kin;
        let f = match p.axial_drive {
            AxialDrive::Rop => w0 - p.c_a * (k.vz - v0) - p.k_a * (k.z - self.state.z_hook),
            AxialDrive::Wob => w0,
        };
        let t = -p.c_t * (k.omega - omega0) - p.k_t * (k.theta - self.state.phi);
        (f, t)
    }

    /// Loads on the rock at the current state and inputs.
    pub fn loads(&self) -> Loads {
        let (f, t) = self.drive(self.time());
        self.contact
            .resolve(self.state.kin.omega, self.state.kin.vz, f, t)
    }

    /// One internal step of length `dt` (the parameter).
    pub fn step(&mut self) -> Result<(), ModelError> {
        self.step_by(self.params.dt)?;
        self.clock.steps += 1;
        Ok(())
    }

    /// Advances by `h` seconds (one step of that length; h should not exceed dt).
    fn step_by(&mut self, h: f64) -> Result<(), ModelError> {
        let p = self.params;
        let t0 = self.time();
        let (f_drive, t_drive) = self.drive(t0);
        let k0 = self.state.kin;
        let loads = self.contact.resolve(k0.omega, k0.vz, f_drive, t_drive);

        let mut k1 = k0;
        // Axial and torsional: stuck motion stays stuck; a speed that would change sign is
        // stopped at zero.
        let advance = |v: f64, a: f64, held: bool| {
            if held {
                return 0.0;
            }
            let v1 = v + h * a;
            if v != 0.0 && v1 * v <= 0.0 { 0.0 } else { v1 }
        };
        k1.vz = advance(k0.vz, (f_drive - loads.fz) / p.m, loads.held_axial);
        k1.omega = advance(k0.omega, (t_drive - loads.tb) / p.j, loads.held_rotation);
        if p.model == ModelKind::Dbtd {
            k1.vx = k0.vx + h * (-p.c_b * k0.vx - p.k_b * k0.x - loads.fx) / p.m;
            k1.vy = k0.vy + h * (-p.c_b * k0.vy - p.k_b * k0.y - loads.fy) / p.m;
            k1.x = k0.x + h * k1.vx;
            k1.y = k0.y + h * k1.vy;
        }
        k1.z = k0.z + h * k1.vz;
        k1.theta = k0.theta + h * k1.omega;
        let (om_a, v_a, _) = self.inputs.at(t0);
        let (om_b, v_b, _) = self.inputs.at(t0 + h);
        let phi = self.state.phi + 0.5 * h * (om_a + om_b);
        // Imposed WOB: the hook is released at the bit's speed, the stretch stays as it was.
        let z_hook = match p.axial_drive {
            AxialDrive::Rop => self.state.z_hook + 0.5 * h * (v_a + v_b),
            AxialDrive::Wob => self.state.z_hook + (k1.z - k0.z),
        };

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
            return Err(ModelError::NonFinite { time: t0, variable });
        }
        if k1.x * k1.x + k1.y * k1.y > 0.25 * p.r * p.r {
            let offset = k1.x.hypot(k1.y);
            return Err(ModelError::LateralRunaway { time: t0, offset });
        }
        let stretch = k1.z - z_hook;
        if stretch.abs() > 1.0 + p.w0.abs() / p.k_a {
            return Err(ModelError::AxialRunaway { time: t0, stretch });
        }
        self.bit.commit(&k0, &k1, &self.contact);
        let contact = self.bit.evaluate(&k1);
        self.state = BitState {
            kin: k1,
            phi,
            z_hook,
        };
        self.contact = contact;
        self.applied = loads;
        let mask = lateral_contacts(&self.contact, self.in_contact);
        self.contact_events += (mask & !self.in_contact).count_ones() as u64;
        self.in_contact = mask;
        Ok(())
    }

    /// Steps until `t_end` (s): whole internal steps, then one partial step for any
    /// remainder longer than a millionth of a step.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), ModelError> {
        if !t_end.is_finite() {
            return Err(ModelError::BadDuration { value: t_end });
        }
        let dt = self.params.dt;
        let tol = 1e-6 * dt;
        while self.time() + dt <= t_end + tol {
            self.step()?;
        }
        let rest = t_end - self.time();
        if rest > tol {
            self.step_by(rest)?;
            self.clock.extra += rest;
        }
        Ok(())
    }

    /// Steps for `duration` seconds (> 0).
    pub fn advance(&mut self, duration: f64) -> Result<(), ModelError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ModelError::BadDuration { value: duration });
        }
        self.advance_to(self.time() + duration)
    }

    /// All outputs at the current time.
    pub fn outputs(&self) -> Outputs {
        let p = &self.params;
        let loads = self.loads();
        let k = self.state.kin;
        let (omega0, v0, _) = self.inputs.at(self.time());
        Outputs {
            time: self.time(),
            kin: k,
            rpm: k.omega * 30.0 / std::f64::consts::PI,
            fx: loads.fx,
            fy: loads.fy,
            wob: loads.fz,
            tob: loads.tb,
            top_torque: p.k_t * (self.state.phi - k.theta) + p.c_t * (omega0 - k.omega),
            string_force: match p.axial_drive {
                AxialDrive::Rop => p.k_a * (self.state.z_hook - k.z) + p.c_a * (v0 - k.vz),
                AxialDrive::Wob => 0.0,
            },
            d_a: self.contact.d_a,
            d_l: self.contact.d_l,
            stuck: k.omega == 0.0,
            stuck_axial: k.vz == 0.0,
            contact_events: self.contact_events,
            blades_in_contact: self.in_contact.count_ones(),
        }
    }

    /// Loads the last internal step applied to the bit (those of the state it started
    /// from); zero before the first step of a new or restored model.
    pub fn applied_loads(&self) -> &Loads {
        &self.applied
    }

    /// Lateral contact events so far (as [`Outputs::contact_events`]).
    pub fn contact_events(&self) -> u64 {
        self.contact_events
    }

    /// The interaction at the current state.
    pub fn contact(&self) -> &Contact {
        &self.contact
    }

    /// Bytes held by the model's history buffers.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Model>() + self.bit.memory_bytes()
    }
}
