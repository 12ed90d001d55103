//! The seam between the FMI wrapper and a model: a small trait that a model implements
//! (inputs, parameters, initialize, outputs, do_step, save/restore, capabilities), and the
//! table of constructors that [`super::instance::Sim::new`] and FMU-state restores pick
//! from by FMU kind (and so by GUID).
//!
//! DrillString.fmu is built on it. DBTD.fmu and BitRock.fmu still live in the enum arms of
//! [`super::instance::Sim`]; moving them means implementing this trait for `DbtdSim` and
//! `BitRockSim` (their bodies are the match arms) and deleting the arms.

use super::instance::{Outcome, Refusal};
use super::variables::FmuKind;

/// What a step reports for the logs.
#[derive(Debug, Default)]
pub struct StepNotes {
    /// A stick or release, for `logStick`.
    pub stick: Option<String>,
    /// Lateral contact events, for `logContact`.
    pub contact: Option<String>,
}

/// A failed step: where the model stopped (s) and why.
#[derive(Debug)]
pub struct StepFailure {
    /// Time the model was left at, s.
    pub time: f64,
    /// What went wrong, in the model's terms.
    pub message: String,
}

/// Declared capabilities, written into modelDescription.xml.
#[derive(Clone, Copy, Debug)]
pub struct Capabilities {
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `DefaultExperiment stopTime`, s.
    pub default_stop_time: f64,
    /// `DefaultExperiment stepSize`, s.
    pub default_step: f64,
}

/// A model behind an FMU instance. Value-reference lookup, types, phases and finiteness of
/// values are checked by the instance before these are called.
pub trait FmuModel: Send {
    /// Which FMU.
    fn kind(&self) -> FmuKind;
    /// A copy (for FMU states).
    fn boxed_clone(&self) -> Box<dyn FmuModel>;
    /// Current value of input `i`.
    fn input(&self, i: usize) -> f64;
    /// Sets inputs: pairs of (input number, value).
    fn set_inputs(&mut self, values: &[(usize, f64)]) -> Outcome<()>;
    /// Sets first derivatives of inputs (only if `can_interpolate_inputs`).
    fn set_input_rates(&mut self, _values: &[(usize, f64)]) -> Outcome<()> {
        Err(Refusal::error(
            "this FMU cannot interpolate inputs (canInterpolateInputs=false)",
        ))
    }
    /// Value of parameter `i` (the binding's index).
    fn parameter(&self, i: usize) -> f64;
    /// Sets parameters before initialization; each value is checked, none is stored if one
    /// is refused.
    fn set_parameters(&mut self, values: &[(usize, f64)]) -> Outcome<()>;
    /// Builds the model from parameters and inputs (fmi2ExitInitializationMode).
    fn initialize(&mut self, start_time: f64) -> Outcome<()>;
    /// Whether [`FmuModel::initialize`] has succeeded.
    fn initialized(&self) -> bool;
    /// Every output by output number, at the current state and inputs (Booleans and
    /// Integers as whole numbers).
    fn outputs(&mut self) -> Outcome<Vec<f64>>;
    /// Internal step, s (for the communication-point tolerance).
    fn internal_step(&self) -> f64;
    /// Advances from the current time to `end` (s); on failure the model is left at the
    /// last completed internal step.
    fn do_step(&mut self, end: f64) -> Result<StepNotes, StepFailure>;
    /// The whole state, serialized.
    fn save(&self) -> Vec<u8>;
}

/// Restores a model from [`FmuModel::save`]'s bytes, or says why not.
pub type Restore = fn(&[u8]) -> Result<Box<dyn FmuModel>, String>;

/// How to make and restore one FMU's model.
pub struct Constructor {
    /// Which FMU.
    pub kind: FmuKind,
    /// A fresh model with default parameters and start values.
    pub new: fn() -> Box<dyn FmuModel>,
    /// A model from [`FmuModel::save`]'s bytes.
    pub restore: Restore,
    /// Declared capabilities.
    pub capabilities: Capabilities,
}

/// The FMUs built on the seam.
pub static CONSTRUCTORS: &[Constructor] = &[super::drill_string::CONSTRUCTOR];

/// The constructor of `kind`, if it is built on the seam.
pub fn constructor(kind: FmuKind) -> Option<&'static Constructor> {
    CONSTRUCTORS.iter().find(|c| c.kind == kind)
}

impl Clone for Box<dyn FmuModel> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}

impl std::fmt::Debug for Box<dyn FmuModel> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FmuModel")
    }
}
