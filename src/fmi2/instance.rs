//! One FMU instance: the FMI state machine, value access by the variable tables, and the
//! two models behind it. Safe Rust throughout; [`super::exports`] is the C boundary.

use super::logging::{Category, Logger};
use super::seam::{FmuModel, StepNotes, constructor};
use super::types::Fmi2Status;
use super::variables::{
    Binding, Causality, FmuKind, NO_WALL_DEPTH, ScalarType, Variable, bitrock_in, dbtd_in,
};
use crate::model::stepper::{START_TIME_RESOLUTION, time_spacing};
use crate::model::{BitRock, Contact, Kinematics, MAX_BLADES, Model, PARAMETERS, Params};
use serde::{Deserialize, Serialize};

/// The phases of the FMI 2.0 Co-Simulation state machine that these FMUs use (steps are
/// synchronous, so "step in progress" and "step canceled" never occur).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1,
    /// Ready for fmi2DoStep.
    StepComplete = 2,
    /// A step returned fmi2Discard: get values, terminate, restore a state, reset.
    StepFailed = 3,
    /// After fmi2Terminate.
    Terminated = 4,
    /// A failure the instance cannot continue from: get values, reset, free.
    Error = 5,
    /// A broken invariant (a caught panic): only free.
    Fatal = 6,
}

impl Phase {
    /// Bit of this phase in an [`Call`] mask.
    pub const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// From a stored number.
    pub fn from_u8(v: u8) -> Option<Phase> {
        Some(match v {
            0 => Phase::Instantiated,
            1 => Phase::InitializationMode,
            2 => Phase::StepComplete,
            3 => Phase::StepFailed,
            4 => Phase::Terminated,
            5 => Phase::Error,
            6 => Phase::Fatal,
            _ => return None,
        })
    }

    /// Name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initialization mode",
            Phase::StepComplete => "step complete",
            Phase::StepFailed => "step failed",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
        }
    }
}

/// An exported function and the phases in which it may be called.
pub struct Call {
    /// The function's name, for messages.
    pub name: &'static str,
    /// Mask of [`Phase::bit`]s.
    pub allowed: u8,
}

impl Call {
    /// Whether the call is allowed in `phase`.
    pub fn allows(&self, phase: Phase) -> bool {
        self.allowed & phase.bit() != 0
    }
}

const I: u8 = Phase::Instantiated.bit();
const N: u8 = Phase::InitializationMode.bit();
const C: u8 = Phase::StepComplete.bit();
const F: u8 = Phase::StepFailed.bit();
const T: u8 = Phase::Terminated.bit();
const E: u8 = Phase::Error.bit();

/// The table of allowed calls (FMI 2.0 section 4.2.4, restricted to synchronous steps).
pub mod calls {
    use super::*;
    macro_rules! calls {
        ($($id:ident = $name:literal : $mask:expr;)*) => {
            $(#[doc = $name] pub const $id: Call = Call { name: $name, allowed: $mask };)*
        };
    }
    calls! {
        SET_DEBUG_LOGGING = "fmi2SetDebugLogging": I | N | C | F | T | E;
        SETUP_EXPERIMENT = "fmi2SetupExperiment": I;
        ENTER_INITIALIZATION_MODE = "fmi2EnterInitializationMode": I;
        EXIT_INITIALIZATION_MODE = "fmi2ExitInitializationMode": N;
        TERMINATE = "fmi2Terminate": C | F;
        RESET = "fmi2Reset": I | N | C | F | T | E;
        GET_REAL = "fmi2GetReal": N | C | F | T | E;
        GET_INTEGER = "fmi2GetInteger": N | C | F | T | E;
        GET_BOOLEAN = "fmi2GetBoolean": N | C | F | T | E;
        GET_STRING = "fmi2GetString": N | C | F | T | E;
        SET_REAL = "fmi2SetReal": I | N | C;
        SET_INTEGER = "fmi2SetInteger": I | N | C;
        SET_BOOLEAN = "fmi2SetBoolean": I | N | C;
        SET_STRING = "fmi2SetString": I | N | C;
        GET_FMU_STATE = "fmi2GetFMUstate": I | N | C | F | T | E;
        SET_FMU_STATE = "fmi2SetFMUstate": I | N | C | F | T | E;
        FREE_FMU_STATE = "fmi2FreeFMUstate": I | N | C | F | T | E;
        SERIALIZED_FMU_STATE_SIZE = "fmi2SerializedFMUstateSize": I | N | C | F | T | E;
        SERIALIZE_FMU_STATE = "fmi2SerializeFMUstate": I | N | C | F | T | E;
        DESERIALIZE_FMU_STATE = "fmi2DeSerializeFMUstate": I | N | C | F | T | E;
        GET_DIRECTIONAL_DERIVATIVE = "fmi2GetDirectionalDerivative": N | C | F | T | E;
        SET_REAL_INPUT_DERIVATIVES = "fmi2SetRealInputDerivatives": I | N | C;
        GET_REAL_OUTPUT_DERIVATIVES = "fmi2GetRealOutputDerivatives": C | F | T | E;
        DO_STEP = "fmi2DoStep": C;
        CANCEL_STEP = "fmi2CancelStep": 0;
        GET_STATUS = "fmi2GetStatus": C | F | T | E;
        GET_REAL_STATUS = "fmi2GetRealStatus": C | F | T | E;
        GET_INTEGER_STATUS = "fmi2GetIntegerStatus": C | F | T | E;
        GET_BOOLEAN_STATUS = "fmi2GetBooleanStatus": C | F | T | E;
        GET_STRING_STATUS = "fmi2GetStringStatus": C | F | T | E;
    }
}

/// A refused or failed call: the status to return and the message to log.
#[derive(Debug)]
pub struct Refusal {
    /// Returned status (Error unless said otherwise).
    pub status: Fmi2Status,
    /// Logged message (the boundary prefixes the function name).
    pub message: String,
}

impl Refusal {
    /// An fmi2Error with `message`.
    pub fn error(message: impl Into<String>) -> Refusal {
        Refusal {
            status: Fmi2Status::Error,
            message: message.into(),
        }
    }
}

/// Result of an instance operation.
pub type Outcome<T = Fmi2Status> = Result<T, Refusal>;

/// Experiment timing and the communication-point bookkeeping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// fmi2SetupExperiment's startTime.
    pub start_time: f64,
    /// fmi2SetupExperiment's stopTime, if defined.
    pub stop_time: Option<f64>,
    /// Where the next fmi2DoStep must start.
    pub next_time: f64,
    /// End of the last successful step (fmi2LastSuccessfulTime).
    pub last_ok: f64,
}

/// DBTD.fmu: the whole model.
#[derive(Clone, Debug)]
pub struct DbtdSim {
    /// Parameters (the inputs' initial values go into omega0, v0, w0).
    pub params: Params,
    /// The model, from fmi2ExitInitializationMode on.
    pub model: Option<Model>,
    /// Input rates set by fmi2SetRealInputDerivatives (order 1), per second.
    pub rates: [f64; 3],
    /// Model built from the current parameters for the outputs of initialization mode.
    provisional: Option<Model>,
}

/// BitRock.fmu: the interaction alone.
#[derive(Clone, Debug)]
pub struct BitRockSim {
    /// Parameters.
    pub params: Params,
    /// The interaction and its history, from fmi2ExitInitializationMode on.
    pub bit: Option<BitRock>,
    /// Current inputs: kinematics, F_drive, T_drive.
    pub inputs: [f64; 10],
    /// Kinematics up to which the history is committed.
    pub anchor: Kinematics,
    /// The interaction at the anchor (acts during the next committed motion); derived.
    anchor_contact: Contact,
    /// Interaction built from the current parameters for initialization mode.
    provisional: Option<BitRock>,
}

/// The model behind an instance.
#[derive(Clone, Debug)]
pub enum Sim {
    /// DBTD.fmu.
    Dbtd(Box<DbtdSim>),
    /// BitRock.fmu.
    BitRock(Box<BitRockSim>),
    /// An FMU built on the seam (DrillString.fmu).
    Seam(Box<dyn FmuModel>),
}

fn kin_from(v: &[f64]) -> Kinematics {
    Kinematics {
        x: v[0],
        y: v[1],
        z: v[2],
        theta: v[3],
        vx: v[4],
        vy: v[5],
        vz: v[6],
        omega: v[7],
    }
}

fn lateral_depth(d: f64) -> f64 {
    if d.is_finite() { d } else { NO_WALL_DEPTH }
}

impl Sim {
    /// A fresh model of `kind` with the default parameters and start values.
    pub fn new(kind: FmuKind) -> Sim {
        if let Some(c) = constructor(kind) {
            return Sim::Seam((c.new)());
        }
        let params = Params::default();
        match kind {
            FmuKind::Dbtd => Sim::Dbtd(Box::new(DbtdSim {
                params,
                model: None,
                rates: [0.0; 3],
                provisional: None,
            })),
            FmuKind::BitRock => {
                let mut inputs = [0.0; 10];
                for v in kind
                    .variables()
                    .iter()
                    .filter(|v| v.causality == Causality::Input)
                {
                    if let Binding::Input(i) = v.binding {
                        inputs[i] = v.start.unwrap_or(0.0);
                    }
                }
                Sim::BitRock(Box::new(BitRockSim {
                    params,
                    bit: None,
                    inputs,
                    anchor: kin_from(&inputs),
                    anchor_contact: Contact::default(),
                    provisional: None,
                }))
            }
            FmuKind::DrillString => unreachable!("DrillString.fmu is built on the seam"),
        }
    }

    /// Which FMU.
    pub fn kind(&self) -> FmuKind {
        match self {
            Sim::Dbtd(_) => FmuKind::Dbtd,
            Sim::BitRock(_) => FmuKind::BitRock,
            Sim::Seam(m) => m.kind(),
        }
    }

    /// The core parameters (None for an FMU on the seam, which has its own table).
    pub fn params(&self) -> Option<&Params> {
        match self {
            Sim::Dbtd(s) => Some(&s.params),
            Sim::BitRock(s) => Some(&s.params),
            Sim::Seam(_) => None,
        }
    }

    fn params_mut(&mut self) -> Option<&mut Params> {
        match self {
            Sim::Dbtd(s) => {
                s.provisional = None;
                Some(&mut s.params)
            }
            Sim::BitRock(s) => {
                s.provisional = None;
                Some(&mut s.params)
            }
            Sim::Seam(_) => None,
        }
    }

    /// Value of the parameter bound at index `i`.
    pub fn param(&self, i: usize) -> f64 {
        match self {
            Sim::Seam(m) => m.parameter(i),
            _ => (PARAMETERS[i].get)(self.params().expect("core parameters")),
        }
    }

    /// Whether fmi2ExitInitializationMode has built the model.
    pub fn initialized(&self) -> bool {
        match self {
            Sim::Dbtd(s) => s.model.is_some(),
            Sim::BitRock(s) => s.bit.is_some(),
            Sim::Seam(m) => m.initialized(),
        }
    }

    /// Current value of input `i`.
    pub fn input(&self, i: usize) -> f64 {
        match self {
            Sim::Dbtd(s) => match &s.model {
                Some(m) => {
                    let (o, v, w) = m.inputs().at(m.time());
                    [o, v, w][i]
                }
                None => [s.params.omega0, s.params.v0, s.params.w0][i],
            },
            Sim::BitRock(s) => s.inputs[i],
            Sim::Seam(m) => m.input(i),
        }
    }

    /// Sets inputs (already checked finite): pairs of (input number, value).
    pub fn set_inputs(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        match self {
            Sim::Dbtd(s) => match &mut s.model {
                Some(m) => {
                    let (o, v, w) = m.inputs().at(m.time());
                    let mut u = [o, v, w];
                    for &(i, x) in values {
                        u[i] = x;
                        // A new value starts a new polynomial: its rate is cleared.
                        s.rates[i] = 0.0;
                    }
                    m.set_inputs_with_rates(u[0], u[1], u[2], s.rates)
                        .map_err(|e| Refusal::error(e.to_string()))
                }
                None => {
                    s.provisional = None;
                    for &(i, x) in values {
                        s.rates[i] = 0.0;
                        match i {
                            dbtd_in::OMEGA0 => s.params.omega0 = x,
                            dbtd_in::V0 => s.params.v0 = x,
                            _ => s.params.w0 = x,
                        }
                    }
                    Ok(())
                }
            },
            Sim::BitRock(s) => {
                for &(i, x) in values {
                    s.inputs[i] = x;
                }
                if s.bit.is_none() {
                    s.anchor = kin_from(&s.inputs);
                    s.provisional = None;
                }
                Ok(())
            }
            Sim::Seam(m) => m.set_inputs(values),
        }
    }

    /// Sets first derivatives of DBTD's inputs.
    pub fn set_input_rates(&mut self, values: &[(usize, f64)]) -> Outcome<()> {
        match self {
            Sim::Dbtd(s) => {
                for &(i, x) in values {
                    s.rates[i] = x;
                }
                if let Some(m) = &mut s.model {
                    let (o, v, w) = m.inputs().at(m.time());
                    m.set_inputs_with_rates(o, v, w, s.rates)
                        .map_err(|e| Refusal::error(e.to_string()))?;
                }
                Ok(())
            }
            Sim::BitRock(_) => Err(Refusal::error(
                "BitRock.fmu cannot interpolate inputs (canInterpolateInputs=false)",
            )),
            Sim::Seam(m) => m.set_input_rates(values),
        }
    }

    /// Builds the model from the parameters and inputs (fmi2ExitInitializationMode).
    pub fn initialize(&mut self, start_time: f64) -> Outcome<()> {
        match self {
            Sim::Dbtd(s) => {
                let mut m = match s.provisional.take() {
                    Some(m) => m,
                    None => Model::new(s.params).map_err(|e| Refusal::error(e.to_string()))?,
                };
                m.set_start_time(start_time)
                    .map_err(|e| Refusal::error(e.to_string()))?;
                let (o, v, w) = (s.params.omega0, s.params.v0, s.params.w0);
                m.set_inputs_with_rates(o, v, w, s.rates)
                    .map_err(|e| Refusal::error(e.to_string()))?;
                s.model = Some(m);
                Ok(())
            }
            Sim::BitRock(s) => {
                let mut bit = match s.provisional.take() {
                    Some(b) => b,
                    None => s.build_bit()?,
                };
                s.anchor = kin_from(&s.inputs);
                s.anchor_contact = bit.evaluate(&s.anchor);
                bit.settle_contacts(&s.anchor_contact);
                s.bit = Some(bit);
                Ok(())
            }
            Sim::Seam(m) => m.initialize(start_time),
        }
    }

    /// All outputs at the current state and inputs, by output number (Booleans and
    /// Integers as whole numbers).
    pub fn outputs(&mut self) -> Outcome<Vec<f64>> {
        match self {
            Sim::Dbtd(s) => {
                if s.model.is_none() && s.provisional.is_none() {
                    s.provisional =
                        Some(Model::new(s.params).map_err(|e| Refusal::error(e.to_string()))?);
                }
                let m = s
                    .model
                    .as_ref()
                    .or(s.provisional.as_ref())
                    .expect("a model was just ensured");
                let o = m.outputs();
                let n = m.params().n_blades as usize;
                let k = o.kin;
                let mut v = vec![k.x, k.y, k.z, k.theta, k.vx, k.vy, k.vz, k.omega, o.rpm];
                v.extend([o.fx, o.fy, o.wob, o.tob, o.top_torque, o.string_force]);
                v.extend((0..MAX_BLADES).map(|i| if i < n { o.d_a[i] } else { 0.0 }));
                v.extend((0..MAX_BLADES).map(|i| {
                    if i < n {
                        lateral_depth(o.d_l[i])
                    } else {
                        NO_WALL_DEPTH
                    }
                }));
                v.push(o.stuck as u8 as f64);
                v.push(o.stuck_axial as u8 as f64);
                v.push(o.contact_events.min(i32::MAX as u64) as f64);
                v.push(o.blades_in_contact as f64);
                Ok(v)
            }
            Sim::BitRock(s) => {
                if s.bit.is_none() && s.provisional.is_none() {
                    s.provisional = Some(s.build_bit()?);
                }
                let bit = s
                    .bit
                    .as_ref()
                    .or(s.provisional.as_ref())
                    .expect("an interaction was just ensured");
                let kin = kin_from(&s.inputs);
                let contact = if s.bit.is_some() && kin == s.anchor {
                    s.anchor_contact
                } else {
                    bit.evaluate(&kin)
                };
                let l = contact.resolve(
                    kin.omega,
                    kin.vz,
                    s.inputs[bitrock_in::F_DRIVE],
                    s.inputs[bitrock_in::T_DRIVE],
                );
                let n = contact.n;
                let mut v = vec![l.fx, l.fy, l.fz, l.tb];
                v.extend((0..MAX_BLADES).map(|i| if i < n { contact.d_a[i] } else { 0.0 }));
                v.extend((0..MAX_BLADES).map(|i| {
                    if i < n {
                        lateral_depth(contact.d_l[i])
                    } else {
                        NO_WALL_DEPTH
                    }
                }));
                v.push(l.held_rotation as u8 as f64);
                v.push(l.held_axial as u8 as f64);
                v.extend([
                    l.torque_range[0],
                    l.torque_range[1],
                    l.force_range[0],
                    l.force_range[1],
                ]);
                v.push(bit.contact_events().min(i32::MAX as u64) as f64);
                v.push(bit.contacts_at(&contact).count_ones() as f64);
                Ok(v)
            }
            Sim::Seam(m) => m.outputs(),
        }
    }
}

impl BitRockSim {
    fn build_bit(&self) -> Outcome<BitRock> {
        self.params
            .validate()
            .map_err(|e| Refusal::error(e.to_string()))?;
        if let Some(msg) = crate::model::bitrock::standalone_refusal(&self.params) {
            return Err(Refusal::error(msg));
        }
        Ok(BitRock::new(
            self.params,
            self.inputs[bitrock_in::KIN + 3],
            self.inputs[bitrock_in::KIN + 2],
        ))
    }
}

/// Marks a live instance (checked on every call, to catch foreign or freed pointers early).
pub const INSTANCE_COOKIE: u64 = 0x6462_7464_666d_6932;

/// One FMU instance.
pub struct Instance {
    /// [`INSTANCE_COOKIE`] while alive.
    pub cookie: u64,
    /// The importer's logger and the category switches.
    pub log: Logger,
    /// Current phase.
    pub phase: Phase,
    /// Timing.
    pub timing: Timing,
    /// The model.
    pub sim: Sim,
    /// Output values at the current state and inputs, computed on demand.
    cache: Option<Vec<f64>>,
}

impl Instance {
    /// A freshly instantiated instance.
    pub fn new(kind: FmuKind, log: Logger) -> Instance {
        Instance {
            cookie: INSTANCE_COOKIE,
            log,
            phase: Phase::Instantiated,
            timing: Timing::default(),
            sim: Sim::new(kind),
            cache: None,
        }
    }

    /// Which FMU.
    pub fn kind(&self) -> FmuKind {
        self.sim.kind()
    }

    /// Logs an event-like message under `cat`.
    pub fn note(&self, cat: Category, message: &str) {
        self.log.log(Fmi2Status::Ok, cat, message);
    }

    /// fmi2Reset: back to the freshly instantiated state (logging settings are kept).
    pub fn reset(&mut self) {
        self.phase = Phase::Instantiated;
        self.timing = Timing::default();
        self.sim = Sim::new(self.kind());
        self.cache = None;
    }

    /// Restores phase, timing and model (from an FMU state).
    pub fn restore(&mut self, phase: Phase, timing: Timing, sim: Sim) {
        self.phase = phase;
        self.timing = timing;
        self.sim = sim;
        self.cache = None;
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Outcome {
        if !start.is_finite() {
            return Err(Refusal::error(format!("startTime = {start} is not finite")));
        }
        if let Some(s) = stop {
            if !(s.is_finite() && s >= start) {
                return Err(Refusal::error(format!(
                    "stopTime = {s} must be finite and not before startTime = {start}"
                )));
            }
        }
        self.timing = Timing {
            start_time: start,
            stop_time: stop,
            next_time: start,
            last_ok: start,
        };
        Ok(Fmi2Status::Ok)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Outcome {
        self.phase = Phase::InitializationMode;
        self.note(Category::Events, "entered initialization mode");
        Ok(Fmi2Status::Ok)
    }

    /// fmi2ExitInitializationMode: builds the model; refused parameters keep the
    /// instance in initialization mode.
    pub fn exit_initialization(&mut self) -> Outcome {
        self.sim.initialize(self.timing.start_time)?;
        self.cache = None;
        self.phase = Phase::StepComplete;
        self.note(
            Category::Events,
            &format!("initialized at t = {} s", self.timing.start_time),
        );
        Ok(Fmi2Status::Ok)
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Outcome {
        self.phase = Phase::Terminated;
        self.note(
            Category::Events,
            &format!("terminated at t = {} s", self.timing.last_ok),
        );
        Ok(Fmi2Status::Ok)
    }

    fn lookup(&self, vr: u32, ty: ScalarType) -> Outcome<&'static Variable> {
        let var = self
            .kind()
            .variable(vr)
            .ok_or_else(|| Refusal::error(format!("unknown value reference {vr}")))?;
        if var.ty != ty {
            return Err(Refusal::error(format!(
                "value reference {vr} ({}) is a {} variable, not a {}",
                var.name,
                var.ty.element(),
                ty.element()
            )));
        }
        Ok(var)
    }

    /// Reads variables of type `ty`, each value as f64.
    pub fn get(&mut self, vrs: &[u32], ty: ScalarType, out: &mut dyn FnMut(usize, f64)) -> Outcome {
        let vars: Vec<&Variable> = vrs
            .iter()
            .map(|&vr| self.lookup(vr, ty))
            .collect::<Result<_, _>>()?;
        for (k, var) in vars.iter().enumerate() {
            let value = match var.binding {
                Binding::Input(i) => self.sim.input(i),
                Binding::Param(i) => self.sim.param(i),
                Binding::Output(i) => {
                    if self.cache.is_none() {
                        self.cache = Some(self.sim.outputs()?);
                    }
                    self.cache.as_ref().expect("cache filled")[i]
                }
            };
            if !value.is_finite() {
                // Never hand a NaN or an infinity to the importer: the model is broken.
                self.phase = Phase::Error;
                return Err(Refusal::error(format!(
                    "{} = {value} is not finite; the instance is in error",
                    var.name
                )));
            }
            out(k, value);
        }
        Ok(Fmi2Status::Ok)
    }

    /// Writes variables of type `ty`; all values are checked before any is stored.
    pub fn set(&mut self, vrs: &[u32], ty: ScalarType, values: &[f64]) -> Outcome {
        let mut params = self.sim.params().copied();
        let mut seam_params = Vec::new();
        let mut param_changed = false;
        let mut inputs = Vec::new();
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = self.lookup(vr, ty)?;
            let what = || format!("{} (value reference {vr}) = {value}", var.name);
            if !value.is_finite() {
                return Err(Refusal::error(format!("{} is not a finite number", what())));
            }
            match var.binding {
                Binding::Output(_) => {
                    return Err(Refusal::error(format!(
                        "{} is an output and cannot be set",
                        what()
                    )));
                }
                Binding::Param(i) => {
                    if !matches!(self.phase, Phase::Instantiated | Phase::InitializationMode) {
                        return Err(Refusal::error(format!(
                            "{}: fixed parameter cannot be set after initialization (phase {})",
                            what(),
                            self.phase.name()
                        )));
                    }
                    match &mut params {
                        Some(p) => p
                            .set(PARAMETERS[i].name, value)
                            .map_err(|e| Refusal::error(e.to_string()))?,
                        None => seam_params.push((i, value)),
                    }
                    param_changed = true;
                }
                Binding::Input(i) => inputs.push((i, value)),
            }
        }
        if param_changed {
            match (params, &mut self.sim) {
                (_, Sim::Seam(m)) => m.set_parameters(&seam_params)?,
                (Some(p), sim) => *sim.params_mut().expect("core parameters") = p,
                (None, _) => unreachable!("only seam models lack core parameters"),
            }
        }
        if !inputs.is_empty() {
            self.sim.set_inputs(&inputs)?;
        }
        self.cache = None;
        Ok(Fmi2Status::Ok)
    }

    /// fmi2SetRealInputDerivatives (order 1 only).
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Outcome {
        let mut rates = Vec::new();
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let var = self.lookup(vr, ScalarType::Real)?;
            let Binding::Input(i) = var.binding else {
                return Err(Refusal::error(format!(
                    "{} (value reference {vr}) is not an input",
                    var.name
                )));
            };
            if order != 1 {
                return Err(Refusal::error(format!(
                    "derivative order {order} of {} is not supported (only order 1)",
                    var.name
                )));
            }
            if !value.is_finite() {
                return Err(Refusal::error(format!(
                    "derivative of {} = {value} is not a finite number",
                    var.name
                )));
            }
            rates.push((i, value));
        }
        self.sim.set_input_rates(&rates)?;
        self.cache = None;
        Ok(Fmi2Status::Ok)
    }

    /// fmi2DoStep: checks the communication point and the step, then advances. A step
    /// that fails, or after which an output would not be finite, returns fmi2Discard.
    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        if !t.is_finite() {
            return Err(Refusal::error(format!(
                "currentCommunicationPoint = {t} is not finite"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Refusal::error(format!(
                "communicationStepSize = {h} must be finite and greater than zero"
            )));
        }
        let expected = self.timing.next_time;
        let tol = point_tolerance(expected, h);
        if (t - expected).abs() > tol {
            return Err(Refusal::error(format!(
                "currentCommunicationPoint = {t} is not where the last step ended ({expected}; \
                 tolerance {tol:e} s)"
            )));
        }
        if time_spacing(t) > START_TIME_RESOLUTION * h {
            return Err(Refusal::error(format!(
                "communicationStepSize = {h} s cannot be resolved at t = {t} s, where doubles are {} s apart",
                time_spacing(t)
            )));
        }
        let end = t + h;
        if let Some(stop) = self.timing.stop_time {
            if end > stop + point_tolerance(stop, h) {
                return Err(Refusal::error(format!(
                    "step to {end} goes past stopTime = {stop}"
                )));
            }
        }
        self.cache = None;
        let notes = match &mut self.sim {
            Sim::Dbtd(s) => {
                let m = s.model.as_mut().expect("initialized in step complete");
                let before = m.outputs();
                // The model counts its own time from the start time (whole steps and a
                // lead): the target is one step on from there, whatever the rounding of
                // the importer's clock (checked against the tolerance above).
                let target = m.elapsed() + h;
                if let Err(e) = m.advance_to_elapsed(target) {
                    self.timing.last_ok = m.time();
                    self.phase = Phase::StepFailed;
                    return Err(Refusal {
                        status: Fmi2Status::Discard,
                        message: format!(
                            "step from {t} to {end} failed at t = {} s: {e}",
                            m.time()
                        ),
                    });
                }
                let after = m.outputs();
                let events = after.contact_events - before.contact_events;
                StepNotes {
                    stick: stick_note(
                        end,
                        [before.stuck, before.stuck_axial],
                        [after.stuck, after.stuck_axial],
                        "stuck",
                    ),
                    contact: (events > 0).then(|| {
                        format!(
                            "t = {end} s: {events} lateral contact event(s), {} blade(s) in contact, {} in all",
                            after.blades_in_contact, after.contact_events
                        )
                    }),
                }
            }
            Sim::BitRock(s) => {
                let bit = s.bit.as_mut().expect("initialized in step complete");
                let (f, tq) = (s.inputs[bitrock_in::F_DRIVE], s.inputs[bitrock_in::T_DRIVE]);
                let held = |c: &Contact, k: &Kinematics| {
                    let l = c.resolve(k.omega, k.vz, f, tq);
                    [l.held_rotation, l.held_axial]
                };
                let held_before = held(&s.anchor_contact, &s.anchor);
                let to = kin_from(&s.inputs);
                let events_before = bit.contact_events();
                s.anchor_contact = match bit.commit(&s.anchor, &to, &s.anchor_contact) {
                    Ok(c) => c,
                    // Nothing was recorded: the instance stays usable at t.
                    Err(e) => {
                        return Err(Refusal::error(format!(
                            "the motion from t = {t} s to {end} s cannot be committed: {e}"
                        )));
                    }
                };
                s.anchor = to;
                let new_events = bit.contact_events() - events_before;
                let held_after = held(&s.anchor_contact, &to);
                StepNotes {
                    stick: stick_note(end, held_before, held_after, "held"),
                    contact: (new_events > 0).then(|| {
                        format!(
                            "t = {end} s: {new_events} lateral contact event(s), {} in all",
                            bit.contact_events()
                        )
                    }),
                }
            }
            Sim::Seam(m) => match m.do_step(end) {
                Ok(notes) => notes,
                Err(failure) => {
                    self.timing.last_ok = failure.time;
                    self.phase = Phase::StepFailed;
                    return Err(Refusal {
                        status: Fmi2Status::Discard,
                        message: format!(
                            "step from {t} to {end} failed at t = {} s: {}",
                            failure.time, failure.message
                        ),
                    });
                }
            },
        };
        // An output that is not finite after the step: the step is discarded here, not
        // reported by a later getter.
        let outputs = self.sim.outputs()?;
        let vars = self.kind().variables();
        if let Some(bad) = vars.iter().find(|v| match v.binding {
            Binding::Output(i) => !outputs[i].is_finite(),
            _ => false,
        }) {
            let value = match bad.binding {
                Binding::Output(i) => outputs[i],
                _ => f64::NAN,
            };
            self.phase = Phase::StepFailed;
            self.timing.last_ok = t;
            return Err(Refusal {
                status: Fmi2Status::Discard,
                message: format!(
                    "the step from {t} to {end} made output {} = {value}, not finite",
                    bad.name
                ),
            });
        }
        self.cache = Some(outputs);
        self.timing.next_time = end;
        self.timing.last_ok = end;
        if let Some(m) = notes.stick {
            self.note(Category::Stick, &m);
        }
        if let Some(m) = notes.contact {
            self.note(Category::Contact, &m);
        }
        Ok(Fmi2Status::Ok)
    }
}

/// Tolerance on a communication point, s: a millionth of the step plus four spacings of
/// doubles at `t` (the importer's own rounding of its clock, however it counts it).
pub fn point_tolerance(t: f64, h: f64) -> f64 {
    1e-6 * h + 4.0 * time_spacing(t)
}

/// The stick message of a step, if the rotation or the axial motion changed: `was` and
/// `now` are (rotation, axial) flags, `word` what a set flag is called.
fn stick_note(end: f64, was: [bool; 2], now: [bool; 2], word: &str) -> Option<String> {
    let mut parts = Vec::new();
    for (what, (a, b)) in ["rotation", "axial motion"]
        .iter()
        .zip(was.into_iter().zip(now))
    {
        if a != b {
            parts.push(format!("{what} {}", if b { word } else { "released" }));
        }
    }
    (!parts.is_empty()).then(|| format!("t = {end} s: {}", parts.join(", ")))
}

/// Wrapper state for serialization (the core's snapshot rides inside).
#[derive(Serialize, Deserialize)]
pub(crate) struct SavedSim {
    pub params: Params,
    pub rates: [f64; 3],
    pub inputs: Vec<f64>,
    pub anchor: Kinematics,
    pub core: Option<Vec<u8>>,
}

impl Sim {
    /// The serializable form.
    pub(crate) fn to_saved(&self) -> SavedSim {
        match self {
            Sim::Seam(m) => SavedSim {
                params: Params::default(),
                rates: [0.0; 3],
                inputs: Vec::new(),
                anchor: Kinematics::default(),
                core: Some(m.save()),
            },
            Sim::Dbtd(s) => SavedSim {
                params: s.params,
                rates: s.rates,
                inputs: Vec::new(),
                anchor: Kinematics::default(),
                core: s.model.as_ref().map(|m| m.save_state()),
            },
            Sim::BitRock(s) => SavedSim {
                params: s.params,
                rates: [0.0; 3],
                inputs: s.inputs.to_vec(),
                anchor: s.anchor,
                core: s.bit.as_ref().map(|b| b.save_state()),
            },
        }
    }

    /// Rebuilds a model from its serializable form.
    pub(crate) fn from_saved(kind: FmuKind, saved: SavedSim) -> Result<Sim, String> {
        saved.params.validate().map_err(|e| e.to_string())?;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&saved.rates) || !finite(&saved.inputs) {
            return Err("non-finite input in state".into());
        }
        if let Some(c) = constructor(kind) {
            let bytes = saved.core.ok_or("state holds no model")?;
            return Ok(Sim::Seam((c.restore)(&bytes)?));
        }
        match kind {
            FmuKind::DrillString => unreachable!("DrillString.fmu is built on the seam"),
            FmuKind::Dbtd => {
                let model = match saved.core {
                    Some(bytes) => Some(Model::load_state(&bytes).map_err(|e| e.to_string())?),
                    None => None,
                };
                Ok(Sim::Dbtd(Box::new(DbtdSim {
                    params: saved.params,
                    model,
                    rates: saved.rates,
                    provisional: None,
                })))
            }
            FmuKind::BitRock => {
                let inputs: [f64; 10] = saved
                    .inputs
                    .as_slice()
                    .try_into()
                    .map_err(|_| "wrong number of inputs in state".to_string())?;
                let bit = match saved.core {
                    Some(bytes) => Some(BitRock::load_state(&bytes).map_err(|e| e.to_string())?),
                    None => None,
                };
                let anchor_contact = bit
                    .as_ref()
                    .map(|b| b.evaluate(&saved.anchor))
                    .unwrap_or_default();
                Ok(Sim::BitRock(Box::new(BitRockSim {
                    params: saved.params,
                    bit,
                    inputs,
                    anchor: saved.anchor,
                    anchor_contact,
                    provisional: None,
                })))
            }
        }
    }
}
