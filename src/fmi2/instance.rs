//! One FMU instance: the FMI state machine and value access by the variable tables, with
//! the model behind the seam ([`FmuModel`]). Safe Rust throughout; [`super::exports`] is
//! the C boundary.

use super::logging::{Category, Logger};
use super::seam::{FmuKind, FmuModel, StepFailure};
use super::types::Fmi2Status;
use super::variables::{Binding, ScalarType, Variable};
use crate::model::num::Num;
use crate::model::stepper::{START_TIME_RESOLUTION, time_spacing};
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
    pub sim: Box<dyn FmuModel>,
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
            sim: kind.new_model(),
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
        self.sim = self.kind().new_model();
        self.cache = None;
    }

    /// Restores phase, timing and model (from an FMU state).
    pub fn restore(&mut self, phase: Phase, timing: Timing, sim: Box<dyn FmuModel>) {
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
                Binding::Param(i) => self.sim.parameter(i),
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
        let mut params = Vec::new();
        let mut inputs = Vec::new();
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = self.lookup(vr, ty)?;
            let what = || format!("{} (value reference {vr}) = {}", var.name, Num(value));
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
                    params.push((i, value));
                }
                Binding::Input(i) => inputs.push((i, value)),
            }
        }
        if !params.is_empty() {
            self.sim.set_parameters(&params)?;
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
        let notes = match self.sim.do_step(t, h) {
            Ok(notes) => notes,
            Err(StepFailure::Refused(message)) => return Err(Refusal::error(message)),
            Err(StepFailure::Failed { time, message }) => {
                self.timing.last_ok = time;
                self.phase = Phase::StepFailed;
                return Err(Refusal {
                    status: Fmi2Status::Discard,
                    message: format!(
                        "step from {} to {} failed at t = {} s: {message}",
                        Num(t),
                        Num(end),
                        Num(time)
                    ),
                });
            }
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
                    "the step from {} to {} made output {} = {value}, not finite",
                    Num(t),
                    Num(end),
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
