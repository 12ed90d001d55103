//! FMI 2.0 Co-Simulation export (fmi2*): DBTD.fmu (the whole model), BitRock.fmu (the
//! bit-rock interaction alone) and DrillString.fmu (a multi-element string to couple to
//! BitRock.fmu) from the one shared library; `fmi2Instantiate` picks the model by the
//! GUID from the seam's table.
//!
//! - [`seam`]: the trait a model implements to become an FMU ([`seam::FmuModel`]) and the
//!   table of FMUs ([`seam::CONSTRUCTORS`]): name, variable table, constructors and
//!   capabilities of each.
//! - [`dbtd`], [`bitrock`], [`drill_string`]: one file per FMU, its model behind the trait
//!   and its variable table (inputs, parameters, and outputs with their getters).
//! - [`variables`]: what a variable table is made of and the helpers that build them.
//! - [`description`]: modelDescription.xml written from the tables.
//! - [`instance`]: the state machine and value access, for any model on the seam.
//! - [`state`]: FMU states (copy, serialize, deserialize).
//! - [`logging`]: categories and the logger call.
//! - [`exports`]: the `fmi2*` symbols, each behind one boundary helper that catches panics.
//! - [`types`]: the FMI C types, declared from the standard.
//!
//! The coupling contract of BitRock.fmu is in docs/fmu.md.

pub mod bitrock;
pub mod dbtd;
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
