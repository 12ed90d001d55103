//! Cost of the FMI layer: fmi2DoStep per 1 ms communication step against the core's
//! `Model::advance_to` alone, on the same case (lateral cutting off, so that the run is
//! stable and the stepping cost is steady). Prints figures; no harness.

use dbtd::fmi2::exports::*;
use dbtd::fmi2::types::{Fmi2CallbackFunctions, Fmi2CallbackLogger, Fmi2Status};
use dbtd::fmi2::variables::FmuKind;
use dbtd::model::{Model, Params};
use std::ffi::{CString, c_char, c_void};
use std::time::Instant;

unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: Fmi2Status,
    _: *const c_char,
    _: *const c_char,
    _: *const c_char,
) {
}
unsafe extern "C" fn alloc(n: usize, s: usize) -> *mut c_void {
    // SAFETY: any sizes.
    unsafe { libc::calloc(n, s) }
}
unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: from calloc.
    unsafe { libc::free(p) }
}

const H: f64 = 1e-3;
const DURATION: f64 = 20.0;

fn vr(name: &str) -> u32 {
    FmuKind::Dbtd
        .variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap()
        .vr
}

fn core_only(p: Params) -> (f64, f64) {
    let mut m = Model::new(p).unwrap();
    let n = (DURATION / H).round() as usize;
    let t0 = Instant::now();
    let mut t = 0.0;
    for _ in 0..n {
        t += H;
        m.advance_to(t).unwrap();
        std::hint::black_box(m.outputs());
    }
    (t0.elapsed().as_secs_f64(), m.state().kin.theta)
}

fn through_fmi(read_outputs: bool) -> (f64, f64) {
    // SAFETY: the logger ignores its arguments; six fixed parameters receive the FMU's
    // "%s"-and-one-string call on the Linux calling conventions.
    let logger: Fmi2CallbackLogger =
        unsafe { std::mem::transmute(quiet as unsafe extern "C" fn(_, _, _, _, _, _)) };
    let cb = Fmi2CallbackFunctions {
        logger: Some(logger),
        allocate_memory: Some(alloc),
        free_memory: Some(release),
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let g = CString::new(dbtd::fmi2::guid(FmuKind::Dbtd)).unwrap();
    let outs: Vec<u32> = ["x", "y", "z", "theta", "vz", "omega", "WOB", "TOB"]
        .iter()
        .map(|n| vr(n))
        .collect();
    let mut vals = vec![0.0; outs.len()];
    let lat = [vr("lateral_cutting")];
    let n = (DURATION / H).round() as usize;
    // SAFETY: valid strings, callbacks and arrays throughout; the instance is freed once.
    unsafe {
        let c = fmi2Instantiate(
            c"bench".as_ptr(),
            1,
            g.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Fmi2Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Fmi2Status::Ok);
        assert_eq!(fmi2SetBoolean(c, lat.as_ptr(), 1, &0), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Fmi2Status::Ok);
        let t0 = Instant::now();
        for i in 0..n {
            assert_eq!(fmi2DoStep(c, i as f64 * H, H, 1), Fmi2Status::Ok);
            if read_outputs {
                assert_eq!(
                    fmi2GetReal(c, outs.as_ptr(), outs.len(), vals.as_mut_ptr()),
                    Fmi2Status::Ok
                );
            }
        }
        let wall = t0.elapsed().as_secs_f64();
        assert_eq!(
            fmi2GetReal(c, outs.as_ptr(), outs.len(), vals.as_mut_ptr()),
            Fmi2Status::Ok
        );
        fmi2FreeInstance(c);
        (wall, vals[3])
    }
}

fn main() {
    let p = Params {
        lateral_cutting: false,
        ..Params::default()
    };
    let n = (DURATION / H).round();
    let best = |f: &dyn Fn() -> (f64, f64)| {
        (0..3)
            .map(|_| f())
            .fold((f64::MAX, 0.0), |a, b| if b.0 < a.0 { b } else { a })
    };
    let (core, th_core) = best(&|| core_only(p));
    let (fmi, th_fmi) = best(&|| through_fmi(false));
    let (fmi_get, _) = best(&|| through_fmi(true));
    assert_eq!(
        th_core.to_bits(),
        th_fmi.to_bits(),
        "FMI and core runs differ"
    );
    let per = |w: f64| w / n * 1e6;
    println!(
        "fmi_overhead: {DURATION} s simulated, {n} communication steps of {} ms, dt = {} s",
        H * 1e3,
        p.dt
    );
    println!("  core advance_to + outputs   {:8.3} us/step", per(core));
    println!(
        "  fmi2DoStep                  {:8.3} us/step  (overhead {:+.3} us, {:+.1}%; target < 1 us)",
        per(fmi),
        per(fmi - core),
        100.0 * (fmi - core) / core
    );
    println!(
        "  fmi2DoStep + fmi2GetReal(8) {:8.3} us/step  (overhead {:+.3} us, {:+.1}%)",
        per(fmi_get),
        per(fmi_get - core),
        100.0 * (fmi_get - core) / core
    );
}
