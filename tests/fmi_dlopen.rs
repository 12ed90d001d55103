//! Loads the built shared library as an importer would (dlopen) and drives both FMUs
//! through the C symbols: instantiate, setup, initialization, steps, FMU states, terminate,
//! free, plus misuse and two instances on two threads.
//!
//! Needs `$CARGO_TARGET_DIR/release/libdbtd.so` (or `target/release/libdbtd.so`): build it
//! first with `cargo build --release --lib`.

use dbtd::fmi2::guid;
use dbtd::fmi2::variables::FmuKind;
use libloading::Library;
use std::ffi::{CString, c_char, c_void};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

type C = *mut c_void;
static ERRORS_LOGGED: AtomicUsize = AtomicUsize::new(0);

/// Six fixed arguments: the FMU always calls its variadic logger with "%s" and one string,
/// which reaches this function in the same registers on the Linux calling conventions.
unsafe extern "C" fn logger(
    _: *mut c_void,
    _: *const c_char,
    status: i32,
    _: *const c_char,
    _: *const c_char,
    _: *const c_char,
) {
    if status >= 3 {
        ERRORS_LOGGED.fetch_add(1, Ordering::SeqCst);
    }
}
unsafe extern "C" fn alloc(n: usize, s: usize) -> *mut c_void {
    // SAFETY: calloc takes any sizes.
    unsafe { libc_calloc(n, s) }
}
unsafe extern "C" fn free(p: *mut c_void) {
    // SAFETY: p from calloc or null.
    unsafe { libc_free(p) }
}
unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, s: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

#[repr(C)]
struct Callbacks {
    logger: unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        i32,
        *const c_char,
        *const c_char,
        *const c_char,
    ),
    alloc: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    env: *mut c_void,
}
// SAFETY: plain function pointers and null pointers.
unsafe impl Sync for Callbacks {}

static CALLBACKS: Callbacks = Callbacks {
    logger,
    alloc,
    free,
    step_finished: std::ptr::null(),
    env: std::ptr::null_mut(),
};

struct Fmi {
    lib: Library,
}

macro_rules! sym {
    ($fmi:expr, $name:literal, $ty:ty) => {{
        // SAFETY: the symbol has this FMI 2.0 signature.
        let s: libloading::Symbol<$ty> = unsafe { $fmi.lib.get($name.as_bytes()) }.expect($name);
        *s
    }};
}

fn so_path() -> PathBuf {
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

impl Fmi {
    fn load() -> Fmi {
        // SAFETY: a Rust cdylib without load-time side effects.
        Fmi {
            lib: unsafe { Library::new(so_path()) }.expect("dlopen libdbtd.so"),
        }
    }

    fn instantiate(&self, kind: FmuKind, ty: i32) -> C {
        let f = sym!(
            self,
            "fmi2Instantiate",
            unsafe extern "C" fn(
                *const c_char,
                i32,
                *const c_char,
                *const c_char,
                *const Callbacks,
                i32,
                i32,
            ) -> C
        );
        let g = CString::new(guid(kind)).unwrap();
        // SAFETY: valid strings and callbacks that live for the whole process.
        unsafe {
            f(
                c"t".as_ptr(),
                ty,
                g.as_ptr(),
                std::ptr::null(),
                &CALLBACKS,
                0,
                0,
            )
        }
    }
    fn simple(&self, name: &str, c: C) -> i32 {
        // SAFETY: `name` is one of the fmi2 functions taking only the component.
        let f: libloading::Symbol<unsafe extern "C" fn(C) -> i32> =
            unsafe { self.lib.get(name.as_bytes()) }.unwrap();
        // SAFETY: c is null or live.
        unsafe { f(c) }
    }
    fn setup(&self, c: C) -> i32 {
        let f = sym!(
            self,
            "fmi2SetupExperiment",
            unsafe extern "C" fn(C, i32, f64, f64, i32, f64) -> i32
        );
        // SAFETY: live instance.
        unsafe { f(c, 0, 0.0, 0.0, 0, 0.0) }
    }
    fn set_real(&self, c: C, vr: &[u32], v: &[f64]) -> i32 {
        let f = sym!(
            self,
            "fmi2SetReal",
            unsafe extern "C" fn(C, *const u32, usize, *const f64) -> i32
        );
        // SAFETY: equal-length arrays.
        unsafe { f(c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    fn get_real(&self, c: C, vr: &[u32]) -> (i32, Vec<f64>) {
        let f = sym!(
            self,
            "fmi2GetReal",
            unsafe extern "C" fn(C, *const u32, usize, *mut f64) -> i32
        );
        let mut v = vec![0.0; vr.len()];
        // SAFETY: equal-length arrays.
        let s = unsafe { f(c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        (s, v)
    }
    fn step(&self, c: C, t: f64, h: f64) -> i32 {
        let f = sym!(
            self,
            "fmi2DoStep",
            unsafe extern "C" fn(C, f64, f64, i32) -> i32
        );
        // SAFETY: live instance.
        unsafe { f(c, t, h, 1) }
    }
    fn get_state(&self, c: C, s: &mut C) -> i32 {
        let f = sym!(
            self,
            "fmi2GetFMUstate",
            unsafe extern "C" fn(C, *mut C) -> i32
        );
        // SAFETY: s is a valid slot.
        unsafe { f(c, s) }
    }
    fn set_state(&self, c: C, s: C) -> i32 {
        let f = sym!(self, "fmi2SetFMUstate", unsafe extern "C" fn(C, C) -> i32);
        // SAFETY: s is ours or null.
        unsafe { f(c, s) }
    }
    fn free_state(&self, c: C, s: &mut C) -> i32 {
        let f = sym!(
            self,
            "fmi2FreeFMUstate",
            unsafe extern "C" fn(C, *mut C) -> i32
        );
        // SAFETY: s is a valid slot.
        unsafe { f(c, s) }
    }
    fn serialize(&self, c: C, s: C) -> Vec<u8> {
        let size = sym!(
            self,
            "fmi2SerializedFMUstateSize",
            unsafe extern "C" fn(C, C, *mut usize) -> i32
        );
        let ser = sym!(
            self,
            "fmi2SerializeFMUstate",
            unsafe extern "C" fn(C, C, *mut c_char, usize) -> i32
        );
        let mut n = 0usize;
        // SAFETY: live instance and state; n writable.
        assert_eq!(unsafe { size(c, s, &mut n) }, 0);
        let mut buf = vec![0u8; n];
        // SAFETY: buffer of n bytes.
        assert_eq!(unsafe { ser(c, s, buf.as_mut_ptr() as *mut c_char, n) }, 0);
        // A short buffer is refused.
        // SAFETY: buffer of n bytes, announced as n - 1.
        assert_eq!(
            unsafe { ser(c, s, buf.as_mut_ptr() as *mut c_char, n - 1) },
            3
        );
        buf
    }
    fn deserialize(&self, c: C, bytes: &[u8], s: &mut C) -> i32 {
        let f = sym!(
            self,
            "fmi2DeSerializeFMUstate",
            unsafe extern "C" fn(C, *const c_char, usize, *mut C) -> i32
        );
        // SAFETY: bytes valid for its length; s a valid slot.
        unsafe { f(c, bytes.as_ptr() as *const c_char, bytes.len(), s) }
    }
    fn free(&self, c: C) {
        let f = sym!(self, "fmi2FreeInstance", unsafe extern "C" fn(C));
        // SAFETY: live instance (or null).
        unsafe { f(c) }
    }
}

fn vr(kind: FmuKind, name: &str) -> u32 {
    kind.variables().iter().find(|v| v.name == name).unwrap().vr
}

fn start(fmi: &Fmi, kind: FmuKind) -> C {
    let c = fmi.instantiate(kind, 1);
    assert!(!c.is_null());
    assert_eq!(fmi.setup(c), 0);
    assert_eq!(fmi.simple("fmi2EnterInitializationMode", c), 0);
    assert_eq!(fmi.simple("fmi2ExitInitializationMode", c), 0);
    c
}

#[test]
fn dbtd_full_cycle_with_states() {
    let fmi = Fmi::load();
    let k = FmuKind::Dbtd;
    let c = start(&fmi, k);
    let outs: Vec<u32> = ["z", "theta", "omega", "WOB", "TOB", "d_l[1]"]
        .iter()
        .map(|n| vr(k, n))
        .collect();
    let h = 1e-3;
    for i in 0..200 {
        assert_eq!(fmi.step(c, i as f64 * h, h), 0);
    }
    let mut st: C = std::ptr::null_mut();
    assert_eq!(fmi.get_state(c, &mut st), 0);
    assert!(!st.is_null());
    let bytes = fmi.serialize(c, st);
    let run = |from: usize| -> Vec<Vec<f64>> {
        (from..from + 200)
            .map(|i| {
                assert_eq!(fmi.step(c, i as f64 * h, h), 0);
                let (s, v) = fmi.get_real(c, &outs);
                assert_eq!(s, 0);
                assert!(v.iter().all(|x| x.is_finite()));
                v
            })
            .collect()
    };
    let a = run(200);
    assert_eq!(fmi.set_state(c, st), 0);
    let b = run(200);
    assert_eq!(a, b, "restored state steps on bitwise");
    // Deserialize into the same handle (reuse) and once more.
    assert_eq!(fmi.deserialize(c, &bytes, &mut st), 0);
    assert_eq!(fmi.set_state(c, st), 0);
    assert_eq!(run(200), a);
    // Corrupted bytes: refused, the state handle is unchanged and still works.
    let mut bad = bytes.clone();
    bad[30] ^= 1;
    let before = st;
    assert_eq!(fmi.deserialize(c, &bad, &mut st), 3);
    assert_eq!(st, before);
    assert_eq!(fmi.free_state(c, &mut st), 0);
    assert!(st.is_null());
    assert_eq!(fmi.simple("fmi2Terminate", c), 0);
    assert_eq!(fmi.step(c, 0.4, h), 3, "no step after terminate");
    assert_eq!(fmi.simple("fmi2Reset", c), 0);
    assert_eq!(
        fmi.simple("fmi2ExitInitializationMode", c),
        3,
        "reset leaves the instance instantiated"
    );
    fmi.free(c);
}

#[test]
fn misuse_is_refused() {
    let fmi = Fmi::load();
    let before = ERRORS_LOGGED.load(Ordering::SeqCst);
    assert!(
        fmi.instantiate(FmuKind::Dbtd, 0).is_null(),
        "Model Exchange refused"
    );
    assert_eq!(
        fmi.simple("fmi2EnterInitializationMode", std::ptr::null_mut()),
        3,
        "null instance"
    );
    let c = fmi.instantiate(FmuKind::Dbtd, 1);
    assert_eq!(fmi.step(c, 0.0, 1e-3), 3, "step before initialization");
    assert_eq!(fmi.simple("fmi2CancelStep", c), 3);
    let c2 = start(&fmi, FmuKind::Dbtd);
    let m = vr(FmuKind::Dbtd, "m");
    assert_eq!(
        fmi.set_real(c2, &[m], &[1.0]),
        3,
        "fixed parameter after initialization"
    );
    assert_eq!(fmi.set_real(c2, &[vr(FmuKind::Dbtd, "w0")], &[f64::NAN]), 3);
    assert_eq!(fmi.set_real(c2, &[77_777], &[1.0]), 3);
    assert_eq!(fmi.get_real(c2, &[77_777]).0, 3);
    assert_eq!(fmi.step(c2, 0.0, -1.0), 3);
    assert_eq!(fmi.step(c2, 1.0, 1e-3), 3, "wrong communication point");
    // A BitRock state is refused by a DBTD instance.
    let b = start(&fmi, FmuKind::BitRock);
    let mut bs: C = std::ptr::null_mut();
    assert_eq!(fmi.get_state(b, &mut bs), 0);
    assert_eq!(fmi.set_state(c2, bs), 3);
    let bytes = fmi.serialize(b, bs);
    let mut into: C = std::ptr::null_mut();
    assert_eq!(fmi.deserialize(c2, &bytes, &mut into), 3);
    assert!(into.is_null());
    assert_eq!(fmi.free_state(b, &mut bs), 0);
    // Nothing above broke c2.
    assert_eq!(fmi.step(c2, 0.0, 1e-3), 0);
    assert!(ERRORS_LOGGED.load(Ordering::SeqCst) >= before + 12);
    for x in [c, c2, b] {
        fmi.free(x);
    }
}

#[test]
fn two_instances_on_two_threads_are_independent() {
    let fmi = std::sync::Arc::new(Fmi::load());
    let run = |rpm: f64| {
        let fmi = fmi.clone();
        std::thread::spawn(move || {
            let k = FmuKind::Dbtd;
            let c = fmi.instantiate(k, 1) as usize;
            let c = c as C;
            assert_eq!(fmi.setup(c), 0);
            assert_eq!(fmi.simple("fmi2EnterInitializationMode", c), 0);
            assert_eq!(fmi.simple("fmi2ExitInitializationMode", c), 0);
            assert_eq!(
                fmi.set_real(c, &[vr(k, "omega0")], &[rpm * std::f64::consts::PI / 30.0]),
                0
            );
            for i in 0..1000 {
                assert_eq!(fmi.step(c, i as f64 * 1e-3, 1e-3), 0);
            }
            let v = fmi.get_real(c, &[vr(k, "theta")]).1[0];
            fmi.free(c);
            v
        })
    };
    let (a, b) = (run(40.0), run(60.0));
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    let a2 = run(40.0).join().unwrap();
    assert_eq!(a, a2, "same inputs, same result, whatever runs alongside");
    assert!(b > a);
}
