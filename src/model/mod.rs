//! The physics core: pure safe Rust, no FFI types.
//!
//! [`Model`] is the whole DBTD (or RGD) model; its entire state, history included, is one
//! serde value, and [`Model::step`] is a function of that state and the inputs.
//! [`BitRock`] is the bit-rock interaction with its history alone; [`DrillString`] a
//! multi-element string to couple to it.

pub mod bit_node;
pub mod bitrock;
pub mod blades;
pub mod budget;
pub mod contact;
pub mod delay;
pub mod drill_string;
pub mod indices;
pub mod lateral;
pub mod lateral_stick;
pub mod nodes;
pub mod num;
pub mod params;
pub mod persist;
pub mod profile;
mod rgd_kernel;
pub mod sincos;
pub mod spectrum;
pub mod stability;
pub mod stepper;
#[cfg(test)]
mod test_rng;

pub use bitrock::{
    BitRock, CONTACT_THRESHOLD, CommitError, MAX_COMMIT_ROTATION, lateral_contacts,
    steady_drilling, steady_rop,
};
pub use contact::{Contact, Kinematics, Loads};
pub use drill_string::{BitLoads, DrillString, DrillStringError, Section, StringConfig};
pub use params::{
    ALIASES, AxialDrive, BLADE_ANGLE_NAMES, Bound, M_PER_H, MAX_BLADES, MIN_DT, ModelKind,
    PARAMETERS, ParamError, ParamInfo, ParamKind, Params, RPM, StartMode,
};
pub use persist::SnapshotError;
pub use stepper::{BitState, Inputs, LateralWall, Model, ModelError, Outputs};
