//! The stable C API (`dbtd_*`), declared in the committed header `include/dbtd.h`.
//!
//! The header is generated from this module by cbindgen (`cbindgen.toml`); the test
//! `tests/capi_header.rs` regenerates it and fails on any difference. The rules every
//! function follows (status codes, the thread's last error message, size-prefixed structs,
//! handle ownership) are written at the top of the header and in `docs/c-api.md`.
//!
//! Layout: [`boundary`] holds the panic guard and pointer checks; [`params`], [`model`],
//! [`bitrock`] and [`indices`] hold the exported functions. No physics lives here: every
//! function converts its arguments, calls [`crate::model`] and converts the result.

pub mod bitrock;
pub(crate) mod boundary;
pub(crate) mod handle;
pub mod indices;
pub mod model;
pub mod params;

use boundary::{copy_c_text, guard, try_out, try_slice_mut};
use std::ffi::c_char;

/// Major version of the C API. A change of major version may break source or binary
/// compatibility; within one major version the API only grows.
pub const DBTD_VERSION_MAJOR: u32 = 1;
/// Minor version of the C API: bumped when functions, status codes or struct fields are
/// appended.
pub const DBTD_VERSION_MINOR: u32 = 6;
/// Patch version of the C API: bumped for fixes that change no declaration.
pub const DBTD_VERSION_PATCH: u32 = 0;
/// The version as one number, `major * 1000000 + minor * 1000 + patch`, as returned by
/// `dbtd_version()`.
pub const DBTD_VERSION: u32 = 1_006_000;

/// Status returned by every function that can fail. The numbers are fixed: new codes are
/// only ever appended, and existing numbers never change meaning. On any status other than
/// `DBTD_STATUS_OK`, `dbtd_last_error_message()` describes what went wrong.
#[allow(non_camel_case_types)]
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum dbtd_status {
    /// Success.
    Ok = 0,
    /// A pointer argument that must not be NULL was NULL.
    NullPointer = 1,
    /// A struct's `struct_size` field is smaller than the first released version of the
    /// struct or larger than 4096 (most likely not initialised to `sizeof`).
    WrongStructSize = 2,
    /// A number argument (input, duration, kinematics, sample) is NaN or infinite.
    NotFinite = 3,
    /// An argument is invalid in another way (not UTF-8, an index out of range, ...).
    InvalidArgument = 4,
    /// No parameter has this name (core: `ParamError::UnknownName`).
    UnknownParameter = 5,
    /// A parameter value is NaN or infinite (core: `ParamError::NotFinite`).
    ParamNotFinite = 6,
    /// A parameter must be strictly positive (core: `ParamError::NotPositive`).
    ParamNotPositive = 7,
    /// A parameter must not be negative (core: `ParamError::Negative`).
    ParamNegative = 8,
    /// A parameter lies outside its range (core: `ParamError::OutOfRange`; also a blade
    /// angle out of its rules, `BladeAngle` and `BladeAngleCount`, a bit-rock law term
    /// too large to sum, `LawOverflow`, and a steady start whose spring stretch is beyond
    /// the axial runaway limit, `SteadyStartOutOfReach`).
    ParamOutOfRange = 9,
    /// `angular_nodes` is not a multiple of `n_blades` (core:
    /// `ParamError::NotMultipleOfBlades`).
    ParamNotMultipleOfBlades = 10,
    /// An integer or switch parameter is not a whole number, or a switch is not 0 or 1
    /// (core: `ParamError::NotInteger`), or it is a whole number that no `uint32_t` field
    /// holds, such as -1 (core: `ParamError::IntegerOutOfRange`, whose message gives the
    /// parameter's range).
    ParamNotInteger = 11,
    /// A duration is not positive, a target time lies before the model's time, or the call
    /// would take more than 2^27 internal steps (split it into shorter calls).
    BadDuration = 12,
    /// A step would have made the state non-finite; the model was kept at the time of the
    /// last good step (which `dbtd_model_time` reports).
    StepFailed = 13,
    /// A caller buffer is too small; the size needed was written to the size out-argument.
    BufferTooSmall = 14,
    /// A state buffer is shorter than its header announces.
    StateTruncated = 15,
    /// A state buffer does not start with the dbtd state magic.
    StateBadMagic = 16,
    /// A state buffer was written by another state format version.
    StateVersion = 17,
    /// A state buffer holds another kind of state (a bit-rock state given to a model, or
    /// the reverse).
    StateKind = 18,
    /// A state buffer's checksum does not match: the bytes were altered.
    StateChecksum = 19,
    /// A state buffer does not decode to a valid state.
    StateInvalid = 20,
    /// The handle was left inconsistent by an earlier internal error; only `_free` may be
    /// called on it.
    HandlePoisoned = 21,
    /// An internal error (a Rust panic) was caught at the boundary. Please report it.
    Panic = 22,
    /// A step would have moved the bit centre further than half the bit radius from the
    /// hole axis (unbounded lateral motion; the literal model with `zeta_p` = 0 does this
    /// at low speed); the model was kept at the last good step.
    LateralRunaway = 23,
    /// A step would have stretched the axial spring by more than a metre beyond its static
    /// stretch (a bit bounce growing without bound); the model was kept at the last good
    /// step.
    AxialRunaway = 24,
    /// The parameters imply histories larger than the memory budget of one model (1 GiB;
    /// core: `ParamError::MemoryBudget`): lower `angular_nodes`, `regen_order` or
    /// `n_blades`. Appended in 1.2.
    ParamMemoryBudget = 25,
    /// `dt` is at or above the stability limit of the integration scheme for the
    /// parameters' stiffest or most damped mode; the message gives the largest stable dt
    /// (core: `ParamError::UnstableStep`). Appended in 1.2.
    ParamUnstableStep = 26,
    /// An output would be NaN or infinite (the parameters, inputs or restored state carry
    /// values too large for the model); nothing was written. Appended in 1.2.
    OutputNotFinite = 27,
}

impl dbtd_status {
    /// Every status, in number order.
    pub const ALL: [dbtd_status; 28] = [
        dbtd_status::Ok,
        dbtd_status::NullPointer,
        dbtd_status::WrongStructSize,
        dbtd_status::NotFinite,
        dbtd_status::InvalidArgument,
        dbtd_status::UnknownParameter,
        dbtd_status::ParamNotFinite,
        dbtd_status::ParamNotPositive,
        dbtd_status::ParamNegative,
        dbtd_status::ParamOutOfRange,
        dbtd_status::ParamNotMultipleOfBlades,
        dbtd_status::ParamNotInteger,
        dbtd_status::BadDuration,
        dbtd_status::StepFailed,
        dbtd_status::BufferTooSmall,
        dbtd_status::StateTruncated,
        dbtd_status::StateBadMagic,
        dbtd_status::StateVersion,
        dbtd_status::StateKind,
        dbtd_status::StateChecksum,
        dbtd_status::StateInvalid,
        dbtd_status::HandlePoisoned,
        dbtd_status::Panic,
        dbtd_status::LateralRunaway,
        dbtd_status::AxialRunaway,
        dbtd_status::ParamMemoryBudget,
        dbtd_status::ParamUnstableStep,
        dbtd_status::OutputNotFinite,
    ];

    fn name(self) -> &'static std::ffi::CStr {
        match self {
            dbtd_status::Ok => c"DBTD_STATUS_OK",
            dbtd_status::NullPointer => c"DBTD_STATUS_NULL_POINTER",
            dbtd_status::WrongStructSize => c"DBTD_STATUS_WRONG_STRUCT_SIZE",
            dbtd_status::NotFinite => c"DBTD_STATUS_NOT_FINITE",
            dbtd_status::InvalidArgument => c"DBTD_STATUS_INVALID_ARGUMENT",
            dbtd_status::UnknownParameter => c"DBTD_STATUS_UNKNOWN_PARAMETER",
            dbtd_status::ParamNotFinite => c"DBTD_STATUS_PARAM_NOT_FINITE",
            dbtd_status::ParamNotPositive => c"DBTD_STATUS_PARAM_NOT_POSITIVE",
            dbtd_status::ParamNegative => c"DBTD_STATUS_PARAM_NEGATIVE",
            dbtd_status::ParamOutOfRange => c"DBTD_STATUS_PARAM_OUT_OF_RANGE",
            dbtd_status::ParamNotMultipleOfBlades => c"DBTD_STATUS_PARAM_NOT_MULTIPLE_OF_BLADES",
            dbtd_status::ParamNotInteger => c"DBTD_STATUS_PARAM_NOT_INTEGER",
            dbtd_status::BadDuration => c"DBTD_STATUS_BAD_DURATION",
            dbtd_status::StepFailed => c"DBTD_STATUS_STEP_FAILED",
            dbtd_status::BufferTooSmall => c"DBTD_STATUS_BUFFER_TOO_SMALL",
            dbtd_status::StateTruncated => c"DBTD_STATUS_STATE_TRUNCATED",
            dbtd_status::StateBadMagic => c"DBTD_STATUS_STATE_BAD_MAGIC",
            dbtd_status::StateVersion => c"DBTD_STATUS_STATE_VERSION",
            dbtd_status::StateKind => c"DBTD_STATUS_STATE_KIND",
            dbtd_status::StateChecksum => c"DBTD_STATUS_STATE_CHECKSUM",
            dbtd_status::StateInvalid => c"DBTD_STATUS_STATE_INVALID",
            dbtd_status::HandlePoisoned => c"DBTD_STATUS_HANDLE_POISONED",
            dbtd_status::Panic => c"DBTD_STATUS_PANIC",
            dbtd_status::LateralRunaway => c"DBTD_STATUS_LATERAL_RUNAWAY",
            dbtd_status::AxialRunaway => c"DBTD_STATUS_AXIAL_RUNAWAY",
            dbtd_status::ParamMemoryBudget => c"DBTD_STATUS_PARAM_MEMORY_BUDGET",
            dbtd_status::ParamUnstableStep => c"DBTD_STATUS_PARAM_UNSTABLE_STEP",
            dbtd_status::OutputNotFinite => c"DBTD_STATUS_OUTPUT_NOT_FINITE",
        }
    }
}

/// The C API version of the library loaded at run time, `major * 1000000 + minor * 1000 +
/// patch`. A program built against this header works with any library whose major
/// version is `DBTD_VERSION_MAJOR` and whose version is at least `DBTD_VERSION`.
///
/// # Safety
/// Always safe to call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_version() -> u32 {
    DBTD_VERSION_MAJOR * 1_000_000 + DBTD_VERSION_MINOR * 1_000 + DBTD_VERSION_PATCH
}

/// The C API version and the library's package version as static text, e.g.
/// `"1.6.0 (dbtd 0.1.0)"`. The pointer is valid for the life of the process.
///
/// # Safety
/// Always safe to call; do not free the result.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_version_string() -> *const c_char {
    VERSION_TEXT.as_ptr()
}

const VERSION_TEXT: &std::ffi::CStr = match std::ffi::CStr::from_bytes_with_nul(
    concat!("1.6.0 (dbtd ", env!("CARGO_PKG_VERSION"), ")\0").as_bytes(),
) {
    Ok(s) => s,
    Err(_) => panic!("version text has an interior NUL"),
};

/// The name of a status code as static text (`"DBTD_STATUS_NULL_POINTER"`), or
/// `"DBTD_STATUS_UNKNOWN"` for a number this library does not know. The pointer is valid
/// for the life of the process.
///
/// # Safety
/// Always safe to call; do not free the result.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_status_name(status: i32) -> *const c_char {
    usize::try_from(status)
        .ok()
        .and_then(|i| dbtd_status::ALL.get(i))
        .map_or(c"DBTD_STATUS_UNKNOWN", |s| s.name())
        .as_ptr()
}

/// The message of the last call on this thread that returned a status other than
/// `DBTD_STATUS_OK`, or an empty string if the last status-returning call succeeded.
///
/// The pointer is owned by the library and stays valid until the next call on the same
/// thread of any function that returns a `dbtd_status` (each such call clears or replaces
/// the message); copy the text to keep it, or use `dbtd_last_error_copy`. Never NULL.
///
/// # Safety
/// Always safe to call; do not free the result and do not use it after the next
/// status-returning call on this thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_last_error_message() -> *const c_char {
    boundary::last_error_ptr()
}

/// Copies the thread's last error message (see `dbtd_last_error_message`) into `buf`,
/// NUL-terminated, and writes its length without the NUL to `*length`. If `capacity` is
/// too small, copies what fits (NUL-terminated if `capacity > 0`) and returns
/// `DBTD_STATUS_BUFFER_TOO_SMALL`; `buf` may be NULL when `capacity` is 0. Unlike every
/// other status-returning call, this one leaves the message in place whatever it returns
/// (`DBTD_STATUS_NULL_POINTER` if `length` is NULL), so it can be called again with a
/// larger buffer.
///
/// # Safety
/// `buf` points to `capacity` writable bytes (or is NULL with `capacity` 0); `length`
/// points to a writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dbtd_last_error_copy(
    buf: *mut c_char,
    capacity: usize,
    length: *mut usize,
) -> dbtd_status {
    let text = boundary::last_error_bytes();
    let status = guard("dbtd_last_error_copy", || {
        let length = try_out!(length);
        let buf = try_slice_mut!(buf, capacity);
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { length.write(text.len()) };
        if copy_c_text(&text, buf) {
            Ok(())
        } else {
            Err(boundary::Failure::new(
                dbtd_status::BufferTooSmall,
                format!(
                    "the message needs {} bytes, the buffer holds {capacity}",
                    text.len() + 1
                ),
            ))
        }
    });
    // The guard cleared the message; a call that only reads it must not lose it.
    boundary::restore_last_error(text);
    status
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_constants_agree() {
        // SAFETY: no arguments.
        let v = unsafe { dbtd_version() };
        assert_eq!(v, DBTD_VERSION);
        // SAFETY: returns a static NUL-terminated string.
        let text = unsafe { std::ffi::CStr::from_ptr(dbtd_version_string()) }
            .to_str()
            .unwrap();
        let api = format!("{DBTD_VERSION_MAJOR}.{DBTD_VERSION_MINOR}.{DBTD_VERSION_PATCH} ");
        assert!(text.starts_with(&api), "{text}");
        assert!(text.contains(env!("CARGO_PKG_VERSION")));
    }

    #[test]
    fn status_numbers_are_their_positions() {
        for (i, s) in dbtd_status::ALL.iter().enumerate() {
            assert_eq!(*s as usize, i);
            // SAFETY: any number is accepted; the result is a static string.
            let name = unsafe { std::ffi::CStr::from_ptr(dbtd_status_name(i as i32)) };
            assert_eq!(name, s.name());
        }
        // SAFETY: as above.
        let unknown = unsafe { std::ffi::CStr::from_ptr(dbtd_status_name(-1)) };
        assert_eq!(unknown, c"DBTD_STATUS_UNKNOWN");
    }
}
