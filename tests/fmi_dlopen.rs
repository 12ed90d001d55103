//! Loads the built shared library as an importer would (dlopen, through the shared test
//! host `tests/fmi_host/`) and drives the FMUs through the C symbols: instantiate, setup,
//! initialization, steps, FMU states, terminate, free, plus misuse and two instances on
//! two threads.
//!
//! Needs `$CARGO_TARGET_DIR/release/libdbtd.so` (or `target/release/libdbtd.so`): build it
//! first with `cargo build --release --lib`.

mod fmi_host;

use dbtd::fmi2::variables::FmuKind;
use fmi_host::*;

/// Setup, enter and exit initialization with the defaults.
fn started(api: &Api, kind: FmuKind) -> Fmu<'_> {
    let f = Fmu::new(api, kind);
    assert_eq!(f.start(0.0, |_| {}), OK);
    f
}

fn simple(f: unsafe extern "C" fn(C) -> i32, c: C) -> i32 {
    // SAFETY: c is null or a live instance.
    unsafe { f(c) }
}

fn get_state(fmu: &Fmu, s: &mut C) -> i32 {
    // SAFETY: a live instance and a valid slot.
    unsafe { (fmu.api.get_state)(fmu.c, s) }
}

fn set_state(fmu: &Fmu, s: C) -> i32 {
    // SAFETY: a live instance; s is a state of this library or null.
    unsafe { (fmu.api.set_state)(fmu.c, s) }
}

fn free_state(fmu: &Fmu, s: &mut C) -> i32 {
    // SAFETY: a live instance and a valid slot.
    unsafe { (fmu.api.free_state)(fmu.c, s) }
}

fn serialize(fmu: &Fmu, s: C) -> Vec<u8> {
    let mut n = 0usize;
    // SAFETY: live instance and state; n writable.
    assert_eq!(unsafe { (fmu.api.state_size)(fmu.c, s, &mut n) }, OK);
    let mut buf = vec![0u8; n];
    // SAFETY: buffer of n bytes.
    assert_eq!(
        unsafe { (fmu.api.serialize)(fmu.c, s, buf.as_mut_ptr(), n) },
        OK
    );
    // A short buffer is refused.
    // SAFETY: buffer of n bytes, announced as n - 1.
    assert_eq!(
        unsafe { (fmu.api.serialize)(fmu.c, s, buf.as_mut_ptr(), n - 1) },
        ERROR
    );
    buf
}

fn deserialize(fmu: &Fmu, bytes: &[u8], s: &mut C) -> i32 {
    // SAFETY: bytes valid for its length; s a valid slot.
    unsafe { (fmu.api.deserialize)(fmu.c, bytes.as_ptr(), bytes.len(), s) }
}

fn errors_logged(fmus: &[&Fmu]) -> usize {
    fmus.iter()
        .map(|f| f.messages().iter().filter(|m| m.status >= ERROR).count())
        .sum()
}

#[test]
fn dbtd_full_cycle_with_states() {
    let api = Api::load();
    let k = FmuKind::Dbtd;
    let fmu = started(&api, k);
    let outs = ["z", "theta", "omega", "WOB", "TOB", "d_l[1]"];
    let h = 1e-3;
    for i in 0..200 {
        assert_eq!(fmu.step(i as f64 * h, h), OK);
    }
    let mut st: C = std::ptr::null_mut();
    assert_eq!(get_state(&fmu, &mut st), OK);
    assert!(!st.is_null());
    let bytes = serialize(&fmu, st);
    let run = |from: usize| -> Vec<Vec<f64>> {
        (from..from + 200)
            .map(|i| {
                assert_eq!(fmu.step(i as f64 * h, h), OK);
                let (s, v) = fmu.get(&outs);
                assert_eq!(s, OK);
                assert!(v.iter().all(|x| x.is_finite()));
                v
            })
            .collect()
    };
    let a = run(200);
    assert_eq!(set_state(&fmu, st), OK);
    let b = run(200);
    assert_eq!(a, b, "restored state steps on bitwise");
    // Deserialize into the same handle (reuse) and once more.
    assert_eq!(deserialize(&fmu, &bytes, &mut st), OK);
    assert_eq!(set_state(&fmu, st), OK);
    assert_eq!(run(200), a);
    // Corrupted bytes: refused, the state handle is unchanged and still works.
    let mut bad = bytes.clone();
    bad[30] ^= 1;
    let before = st;
    assert_eq!(deserialize(&fmu, &bad, &mut st), ERROR);
    assert_eq!(st, before);
    assert_eq!(free_state(&fmu, &mut st), OK);
    assert!(st.is_null());
    assert_eq!(simple(api.terminate, fmu.c), OK);
    assert_eq!(fmu.step(0.4, h), ERROR, "no step after terminate");
    assert_eq!(simple(api.reset, fmu.c), OK);
    assert_eq!(
        simple(api.exit_init, fmu.c),
        ERROR,
        "reset leaves the instance instantiated"
    );
}

#[test]
fn misuse_is_refused() {
    let api = Api::load();
    assert!(
        Fmu::try_new(&api, FmuKind::Dbtd, 0).is_none(),
        "Model Exchange refused"
    );
    assert_eq!(
        simple(api.enter_init, std::ptr::null_mut()),
        ERROR,
        "null instance"
    );
    let c = Fmu::new(&api, FmuKind::Dbtd);
    assert_eq!(c.step(0.0, 1e-3), ERROR, "step before initialization");
    assert_eq!(simple(api.cancel_step, c.c), ERROR);
    let c2 = started(&api, FmuKind::Dbtd);
    assert_eq!(
        c2.set(&["m"], &[1.0]),
        ERROR,
        "fixed parameter after initialization"
    );
    assert_eq!(c2.set(&["w0"], &[f64::NAN]), ERROR);
    // SAFETY: arrays of length 1 on a live instance.
    unsafe {
        assert_eq!((api.set_real)(c2.c, &77_777, 1, &1.0), ERROR);
        let mut v = 0.0;
        assert_eq!((api.get_real)(c2.c, &77_777, 1, &mut v), ERROR);
    }
    assert_eq!(c2.step(0.0, -1.0), ERROR);
    assert_eq!(c2.step(1.0, 1e-3), ERROR, "wrong communication point");
    // A BitRock state is refused by a DBTD instance.
    let b = started(&api, FmuKind::BitRock);
    let mut bs: C = std::ptr::null_mut();
    assert_eq!(get_state(&b, &mut bs), OK);
    assert_eq!(set_state(&c2, bs), ERROR);
    let bytes = serialize(&b, bs);
    let mut into: C = std::ptr::null_mut();
    assert_eq!(deserialize(&c2, &bytes, &mut into), ERROR);
    assert!(into.is_null());
    assert_eq!(free_state(&b, &mut bs), OK);
    // Nothing above broke c2.
    assert_eq!(c2.step(0.0, 1e-3), OK);
    // Each refusal above on a live instance was logged as an error.
    assert!(errors_logged(&[&c, &c2, &b]) >= 10);
}

#[test]
fn two_instances_on_two_threads_are_independent() {
    let api = std::sync::Arc::new(Api::load());
    let run = |rpm: f64| {
        let api = api.clone();
        std::thread::spawn(move || {
            let k = FmuKind::Dbtd;
            let fmu = started(&api, k);
            assert_eq!(
                fmu.set(&["omega0"], &[rpm * std::f64::consts::PI / 30.0]),
                OK
            );
            for i in 0..1000 {
                assert_eq!(fmu.step(i as f64 * 1e-3, 1e-3), OK);
            }
            fmu.get(&["theta"]).1[0]
        })
    };
    let (a, b) = (run(40.0), run(60.0));
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    let a2 = run(40.0).join().unwrap();
    assert_eq!(a, a2, "same inputs, same result, whatever runs alongside");
    assert!(b > a);
}
