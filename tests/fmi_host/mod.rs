//! A minimal FMI 2.0 Co-Simulation host for the tests: loads the built `libdbtd.so` with
//! libloading as an importer does, and records every message the FMU logs (status,
//! category, text) per instance.
//!
//! Needs `$CARGO_TARGET_DIR/release/libdbtd.so` (or `target/release/libdbtd.so`): build it
//! first with `cargo build --release --lib`.
#![allow(dead_code)]

use dbtd::fmi2::guid;
use dbtd::fmi2::variables::FmuKind;
use libloading::Library;
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char, c_void};
use std::path::PathBuf;

pub type C = *mut c_void;
pub const OK: i32 = 0;
pub const DISCARD: i32 = 2;
pub const ERROR: i32 = 3;
pub const FATAL: i32 = 4;

/// One logged message.
#[derive(Clone, Debug)]
pub struct Message {
    pub status: i32,
    pub category: String,
    pub text: String,
}

/// Six fixed arguments: the FMU always calls its variadic logger with "%s" and one
/// string, which reaches this function in the same registers on the Linux calling
/// conventions.
unsafe extern "C" fn logger(
    env: *mut c_void,
    _: *const c_char,
    status: i32,
    category: *const c_char,
    _: *const c_char,
    text: *const c_char,
) {
    let read = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings valid for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: env is the Box<RefCell<Vec<Message>>> of the Fmu that made the instance.
    let log = unsafe { &*(env as *const RefCell<Vec<Message>>) };
    log.borrow_mut().push(Message {
        status,
        category: read(category),
        text: read(text),
    });
}
unsafe extern "C" fn alloc(n: usize, s: usize) -> *mut c_void {
    // SAFETY: calloc takes any sizes.
    unsafe { libc_calloc(n, s) }
}
unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: p from calloc or null.
    unsafe { libc_free(p) }
}
unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, s: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

type Logger = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    i32,
    *const c_char,
    *const c_char,
    *const c_char,
);

#[repr(C)]
pub struct Callbacks {
    logger: Logger,
    alloc: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    env: *mut c_void,
}

macro_rules! api {
    ($($field:ident = $name:literal : $ty:ty;)*) => {
        /// Every fmi2 function of the library.
        pub struct Api {
            _lib: Library,
            $(pub $field: $ty,)*
        }
        impl Api {
            pub fn load() -> Api {
                // SAFETY: a Rust cdylib without load-time side effects.
                let lib = unsafe { Library::new(so_path()) }.expect("dlopen libdbtd.so");
                $(
                    // SAFETY: the symbol has this FMI 2.0 signature.
                    let $field: $ty = *unsafe { lib.get::<$ty>($name.as_bytes()) }.expect($name);
                )*
                Api { _lib: lib, $($field,)* }
            }
        }
    };
}

api! {
    types_platform = "fmi2GetTypesPlatform": unsafe extern "C" fn() -> *const c_char;
    version = "fmi2GetVersion": unsafe extern "C" fn() -> *const c_char;
    set_debug_logging = "fmi2SetDebugLogging": unsafe extern "C" fn(C, i32, usize, *const *const c_char) -> i32;
    instantiate = "fmi2Instantiate": unsafe extern "C" fn(*const c_char, i32, *const c_char, *const c_char, *const Callbacks, i32, i32) -> C;
    free_instance = "fmi2FreeInstance": unsafe extern "C" fn(C);
    setup_experiment = "fmi2SetupExperiment": unsafe extern "C" fn(C, i32, f64, f64, i32, f64) -> i32;
    enter_init = "fmi2EnterInitializationMode": unsafe extern "C" fn(C) -> i32;
    exit_init = "fmi2ExitInitializationMode": unsafe extern "C" fn(C) -> i32;
    terminate = "fmi2Terminate": unsafe extern "C" fn(C) -> i32;
    reset = "fmi2Reset": unsafe extern "C" fn(C) -> i32;
    get_real = "fmi2GetReal": unsafe extern "C" fn(C, *const u32, usize, *mut f64) -> i32;
    get_integer = "fmi2GetInteger": unsafe extern "C" fn(C, *const u32, usize, *mut i32) -> i32;
    get_boolean = "fmi2GetBoolean": unsafe extern "C" fn(C, *const u32, usize, *mut i32) -> i32;
    get_string = "fmi2GetString": unsafe extern "C" fn(C, *const u32, usize, *mut *const c_char) -> i32;
    set_real = "fmi2SetReal": unsafe extern "C" fn(C, *const u32, usize, *const f64) -> i32;
    set_integer = "fmi2SetInteger": unsafe extern "C" fn(C, *const u32, usize, *const i32) -> i32;
    set_boolean = "fmi2SetBoolean": unsafe extern "C" fn(C, *const u32, usize, *const i32) -> i32;
    set_string = "fmi2SetString": unsafe extern "C" fn(C, *const u32, usize, *const *const c_char) -> i32;
    get_state = "fmi2GetFMUstate": unsafe extern "C" fn(C, *mut C) -> i32;
    set_state = "fmi2SetFMUstate": unsafe extern "C" fn(C, C) -> i32;
    free_state = "fmi2FreeFMUstate": unsafe extern "C" fn(C, *mut C) -> i32;
    state_size = "fmi2SerializedFMUstateSize": unsafe extern "C" fn(C, C, *mut usize) -> i32;
    serialize = "fmi2SerializeFMUstate": unsafe extern "C" fn(C, C, *mut u8, usize) -> i32;
    deserialize = "fmi2DeSerializeFMUstate": unsafe extern "C" fn(C, *const u8, usize, *mut C) -> i32;
    directional = "fmi2GetDirectionalDerivative": unsafe extern "C" fn(C, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> i32;
    set_input_derivatives = "fmi2SetRealInputDerivatives": unsafe extern "C" fn(C, *const u32, usize, *const i32, *const f64) -> i32;
    get_output_derivatives = "fmi2GetRealOutputDerivatives": unsafe extern "C" fn(C, *const u32, usize, *const i32, *mut f64) -> i32;
    do_step = "fmi2DoStep": unsafe extern "C" fn(C, f64, f64, i32) -> i32;
    cancel_step = "fmi2CancelStep": unsafe extern "C" fn(C) -> i32;
    get_status = "fmi2GetStatus": unsafe extern "C" fn(C, i32, *mut i32) -> i32;
    get_real_status = "fmi2GetRealStatus": unsafe extern "C" fn(C, i32, *mut f64) -> i32;
    get_integer_status = "fmi2GetIntegerStatus": unsafe extern "C" fn(C, i32, *mut i32) -> i32;
    get_boolean_status = "fmi2GetBooleanStatus": unsafe extern "C" fn(C, i32, *mut i32) -> i32;
    get_string_status = "fmi2GetStringStatus": unsafe extern "C" fn(C, i32, *mut *const c_char) -> i32;
}

pub fn so_path() -> PathBuf {
    let dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target")));
    let p = dir.join("release").join("libdbtd.so");
    assert!(
        p.exists(),
        "{} missing: run `cargo build --release --lib` first",
        p.display()
    );
    p
}

/// Value reference of a variable by name.
pub fn vr(kind: FmuKind, name: &str) -> u32 {
    kind.variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// One instance with its message log.
pub struct Fmu<'a> {
    pub api: &'a Api,
    pub c: C,
    pub kind: FmuKind,
    log: Box<RefCell<Vec<Message>>>,
    _callbacks: Box<Callbacks>,
}

impl<'a> Fmu<'a> {
    /// Instantiates `kind` with logging on for every category.
    pub fn new(api: &'a Api, kind: FmuKind) -> Fmu<'a> {
        Fmu::try_new(api, kind, 1).unwrap_or_else(|| panic!("instantiate {kind:?}"))
    }

    /// Instantiates `kind` as FMI type `ty` (0: Model Exchange, 1: Co-Simulation) with
    /// logging on; None if fmi2Instantiate refuses.
    pub fn try_new(api: &'a Api, kind: FmuKind, ty: i32) -> Option<Fmu<'a>> {
        let log = Box::new(RefCell::new(Vec::new()));
        let callbacks = Box::new(Callbacks {
            logger,
            alloc,
            free: release,
            step_finished: std::ptr::null(),
            env: &*log as *const RefCell<Vec<Message>> as *mut c_void,
        });
        let g = CString::new(guid(kind)).unwrap();
        // SAFETY: valid strings and callbacks that outlive the instance (boxed here).
        let c = unsafe {
            (api.instantiate)(
                c"fmu".as_ptr(),
                ty,
                g.as_ptr(),
                c"".as_ptr(),
                &*callbacks,
                0,
                1,
            )
        };
        (!c.is_null()).then_some(Fmu {
            api,
            c,
            kind,
            log,
            _callbacks: callbacks,
        })
    }

    /// Messages logged so far.
    pub fn messages(&self) -> Vec<Message> {
        self.log.borrow().clone()
    }

    /// Clears the log.
    pub fn clear(&self) {
        self.log.borrow_mut().clear();
    }

    /// setupExperiment(start), enter and exit initialization after `init`.
    pub fn start(&self, start: f64, init: impl FnOnce(&Fmu)) -> i32 {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(
                (self.api.setup_experiment)(self.c, 0, 0.0, start, 0, 0.0),
                OK
            );
            assert_eq!((self.api.enter_init)(self.c), OK);
        }
        init(self);
        // SAFETY: a live instance.
        unsafe { (self.api.exit_init)(self.c) }
    }

    pub fn set(&self, names: &[&str], values: &[f64]) -> i32 {
        let vrs: Vec<u32> = names.iter().map(|n| vr(self.kind, n)).collect();
        // SAFETY: arrays of the given length.
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get(&self, names: &[&str]) -> (i32, Vec<f64>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(self.kind, n)).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of the given length.
        let s = unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }

    pub fn get_bool(&self, names: &[&str]) -> (i32, Vec<bool>) {
        let vrs: Vec<u32> = names.iter().map(|n| vr(self.kind, n)).collect();
        let mut out = vec![0; vrs.len()];
        // SAFETY: arrays of the given length.
        let s =
            unsafe { (self.api.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out.into_iter().map(|b| b != 0).collect())
    }

    pub fn step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: a live instance.
        unsafe { (self.api.do_step)(self.c, t, h, 1) }
    }

    /// Names of the Real outputs.
    pub fn real_outputs(&self) -> Vec<String> {
        use dbtd::fmi2::variables::{Causality, ScalarType};
        self.kind
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Output && v.ty == ScalarType::Real)
            .map(|v| v.name.clone())
            .collect()
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (self.api.free_instance)(self.c) }
    }
}
