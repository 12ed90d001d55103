//! The FMI 2.0 C types, declared from the standard's definitions (no header is vendored).

use std::ffi::{c_char, c_void};

/// Opaque instance handle handed to the importer (`fmi2Component`).
pub type Fmi2Component = *mut c_void;
/// Opaque FMU state handle (`fmi2FMUstate`).
pub type Fmi2FmuState = *mut c_void;
/// Importer's environment pointer passed back to the logger (`fmi2ComponentEnvironment`).
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = i32;
/// `fmi2Boolean`: 0 is false, anything else true.
pub type Fmi2Boolean = i32;
/// `fmi2Char`.
pub type Fmi2Char = c_char;
/// `fmi2String`.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = u32;

/// `fmi2True`.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2Status`, with the standard's numbering.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fmi2Status {
    /// All well.
    Ok = 0,
    /// Something is off but the call did its work.
    Warning = 1,
    /// The step could not be completed; the state of the last successful time is kept.
    Discard = 2,
    /// The call was refused or failed.
    Error = 3,
    /// The instance is unusable.
    Fatal = 4,
    /// Asynchronous step still running (never returned here).
    Pending = 5,
}

/// `fmi2Type`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi2Type {
    /// Model Exchange (refused by these FMUs).
    ModelExchange = 0,
    /// Co-Simulation.
    CoSimulation = 1,
}

/// `fmi2StatusKind`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi2StatusKind {
    /// Status of an asynchronous fmi2DoStep.
    DoStepStatus = 0,
    /// Text of a pending step.
    PendingStatus = 1,
    /// Time of the last successful step end.
    LastSuccessfulTime = 2,
    /// Whether the slave wants the simulation to end.
    Terminated = 3,
}

/// The importer's logger: printf-style, so it is always called with the format `"%s"`.
pub type Fmi2CallbackLogger = unsafe extern "C" fn(
    Fmi2ComponentEnvironment,
    Fmi2String,
    Fmi2Status,
    Fmi2String,
    Fmi2String,
    ...
);
/// `fmi2CallbackAllocateMemory`.
pub type Fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`.
pub type Fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished`.
pub type Fmi2StepFinished = unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status);

/// `fmi2CallbackFunctions`: function pointers are nullable, hence the `Option`s.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Fmi2CallbackFunctions {
    /// Mandatory.
    pub logger: Option<Fmi2CallbackLogger>,
    /// Mandatory by the standard (the FMU allocates with Rust's allocator all the same).
    pub allocate_memory: Option<Fmi2CallbackAllocateMemory>,
    /// Mandatory by the standard.
    pub free_memory: Option<Fmi2CallbackFreeMemory>,
    /// Only for asynchronous steps; may be null.
    pub step_finished: Option<Fmi2StepFinished>,
    /// Handed back to the logger.
    pub component_environment: Fmi2ComponentEnvironment,
}
