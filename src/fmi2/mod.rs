//! FMI 2.0 Co-Simulation export (fmi2*): DBTD.fmu (the whole model), BitRock.fmu (the
//! bit-rock interaction alone) and DrillString.fmu (a multi-element string to couple to
//! BitRock.fmu) from the one shared library; `fmi2Instantiate` picks the
//! model by the GUID.
//!
//! - [`types`]: the FMI C types, declared from the standard.
//! - [`variables`]: the variable table of each FMU, the one source of truth.
//! - [`description`]: modelDescription.xml written from the tables.
//! - [`instance`]: the state machine, value access, and the models behind it.
//! - [`seam`]: the trait a model implements to become an FMU, and the constructor table
//!   (DrillString.fmu is built on it; [`drill_string`] is that FMU's model and table).
//! - [`state`]: FMU states (copy, serialize, deserialize).
//! - [`logging`]: categories and the logger call.
//! - [`exports`]: the `fmi2*` symbols, each behind one boundary helper that catches panics.
//!
//! The coupling contract of BitRock.fmu is in docs/fmu.md.

pub mod description;
pub mod drill_string;
pub mod exports;
pub mod instance;
pub mod logging;
pub mod seam;
pub mod state;
pub mod types;
pub mod variables;

pub use description::{guid, model_description};
pub use variables::{FMU_KINDS, FmuKind};
