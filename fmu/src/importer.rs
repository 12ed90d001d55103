//! A minimal FMI 2.0 Co-Simulation importer over dlopen, enough to run an FMU's shared
//! object as a simulation tool would.

use std::ffi::{CStr, CString, c_char, c_void};
use std::path::Path;

type Component = *mut c_void;
type Status = i32;

/// The logger as the FMU calls it. The FMI type is variadic, which stable Rust cannot
/// define; the FMUs here always pass the format "%s" and one string, and on the x86-64
/// and AArch64 Linux calling conventions a variadic call with those arguments reaches a
/// function with six fixed pointer-sized parameters in the same registers.
unsafe extern "C" fn logger(
    _env: *mut c_void,
    name: *const c_char,
    status: Status,
    category: *const c_char,
    _fmt: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings valid for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    eprintln!("[{}] {} ({status}): {}", s(name), s(category), s(message));
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc accepts any sizes and returns null on failure.
    unsafe { libc::calloc(n, size) }
}

unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: p came from `allocate` (or is null).
    unsafe { libc::free(p) }
}

#[repr(C)]
struct Callbacks {
    logger: unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        Status,
        *const c_char,
        *const c_char,
        *const c_char,
    ),
    allocate: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    env: *mut c_void,
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    i32,
    *const c_char,
    *const c_char,
    *const Callbacks,
    i32,
    i32,
) -> Component;
type Simple = unsafe extern "C" fn(Component) -> Status;
type Setup = unsafe extern "C" fn(Component, i32, f64, f64, i32, f64) -> Status;
type GetReal = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status;
type SetReal = unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status;
type GetInt = unsafe extern "C" fn(Component, *const u32, usize, *mut i32) -> Status;
type DoStep = unsafe extern "C" fn(Component, f64, f64, i32) -> Status;
type Free = unsafe extern "C" fn(Component);

/// A loaded FMU binary and one instance of it.
pub struct Slave {
    _lib: libloading::Library,
    callbacks: Box<Callbacks>,
    c: Component,
    get_real: GetReal,
    set_real: SetReal,
    get_boolean: GetInt,
    do_step: DoStep,
    terminate: Simple,
    free: Free,
}

fn check(what: &str, s: Status) -> Result<(), String> {
    if s == 0 {
        Ok(())
    } else {
        Err(format!("{what} returned status {s}"))
    }
}

/// Looks up the function `name` in `lib` with the type `T` the standard gives it.
///
/// # Safety
/// `T` must be the exact function-pointer type of the exported symbol.
unsafe fn load<T: Copy>(lib: &libloading::Library, name: &str) -> Result<T, String> {
    // SAFETY: the caller promises that `T` is the symbol's type; the pointer is copied out
    // while `lib` is alive and the caller keeps `lib` alive as long as it is used.
    unsafe {
        lib.get::<T>(name.as_bytes())
            .map(|s| *s)
            .map_err(|e| format!("symbol {name}: {e}"))
    }
}

impl Slave {
    /// Loads `so`, instantiates the FMU `guid` in Co-Simulation and initializes it at t = 0
    /// with the given Real start values.
    pub fn start(so: &Path, guid: &str, start_values: &[(u32, f64)]) -> Result<Slave, String> {
        // SAFETY: loading the FMU's shared object runs no initializers of concern (a Rust
        // cdylib); the symbols are checked for presence and typed after the standard.
        unsafe {
            let lib = libloading::Library::new(so)
                .map_err(|e| format!("dlopen {}: {e}", so.display()))?;
            let instantiate: Instantiate = load(&lib, "fmi2Instantiate")?;
            let setup: Setup = load(&lib, "fmi2SetupExperiment")?;
            let enter: Simple = load(&lib, "fmi2EnterInitializationMode")?;
            let exit: Simple = load(&lib, "fmi2ExitInitializationMode")?;
            let mut slave = Slave {
                callbacks: Box::new(Callbacks {
                    logger,
                    allocate,
                    free,
                    step_finished: std::ptr::null(),
                    env: std::ptr::null_mut(),
                }),
                c: std::ptr::null_mut(),
                get_real: load(&lib, "fmi2GetReal")?,
                set_real: load(&lib, "fmi2SetReal")?,
                get_boolean: load(&lib, "fmi2GetBoolean")?,
                do_step: load(&lib, "fmi2DoStep")?,
                terminate: load(&lib, "fmi2Terminate")?,
                free: load(&lib, "fmi2FreeInstance")?,
                _lib: lib,
            };
            let name = CString::new("packager").expect("no NUL");
            let g = CString::new(guid).map_err(|e| e.to_string())?;
            slave.c = instantiate(
                name.as_ptr(),
                1,
                g.as_ptr(),
                std::ptr::null(),
                &*slave.callbacks,
                0,
                0,
            );
            if slave.c.is_null() {
                return Err("fmi2Instantiate returned NULL".into());
            }
            check("fmi2SetupExperiment", setup(slave.c, 0, 0.0, 0.0, 0, 0.0))?;
            check("fmi2EnterInitializationMode", enter(slave.c))?;
            for &(vr, v) in start_values {
                slave.set(&[vr], &[v])?;
            }
            check("fmi2ExitInitializationMode", exit(slave.c))?;
            Ok(slave)
        }
    }

    /// fmi2GetReal.
    pub fn get(&self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: live instance; arrays of equal length.
        check("fmi2GetReal", unsafe {
            (self.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        })
    }

    /// fmi2GetBoolean.
    pub fn get_bool(&self, vr: u32) -> Result<bool, String> {
        let mut v = 0;
        // SAFETY: live instance; one element.
        check("fmi2GetBoolean", unsafe {
            (self.get_boolean)(self.c, &vr, 1, &mut v)
        })?;
        Ok(v != 0)
    }

    /// fmi2SetReal.
    pub fn set(&self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: live instance; arrays of equal length.
        check("fmi2SetReal", unsafe {
            (self.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    /// fmi2DoStep.
    pub fn step(&self, t: f64, h: f64) -> Result<(), String> {
        // SAFETY: live instance.
        check("fmi2DoStep", unsafe { (self.do_step)(self.c, t, h, 1) })
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: live instance, freed once; terminate may be refused in some phases,
            // which does not matter here.
            unsafe {
                (self.terminate)(self.c);
                (self.free)(self.c);
            }
        }
    }
}
