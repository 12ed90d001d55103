//! dbtd: drill-bit time-delay dynamics.
//!
//! The physics core lives in [`model`]; [`run`] records simulations and computes their
//! summaries. The C API and the FMI 2.0 Co-Simulation export wrap them. The modules of the
//! command-line tool ([`plot`], [`sweep`], [`provenance`]) need the feature `cli` (on by
//! default); the library that C and FMI users link is built without it.
#![deny(unsafe_op_in_unsafe_fn)]

pub mod capi;
pub mod fmi2;
#[cfg(feature = "cli")]
pub mod input;
pub mod model;
#[cfg(feature = "cli")]
pub mod plot;
#[cfg(feature = "cli")]
pub mod provenance;
pub mod run;
#[cfg(feature = "cli")]
pub mod sweep;
