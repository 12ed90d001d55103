//! dbtd: drill-bit time-delay dynamics.
//!
//! The physics core lives in [`model`]; [`run`] records simulations and computes their
//! summaries. The C API and the FMI 2.0 Co-Simulation export wrap them.
#![deny(unsafe_op_in_unsafe_fn)]

pub mod capi;
pub mod fmi2;
pub mod model;
pub mod plot;
pub mod provenance;
pub mod run;
pub mod sweep;
