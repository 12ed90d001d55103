//! What every exported function goes through: the panic guard, the thread's last error
//! message, pointer checks and the size-prefixed struct rule.

use super::dbtd_status;
use crate::model::{ModelError, ParamError, SnapshotError};
use std::cell::RefCell;
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// An error on its way to the caller: the status it returns and the message it can read.
#[derive(Debug)]
pub(crate) struct Failure {
    pub status: dbtd_status,
    pub message: String,
}

impl Failure {
    pub fn new(status: dbtd_status, message: impl Into<String>) -> Failure {
        Failure {
            status,
            message: message.into(),
        }
    }

    pub fn null(what: &str) -> Failure {
        Failure::new(
            dbtd_status::NullPointer,
            format!("argument `{what}` is a null pointer"),
        )
    }
}

/// Result of an exported function's body.
pub(crate) type CResult = Result<(), Failure>;

impl From<ParamError> for Failure {
    fn from(e: ParamError) -> Failure {
        let status = match e {
            ParamError::NotFinite { .. } => dbtd_status::ParamNotFinite,
            ParamError::NotPositive { .. } => dbtd_status::ParamNotPositive,
            ParamError::Negative { .. } => dbtd_status::ParamNegative,
            // A blade angle out of its order or range, a count other than n_blades, the
            // law's terms beyond what doubles can sum, or a steady start out of reach.
            ParamError::OutOfRange { .. }
            | ParamError::BladeAngle { .. }
            | ParamError::BladeAngleCount { .. }
            | ParamError::LawOverflow { .. }
            | ParamError::SteadyStartOutOfReach { .. } => dbtd_status::ParamOutOfRange,
            ParamError::NotMultipleOfBlades { .. } => dbtd_status::ParamNotMultipleOfBlades,
            // (a whole number no uint32_t field holds: the status it has always had)
            ParamError::NotInteger { .. } | ParamError::IntegerOutOfRange { .. } => {
                dbtd_status::ParamNotInteger
            }
            ParamError::UnknownName(_) => dbtd_status::UnknownParameter,
            ParamError::MemoryBudget { .. } => dbtd_status::ParamMemoryBudget,
            ParamError::UnstableStep { .. } => dbtd_status::ParamUnstableStep,
        };
        Failure::new(status, e.to_string())
    }
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Failure {
        match e {
            ModelError::Param(p) => p.into(),
            ModelError::BadInput { .. } => Failure::new(dbtd_status::NotFinite, e.to_string()),
            ModelError::BadDuration { .. } => Failure::new(dbtd_status::BadDuration, e.to_string()),
            ModelError::NonFinite { .. } => Failure::new(dbtd_status::StepFailed, e.to_string()),
            ModelError::LateralRunaway { .. } => {
                Failure::new(dbtd_status::LateralRunaway, e.to_string())
            }
            ModelError::AxialRunaway { .. } => {
                Failure::new(dbtd_status::AxialRunaway, e.to_string())
            }
            ModelError::Commit { .. } => Failure::new(dbtd_status::StepFailed, e.to_string()),
            ModelError::TooManySteps { .. }
            | ModelError::StartTime { .. }
            | ModelError::ClockResolution { .. } => {
                Failure::new(dbtd_status::BadDuration, e.to_string())
            }
        }
    }
}

impl From<SnapshotError> for Failure {
    fn from(e: SnapshotError) -> Failure {
        let status = match e {
            SnapshotError::Truncated { .. } => dbtd_status::StateTruncated,
            SnapshotError::BadMagic => dbtd_status::StateBadMagic,
            SnapshotError::Version { .. } => dbtd_status::StateVersion,
            SnapshotError::Kind { .. } => dbtd_status::StateKind,
            SnapshotError::Checksum => dbtd_status::StateChecksum,
            SnapshotError::Invalid(_) => dbtd_status::StateInvalid,
        };
        Failure::new(status, e.to_string())
    }
}

thread_local! {
    /// The message of the last failed call on this thread; `None` after a success.
    static LAST_ERROR: RefCell<Option<CString>> = const { RefCell::new(None) };
}

fn set_last_error(message: String) {
    // A message with an interior NUL is cut there rather than lost.
    let bytes: Vec<u8> = message
        .into_bytes()
        .into_iter()
        .take_while(|&b| b != 0)
        .collect();
    let text = CString::new(bytes).unwrap_or_default();
    LAST_ERROR.with(|l| *l.borrow_mut() = Some(text));
}

/// Puts back a message read by [`last_error_bytes`] (empty: no message).
pub(crate) fn restore_last_error(bytes: Vec<u8>) {
    if bytes.is_empty() {
        clear_last_error();
    } else {
        set_last_error(String::from_utf8_lossy(&bytes).into_owned());
    }
}

fn clear_last_error() {
    LAST_ERROR.with(|l| *l.borrow_mut() = None);
}

/// The last message as a C string pointer (an empty static string when there is none).
pub(crate) fn last_error_ptr() -> *const c_char {
    LAST_ERROR.with(|l| match &*l.borrow() {
        Some(s) => s.as_ptr(),
        None => c"".as_ptr(),
    })
}

/// The last message's bytes without the terminating NUL.
pub(crate) fn last_error_bytes() -> Vec<u8> {
    LAST_ERROR.with(|l| {
        l.borrow()
            .as_ref()
            .map(|s| s.as_bytes().to_vec())
            .unwrap_or_default()
    })
}

/// The message of a caught panic (for the C API's last error and the FMUs' logs).
pub(crate) fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// The one boundary every status-returning function crosses: clears the thread's last
/// error, runs `body` under `catch_unwind`, and turns its failure (or panic) into a status
/// and a message that names the function.
pub(crate) fn guard(function: &'static str, body: impl FnOnce() -> CResult) -> dbtd_status {
    clear_last_error();
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => dbtd_status::Ok,
        Ok(Err(f)) => {
            set_last_error(format!("{function}: {}", f.message));
            f.status
        }
        Err(payload) => {
            let text = panic_text(&*payload);
            // Dropping the payload may itself panic; keep that inside too.
            let _ = catch_unwind(AssertUnwindSafe(move || drop(payload)));
            set_last_error(format!("{function}: internal error (panic): {text}"));
            dbtd_status::Panic
        }
    }
}

/// The boundary for functions that return nothing (the `_free` functions): a panic is
/// caught and recorded, never propagated.
pub(crate) fn guard_void(function: &'static str, body: impl FnOnce()) {
    let _ = guard(function, || {
        body();
        Ok(())
    });
}

/// Shared reference from a pointer argument, or `NullPointer`.
macro_rules! try_ref {
    ($ptr:ident) => {{
        let p = $ptr;
        if p.is_null() {
            return Err($crate::capi::boundary::Failure::null(stringify!($ptr)));
        }
        // SAFETY: non-null; the caller promises (see the function's `# Safety`) that it
        // points to a live, properly aligned value not mutated during the call.
        unsafe { &*p }
    }};
}

/// Exclusive reference from a pointer argument, or `NullPointer`.
macro_rules! try_mut {
    ($ptr:ident) => {{
        let p = $ptr;
        if p.is_null() {
            return Err($crate::capi::boundary::Failure::null(stringify!($ptr)));
        }
        // SAFETY: non-null; the caller promises that it points to a live, aligned value
        // that nothing else accesses during the call.
        unsafe { &mut *p }
    }};
}

/// Checks that an out-pointer is non-null and gives it back as is.
macro_rules! try_out {
    ($ptr:ident) => {{
        let p = $ptr;
        if p.is_null() {
            return Err($crate::capi::boundary::Failure::null(stringify!($ptr)));
        }
        p
    }};
}

/// A `&str` from a NUL-terminated C string argument: `NullPointer` or `InvalidArgument`
/// (not UTF-8).
macro_rules! try_str {
    ($ptr:ident) => {{
        let p = $ptr;
        if p.is_null() {
            return Err($crate::capi::boundary::Failure::null(stringify!($ptr)));
        }
        // SAFETY: non-null; the caller promises a NUL-terminated string that stays
        // unchanged during the call.
        let c = unsafe { ::std::ffi::CStr::from_ptr(p) };
        match c.to_str() {
            Ok(s) => s,
            Err(_) => {
                return Err($crate::capi::boundary::Failure::new(
                    $crate::capi::dbtd_status::InvalidArgument,
                    format!("argument `{}` is not valid UTF-8", stringify!($ptr)),
                ));
            }
        }
    }};
}

/// A slice from a pointer and a length; the pointer may be null only if the length is 0.
macro_rules! try_slice {
    ($ptr:ident, $len:expr) => {{
        let p = $ptr;
        let n: usize = $len;
        if n == 0 {
            &[][..]
        } else if p.is_null() {
            return Err($crate::capi::boundary::Failure::null(stringify!($ptr)));
        } else {
            // SAFETY: non-null and n > 0; the caller promises `n` readable, initialised,
            // aligned elements that are not mutated during the call.
            unsafe { ::std::slice::from_raw_parts(p, n) }
        }
    }};
}

/// A mutable slice from a pointer and a capacity; null only if the capacity is 0.
macro_rules! try_slice_mut {
    ($ptr:ident, $len:expr) => {{
        let p = $ptr;
        let n: usize = $len;
        if n == 0 {
            &mut [][..]
        } else if p.is_null() {
            return Err($crate::capi::boundary::Failure::null(stringify!($ptr)));
        } else {
            // SAFETY: non-null and n > 0; the caller promises `n` writable, aligned
            // elements that nothing else accesses during the call.
            unsafe { ::std::slice::from_raw_parts_mut(p, n) }
        }
    }};
}

pub(crate) use {try_mut, try_out, try_ref, try_slice, try_slice_mut, try_str};

/// Rejects a non-finite number argument with `NotFinite`, naming it.
pub(crate) fn finite(name: &str, value: f64) -> Result<f64, Failure> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Failure::new(
            dbtd_status::NotFinite,
            format!("argument `{name}` = {value} is not a finite number"),
        ))
    }
}

/// Largest `struct_size` accepted: anything above it is taken for an uninitialised field.
pub(crate) const MAX_STRUCT_SIZE: usize = 4096;

/// A `#[repr(C)]` struct whose first field is its size in bytes (`size_t struct_size`).
///
/// # Safety
/// Implementors are `#[repr(C)]`, start with a `usize` field holding the size, and are
/// valid for every bit pattern of their fields (no `bool`, no enums, no references).
pub(crate) unsafe trait SizedStruct: Copy {
    /// Size of the first released version of the struct: the smallest a caller may pass.
    const MIN_SIZE: usize;
    /// The C name, for messages.
    const NAME: &'static str;
    /// Sets the size field.
    fn set_size(&mut self, size: usize);
}

/// Reads the caller's `struct_size` and checks it.
///
/// # Safety
/// `ptr` is non-null and points to at least `size_of::<usize>()` readable bytes.
unsafe fn caller_size<T: SizedStruct>(ptr: *const T) -> Result<usize, Failure> {
    // SAFETY: the caller of this function guarantees the first field is readable; an
    // unaligned read does not assume alignment.
    let size = unsafe { ptr.cast::<usize>().read_unaligned() };
    if size < T::MIN_SIZE || size > MAX_STRUCT_SIZE {
        return Err(Failure::new(
            dbtd_status::WrongStructSize,
            format!(
                "{}.struct_size = {size}, expected sizeof({}) = {} (at least {}, at most {MAX_STRUCT_SIZE})",
                T::NAME,
                T::NAME,
                std::mem::size_of::<T>(),
                T::MIN_SIZE
            ),
        ));
    }
    Ok(size)
}

/// Reads a size-prefixed input struct: the fields the caller's version has come from the
/// caller, any later ones from `defaults`.
///
/// # Safety
/// `ptr`, if non-null, points to `struct_size` readable bytes, `struct_size` being its
/// first field.
pub(crate) unsafe fn read_sized<T: SizedStruct>(
    ptr: *const T,
    what: &str,
    defaults: T,
) -> Result<T, Failure> {
    if ptr.is_null() {
        return Err(Failure::null(what));
    }
    // SAFETY: non-null, and the caller guarantees the size field is readable.
    let size = unsafe { caller_size(ptr)? };
    let mut value = defaults;
    let n = size.min(std::mem::size_of::<T>());
    // SAFETY: the source has `size` >= n readable bytes (the caller's promise); the
    // destination is a local T of size >= n; every bit pattern is valid for T
    // (SizedStruct's contract), and the regions cannot overlap.
    unsafe { std::ptr::copy_nonoverlapping(ptr.cast::<u8>(), (&raw mut value).cast::<u8>(), n) };
    value.set_size(size);
    Ok(value)
}

/// Writes a size-prefixed output struct: as many bytes of `value` as the caller's version
/// holds; bytes of a newer caller's later fields are left untouched. The caller's
/// `struct_size` must be set before the call and is kept.
///
/// # Safety
/// `ptr`, if non-null, points to `struct_size` writable bytes, `struct_size` being its
/// first field, already initialised.
pub(crate) unsafe fn write_sized<T: SizedStruct>(ptr: *mut T, what: &str, mut value: T) -> CResult {
    if ptr.is_null() {
        return Err(Failure::null(what));
    }
    // SAFETY: non-null, and the caller guarantees the size field is readable.
    let size = unsafe { caller_size(ptr.cast_const())? };
    value.set_size(size);
    let n = size.min(std::mem::size_of::<T>());
    // SAFETY: the destination has `size` >= n writable bytes (the caller's promise), the
    // source is a local T, and the regions cannot overlap.
    unsafe { std::ptr::copy_nonoverlapping((&raw const value).cast::<u8>(), ptr.cast::<u8>(), n) };
    Ok(())
}

/// Copies `text` into a caller buffer of `capacity` bytes, NUL-terminated and cut if it
/// does not fit; returns whether it fitted.
pub(crate) fn copy_c_text(text: &[u8], buf: &mut [c_char]) -> bool {
    if buf.is_empty() {
        return false;
    }
    let n = text.len().min(buf.len() - 1);
    for (d, s) in buf.iter_mut().zip(&text[..n]) {
        *d = *s as c_char;
    }
    buf[n] = 0;
    n == text.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_a_status_and_a_message() {
        let status = guard("dbtd_test", || panic!("boom {}", 42));
        assert_eq!(status, dbtd_status::Panic);
        let msg = String::from_utf8(last_error_bytes()).unwrap();
        assert!(
            msg.contains("dbtd_test") && msg.contains("boom 42"),
            "{msg}"
        );
        assert_eq!(guard("dbtd_ok", || Ok(())), dbtd_status::Ok);
        assert!(last_error_bytes().is_empty());
        guard_void("dbtd_void", || panic!("in a free"));
        assert!(
            String::from_utf8(last_error_bytes())
                .unwrap()
                .contains("in a free")
        );
    }

    #[test]
    fn each_core_error_kind_has_its_own_status() {
        let name = "x";
        let value = -1.0;
        let cases: Vec<(Failure, dbtd_status)> = vec![
            (
                ParamError::NotFinite { name, value }.into(),
                dbtd_status::ParamNotFinite,
            ),
            (
                ParamError::NotPositive { name, value }.into(),
                dbtd_status::ParamNotPositive,
            ),
            (
                ParamError::Negative { name, value }.into(),
                dbtd_status::ParamNegative,
            ),
            (
                ParamError::OutOfRange {
                    name,
                    value,
                    min: 0.0,
                    max: 1.0,
                }
                .into(),
                dbtd_status::ParamOutOfRange,
            ),
            (
                ParamError::NotMultipleOfBlades {
                    name,
                    value,
                    n_blades: 3,
                }
                .into(),
                dbtd_status::ParamNotMultipleOfBlades,
            ),
            (
                ParamError::NotInteger { name, value }.into(),
                dbtd_status::ParamNotInteger,
            ),
            (
                ParamError::UnknownName("q".into()).into(),
                dbtd_status::UnknownParameter,
            ),
            (
                ParamError::MemoryBudget {
                    bytes: 2 << 30,
                    limit: 1 << 30,
                    n_blades: 1,
                    regen_order: 1000,
                    angular_nodes: 1_000_000,
                }
                .into(),
                dbtd_status::ParamMemoryBudget,
            ),
            (
                ParamError::UnstableStep {
                    dt: 2e-4,
                    max_dt: 1e-7,
                    mode: "torsional",
                    from: "k_t, c_t, j",
                }
                .into(),
                dbtd_status::ParamUnstableStep,
            ),
            (
                ModelError::BadInput { name, value }.into(),
                dbtd_status::NotFinite,
            ),
            (
                ModelError::BadDuration { value }.into(),
                dbtd_status::BadDuration,
            ),
            (
                ModelError::NonFinite {
                    time: 1.0,
                    variable: name,
                }
                .into(),
                dbtd_status::StepFailed,
            ),
            (
                ModelError::LateralRunaway {
                    time: 1.0,
                    offset: 0.1,
                    wall: crate::model::stepper::LateralWall::DampedPenalty,
                }
                .into(),
                dbtd_status::LateralRunaway,
            ),
            (
                ModelError::AxialRunaway {
                    time: 1.0,
                    stretch: 2.0,
                }
                .into(),
                dbtd_status::AxialRunaway,
            ),
            (
                SnapshotError::Truncated { len: 1, needed: 2 }.into(),
                dbtd_status::StateTruncated,
            ),
            (SnapshotError::BadMagic.into(), dbtd_status::StateBadMagic),
            (
                SnapshotError::Version {
                    found: 2,
                    expected: 1,
                }
                .into(),
                dbtd_status::StateVersion,
            ),
            (
                SnapshotError::Kind {
                    found: 2,
                    expected: 1,
                }
                .into(),
                dbtd_status::StateKind,
            ),
            (SnapshotError::Checksum.into(), dbtd_status::StateChecksum),
            (
                SnapshotError::Invalid("bad".into()).into(),
                dbtd_status::StateInvalid,
            ),
        ];
        for (f, want) in &cases {
            assert_eq!(f.status, *want, "{}", f.message);
            assert!(!f.message.is_empty());
        }
        // Distinct core errors never share a status.
        let seen: std::collections::HashSet<u32> =
            cases.iter().map(|(f, _)| f.status as u32).collect();
        assert_eq!(seen.len(), cases.len());
        // Errors that are a parameter outside the range the model holds share its status
        // (a blade angle out of order, the law's terms beyond what doubles can sum).
        let law: Failure = ParamError::LawOverflow {
            what: "the friction torque",
            from: "gamma, mu, sigma, l_am, r",
            value: f64::INFINITY,
        }
        .into();
        assert_eq!(law.status, dbtd_status::ParamOutOfRange);
        assert!(law.message.contains("mu"), "{}", law.message);
        let steady: Failure = ParamError::SteadyStartOutOfReach {
            omega0: 0.5,
            v0: 0.005,
            depth: 0.016,
            fz: 2.8e7,
            stretch: -45.0,
            limit: 1.08,
        }
        .into();
        assert_eq!(steady.status, dbtd_status::ParamOutOfRange);
        assert!(steady.message.contains("start = 1"), "{}", steady.message);
    }

    #[test]
    fn messages_are_per_thread() {
        let _ = guard("dbtd_here", || {
            Err(Failure::new(dbtd_status::InvalidArgument, "here"))
        });
        std::thread::spawn(|| assert!(last_error_bytes().is_empty()))
            .join()
            .unwrap();
        assert!(
            String::from_utf8(last_error_bytes())
                .unwrap()
                .ends_with("here")
        );
    }

    #[test]
    fn text_is_cut_to_the_buffer() {
        let mut buf = [1 as c_char; 4];
        assert!(!copy_c_text(b"hello", &mut buf));
        assert_eq!(buf, [b'h' as c_char, b'e' as c_char, b'l' as c_char, 0]);
        assert!(copy_c_text(b"hi", &mut buf));
        assert_eq!(&buf[..3], &[b'h' as c_char, b'i' as c_char, 0]);
    }
}
