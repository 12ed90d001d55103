//! The seam between the FMI wrapper and a model: the small trait every FMU's model
//! implements ([`FmuModel`]: inputs, parameters, initialize, outputs, do_step,
//! save/restore) and the one table of FMUs ([`CONSTRUCTORS`]) that `fmi2Instantiate`,
//! FMU-state restores and the description writer pick from by FMU kind (and so by GUID):
//! each row names the FMU, its variable table, its constructors and its capabilities.
//!
//! Adding an FMU: a new file with the model, its variable table and its [`Constructor`]
//! (as [`super::drill_string`]), then here a variant of [`FmuKind`] and its row in
//! [`CONSTRUCTORS`] (and the `pub mod` line in `mod.rs`). Nothing else dispatches on the
//! kind.

use super::instance::{Outcome, Refusal};
use super::variables::{Causality, Variable};
use std::sync::OnceLock;

/// Which FMU an instance or a description is: a row of [`CONSTRUCTORS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FmuKind {
    /// DBTD.fmu: the whole model (lumped string and bit-rock interaction).
    Dbtd = 0,
    /// BitRock.fmu: the bit-rock interaction alone, for an external string model.
    BitRock = 1,
    /// DrillString.fmu: a multi-element drill string for BitRock.fmu.
    DrillString = 2,
}

/// The FMUs, in the order of [`CONSTRUCTORS`].
pub const FMU_KINDS: [FmuKind; 3] = [FmuKind::Dbtd, FmuKind::BitRock, FmuKind::DrillString];

/// The table of FMUs, one row per [`FmuKind`] in its order.
pub static CONSTRUCTORS: [Constructor; FMU_KINDS.len()] = [
    super::dbtd::CONSTRUCTOR,
    super::bitrock::CONSTRUCTOR,
    super::drill_string::CONSTRUCTOR,
];

/// What a step reports for the logs.
#[derive(Debug, Default)]
pub struct StepNotes {
    /// A stick or release, for `logStick`.
    pub stick: Option<String>,
    /// Lateral contact events, for `logContact`.
    pub contact: Option<String>,
}

/// Why a step did not complete.
#[derive(Debug)]
pub enum StepFailure {
    /// Refused before anything changed (fmi2Error): the instance stays usable where the
    /// step would have started.
    Refused(String),
    /// The model failed within the step and was left at `time` (fmi2Discard).
    Failed {
        /// Time the model was left at, s.
        time: f64,
        /// What went wrong, in the model's terms.
        message: String,
    },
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
/// values are checked by the instance before these are called; `i` is the binding's index
/// in the model's variable table.
pub trait FmuModel: Send {
    /// Which FMU.
    fn kind(&self) -> FmuKind;
    /// A copy (for FMU states).
    fn boxed_clone(&self) -> Box<dyn FmuModel>;
    /// Current value of input `i`.
    fn input(&self, i: usize) -> f64;
    /// Sets inputs: pairs of (input number, value).
    fn set_inputs(&mut self, values: &[(usize, f64)]) -> Outcome<()>;
    /// Sets first derivatives of inputs (only with `can_interpolate_inputs`).
    fn set_input_rates(&mut self, _values: &[(usize, f64)]) -> Outcome<()> {
        Err(Refusal::error(format!(
            "{}.fmu cannot interpolate inputs (canInterpolateInputs=false)",
            self.kind().model_identifier()
        )))
    }
    /// Value of parameter `i`.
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
    /// Advances from the communication point `t` by `h` (s, checked by the instance).
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepNotes, StepFailure>;
    /// The whole state, serialized (read back by the row's [`Constructor::restore`]).
    fn save(&self) -> Vec<u8>;
}

/// Restores a model from [`FmuModel::save`]'s bytes, checking them as untrusted data, or
/// says why not.
pub type Restore = fn(&[u8]) -> Result<Box<dyn FmuModel>, String>;

/// One row of the table of FMUs.
pub struct Constructor {
    /// Which FMU.
    pub kind: FmuKind,
    /// `modelIdentifier`: names the shared object inside the archive.
    pub model_identifier: &'static str,
    /// One line for the description.
    pub summary: &'static str,
    /// Tag stored in serialized FMU states (never reused).
    pub tag: u8,
    /// Builds the variable table (sorted by value reference).
    pub variables: fn() -> Vec<Variable>,
    /// A fresh model with default parameters and start values.
    pub new: fn() -> Box<dyn FmuModel>,
    /// A model from [`FmuModel::save`]'s bytes.
    pub restore: Restore,
    /// Declared capabilities.
    pub capabilities: Capabilities,
}

impl FmuKind {
    /// The row of this FMU.
    pub fn constructor(self) -> &'static Constructor {
        &CONSTRUCTORS[self as usize]
    }

    /// `modelIdentifier`: names the shared object inside the archive.
    pub fn model_identifier(self) -> &'static str {
        self.constructor().model_identifier
    }

    /// One line for the description.
    pub fn summary(self) -> &'static str {
        self.constructor().summary
    }

    /// Tag stored in serialized FMU states.
    pub(crate) fn tag(self) -> u8 {
        self.constructor().tag
    }

    /// Declared capabilities.
    pub fn capabilities(self) -> Capabilities {
        self.constructor().capabilities
    }

    /// The variable table (built once).
    pub fn variables(self) -> &'static [Variable] {
        static TABLES: [OnceLock<Vec<Variable>>; FMU_KINDS.len()] =
            [const { OnceLock::new() }; FMU_KINDS.len()];
        TABLES[self as usize].get_or_init(self.constructor().variables)
    }

    /// Looks a value reference up.
    pub fn variable(self, vr: u32) -> Option<&'static Variable> {
        let vars = self.variables();
        // Tables are sorted by value reference.
        vars.binary_search_by_key(&vr, |v| v.vr)
            .ok()
            .map(|i| &vars[i])
    }

    /// Number of inputs.
    pub fn input_count(self) -> usize {
        self.variables()
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .count()
    }

    /// A fresh model of this FMU.
    pub fn new_model(self) -> Box<dyn FmuModel> {
        (self.constructor().new)()
    }
}

/// The stick message of a step, if the rotation or the axial motion changed: `was` and
/// `now` are (rotation, axial) flags, `word` what a set flag is called.
pub fn stick_note(end: f64, was: [bool; 2], now: [bool; 2], word: &str) -> Option<String> {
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

/// A refusal (fmi2Error) whose message is `e`.
pub fn refuse(e: impl std::fmt::Display) -> Refusal {
    Refusal::error(e.to_string())
}

impl Clone for Box<dyn FmuModel> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}

impl std::fmt::Debug for Box<dyn FmuModel> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FmuModel({})", self.kind().model_identifier())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_one_row_per_kind_in_order_with_distinct_tags_and_names() {
        for (i, kind) in FMU_KINDS.into_iter().enumerate() {
            assert_eq!(kind as usize, i);
            assert_eq!(CONSTRUCTORS[i].kind, kind);
            assert_eq!(kind.new_model().kind(), kind);
        }
        for a in &CONSTRUCTORS {
            for b in &CONSTRUCTORS {
                if a.kind != b.kind {
                    assert_ne!(a.tag, b.tag);
                    assert_ne!(a.model_identifier, b.model_identifier);
                }
            }
        }
    }
}
