//! The physics core: pure safe Rust, no FFI types.
//!
//! [`Model`] is the whole DBTD (or RGD) model; its entire state, history included, is one
//! serde value, and [`Model::step`] is a function of that state and the inputs.
//! [`BitRock`] is the bit-rock interaction with its history alone.

pub mod bitrock;
pub mod contact;
pub mod delay;
pub mod indices;
pub mod lateral;
pub mod nodes;
pub mod params;
pub mod persist;
pub mod profile;
pub mod stepper;

pub use bitrock::{BitRock, steady_drilling, steady_rop};
pub use contact::{Contact, Kinematics, Loads};
pub use params::{
    AxialDrive, M_PER_H, MAX_BLADES, ModelKind, PARAMETERS, ParamError, ParamInfo, ParamKind,
    Params, RPM, StartMode,
};
pub use persist::SnapshotError;
pub use stepper::{
    BitState, CONTACT_THRESHOLD, Inputs, Model, ModelError, Outputs, lateral_contacts,
};
