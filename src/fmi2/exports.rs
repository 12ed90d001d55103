//! The exported fmi2* functions: thin delegations into [`Instance`], each behind the one
//! boundary helper ([`with_instance`], or [`boundary`] where there is no instance yet) that
//! checks the handle and the call's phase, catches panics, and logs refusals.
#![allow(non_snake_case)]

use super::description::guid;
use super::instance::{Call, INSTANCE_COOKIE, Instance, Outcome, Phase, Refusal, calls};
use super::logging::{Category, LOG_CATEGORIES, Logger};
use super::state::{FmuState, STATE_COOKIE};
use super::types::*;
use super::variables::{FMU_KINDS, ScalarType};
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Runs `f`, turning a panic into `on_panic`: nothing unwinds into the importer.
pub(crate) fn boundary<R>(on_panic: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Checks the handle and the phase, then runs `body` with panics caught; refusals are
/// logged with the function's name and returned as their status. A panic leaves the
/// instance in the fatal phase.
///
/// # Safety
/// `c` is null or a handle from [`fmi2Instantiate`] that was not freed and is not in use on
/// another thread.
pub(crate) unsafe fn with_instance(
    c: Fmi2Component,
    call: &Call,
    body: impl FnOnce(&mut Instance) -> Outcome,
) -> Fmi2Status {
    if c.is_null() {
        return Fmi2Status::Error;
    }
    // SAFETY: by this function's contract `c` points to a live Instance made by
    // fmi2Instantiate with exclusive access for the duration of the call; the cookie
    // check only catches some misuse.
    let inst = unsafe { &mut *(c as *mut Instance) };
    if inst.cookie != INSTANCE_COOKIE {
        return Fmi2Status::Error;
    }
    boundary(Fmi2Status::Fatal, || {
        if !call.allows(inst.phase) {
            let hint = if call.allowed == 0 {
                ": steps are synchronous, none is ever in progress"
            } else {
                ""
            };
            inst.log.log(
                Fmi2Status::Error,
                Category::StatusError,
                &format!(
                    "{} is not allowed in phase {}{hint}",
                    call.name,
                    inst.phase.name()
                ),
            );
            return Fmi2Status::Error;
        }
        match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
            Ok(Ok(status)) => {
                if inst.log.wants(Category::All) {
                    inst.note(Category::All, &format!("{} returned {status:?}", call.name));
                }
                status
            }
            Ok(Err(Refusal { status, message })) => {
                if status == Fmi2Status::Fatal {
                    inst.phase = Phase::Fatal;
                }
                inst.log.log(
                    status,
                    Category::for_status(status),
                    &format!("{}: {message}", call.name),
                );
                status
            }
            Err(p) => {
                inst.phase = Phase::Fatal;
                let text = panic_text(p.as_ref());
                inst.log.log(
                    Fmi2Status::Fatal,
                    Category::StatusFatal,
                    &format!(
                        "{}: internal error ({text}); the instance can only be freed",
                        call.name
                    ),
                );
                Fmi2Status::Fatal
            }
        }
    })
}

/// A slice from an importer's array; null is refused unless the length is zero.
///
/// # Safety
/// A non-null `p` points to `n` initialized values that stay valid and unaliased by
/// writers for `'a`.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Refusal::error(format!(
            "{what} is a null pointer (length {n})"
        )));
    }
    // SAFETY: non-null, and by the contract valid for n elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from an importer's array; null is refused unless the length is zero.
///
/// # Safety
/// A non-null `p` points to `n` writable values not otherwise accessed for `'a`.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(Refusal::error(format!(
            "{what} is a null pointer (length {n})"
        )));
    }
    // SAFETY: non-null, and by the contract valid and exclusive for n elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// An importer's string, or None for null / invalid UTF-8.
///
/// # Safety
/// A non-null `p` points to a NUL-terminated string.
unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by the contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// A state handle from the importer, checked for being one of ours.
///
/// # Safety
/// A non-null `s` is a state made by this library and not yet freed.
unsafe fn state_ref<'a>(s: Fmi2FmuState, what: &str) -> Outcome<&'a mut FmuState> {
    if s.is_null() {
        return Err(Refusal::error(format!("{what} is a null pointer")));
    }
    // SAFETY: by the contract `s` points to a live FmuState made by fmi2GetFMUstate or
    // fmi2DeSerializeFMUstate.
    let st = unsafe { &mut *(s as *mut FmuState) };
    if st.cookie != STATE_COOKIE {
        return Err(Refusal::error(format!(
            "{what} is not an FMU state of this library (freed or foreign)"
        )));
    }
    Ok(st)
}

/// Stores `new` into `*slot`, reusing the state already there if any.
///
/// # Safety
/// `slot` is valid for reads and writes; a non-null `*slot` is a live state of ours.
unsafe fn put_state(
    slot: *mut Fmi2FmuState,
    new: FmuState,
    kind_check: super::variables::FmuKind,
) -> Outcome {
    // SAFETY: `slot` is valid by the contract.
    let existing = unsafe { *slot };
    if existing.is_null() {
        // SAFETY: as above; the importer owns the new handle until fmi2FreeFMUstate.
        unsafe { *slot = Box::into_raw(Box::new(new)) as Fmi2FmuState };
    } else {
        // SAFETY: a non-null `*slot` is a live state of ours by the contract.
        let st = unsafe { state_ref(existing, "*FMUstate")? };
        if st.kind() != kind_check {
            return Err(Refusal::error("*FMUstate to reuse belongs to another FMU"));
        }
        *st = new;
    }
    Ok(Fmi2Status::Ok)
}

/// `fmi2GetTypesPlatform`: "default".
///
/// # Safety
/// Always safe; `unsafe` for the FMI signature's sake.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: "2.0".
///
/// # Safety
/// Always safe; `unsafe` for the FMI signature's sake.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: switches debug logging and, with `n_categories > 0`, only the
/// named categories.
///
/// # Safety
/// `c` is a live instance; `categories` holds `n_categories` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: `categories` holds n_categories entries by the contract.
        let names = unsafe { slice(categories, n_categories, "categories")? };
        let mut enabled = [n_categories == 0; 9];
        for &p in names {
            // SAFETY: each entry is null or NUL-terminated by the contract.
            let name =
                unsafe { c_str(p) }.ok_or_else(|| Refusal::error("a category name is null"))?;
            let cat = Category::from_name(name).ok_or_else(|| {
                let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                Refusal::error(format!(
                    "unknown log category {name:?} (known: {})",
                    known.join(", ")
                ))
            })?;
            enabled[cat as usize] = true;
        }
        inst.log.debug = logging_on != FMI2_FALSE;
        inst.log.enabled = enabled;
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::SET_DEBUG_LOGGING, body) }
}

/// `fmi2Instantiate`: a Co-Simulation instance of the FMU whose GUID is `guid`, or null
/// (with a logged reason where a logger was given).
///
/// # Safety
/// Strings are null or NUL-terminated; `functions` is null or points to callbacks that
/// stay valid until fmi2FreeInstance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: i32,
    fmu_guid: Fmi2String,
    _resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    boundary(std::ptr::null_mut(), || {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null and valid by the contract; the struct is plain data.
        let cb = unsafe { *functions };
        if cb.logger.is_none() {
            return std::ptr::null_mut();
        }
        // SAFETY: null or NUL-terminated by the contract.
        let name = unsafe { c_str(instance_name) };
        let log = Logger::new(
            cb,
            CString::new(name.unwrap_or("?")).unwrap_or_default(),
            logging_on != FMI2_FALSE,
        );
        let fail = |msg: String| {
            log.log(
                Fmi2Status::Error,
                Category::StatusError,
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        if name.is_none() {
            return fail("instanceName is null or not UTF-8".into());
        }
        if cb.allocate_memory.is_none() || cb.free_memory.is_none() {
            return fail(
                "callback functions allocateMemory and freeMemory must not be null".into(),
            );
        }
        if fmu_type != Fmi2Type::CoSimulation as i32 {
            return fail(format!(
                "fmuType = {fmu_type}: only Co-Simulation (1) is supported"
            ));
        }
        // SAFETY: null or NUL-terminated by the contract.
        let Some(g) = (unsafe { c_str(fmu_guid) }) else {
            return fail("fmuGUID is null".into());
        };
        let Some(kind) = FMU_KINDS.into_iter().find(|&k| guid(k) == g) else {
            let known: Vec<String> = FMU_KINDS
                .iter()
                .map(|&k| format!("{} ({})", k.model_identifier(), guid(k)))
                .collect();
            return fail(format!("fmuGUID {g} is not that of {}", known.join(", ")));
        };
        let inst = Instance::new(kind, log);
        inst.note(
            Category::Events,
            &format!("instantiated {}", kind.model_identifier()),
        );
        Box::into_raw(Box::new(inst)) as Fmi2Component
    })
}

/// `fmi2FreeInstance`: releases the instance (null is ignored).
///
/// # Safety
/// `c` is null or a live instance, not used again afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    boundary((), || {
        if c.is_null() {
            return;
        }
        // SAFETY: a live instance by the contract.
        let inst = unsafe { &mut *(c as *mut Instance) };
        if inst.cookie != INSTANCE_COOKIE {
            return;
        }
        inst.cookie = 0;
        // SAFETY: made by Box::into_raw in fmi2Instantiate and freed only here.
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    })
}

/// `fmi2SetupExperiment`: start time and optional stop time (tolerance is ignored: the
/// internal step is fixed).
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        inst.setup_experiment(
            start_time,
            (stop_time_defined != FMI2_FALSE).then_some(stop_time),
        )
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::SETUP_EXPERIMENT, body) }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe {
        with_instance(c, &calls::ENTER_INITIALIZATION_MODE, |inst| {
            inst.enter_initialization()
        })
    }
}

/// `fmi2ExitInitializationMode`: builds the model; refused parameters are reported and
/// leave the instance in initialization mode.
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe {
        with_instance(c, &calls::EXIT_INITIALIZATION_MODE, |inst| {
            inst.exit_initialization()
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::TERMINATE, |inst| inst.terminate()) }
}

/// `fmi2Reset`: back to the state right after fmi2Instantiate.
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        inst.reset();
        inst.note(Category::Events, "reset");
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::RESET, body) }
}

macro_rules! getter {
    ($(#[$doc:meta])* $fn:ident, $call:expr, $ty:ty, $st:expr, $conv:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` is a live instance; `vr` and `value` hold `nvr` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $fn(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *mut $ty) -> Fmi2Status {
            let body = |inst: &mut Instance| {
                // SAFETY: both arrays hold nvr elements by the contract.
                let vrs = unsafe { slice(vr, nvr, "vr")? };
                // SAFETY: as above.
                let out = unsafe { slice_mut(value, nvr, "value")? };
                let conv: fn(f64) -> $ty = $conv;
                inst.get(vrs, $st, &mut |k, v| out[k] = conv(v))
            };
            // SAFETY: the handle is live and exclusive by this function's contract.
            unsafe { with_instance(c, &$call, body) }
        }
    };
}

macro_rules! setter {
    ($(#[$doc:meta])* $fn:ident, $call:expr, $ty:ty, $st:expr, $conv:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` is a live instance; `vr` and `value` hold `nvr` elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $fn(c: Fmi2Component, vr: *const Fmi2ValueReference, nvr: usize, value: *const $ty) -> Fmi2Status {
            let body = |inst: &mut Instance| {
                // SAFETY: both arrays hold nvr elements by the contract.
                let vrs = unsafe { slice(vr, nvr, "vr")? };
                // SAFETY: as above.
                let vals = unsafe { slice(value, nvr, "value")? };
                let conv: fn($ty) -> f64 = $conv;
                let vals: Vec<f64> = vals.iter().map(|&v| conv(v)).collect();
                inst.set(vrs, $st, &vals)
            };
            // SAFETY: the handle is live and exclusive by this function's contract.
            unsafe { with_instance(c, &$call, body) }
        }
    };
}

getter!(
    /// `fmi2GetReal`.
    fmi2GetReal, calls::GET_REAL, Fmi2Real, ScalarType::Real, |v| v
);
getter!(
    /// `fmi2GetInteger`.
    fmi2GetInteger, calls::GET_INTEGER, Fmi2Integer, ScalarType::Integer, |v| v as i32
);
getter!(
    /// `fmi2GetBoolean`.
    fmi2GetBoolean, calls::GET_BOOLEAN, Fmi2Boolean, ScalarType::Boolean, |v| (v != 0.0) as i32
);
setter!(
    /// `fmi2SetReal`: inputs at any communication point, parameters before the end of
    /// initialization; values are checked (finite, kind) before any is stored.
    fmi2SetReal, calls::SET_REAL, Fmi2Real, ScalarType::Real, |v| v
);
setter!(
    /// `fmi2SetInteger`: parameters before the end of initialization.
    fmi2SetInteger, calls::SET_INTEGER, Fmi2Integer, ScalarType::Integer, |v| v as f64
);
setter!(
    /// `fmi2SetBoolean`: parameters before the end of initialization.
    fmi2SetBoolean, calls::SET_BOOLEAN, Fmi2Boolean, ScalarType::Boolean, |v| if v != FMI2_FALSE { 1.0 } else { 0.0 }
);

fn no_strings(inst: &Instance, vrs: &[u32]) -> Outcome {
    match vrs.first() {
        None => Ok(Fmi2Status::Ok),
        Some(&vr) => match inst.kind().variable(vr) {
            Some(v) => Err(Refusal::error(format!(
                "value reference {vr} ({}) is a {} variable, not a String",
                v.name,
                v.ty.element()
            ))),
            None => Err(Refusal::error(format!(
                "unknown value reference {vr} (the FMU has no String variables)"
            ))),
        },
    }
}

/// `fmi2GetString`: there are no String variables.
///
/// # Safety
/// `c` is a live instance; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: arrays hold nvr elements by the contract.
        let vrs = unsafe { slice(vr, nvr, "vr")? };
        // SAFETY: as above.
        unsafe { slice_mut(value, nvr, "value")? };
        no_strings(inst, vrs)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_STRING, body) }
}

/// `fmi2SetString`: there are no String variables.
///
/// # Safety
/// `c` is a live instance; `vr` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2String,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: arrays hold nvr elements by the contract.
        let vrs = unsafe { slice(vr, nvr, "vr")? };
        // SAFETY: as above.
        unsafe { slice(value, nvr, "value")? };
        no_strings(inst, vrs)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::SET_STRING, body) }
}

/// `fmi2GetFMUstate`: copies the instance (phase, timing, model and history) into a new
/// state, or into `*state` if it already holds one of this FMU's.
///
/// # Safety
/// `c` is a live instance; `state` is valid for reads and writes and `*state` is null or
/// a live state of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        if state.is_null() {
            return Err(Refusal::error("FMUstate is a null pointer"));
        }
        let copy = FmuState::new(inst.phase, inst.timing, inst.sim.clone());
        inst.note(
            Category::Events,
            &format!("FMU state taken at t = {} s", inst.timing.last_ok),
        );
        // SAFETY: `state` is valid and `*state` null or ours, by the contract.
        unsafe { put_state(state, copy, inst.kind()) }
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_FMU_STATE, body) }
}

/// `fmi2SetFMUstate`: restores a state of this FMU (the state itself is kept).
///
/// # Safety
/// `c` is a live instance; `state` is null or a live state of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: null or ours by the contract.
        let st = unsafe { state_ref(state, "FMUstate")? };
        if st.kind() != inst.kind() {
            return Err(Refusal::error(format!(
                "FMUstate belongs to {}, not to {}",
                st.kind().model_identifier(),
                inst.kind().model_identifier()
            )));
        }
        inst.restore(st.phase, st.timing, st.sim.clone());
        inst.note(
            Category::Events,
            &format!("FMU state restored at t = {} s", inst.timing.last_ok),
        );
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::SET_FMU_STATE, body) }
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to null (a null `*state` is ignored).
///
/// # Safety
/// `c` is a live instance; `state` is valid for reads and writes and `*state` is null or
/// a live state of this library, not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    let body = |_: &mut Instance| {
        if state.is_null() {
            return Err(Refusal::error("FMUstate is a null pointer"));
        }
        // SAFETY: valid by the contract.
        let s = unsafe { *state };
        if s.is_null() {
            return Ok(Fmi2Status::Ok);
        }
        // SAFETY: ours by the contract; checked by cookie.
        let st = unsafe { state_ref(s, "*FMUstate")? };
        st.cookie = 0;
        // SAFETY: made by Box::into_raw in put_state, freed only here.
        drop(unsafe { Box::from_raw(s as *mut FmuState) });
        // SAFETY: valid by the contract.
        unsafe { *state = std::ptr::null_mut() };
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::FREE_FMU_STATE, body) }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `c` is a live instance; `state` a live state of this library; `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: ours by the contract.
        let st = unsafe { state_ref(state, "FMUstate")? };
        if st.kind() != inst.kind() {
            return Err(Refusal::error("FMUstate belongs to another FMU"));
        }
        // SAFETY: one writable size_t by the contract.
        let out = unsafe { slice_mut(size, 1, "size")? };
        out[0] = st.serialized().len();
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::SERIALIZED_FMU_STATE_SIZE, body) }
}

/// `fmi2SerializeFMUstate`: writes the state's bytes (see [`super::state`]).
///
/// # Safety
/// `c` is a live instance; `state` a live state of this library; `bytes` holds `size`
/// writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: ours by the contract.
        let st = unsafe { state_ref(state, "FMUstate")? };
        if st.kind() != inst.kind() {
            return Err(Refusal::error("FMUstate belongs to another FMU"));
        }
        let data = st.serialized();
        if size < data.len() {
            return Err(Refusal::error(format!(
                "buffer of {size} bytes is smaller than the state ({} bytes)",
                data.len()
            )));
        }
        // SAFETY: `bytes` holds `size` >= data.len() writable bytes by the contract.
        let out = unsafe { slice_mut(bytes as *mut u8, data.len(), "serializedState")? };
        out.copy_from_slice(data);
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::SERIALIZE_FMU_STATE, body) }
}

/// `fmi2DeSerializeFMUstate`: a state from bytes; refused bytes leave `*state` and the
/// instance untouched.
///
/// # Safety
/// `c` is a live instance; `bytes` holds `size` bytes; `state` is valid for reads and
/// writes and `*state` is null or a live state of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        if state.is_null() {
            return Err(Refusal::error("FMUstate is a null pointer"));
        }
        // SAFETY: `bytes` holds `size` bytes by the contract.
        let data = unsafe { slice(bytes as *const u8, size, "serializedState")? };
        let st = FmuState::decode(inst.kind(), data).map_err(Refusal::error)?;
        // SAFETY: `state` valid and `*state` null or ours by the contract.
        unsafe { put_state(state, st, inst.kind()) }
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::DESERIALIZE_FMU_STATE, body) }
}

/// `fmi2GetDirectionalDerivative`: not provided (providesDirectionalDerivative=false).
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _v_unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _v_known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    let body = |_: &mut Instance| {
        Err(Refusal::error(
            "directional derivatives are not supported (providesDirectionalDerivative=false)",
        ))
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_DIRECTIONAL_DERIVATIVE, body) }
}

/// `fmi2SetRealInputDerivatives`: first derivatives of DBTD's inputs (the inputs then vary
/// linearly from the current time on); BitRock refuses.
///
/// # Safety
/// `c` is a live instance; `vr`, `order` and `value` hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const Fmi2Integer,
    value: *const Fmi2Real,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: each array holds nvr elements by the contract.
        let (vrs, orders, vals) = unsafe {
            (
                slice(vr, nvr, "vr")?,
                slice(order, nvr, "order")?,
                slice(value, nvr, "value")?,
            )
        };
        inst.set_input_derivatives(vrs, orders, vals)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::SET_REAL_INPUT_DERIVATIVES, body) }
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder=0).
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    let body = |_: &mut Instance| {
        Err(Refusal::error(
            "output derivatives are not provided (maxOutputDerivativeOrder=0)",
        ))
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_REAL_OUTPUT_DERIVATIVES, body) }
}

/// `fmi2DoStep`: advances from `t` (where the last step ended) to `t + h`. DBTD runs the
/// fixed internal step; BitRock commits the motion to the current inputs (see
/// docs/fmu.md). A numerical failure returns fmi2Discard with fmi2LastSuccessfulTime set.
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: Fmi2Real,
    communication_step_size: Fmi2Real,
    _no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe {
        with_instance(c, &calls::DO_STEP, |inst| {
            inst.do_step(current_communication_point, communication_step_size)
        })
    }
}

/// `fmi2CancelStep`: steps are synchronous, so there is never one to cancel.
///
/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::CANCEL_STEP, |_| Ok(Fmi2Status::Ok)) }
}

fn unavailable(kind: i32) -> Refusal {
    Refusal {
        status: Fmi2Status::Discard,
        message: format!("status kind {kind} is not available (steps are synchronous)"),
    }
}

/// `fmi2GetStatus`: no status of this kind is available (steps are never pending).
///
/// # Safety
/// `c` is a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: i32,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    let body = |_: &mut Instance| {
        // SAFETY: one writable value by the contract.
        unsafe { slice_mut(value, 1, "value")? };
        Err(unavailable(kind))
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_STATUS, body) }
}

/// `fmi2GetRealStatus`: fmi2LastSuccessfulTime.
///
/// # Safety
/// `c` is a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: i32,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: one writable value by the contract.
        let out = unsafe { slice_mut(value, 1, "value")? };
        if kind != Fmi2StatusKind::LastSuccessfulTime as i32 {
            return Err(unavailable(kind));
        }
        out[0] = inst.timing.last_ok;
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_REAL_STATUS, body) }
}

/// `fmi2GetIntegerStatus`: none available.
///
/// # Safety
/// `c` is a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: i32,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    let body = |_: &mut Instance| {
        // SAFETY: one writable value by the contract.
        unsafe { slice_mut(value, 1, "value")? };
        Err(unavailable(kind))
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_INTEGER_STATUS, body) }
}

/// `fmi2GetBooleanStatus`: fmi2Terminated, true after a discarded step (the instance
/// cannot go on without a restored state).
///
/// # Safety
/// `c` is a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: i32,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    let body = |inst: &mut Instance| {
        // SAFETY: one writable value by the contract.
        let out = unsafe { slice_mut(value, 1, "value")? };
        if kind != Fmi2StatusKind::Terminated as i32 {
            return Err(unavailable(kind));
        }
        out[0] = if inst.phase == Phase::StepFailed {
            FMI2_TRUE
        } else {
            FMI2_FALSE
        };
        Ok(Fmi2Status::Ok)
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_BOOLEAN_STATUS, body) }
}

/// `fmi2GetStringStatus`: none available.
///
/// # Safety
/// `c` is a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: i32,
    value: *mut Fmi2String,
) -> Fmi2Status {
    let body = |_: &mut Instance| {
        // SAFETY: one writable value by the contract.
        unsafe { slice_mut(value, 1, "value")? };
        Err(unavailable(kind))
    };
    // SAFETY: the handle is live and exclusive by this function's contract.
    unsafe { with_instance(c, &calls::GET_STRING_STATUS, body) }
}
