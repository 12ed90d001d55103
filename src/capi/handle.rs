//! The one opaque handle of the C API: a value with its poisoning rule, and the life cycle
//! every handle type shares (hand out, clone, free, state size, save, restore). The C
//! types `dbtd_model` and `dbtd_bitrock` are newtypes over [`Handle`] (so that the header
//! keeps them as distinct opaque structs); their exported functions check their own
//! arguments, by their own names, and call these.

use super::boundary::{CResult, Failure, guard, guard_void, try_out, try_slice, try_slice_mut};
use super::dbtd_status;
use crate::model::persist::declared_len;
use crate::model::{BitRock, Model, SnapshotError};
use std::ops::DerefMut;

/// A value behind an opaque handle.
pub struct Handle<T> {
    value: T,
    /// Set while a call changes the value; left set if that call panicked.
    poisoned: bool,
}

fn poisoned() -> Failure {
    Failure::new(
        dbtd_status::HandlePoisoned,
        "the handle was left inconsistent by an earlier internal error; free it",
    )
}

impl<T> Handle<T> {
    /// A fresh handle.
    pub(crate) fn new(value: T) -> Handle<T> {
        Handle {
            value,
            poisoned: false,
        }
    }

    /// The value, unless an earlier call panicked while changing it.
    pub(crate) fn get(&self) -> Result<&T, Failure> {
        if self.poisoned {
            Err(poisoned())
        } else {
            Ok(&self.value)
        }
    }

    /// Runs `f` on the value, poisoning the handle if `f` unwinds.
    pub(crate) fn with_mut<R>(
        &mut self,
        f: impl FnOnce(&mut T) -> Result<R, Failure>,
    ) -> Result<R, Failure> {
        if self.poisoned {
            return Err(poisoned());
        }
        self.poisoned = true;
        let r = f(&mut self.value);
        self.poisoned = false;
        r
    }
}

/// A value that saves itself as a core snapshot and loads one back (validated).
pub trait Snapshot: Sized + Clone {
    /// The value's whole state.
    fn save(&self) -> Vec<u8>;
    /// A value from [`Snapshot::save`]'s bytes.
    fn load(bytes: &[u8]) -> Result<Self, SnapshotError>;
}

impl Snapshot for Model {
    fn save(&self) -> Vec<u8> {
        self.save_state()
    }
    fn load(bytes: &[u8]) -> Result<Self, SnapshotError> {
        Model::load_state(bytes)
    }
}

impl Snapshot for BitRock {
    fn save(&self) -> Vec<u8> {
        self.save_state()
    }
    fn load(bytes: &[u8]) -> Result<Self, SnapshotError> {
        BitRock::load_state(bytes)
    }
}

/// A C handle type: a newtype over `Handle<Value>`.
pub trait Opaque: From<Handle<Self::Value>> + DerefMut<Target = Handle<Self::Value>> {
    /// What the handle holds.
    type Value: Snapshot;
    /// The name of a handle argument of this type in the C declarations (for messages).
    const ARG: &'static str;
}

/// Declares the C handle type `$c` over `Handle<$value>`, named `$arg` as an argument.
macro_rules! opaque {
    ($c:ident, $value:ty, $arg:literal) => {
        impl From<$crate::capi::handle::Handle<$value>> for $c {
            fn from(h: $crate::capi::handle::Handle<$value>) -> $c {
                $c(h)
            }
        }
        impl ::std::ops::Deref for $c {
            type Target = $crate::capi::handle::Handle<$value>;
            fn deref(&self) -> &Self::Target {
                &self.0
            }
        }
        impl ::std::ops::DerefMut for $c {
            fn deref_mut(&mut self) -> &mut Self::Target {
                &mut self.0
            }
        }
        impl $crate::capi::handle::Opaque for $c {
            type Value = $value;
            const ARG: &'static str = $arg;
        }
    };
}
pub(crate) use opaque;

/// Clears an out-handle before the work, so that it is NULL on any failure.
///
/// # Safety
/// `out` is non-null and writable.
pub(crate) unsafe fn clear<H>(out: *mut *mut H) {
    // SAFETY: the caller checked `out`.
    unsafe { out.write(std::ptr::null_mut()) };
}

/// Hands a new handle holding `value` to the caller through `out`; the caller owns it.
///
/// # Safety
/// `out` is non-null and writable.
pub(crate) unsafe fn give<H: Opaque>(out: *mut *mut H, value: H::Value) {
    let handle = Box::into_raw(Box::new(H::from(Handle::new(value))));
    // SAFETY: the caller of this function checked `out`.
    unsafe { out.write(handle) };
}

/// Releases a handle (NULL does nothing), behind the panic guard of `function`.
///
/// # Safety
/// `h` is NULL or a live handle made by [`give`], not in use by another thread.
pub(crate) unsafe fn free<H: Opaque>(function: &'static str, h: *mut H) {
    guard_void(function, || {
        if !h.is_null() {
            // SAFETY: the caller promises a live handle made by Box::into_raw in `give`.
            drop(unsafe { Box::from_raw(h) });
        }
    })
}

/// Writes an independent copy of `h` to `*out`.
///
/// # Safety
/// `out` is non-null and writable.
pub(crate) unsafe fn clone_to<H: Opaque>(h: &H, out: *mut *mut H) -> CResult {
    let copy = h.get()?.clone();
    // SAFETY: forwarded from the caller.
    unsafe { give(out, copy) };
    Ok(())
}

/// Writes the size in bytes of `h`'s state to `*size`.
///
/// # Safety
/// `size` is non-null and writable.
pub(crate) unsafe fn state_size<H: Opaque>(h: &H, size: *mut usize) -> CResult {
    let n = h.get()?.save().len();
    // SAFETY: forwarded from the caller.
    unsafe { size.write(n) };
    Ok(())
}

/// Writes `h`'s state into `buf` and its length to `*size` (see `write_state`).
///
/// # Safety
/// `size` is non-null and writable.
pub(crate) unsafe fn save_state<H: Opaque>(h: &H, buf: &mut [u8], size: *mut usize) -> CResult {
    write_state(&h.get()?.save(), buf, size)
}

/// Replaces the value behind `h` by the state in `bytes`; unchanged if it is refused.
pub(crate) fn restore_state<H: Opaque>(h: &mut H, bytes: &[u8]) -> CResult {
    let restored = H::Value::load(state_bytes(bytes))?;
    h.with_mut(|v| {
        *v = restored;
        Ok(())
    })
}

/// A new handle from the state in `bytes`, written to `*out`.
///
/// # Safety
/// `out` is non-null and writable.
pub(crate) unsafe fn from_state<H: Opaque>(bytes: &[u8], out: *mut *mut H) -> CResult {
    let value = H::Value::load(state_bytes(bytes))?;
    // SAFETY: forwarded from the caller.
    unsafe { give(out, value) };
    Ok(())
}

/// Copies a snapshot into a caller buffer, or reports the size needed.
pub(crate) fn write_state(bytes: &[u8], buf: &mut [u8], size: *mut usize) -> CResult {
    // SAFETY: the callers checked `size` non-null; the caller promises it is writable.
    unsafe { size.write(bytes.len()) };
    if buf.len() < bytes.len() {
        return Err(Failure::new(
            dbtd_status::BufferTooSmall,
            format!(
                "the state needs {} bytes, the buffer holds {}",
                bytes.len(),
                buf.len()
            ),
        ));
    }
    buf[..bytes.len()].copy_from_slice(bytes);
    Ok(())
}

/// The snapshot part of a caller buffer that may be longer than the snapshot.
pub(crate) fn state_bytes(buf: &[u8]) -> &[u8] {
    match declared_len(buf) {
        Some(n) if n < buf.len() => &buf[..n],
        _ => buf,
    }
}

/// The handle argument of an exported function: a reference, or `NullPointer` naming the
/// argument as the C declaration does ([`Opaque::ARG`]).
///
/// # Safety
/// `h` is NULL or a live handle that nothing mutates during the call.
unsafe fn arg<'a, H: Opaque>(h: *const H) -> Result<&'a H, Failure> {
    if h.is_null() {
        return Err(Failure::null(H::ARG));
    }
    // SAFETY: non-null; the caller promises a live handle not mutated during the call.
    Ok(unsafe { &*h })
}

/// [`arg`] for a handle the call changes.
///
/// # Safety
/// `h` is NULL or a live handle that nothing else accesses during the call.
unsafe fn arg_mut<'a, H: Opaque>(h: *mut H) -> Result<&'a mut H, Failure> {
    if h.is_null() {
        return Err(Failure::null(H::ARG));
    }
    // SAFETY: non-null; the caller promises a live handle used by no one else meanwhile.
    Ok(unsafe { &mut *h })
}

/// The whole of `dbtd_*_clone` (`function`): an independent copy of `h` through `copy`,
/// NULL on failure.
///
/// # Safety
/// As the exported function's: `h` is a live handle; `copy` points to a writable pointer.
pub(crate) unsafe fn export_clone<H: Opaque>(
    function: &'static str,
    h: *const H,
    copy: *mut *mut H,
) -> dbtd_status {
    guard(function, || {
        let out = try_out!(copy);
        // SAFETY: checked non-null.
        unsafe { clear(out) };
        // SAFETY: forwarded from the caller; `out` checked non-null.
        unsafe { clone_to(arg(h)?, out) }
    })
}

/// The whole of `dbtd_*_state_size` (`function`).
///
/// # Safety
/// As the exported function's: `h` is a live handle; `size` points to a writable `size_t`.
pub(crate) unsafe fn export_state_size<H: Opaque>(
    function: &'static str,
    h: *const H,
    size: *mut usize,
) -> dbtd_status {
    guard(function, || {
        // SAFETY: forwarded from the caller.
        let h = unsafe { arg(h)? };
        let size = try_out!(size);
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { state_size(h, size) }
    })
}

/// The whole of `dbtd_*_save_state` (`function`).
///
/// # Safety
/// As the exported function's: `h` is a live handle; `buf` points to `capacity` writable
/// bytes (or is NULL with `capacity` 0); `size` points to a writable `size_t`.
pub(crate) unsafe fn export_save_state<H: Opaque>(
    function: &'static str,
    h: *const H,
    buf: *mut u8,
    capacity: usize,
    size: *mut usize,
) -> dbtd_status {
    guard(function, || {
        // SAFETY: forwarded from the caller.
        let h = unsafe { arg(h)? };
        let size = try_out!(size);
        let buf = try_slice_mut!(buf, capacity);
        // SAFETY: checked non-null; the caller promises it is writable.
        unsafe { save_state(h, buf, size) }
    })
}

/// The whole of `dbtd_*_restore_state` (`function`): unchanged on any refusal.
///
/// # Safety
/// As the exported function's: `h` is a live handle not in use by another thread; `buf`
/// points to `size` readable bytes.
pub(crate) unsafe fn export_restore_state<H: Opaque>(
    function: &'static str,
    h: *mut H,
    buf: *const u8,
    size: usize,
) -> dbtd_status {
    guard(function, || {
        // SAFETY: forwarded from the caller.
        let h = unsafe { arg_mut(h)? };
        let bytes = try_slice!(buf, size);
        restore_state(h, bytes)
    })
}

/// The whole of `dbtd_*_from_state` (`function`): a new handle through `out`, NULL on
/// failure.
///
/// # Safety
/// As the exported function's: `buf` points to `size` readable bytes; `out` points to a
/// writable pointer.
pub(crate) unsafe fn export_from_state<H: Opaque>(
    function: &'static str,
    buf: *const u8,
    size: usize,
    out: *mut *mut H,
) -> dbtd_status {
    guard(function, || {
        if out.is_null() {
            return Err(Failure::null(H::ARG));
        }
        // SAFETY: checked non-null.
        unsafe { clear(out) };
        let bytes = try_slice!(buf, size);
        // SAFETY: checked non-null.
        unsafe { from_state(bytes, out) }
    })
}
