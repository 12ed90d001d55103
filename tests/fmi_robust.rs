//! Robustness of the FMUs and the stepping (issue 8, items 4, 6, 7, 8, 11): inputs that
//! must be refused rather than hang, time at large start times, a centred bit, and
//! communication steps that are not multiples of the internal step.
//!
//! Loads the built `libdbtd.so` (see `tests/fmi_host`): `cargo build --release --lib` first.

mod fmi_host;

use dbtd::fmi2::variables::FmuKind;
use dbtd::model::{MAX_COMMIT_ROTATION, Model, ModelError, Params};
use dbtd::run::{RunConfig, simulate};
use fmi_host::*;

const KIN: [&str; 8] = ["x", "y", "z", "theta", "vx", "vy", "vz", "omega"];
/// 40 r/min exactly, rad/s.
const OMEGA_40: f64 = 4.1887902047863905;

fn bitrock(api: &Api) -> Fmu<'_> {
    let f = Fmu::new(api, FmuKind::BitRock);
    assert_eq!(f.start(0.0, |_| {}), OK);
    f
}

fn has(f: &Fmu, status: i32, needle: &str) -> bool {
    f.messages()
        .iter()
        .any(|m| m.status == status && m.text.contains(needle))
}

fn all_outputs_ok(f: &Fmu) -> Vec<f64> {
    let names = f.real_outputs();
    let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let (s, v) = f.get(&names);
    assert_eq!(s, OK, "outputs: {:?}", f.messages().last());
    assert!(v.iter().all(|x| x.is_finite()), "{v:?}");
    v
}

// ---- item 4: finite inputs that never return -------------------------------------------

#[test]
fn a_rotation_jump_too_large_to_commit_is_refused_and_changes_nothing() {
    let api = Api::load();
    for jump in [1e7, -1e9, 1e12, -1e300, 1.01 * MAX_COMMIT_ROTATION] {
        let f = bitrock(&api);
        let (_, before) = f.get(&["TOB", "Fz"]);
        assert_eq!(f.set(&["theta"], &[jump]), OK);
        assert_eq!(f.step(0.0, 1e-3), ERROR, "jump {jump}");
        // Beyond the grid's range (1e12 rad) the angle itself is refused.
        let why = if jump.abs() < 1e11 {
            "too large to commit"
        } else {
            "the history can index"
        };
        assert!(has(&f, ERROR, why), "{:?}", f.messages());
        // Nothing was recorded: a sane motion from the same point is accepted.
        assert_eq!(f.set(&["theta"], &[0.004]), OK);
        assert_eq!(f.step(0.0, 1e-3), OK, "{:?}", f.messages().last());
        let (s, after) = f.get(&["TOB", "Fz"]);
        assert_eq!(s, OK);
        assert!(after.iter().chain(&before).all(|v| v.is_finite()));
    }
    // A rotation just within the limit is committed.
    let f = bitrock(&api);
    assert_eq!(f.set(&["theta"], &[0.99 * MAX_COMMIT_ROTATION]), OK);
    assert_eq!(f.step(0.0, 1e-3), OK, "{:?}", f.messages().last());
}

#[test]
fn unstable_parameters_and_tiny_steps_finish_or_are_refused() {
    let cfg = RunConfig::new;
    for (name, value) in [("k_t", 1e300), ("j", 1e-9), ("c_t", 1e12), ("k_a", 1e300)] {
        let mut p = Params::default();
        p.set(name, value).unwrap();
        match simulate(p, cfg(0.01), None, |_| {}) {
            Ok(run) => panic!("{name} = {value} ran as valid: {:?}", run.summary.mean_rpm),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    // A dt below the smallest is refused by name (before the lower bound, dt = 1e-300 was
    // caught only by the step count; dt = 1e-12 passed and a 2 ms step ran for an hour).
    let p = Params {
        dt: 1e-300,
        ..Params::default()
    };
    let err = simulate(p, cfg(1e-6), None, |_| {})
        .map(|_| ())
        .unwrap_err();
    assert!(err.to_string().contains("parameter dt"), "{err}");
    assert!(Model::new(p).is_err());
    // At the smallest dt a run too long for the step counter is refused before it starts,
    // and the core's own advance is bounded per call.
    let p = Params {
        dt: dbtd::model::MIN_DT,
        ..Params::default()
    };
    let err = simulate(p, cfg(1e5), None, |_| {}).map(|_| ()).unwrap_err();
    assert!(err.to_string().contains("internal steps"), "{err}");
    let mut m = Model::new(p).unwrap();
    let e = m.advance(10.0).unwrap_err();
    assert!(matches!(e, ModelError::TooManySteps { .. }), "{e}");
}

#[test]
fn a_start_time_where_dt_is_not_representable_is_refused_at_initialization() {
    let api = Api::load();
    for start in [1e300, 1e15, -1e15] {
        let f = Fmu::new(&api, FmuKind::Dbtd);
        assert_eq!(f.start(start, |_| {}), ERROR, "start {start}");
        assert!(has(&f, ERROR, "too large for dt"), "{:?}", f.messages());
        // Still in initialization mode: a step is refused at once.
        assert_eq!(f.step(start, 1e-3), ERROR);
    }
    for start in [1e300, 1e15] {
        let f = Fmu::new(&api, FmuKind::BitRock);
        assert_eq!(f.start(start, |_| {}), OK);
        assert_eq!(f.step(start, 1e-3), ERROR);
        assert!(has(&f, ERROR, "cannot be resolved"), "{:?}", f.messages());
    }
}

// ---- item 6: time -------------------------------------------------------------------------

fn dbtd_run(api: &Api, start: f64, h: f64, n: usize, computed_clock: bool) -> Vec<Vec<f64>> {
    let f = Fmu::new(api, FmuKind::Dbtd);
    assert_eq!(f.start(start, |_| {}), OK, "{:?}", f.messages());
    let mut rows = Vec::new();
    let mut t = start;
    for k in 0..n {
        let at = if computed_clock {
            start + k as f64 * h
        } else {
            t
        };
        assert_eq!(
            f.step(at, h),
            OK,
            "step {k} at {at}: {:?}",
            f.messages().last()
        );
        t += h;
        let (s, v) = f.get(&KIN);
        assert_eq!(s, OK);
        rows.push(v);
    }
    rows
}

#[test]
fn the_communication_point_tolerance_is_relative_to_the_step() {
    let api = Api::load();
    for start in [0.0, 1.7e9] {
        let f = Fmu::new(&api, FmuKind::Dbtd);
        assert_eq!(f.start(start, |_| {}), OK);
        assert_eq!(f.step(start, 1e-3), OK);
        let next = start + 1e-3;
        for off in [1.0, -1.0, 1e-4, 2e-5] {
            assert_eq!(
                f.step(next + off, 1e-3),
                ERROR,
                "start {start} offset {off}"
            );
        }
        assert!(has(&f, ERROR, "not where the last step ended"));
        assert_eq!(f.step(next, 1e-3), OK);
    }
    let f = Fmu::new(&api, FmuKind::Dbtd);
    assert_eq!(f.start(0.0, |_| {}), OK);
    assert_eq!(f.step(0.0, 1e-3), OK);
    // A hundred-millionth of the step is the importer's rounding: accepted.
    assert_eq!(f.step(1e-3 + 1e-11, 1e-3), OK);
    assert_eq!(f.step(2e-3 + 1e-7, 1e-3), ERROR);
}

#[test]
fn time_keeps_its_resolution_at_a_unix_epoch_start_time() {
    let api = Api::load();
    let base = dbtd_run(&api, 0.0, 1e-3, 2000, false);
    for computed in [false, true] {
        let late = dbtd_run(&api, 1.7e9, 1e-3, 2000, computed);
        // The model counts its own time from the start: the same motion bitwise.
        assert_eq!(base, late, "computed clock {computed}");
    }
    let f = Fmu::new(&api, FmuKind::Dbtd);
    assert_eq!(f.start(1.7e9, |_| {}), OK);
    assert_eq!(f.step(1.7e9, 1e-3), OK);
    let (_, t) = f.get(&["theta"]);
    assert!((t[0] - base[0][3]).abs() == 0.0);
}

// ---- item 7: a centred bit ------------------------------------------------------------

fn centred_kin(t: f64, omega: f64) -> [f64; 8] {
    [0.0, 0.0, 0.005 * t, omega * t, 0.0, 0.0, 0.005, omega]
}

#[test]
fn bitrock_fmu_gives_finite_loads_for_a_centred_bit() {
    let api = Api::load();
    let h = 1e-3;
    for omega in [OMEGA_40, 4.18879, 2.0 * OMEGA_40] {
        let f = Fmu::new(&api, FmuKind::BitRock);
        assert_eq!(
            f.start(0.0, |f| assert_eq!(
                f.set(&KIN, &centred_kin(0.0, omega)),
                OK
            )),
            OK
        );
        for n in 0..400 {
            let t = n as f64 * h;
            assert_eq!(f.set(&KIN, &centred_kin(t + h, omega)), OK);
            assert_eq!(
                f.step(t, h),
                OK,
                "omega {omega} t {t}: {:?}",
                f.messages().last()
            );
            all_outputs_ok(&f);
        }
    }
    // Exactly symmetric: every blade on a node of the angle grid, the bit centred.
    let f = bitrock(&api);
    let delta = std::f64::consts::TAU / Params::default().angular_nodes as f64;
    for n in 1..2000 {
        let theta = n as f64 * delta;
        let kin = [0.0, 0.0, 1e-6 * n as f64, theta, 0.0, 0.0, 0.005, OMEGA_40];
        assert_eq!(f.set(&KIN, &kin), OK);
        assert_eq!(f.step((n - 1) as f64 * h, h), OK);
        all_outputs_ok(&f);
    }
}

#[test]
fn dbtd_fmu_stays_finite_for_a_centred_bit_at_exactly_40_rpm() {
    let api = Api::load();
    let f = Fmu::new(&api, FmuKind::Dbtd);
    let init = |f: &Fmu| {
        assert_eq!(f.set(&["x0", "y0", "omega0"], &[0.0, 0.0, OMEGA_40]), OK);
    };
    assert_eq!(f.start(0.0, init), OK);
    for n in 0..1000 {
        assert_eq!(
            f.step(n as f64 * 1e-3, 1e-3),
            OK,
            "{:?}",
            f.messages().last()
        );
        all_outputs_ok(&f);
    }
}

#[test]
fn the_c_bitrock_handle_gives_finite_loads_for_a_centred_bit() {
    use dbtd::capi::bitrock::*;
    use dbtd::capi::dbtd_status;
    use dbtd::capi::params::{dbtd_params, dbtd_params_default};
    // SAFETY: dbtd_params is plain repr(C) numbers; the size is set before use, and every
    // pointer passed points to a live local.
    unsafe {
        let mut p: dbtd_params = std::mem::zeroed();
        p.struct_size = std::mem::size_of::<dbtd_params>();
        assert_eq!(dbtd_params_default(&mut p), dbtd_status::Ok);
        let mut b = std::ptr::null_mut();
        assert_eq!(dbtd_bitrock_create(&p, 0.0, 0.0, &mut b), dbtd_status::Ok);
        let kin = |t: f64| {
            let k = centred_kin(t, OMEGA_40);
            dbtd_kinematics {
                struct_size: std::mem::size_of::<dbtd_kinematics>(),
                x: k[0],
                y: k[1],
                z: k[2],
                theta: k[3],
                vx: k[4],
                vy: k[5],
                vz: k[6],
                omega: k[7],
            }
        };
        for n in 0..400 {
            let (k0, k1) = (kin(n as f64 * 1e-3), kin((n + 1) as f64 * 1e-3));
            assert_eq!(dbtd_bitrock_commit(b, &k0, &k1), dbtd_status::Ok);
            let mut l = dbtd_loads {
                struct_size: std::mem::size_of::<dbtd_loads>(),
                ..Default::default()
            };
            assert_eq!(
                dbtd_bitrock_evaluate(b, &k1, 5e4, 1500.0, &mut l),
                dbtd_status::Ok
            );
            for v in [l.fx, l.fy, l.fz, l.tb] {
                assert!(v.is_finite(), "step {n}: {l:?}");
            }
        }
        dbtd_bitrock_free(b);
    }
}

#[test]
fn a_step_that_makes_an_output_non_finite_is_discarded_by_the_step() {
    let api = Api::load();
    let f = bitrock(&api);
    let h = 1e-3;
    for n in 0..100 {
        let t = n as f64 * h;
        assert_eq!(f.set(&KIN, &centred_kin(t + h, OMEGA_40)), OK);
        assert_eq!(f.step(t, h), OK);
    }
    // A finite but absurd axial speed with the bit pressed 1 cm into the rock: the
    // penalty's damping overflows.
    let mut k = centred_kin(0.1 + h, OMEGA_40);
    k[2] += 0.01;
    k[6] = 1e305;
    assert_eq!(f.set(&KIN, &k), OK);
    assert_eq!(f.step(0.1, h), DISCARD, "{:?}", f.messages().last());
    assert!(has(&f, DISCARD, "not finite"));
}

// ---- item 8: communication steps that are not multiples of dt ----------------------------

struct Series {
    stuck: Vec<bool>,
    tob: Vec<f64>,
    top: Vec<f64>,
    rpm: Vec<f64>,
    vz: Vec<f64>,
}

fn series(api: &Api, h: f64, duration: f64, computed_clock: bool) -> Series {
    let f = Fmu::new(api, FmuKind::Dbtd);
    // The unperturbed start: with the default kick this run reaches, at 23.1 s, a release
    // that alternates sticks of 4 internal steps with slips of 1, which a 0.3 ms
    // communication step shows as flips at consecutive points with no artefact at all.
    assert_eq!(
        f.start(0.0, |f| assert_eq!(f.set(&["omega_kick"], &[0.0]), OK)),
        OK
    );
    let n = (duration / h).round() as usize;
    let mut s = Series {
        stuck: Vec::new(),
        tob: Vec::new(),
        top: Vec::new(),
        rpm: Vec::new(),
        vz: Vec::new(),
    };
    let mut t = 0.0;
    for k in 0..n {
        let at = if computed_clock { k as f64 * h } else { t };
        assert_eq!(
            f.step(at, h),
            OK,
            "h {h} step {k}: {:?}",
            f.messages().last()
        );
        t += h;
        let (st, v) = f.get(&["TOB", "top_torque", "rpm", "vz"]);
        assert_eq!(st, OK);
        let (_, b) = f.get_bool(&["stuck"]);
        s.stuck.push(b[0]);
        s.tob.push(v[0]);
        s.top.push(v[1]);
        s.rpm.push(v[2]);
        s.vz.push(v[3]);
    }
    s
}

fn mean_after(v: &[f64], from: usize) -> f64 {
    v[from..].iter().sum::<f64>() / (v.len() - from) as f64
}

#[test]
fn partial_communication_steps_neither_create_nor_release_sticking() {
    let api = Api::load();
    let duration = 30.0;
    let reference = series(&api, 1e-3, duration, false);
    let ref_rpm = mean_after(&reference.rpm, reference.rpm.len() / 4);
    let ref_vz = mean_after(&reference.vz, reference.vz.len() / 4);
    assert!(
        reference.stuck.iter().any(|&s| s),
        "the reference run sticks"
    );
    // The internal trajectory, one point per internal step: point i is the state after
    // i + 1 whole steps.
    let dt = dbtd::model::Params::default().dt;
    let fine = series(&api, dt, duration, false).stuck;
    for h in [0.3e-3, 0.7e-3, 1.3e-3] {
        for computed in [false, true] {
            let s = series(&api, h, duration, computed);
            let what = format!("h = {h} s, computed clock {computed}");
            // A point between two whole steps is a partial step from the earlier one, never
            // committed: it may be stuck only as one of the two whole steps around it is,
            // and at a whole step it is that step's state. (A slip of a single internal step
            // amid sticks, which this run has at 13.36 s, shows as flips at consecutive
            // points of a 0.3 ms grid and is no artefact.)
            for k in 0..s.stuck.len() {
                let steps = (k + 1) as f64 * h / dt;
                let whole = steps.round();
                let ok = if (steps - whole).abs() < 1e-6 {
                    s.stuck[k] == fine[whole as usize - 1]
                } else {
                    let before = steps.floor() as usize;
                    let after = fine.get(before).copied().unwrap_or(fine[before - 1]);
                    s.stuck[k] == fine[before - 1] || s.stuck[k] == after
                };
                assert!(
                    ok,
                    "{what}: stuck = {} at {:.4} s, where the internal steps around it are not",
                    s.stuck[k],
                    (k + 1) as f64 * h
                );
            }
            for k in 0..s.stuck.len() {
                if s.stuck[k] {
                    // Held: the rock returns the drive exactly; released at zero speed:
                    // the rock's limit, below the drive.
                    assert!(
                        s.tob[k] <= s.top[k] + 1e-9 * s.top[k].abs(),
                        "{what}: TOB {} above the drive {} while stuck at step {k}",
                        s.tob[k],
                        s.top[k]
                    );
                }
            }
            let rpm = mean_after(&s.rpm, s.rpm.len() / 4);
            let vz = mean_after(&s.vz, s.vz.len() / 4);
            assert!(
                (rpm / ref_rpm - 1.0).abs() < 0.03,
                "{what}: {rpm} vs {ref_rpm}"
            );
            assert!((vz / ref_vz - 1.0).abs() < 0.03, "{what}: {vz} vs {ref_vz}");
        }
    }
}

// ---- item 11: logStick ------------------------------------------------------------------

#[test]
fn log_stick_reports_the_axial_motion_too() {
    let api = Api::load();
    // BitRock.fmu: hold the axial motion (vz = 0, F_drive within the static range), then
    // release it.
    let f = bitrock(&api);
    let (_, r) = f.get(&["F_static_min", "F_static_max"]);
    let k0 = centred_kin(0.0, OMEGA_40);
    let mut k = k0;
    k[6] = 0.0;
    assert_eq!(f.set(&KIN, &k), OK);
    assert_eq!(f.set(&["F_drive"], &[0.5 * (r[0] + r[1])]), OK);
    assert_eq!(f.step(0.0, 1e-3), OK);
    assert_eq!(f.get_bool(&["held_axial"]).1, vec![true]);
    k[6] = 0.005;
    assert_eq!(f.set(&KIN, &k), OK);
    assert_eq!(f.step(1e-3, 1e-3), OK);
    let stick: Vec<String> = f
        .messages()
        .into_iter()
        .filter(|m| m.category == "logStick")
        .map(|m| m.text)
        .collect();
    assert!(
        stick.iter().any(|m| m.contains("axial motion held")),
        "{stick:?}"
    );
    assert!(
        stick.iter().any(|m| m.contains("axial motion released")),
        "{stick:?}"
    );

    // DBTD.fmu: the baseline's stick-slip stops the axial motion with the rotation.
    let f = Fmu::new(&api, FmuKind::Dbtd);
    assert_eq!(f.start(0.0, |_| {}), OK);
    let mut axial_stuck = false;
    for n in 0..10000 {
        assert_eq!(f.step(n as f64 * 1e-3, 1e-3), OK);
        axial_stuck |= f.get_bool(&["stuck_axial"]).1[0];
    }
    let axial: Vec<String> = f
        .messages()
        .into_iter()
        .filter(|m| m.category == "logStick" && m.text.contains("axial motion"))
        .map(|m| m.text)
        .collect();
    assert!(
        axial_stuck,
        "the baseline holds the axial motion at some point"
    );
    assert!(
        axial.iter().any(|m| m.contains("axial motion stuck")),
        "{axial:?}"
    );
}

/// Found from outside (session 14): the FMUs' refusals spelled a value of 1e300 out in
/// 301 digits (setting an output, a drill-string parameter beyond its range).
#[test]
fn refusals_give_extreme_values_in_exponent_form() {
    let api = Api::load();
    let longest_digit_run = |s: &str| {
        s.split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0)
    };
    let f = Fmu::new(&api, FmuKind::Dbtd);
    assert_eq!(f.start(0.0, |_| {}), OK);
    assert_ne!(f.set(&["WOB"], &[1e300]), OK);
    assert!(has(&f, ERROR, "WOB (value reference"), "{:?}", f.messages());
    assert!(has(&f, ERROR, "= 1e300 is an output"), "{:?}", f.messages());
    let s = Fmu::new(&api, FmuKind::DrillString);
    assert_ne!(s.set(&["pipe_length"], &[1e300]), OK);
    assert!(
        has(&s, ERROR, "parameter pipe_length = 1e300 must lie in"),
        "{:?}",
        s.messages()
    );
    for m in f.messages().iter().chain(&s.messages()) {
        assert!(longest_digit_run(&m.text) <= 17, "{}", m.text);
    }
}
