//! FMI call-sequence fuzzing of the three FMUs (DBTD, BitRock, DrillString) through the built `libdbtd.so` (loaded as an
//! importer does, see `tests/fmi_host`): random sequences of every fmi2 function, in
//! every phase, with random value references and values (NaN, infinities, huge and tiny
//! numbers among ordinary ones), random communication points and step sizes, FMU states
//! saved, restored, serialized, damaged and read back.
//!
//! Every call must return a defined status other than fmi2Fatal (no panic reaches the
//! boundary: a caught panic is logged under `logStatusFatal`, which fails the case), a
//! getter that returns fmi2OK returns finite values, and after an fmi2OK step every Real
//! output reads back finite. Each case runs under a watchdog (a case running for more than
//! [`CASE_LIMIT_S`] aborts the run: a hang) and the process under a 4 GiB address-space
//! limit (an allocation sized by bad data aborts instead of swapping).
//!
//! `DBTD_FUZZ_CASES` sets the number of random cases (default 1500, well under a minute on two cores).
//! Failing seeds are kept by proptest in `tests/fuzz_fmi.proptest-regressions`; cases
//! that once failed are also spelt out in [`regression_corpus`].
//!
//! Needs `cargo build --release --lib` first.

mod fmi_host;

use dbtd::fmi2::variables::{Causality, FMU_KINDS, FmuKind, ScalarType};
use fmi_host::*;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::ffi::c_char;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Longest a case may run before it counts as a hang, s (a case is at most 40 calls,
/// each bounded by the step and commit limits to well under a second).
const CASE_LIMIT_S: u64 = 60;

/// Where a step starts.
#[derive(Clone, Debug)]
enum At {
    /// Where the last successful step ended (as the host counts it).
    Expected,
    /// That plus an offset, s.
    Off(f64),
    /// Anywhere.
    Any(f64),
}

/// How a serialized state is damaged before it is read back.
#[derive(Clone, Debug)]
enum Damage {
    None,
    Flip(usize, u8),
    Truncate(usize),
    Append(u8),
}

#[derive(Clone, Debug)]
enum Op {
    Logging(bool, Vec<u8>),
    Setup(f64, Option<f64>),
    Enter,
    Exit,
    Terminate,
    Reset,
    GetReal(Vec<u32>),
    GetInteger(Vec<u32>),
    GetBoolean(Vec<u32>),
    GetString(Vec<u32>),
    SetReal(Vec<(u32, f64)>),
    SetInteger(Vec<(u32, i32)>),
    SetBoolean(Vec<(u32, i32)>),
    SetString(Vec<u32>),
    /// A Real variable by name (for the corpus).
    SetNamed(&'static str, f64),
    /// A plausible move of BitRock's kinematics: rotation and depth advanced by the given
    /// fractions of a 1 ms step at 40 r/min, lateral offset set (m).
    Move(f64, f64, f64),
    GetState(u8),
    SetState(u8),
    FreeState(u8),
    Serialize(u8, Damage),
    Directional(Vec<u32>),
    InputDerivatives(Vec<(u32, i32, f64)>),
    OutputDerivatives(Vec<u32>),
    Step(At, f64),
    Cancel,
    Status(u8, i32),
    NullArguments(u8),
}

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop::sample::select(vec![
            0.0, -0.0, 1.0, -1.0, 1e-3, 0.5, 4.1887902047863905, 0.005, 5e4, 1500.0,
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -f64::MAX,
            f64::MIN_POSITIVE, 5e-324, 1e300, -1e300, 1e15, 1.7e9, 1e7, -1e9,
        ]),
        3 => -10.0..10.0f64,
        1 => -1e6..1e6f64,
        1 => any::<f64>(),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => prop::sample::select(vec![1e-3, 0.7e-3, 0.3e-3, 1.3e-3, 2e-4, 1e-4, 5e-3]),
        2 => 1e-6..2e-2f64,
        1 => prop::sample::select(vec![
            0.0, -1e-3, f64::NAN, f64::INFINITY, 1e300, 1e-300, 5e-324, 0.5,
        ]),
    ]
}

fn integer() -> impl Strategy<Value = i32> {
    // Sizes stay where the memory they imply is small, or are refused by validation.
    prop::sample::select(vec![
        0,
        1,
        2,
        3,
        4,
        6,
        12,
        16,
        17,
        50,
        64,
        360,
        720,
        7200,
        14400,
        -1,
        -5,
        1001,
        1_000_001,
        i32::MAX,
        i32::MIN,
    ])
}

fn at() -> impl Strategy<Value = At> {
    prop_oneof![
        6 => Just(At::Expected),
        1 => real().prop_map(At::Off),
        1 => real().prop_map(At::Any),
    ]
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        2 => Just(Damage::None),
        2 => (any::<usize>(), 1..=255u8).prop_map(|(i, x)| Damage::Flip(i, x)),
        1 => any::<usize>().prop_map(Damage::Truncate),
        1 => any::<u8>().prop_map(Damage::Append),
    ]
}

fn sel() -> impl Strategy<Value = u32> {
    any::<u32>()
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => (any::<bool>(), vec(0..12u8, 0..4)).prop_map(|(on, c)| Op::Logging(on, c)),
        2 => (real(), prop::option::of(real())).prop_map(|(a, b)| Op::Setup(a, b)),
        3 => Just(Op::Enter),
        3 => Just(Op::Exit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        2 => vec(sel(), 0..6).prop_map(Op::GetReal),
        1 => vec(sel(), 0..4).prop_map(Op::GetInteger),
        1 => vec(sel(), 0..4).prop_map(Op::GetBoolean),
        1 => vec(sel(), 0..3).prop_map(Op::GetString),
        4 => vec((sel(), real()), 1..4).prop_map(Op::SetReal),
        1 => vec((sel(), integer()), 1..3).prop_map(Op::SetInteger),
        1 => vec((sel(), any::<i32>()), 1..3).prop_map(Op::SetBoolean),
        1 => vec(sel(), 1..3).prop_map(Op::SetString),
        4 => (0.0..3.0f64, 0.0..3.0f64, -2e-3..2e-3f64).prop_map(|(a, b, c)| Op::Move(a, b, c)),
        1 => (0..4u8).prop_map(Op::GetState),
        1 => (0..5u8).prop_map(Op::SetState),
        1 => (0..5u8).prop_map(Op::FreeState),
        1 => ((0..4u8), damage()).prop_map(|(s, d)| Op::Serialize(s, d)),
        1 => vec(sel(), 0..3).prop_map(Op::Directional),
        1 => vec((sel(), -1..3i32, real()), 1..3).prop_map(Op::InputDerivatives),
        1 => vec(sel(), 0..3).prop_map(Op::OutputDerivatives),
        8 => (at(), step_size()).prop_map(|(a, h)| Op::Step(a, h)),
        1 => Just(Op::Cancel),
        1 => ((0..5u8), -1..5i32).prop_map(|(w, k)| Op::Status(w, k)),
        1 => (0..8u8).prop_map(Op::NullArguments),
    ]
}

/// Time the current case started (ms since the epoch; 0 between cases) and its text.
static CASE_START: AtomicU64 = AtomicU64::new(0);
static CASE_TEXT: Mutex<String> = Mutex::new(String::new());
static WATCHDOG: std::sync::Once = std::sync::Once::new();

fn now_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

/// Starts the hang watchdog and the memory limit (once per process).
fn guard_process() {
    WATCHDOG.call_once(|| {
        let limit = libc::rlimit {
            rlim_cur: 4 << 30,
            rlim_max: libc::RLIM_INFINITY,
        };
        // SAFETY: setrlimit with a valid struct; lowers this process's soft limit only.
        unsafe { libc::setrlimit(libc::RLIMIT_AS, &limit) };
        std::thread::spawn(|| {
            loop {
                std::thread::sleep(Duration::from_millis(500));
                let start = CASE_START.load(Ordering::SeqCst);
                if start != 0 && now_ms().saturating_sub(start) > CASE_LIMIT_S * 1000 {
                    let text = CASE_TEXT.lock().map(|t| t.clone()).unwrap_or_default();
                    // Straight to the stream: the test harness's capture of eprintln!
                    // would be lost with the abort.
                    let _ = std::io::Write::write_all(
                        &mut std::io::stderr(),
                        format!(
                            "fuzz case still running after {CASE_LIMIT_S} s (a hang):\n{text}\n"
                        )
                        .as_bytes(),
                    );
                    std::process::abort();
                }
            }
        });
    });
}

/// The value reference that `s` selects: mostly one of the FMU's variables (of `ty` if
/// given), now and then any number.
fn pick(kind: FmuKind, s: u32, ty: Option<ScalarType>) -> u32 {
    if s % 11 == 10 {
        return s;
    }
    let vars: Vec<_> = kind
        .variables()
        .iter()
        .filter(|v| ty.is_none_or(|t| v.ty == t) || s % 7 == 6)
        .collect();
    if vars.is_empty() {
        return s;
    }
    vars[(s / 11) as usize % vars.len()].vr
}

struct Host<'a> {
    f: Fmu<'a>,
    states: [C; 5],
    next: f64,
    inputs: [f64; 8],
}

impl Host<'_> {
    fn check(&self, call: &str, status: i32) -> Result<(), TestCaseError> {
        prop_assert!(
            (OK..=ERROR).contains(&status),
            "{call} returned status {status}: {:?}",
            self.f.messages().last()
        );
        let fatal = self
            .f
            .messages()
            .into_iter()
            .find(|m| m.category == "logStatusFatal" || m.text.contains("internal error"));
        prop_assert!(fatal.is_none(), "{call}: {fatal:?}");
        Ok(())
    }

    fn outputs_finite(&self, call: &str) -> Result<(), TestCaseError> {
        let names = self.f.real_outputs();
        let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let (s, v) = self.f.get(&names);
        prop_assert_eq!(
            s,
            OK,
            "outputs after an OK {}: {:?}",
            call,
            self.f.messages().last()
        );
        prop_assert!(v.iter().all(|x| x.is_finite()), "{call}: {v:?}");
        Ok(())
    }

    fn run(&mut self, op: &Op) -> Result<(), TestCaseError> {
        let api = self.f.api;
        let c = self.f.c;
        let kind = self.f.kind;
        let vrs = |s: &[u32], ty| {
            s.iter()
                .map(|&s| pick(kind, s, Some(ty)))
                .collect::<Vec<_>>()
        };
        // SAFETY (for every call below): a live instance, arrays of the lengths passed,
        // state handles made by this library or null, strings NUL-terminated.
        let status = unsafe {
            match op {
                Op::Logging(on, cats) => {
                    let names: Vec<*const c_char> = cats
                        .iter()
                        .map(|&i| match i {
                            0 => c"logEvents".as_ptr(),
                            1 => c"logStatusError".as_ptr(),
                            2 => c"logStick".as_ptr(),
                            3 => c"logContact".as_ptr(),
                            4 => c"logAll".as_ptr(),
                            5 => c"logStatusDiscard".as_ptr(),
                            6 => c"logStatusWarning".as_ptr(),
                            7 => c"logStatusPending".as_ptr(),
                            8 => c"logStatusFatal".as_ptr(),
                            9 => std::ptr::null(),
                            _ => c"noSuchCategory".as_ptr(),
                        })
                        .collect();
                    let s = (api.set_debug_logging)(c, *on as i32, names.len(), names.as_ptr());
                    // Keep every category on, so that every message is seen.
                    (api.set_debug_logging)(c, 1, 0, std::ptr::null());
                    s
                }
                Op::Setup(start, stop) => {
                    let s = (api.setup_experiment)(
                        c,
                        0,
                        0.0,
                        *start,
                        stop.is_some() as i32,
                        stop.unwrap_or(0.0),
                    );
                    if s == OK {
                        self.next = *start;
                    }
                    s
                }
                Op::Enter => (api.enter_init)(c),
                Op::Exit => (api.exit_init)(c),
                Op::Terminate => (api.terminate)(c),
                Op::Reset => {
                    let s = (api.reset)(c);
                    if s == OK {
                        self.next = 0.0;
                    }
                    s
                }
                Op::GetReal(s) => {
                    let v = vrs(s, ScalarType::Real);
                    let mut out = vec![0.0; v.len()];
                    let st = (api.get_real)(c, v.as_ptr(), v.len(), out.as_mut_ptr());
                    if st == OK {
                        prop_assert!(out.iter().all(|x| x.is_finite()), "GetReal {v:?}: {out:?}");
                    }
                    st
                }
                Op::GetInteger(s) => {
                    let v = vrs(s, ScalarType::Integer);
                    let mut out = vec![0; v.len()];
                    (api.get_integer)(c, v.as_ptr(), v.len(), out.as_mut_ptr())
                }
                Op::GetBoolean(s) => {
                    let v = vrs(s, ScalarType::Boolean);
                    let mut out = vec![0; v.len()];
                    (api.get_boolean)(c, v.as_ptr(), v.len(), out.as_mut_ptr())
                }
                Op::GetString(s) => {
                    let v: Vec<u32> = s.iter().map(|&s| pick(kind, s, None)).collect();
                    let mut out = vec![std::ptr::null(); v.len()];
                    (api.get_string)(c, v.as_ptr(), v.len(), out.as_mut_ptr())
                }
                Op::SetReal(pairs) => {
                    let v: Vec<u32> = pairs
                        .iter()
                        .map(|p| pick(kind, p.0, Some(ScalarType::Real)))
                        .collect();
                    let x: Vec<f64> = pairs.iter().map(|p| p.1).collect();
                    (api.set_real)(c, v.as_ptr(), v.len(), x.as_ptr())
                }
                Op::SetInteger(pairs) => {
                    let v: Vec<u32> = pairs
                        .iter()
                        .map(|p| pick(kind, p.0, Some(ScalarType::Integer)))
                        .collect();
                    let x: Vec<i32> = pairs.iter().map(|p| p.1).collect();
                    (api.set_integer)(c, v.as_ptr(), v.len(), x.as_ptr())
                }
                Op::SetBoolean(pairs) => {
                    let v: Vec<u32> = pairs
                        .iter()
                        .map(|p| pick(kind, p.0, Some(ScalarType::Boolean)))
                        .collect();
                    let x: Vec<i32> = pairs.iter().map(|p| p.1).collect();
                    (api.set_boolean)(c, v.as_ptr(), v.len(), x.as_ptr())
                }
                Op::SetString(s) => {
                    let v: Vec<u32> = s.iter().map(|&s| pick(kind, s, None)).collect();
                    let x = vec![c"text".as_ptr(); v.len()];
                    (api.set_string)(c, v.as_ptr(), v.len(), x.as_ptr())
                }
                Op::SetNamed(name, value) => {
                    let v = vr(kind, name);
                    (api.set_real)(c, &v, 1, value)
                }
                Op::Move(turn, sink, offset) => {
                    if kind != FmuKind::BitRock {
                        return Ok(());
                    }
                    let k = &mut self.inputs;
                    k[3] += turn * 4.1887902047863905e-3;
                    k[2] += sink * 5e-6;
                    k[0] = *offset;
                    k[1] = -0.5 * offset;
                    let names = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega"];
                    let v: Vec<u32> = names.iter().map(|n| vr(kind, n)).collect();
                    (api.set_real)(c, v.as_ptr(), v.len(), k.as_ptr())
                }
                Op::GetState(slot) => (api.get_state)(c, &mut self.states[*slot as usize]),
                Op::SetState(slot) => (api.set_state)(c, self.states[*slot as usize]),
                Op::FreeState(slot) => (api.free_state)(c, &mut self.states[*slot as usize]),
                Op::Serialize(slot, damage) => {
                    let st = self.states[*slot as usize];
                    let mut size = 0usize;
                    let s = (api.state_size)(c, st, &mut size);
                    self.check("fmi2SerializedFMUstateSize", s)?;
                    if s != OK {
                        return Ok(());
                    }
                    prop_assert!(size < 1 << 30, "state size {size}");
                    let mut bytes = vec![0u8; size];
                    let s = (api.serialize)(c, st, bytes.as_mut_ptr(), size);
                    self.check("fmi2SerializeFMUstate", s)?;
                    match *damage {
                        Damage::None => {}
                        Damage::Flip(i, x) if !bytes.is_empty() => {
                            let n = bytes.len();
                            bytes[i % n] ^= x;
                        }
                        Damage::Flip(..) => {}
                        Damage::Truncate(n) => bytes.truncate(n % (size + 1)),
                        Damage::Append(b) => bytes.push(b),
                    }
                    let into = &mut self.states[4];
                    (api.deserialize)(c, bytes.as_ptr(), bytes.len(), into)
                }
                Op::Directional(s) => {
                    let v = vrs(s, ScalarType::Real);
                    let seed = vec![1.0; v.len()];
                    let mut out = vec![0.0; v.len()];
                    (api.directional)(
                        c,
                        v.as_ptr(),
                        v.len(),
                        v.as_ptr(),
                        v.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    )
                }
                Op::InputDerivatives(triples) => {
                    let v: Vec<u32> = triples
                        .iter()
                        .map(|p| pick(kind, p.0, Some(ScalarType::Real)))
                        .collect();
                    let o: Vec<i32> = triples.iter().map(|p| p.1).collect();
                    let x: Vec<f64> = triples.iter().map(|p| p.2).collect();
                    (api.set_input_derivatives)(c, v.as_ptr(), v.len(), o.as_ptr(), x.as_ptr())
                }
                Op::OutputDerivatives(s) => {
                    let v = vrs(s, ScalarType::Real);
                    let o = vec![1; v.len()];
                    let mut out = vec![0.0; v.len()];
                    (api.get_output_derivatives)(
                        c,
                        v.as_ptr(),
                        v.len(),
                        o.as_ptr(),
                        out.as_mut_ptr(),
                    )
                }
                Op::Step(at, h) => {
                    let t = match at {
                        At::Expected => self.next,
                        At::Off(d) => self.next + d,
                        At::Any(t) => *t,
                    };
                    let s = (api.do_step)(c, t, *h, 1);
                    if s == OK {
                        self.next = t + h;
                        self.check("fmi2DoStep", s)?;
                        self.outputs_finite("fmi2DoStep")?;
                    }
                    s
                }
                Op::Cancel => (api.cancel_step)(c),
                Op::Status(which, k) => match which {
                    0 => {
                        let mut v = 0;
                        (api.get_status)(c, *k, &mut v)
                    }
                    1 => {
                        let mut v = 0.0;
                        let s = (api.get_real_status)(c, *k, &mut v);
                        if s == OK {
                            prop_assert!(v.is_finite(), "GetRealStatus {k}: {v}");
                        }
                        s
                    }
                    2 => {
                        let mut v = 0;
                        (api.get_integer_status)(c, *k, &mut v)
                    }
                    3 => {
                        let mut v = 0;
                        (api.get_boolean_status)(c, *k, &mut v)
                    }
                    _ => {
                        let mut v = std::ptr::null();
                        (api.get_string_status)(c, *k, &mut v)
                    }
                },
                Op::NullArguments(which) => match which {
                    0 => (api.get_real)(c, std::ptr::null(), 3, std::ptr::null_mut()),
                    1 => (api.set_real)(c, std::ptr::null(), 2, std::ptr::null()),
                    2 => (api.get_state)(c, std::ptr::null_mut()),
                    3 => (api.state_size)(c, std::ptr::null_mut(), std::ptr::null_mut()),
                    4 => (api.deserialize)(c, std::ptr::null(), 10, std::ptr::null_mut()),
                    5 => (api.get_status)(c, 0, std::ptr::null_mut()),
                    6 => (api.set_debug_logging)(c, 1, 2, std::ptr::null()),
                    _ => (api.do_step)(std::ptr::null_mut(), 0.0, 1e-3, 1),
                },
            }
        };
        self.check(&format!("{op:?}"), status)
    }
}

fn run_case(api: &Api, kind: FmuKind, ops: &[Op]) -> Result<(), TestCaseError> {
    if let Ok(mut t) = CASE_TEXT.lock() {
        *t = format!("{kind:?}: {ops:#?}");
    }
    CASE_START.store(now_ms(), Ordering::SeqCst);
    let inputs = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.005, 4.1887902047863905];
    let mut host = Host {
        f: Fmu::new(api, kind),
        states: [std::ptr::null_mut(); 5],
        next: 0.0,
        inputs,
    };
    let mut result = Ok(());
    for op in ops {
        result = host.run(op);
        if result.is_err() {
            break;
        }
    }
    for s in &mut host.states {
        if !s.is_null() {
            // SAFETY: a state of this instance, freed once.
            unsafe { (api.free_state)(host.f.c, s) };
        }
    }
    drop(host);
    CASE_START.store(0, Ordering::SeqCst);
    result
}

/// The library, loaded once for the process.
fn api() -> &'static Api {
    static API: std::sync::OnceLock<Api> = std::sync::OnceLock::new();
    API.get_or_init(Api::load)
}

fn cases() -> u32 {
    std::env::var("DBTD_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1500)
}

/// A prefix that brings the instance to stepping, so that random calls reach every phase.
fn initialized_prefix() -> Vec<Op> {
    vec![Op::Setup(0.0, None), Op::Enter, Op::Exit]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel(
            "proptest-regressions",
        ))),
        max_shrink_iters: 2000,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_call_sequences(which in 0..FMU_KINDS.len(), start in any::<bool>(), ops in vec(op(), 1..40)) {
        guard_process();
        let api = api();
        let mut all = if start { initialized_prefix() } else { Vec::new() };
        all.extend(ops);
        run_case(api, FMU_KINDS[which], &all)?;
    }
}

/// Cases that once failed (found by this fuzzer or the issue), kept as regressions.
#[test]
fn regression_corpus() {
    guard_process();
    let api = api();
    let init = initialized_prefix();
    let with = |ops: Vec<Op>| {
        let mut v = init.clone();
        v.extend(ops);
        v
    };
    let (dbtd, bitrock, string) = (FmuKind::Dbtd, FmuKind::BitRock, FmuKind::DrillString);
    let corpus: Vec<(FmuKind, Vec<Op>)> = vec![
        // A rotation jump of 1e7 rad then a 1 ms step: ran for longer than 10 s.
        (
            bitrock,
            with(vec![
                Op::SetNamed("theta", 1e7),
                Op::Step(At::Expected, 1e-3),
            ]),
        ),
        (
            bitrock,
            with(vec![
                Op::SetNamed("theta", -1e9),
                Op::Step(At::Expected, 1e-3),
            ]),
        ),
        // Start time 1e300: t + dt == t, the step never returned.
        (
            dbtd,
            vec![
                Op::Setup(1e300, None),
                Op::Enter,
                Op::Exit,
                Op::Step(At::Expected, 1e-3),
            ],
        ),
        (
            bitrock,
            vec![
                Op::Setup(1e300, None),
                Op::Enter,
                Op::Exit,
                Op::Step(At::Expected, 1e-3),
            ],
        ),
        // A centred bit at exactly 40 r/min: Fx = inf after an OK step.
        (
            bitrock,
            with(
                (0..100)
                    .flat_map(|_| [Op::Move(1.0, 1.0, 0.0), Op::Step(At::Expected, 1e-3)])
                    .collect(),
            ),
        ),
        // Huge step sizes and a tiny dt.
        (dbtd, with(vec![Op::Step(At::Expected, 1e300)])),
        (dbtd, with(vec![Op::Step(At::Expected, 1e-300)])),
        (string, with(vec![Op::Step(At::Expected, 1e300)])),
        (string, with(vec![Op::Step(At::Expected, 1e-300)])),
        // A bit load of 1e300 N m: the step goes non-finite and must be discarded.
        (
            string,
            with(vec![
                Op::SetNamed("TOB", 1e300),
                Op::Step(At::Expected, 1e-3),
                Op::Step(At::Expected, 1e-3),
            ]),
        ),
        // Static ranges upside down and huge.
        (
            string,
            with(vec![
                Op::SetNamed("T_static_min", 1e300),
                Op::SetNamed("T_static_max", -1e300),
                Op::Step(At::Expected, 1e-3),
            ]),
        ),
    ];
    for (kind, ops) in corpus {
        if let Err(e) = run_case(api, kind, &ops) {
            panic!("{e}\n{ops:?}");
        }
    }
}

/// The variables exist for every scalar type used above (a guard on the generator).
#[test]
fn the_generator_reaches_every_type() {
    for kind in FMU_KINDS {
        let inputs = kind
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .count();
        assert!(inputs > 0);
        for ty in [ScalarType::Real, ScalarType::Integer, ScalarType::Boolean] {
            assert!(
                kind.variables().iter().any(|v| v.ty == ty),
                "{kind:?} {ty:?}"
            );
        }
    }
}
