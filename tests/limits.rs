//! The limits that validation and the C API enforce: the memory budget of a parameter
//! set, the stability rule for dt, the index functions' arguments, the C API's inputs
//! and outputs. Each case reproduced a failure (an abort, a hang-like run, or nonsense
//! reported as success) before these limits.

use dbtd::capi::dbtd_status;
use dbtd::capi::indices::{dbtd_lvii, dbtd_stick_slip, dbtd_stick_slip_indices};
use dbtd::capi::model::*;
use dbtd::capi::params::{dbtd_params, dbtd_params_default, dbtd_params_set};
use dbtd::model::{Model, ParamError, Params, stability};
use std::ffi::CString;
use std::process::Command;

fn c_defaults() -> dbtd_params {
    // SAFETY: zeroed is a valid dbtd_params (numbers only).
    let mut c: dbtd_params = unsafe { std::mem::zeroed() };
    c.struct_size = std::mem::size_of::<dbtd_params>();
    // SAFETY: a local struct with its size set.
    assert_eq!(unsafe { dbtd_params_default(&mut c) }, dbtd_status::Ok);
    c
}

fn set(c: &mut dbtd_params, name: &str, v: f64) {
    let n = CString::new(name).unwrap();
    // SAFETY: a local struct and a NUL-terminated name.
    assert_eq!(
        unsafe { dbtd_params_set(c, n.as_ptr(), v) },
        dbtd_status::Ok
    );
}

fn create(c: &dbtd_params) -> (dbtd_status, *mut dbtd_model) {
    let mut h = std::ptr::null_mut();
    // SAFETY: valid pointers.
    let s = unsafe { dbtd_model_create(c, &mut h) };
    (s, h)
}

fn last_error() -> String {
    // SAFETY: always a valid NUL-terminated string.
    unsafe { std::ffi::CStr::from_ptr(dbtd::capi::dbtd_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn parameters_that_would_exhaust_memory_are_refused_by_name() {
    let p = Params {
        n_blades: 1,
        regen_order: 1000,
        angular_nodes: 1_000_000,
        ..Params::default()
    };
    let e = p.validate().unwrap_err();
    assert!(matches!(e, ParamError::MemoryBudget { .. }), "{e:?}");
    assert!(Model::new(p).is_err());
    let mut c = c_defaults();
    set(&mut c, "n_blades", 1.0);
    set(&mut c, "regen_order", 1000.0);
    set(&mut c, "angular_nodes", 1e6);
    let (s, h) = create(&c);
    assert_eq!(s, dbtd_status::ParamMemoryBudget);
    assert!(h.is_null());
    let msg = last_error();
    assert!(
        msg.contains("regen_order = 1000") && msg.contains("GiB"),
        "{msg}"
    );
}

#[test]
fn a_time_step_beyond_the_stability_limit_is_refused_with_the_largest_stable_dt() {
    for (name, v) in [("c_t", 1e9), ("k_t", 1e300), ("j", 1e-9), ("k_p", 1e13)] {
        let mut p = Params::default();
        p.set(name, v).unwrap();
        let e = p.validate().unwrap_err();
        let ParamError::UnstableStep { max_dt, .. } = e else {
            panic!("{name} = {v}: {e:?}")
        };
        assert!(max_dt < p.dt, "{name}");
        // The limit it gives is stable.
        let ok = Params {
            dt: 0.9 * max_dt,
            ..p
        };
        if ok.dt > 0.0 {
            assert!(stability::check(&ok).is_ok(), "{name}: {max_dt}");
        }
    }
    // The defaults, the literal model and the documented examples pass.
    for p in [
        Params::default(),
        Params {
            zeta_p: 0.0,
            ..Params::default()
        },
        Params {
            regen_order: 6,
            ..Params::default()
        },
        Params {
            model: dbtd::model::ModelKind::Rgd,
            ..Params::default()
        },
    ] {
        p.validate().unwrap();
    }
}

#[test]
fn the_cli_refuses_an_unstable_run() {
    let out = Command::new(env!("CARGO_BIN_EXE_dbtd"))
        .args(["simulate", "--duration", "3", "--set", "c_t=1e9", "-q"])
        .output()
        .unwrap();
    assert!(!out.status.success(), "an unstable run exited 0");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("largest stable dt"), "{err}");
}

fn ssi(omega: &[f64], dt: f64, f: f64, w0: f64) -> (dbtd_status, dbtd_stick_slip) {
    let mut r = dbtd_stick_slip {
        struct_size: std::mem::size_of::<dbtd_stick_slip>(),
        ..Default::default()
    };
    // SAFETY: a valid array and struct.
    let s = unsafe { dbtd_stick_slip_indices(omega.as_ptr(), omega.len(), dt, f, w0, &mut r) };
    (s, r)
}

#[test]
fn index_functions_refuse_what_would_abort_or_mislead() {
    let w: Vec<f64> = (0..256).map(|i| 4.0 + (i as f64 * 0.3).sin()).collect();
    // 4e9 Hz over 256 samples once reserved 80 GB; 4e7 Hz gave SSI = -inf.
    for f in [4e9, 4e7, 501.0] {
        let (s, _) = ssi(&w, 1e-3, f, 4.0);
        assert_eq!(s, dbtd_status::InvalidArgument, "f = {f}");
        assert!(last_error().contains("Nyquist"), "{}", last_error());
    }
    let (s, r) = ssi(&w, 1e-3, 500.0, 4.0);
    assert_eq!(s, dbtd_status::Ok);
    assert!(r.ssi.is_finite() && r.ssi >= 0.0);
    // omega0 = 5e-324 gave SSI = inf, omega0 = -1 a negative SSI.
    assert_eq!(ssi(&w, 1e-3, 5.0, 5e-324).0, dbtd_status::InvalidArgument);
    assert_eq!(ssi(&w, 1e-3, 5.0, -1.0).0, dbtd_status::InvalidArgument);
    assert_eq!(ssi(&w, 1e-3, 5.0, 0.0).0, dbtd_status::InvalidArgument);
    let mut v = f64::NAN;
    // SAFETY: a valid out-pointer.
    let s = unsafe { dbtd_lvii(u64::MAX, 5e-324, 5e-324, &mut v) };
    assert_eq!(s, dbtd_status::InvalidArgument);
}

#[test]
fn the_c_api_never_reports_a_non_finite_value_with_ok() {
    let mut c = c_defaults();
    set(&mut c, "angular_nodes", 720.0);
    set(&mut c, "regen_order", 2.0);
    let (s, h) = create(&c);
    assert_eq!(s, dbtd_status::Ok);
    // SAFETY: a live handle.
    unsafe {
        assert_eq!(
            dbtd_model_set_inputs(h, f64::MAX, 0.0, 5e4),
            dbtd_status::InvalidArgument
        );
        assert!(last_error().contains("omega0"));
        assert_eq!(
            dbtd_model_set_inputs(h, 4.0, 0.005, f64::MAX),
            dbtd_status::InvalidArgument
        );
        assert_eq!(
            dbtd_model_set_inputs(h, 4.0, f64::NAN, 5e4),
            dbtd_status::NotFinite
        );
        let mut o = dbtd_outputs {
            struct_size: std::mem::size_of::<dbtd_outputs>(),
            ..Default::default()
        };
        assert_eq!(dbtd_model_outputs(h, &mut o), dbtd_status::Ok);
        assert!(o.top_torque.is_finite());
        dbtd_model_free(h);
    }
    // Parameters whose steady start is not finite (a friction coefficient of 1.8e308)
    // once gave a model with theta = -inf and OK outputs, then were refused at creation
    // for their first state (OUTPUT_NOT_FINITE); from rest they made a panic reach the
    // boundary. They are now refused by validation: the law's friction torque does not fit
    // in a double.
    for start in [0.0, 1.0] {
        let mut c = c_defaults();
        set(&mut c, "mu", f64::MAX);
        set(&mut c, "start", start);
        let (s, h) = create(&c);
        assert!(h.is_null());
        assert_eq!(s, dbtd_status::ParamOutOfRange, "{}", last_error());
        assert!(last_error().contains("mu"), "{}", last_error());
    }
}

/// A tiny dt made a short advance run for hours (dt = 1e-12 s: a 2 ms step is 2e9 internal
/// steps; a crafted saved state carrying it held the state fuzzer past its watchdog). dt has a
/// lower bound now, in the core, the C API, the CLI and the drill string alike, and one call's
/// work is bounded.
#[test]
fn a_time_step_below_the_smallest_is_refused_everywhere() {
    use dbtd::model::MIN_DT;
    use dbtd::model::drill_string::{DrillString, StringConfig};
    for dt in [1e-12, 0.5 * MIN_DT, 0.0, -1e-4] {
        let p = Params {
            dt,
            ..Params::default()
        };
        let e = p.validate().unwrap_err();
        assert!(
            matches!(
                e,
                ParamError::OutOfRange { name: "dt", .. }
                    | ParamError::NotPositive { name: "dt", .. }
            ),
            "{dt}: {e:?}"
        );
        assert!(e.to_string().contains("dt"), "{e}");
        assert!(Model::new(p).is_err());
        let mut c = c_defaults();
        set(&mut c, "dt", dt);
        let (s, h) = create(&c);
        assert_ne!(s, dbtd_status::Ok, "dt = {dt} created");
        assert!(h.is_null());
        assert!(last_error().contains("dt"), "{}", last_error());
        let mut cfg = StringConfig::from_params(&Params::default(), 1);
        cfg.dt = dt;
        let Err(e) = DrillString::new(cfg) else {
            panic!("a string with dt = {dt} was built")
        };
        assert!(e.to_string().contains("dt"), "{e}");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_dbtd"))
        .args(["simulate", "--duration", "0.01", "--set", "dt=1e-12", "-q"])
        .output()
        .unwrap();
    assert!(!out.status.success(), "dt = 1e-12 ran");
    assert!(String::from_utf8_lossy(&out.stderr).contains("dt"));
    // The smallest dt itself is accepted and a 2 ms step is a bounded amount of work.
    let mut m = Model::new(Params {
        dt: MIN_DT,
        ..Params::default()
    })
    .unwrap();
    m.advance(2e-5).unwrap();
}

/// One call may take at most MAX_STEPS_PER_CALL internal steps (a few minutes of work);
/// a longer one is refused at once with the model where it was.
#[test]
fn one_call_s_work_is_bounded() {
    use dbtd::model::stepper::MAX_STEPS_PER_CALL;
    use dbtd::model::{MIN_DT, ModelError};
    let mut m = Model::new(Params {
        dt: MIN_DT,
        ..Params::default()
    })
    .unwrap();
    let before = m.save_state();
    let e = m.advance(1.01 * MAX_STEPS_PER_CALL * MIN_DT).unwrap_err();
    assert!(matches!(e, ModelError::TooManySteps { .. }), "{e}");
    assert!(e.to_string().contains("split it"), "{e}");
    assert_eq!(m.save_state(), before);
    // Through the C API the same request is refused with the model intact.
    let mut c = c_defaults();
    set(&mut c, "dt", MIN_DT);
    let (s, h) = create(&c);
    assert_eq!(s, dbtd_status::Ok);
    // SAFETY: a live handle.
    let st = unsafe { dbtd_model_advance(h, 1.01 * MAX_STEPS_PER_CALL * MIN_DT) };
    assert_ne!(st, dbtd_status::Ok);
    let mut t = f64::NAN;
    // SAFETY: a live handle and a local out-pointer.
    assert_eq!(unsafe { dbtd_model_time(h, &mut t) }, dbtd_status::Ok);
    assert_eq!(t, 0.0);
    // SAFETY: owned here.
    unsafe { dbtd_model_free(h) };
}

/// The drill string's clock, like the core's, counts time in doubles: with a start time of
/// 1e17 s (doubles 16 s apart) `time + dt` stayed at `time` and the first advance never
/// ended (found from outside through DrillString.fmu's fmi2SetupExperiment). A start time or
/// target where the doubles cannot resolve dt is refused, the string unchanged.
#[test]
fn a_drill_string_clock_that_cannot_count_its_steps_is_refused() {
    use dbtd::model::drill_string::{BitLoads, DrillString, DrillStringError, StringConfig};
    let cfg = StringConfig::from_params(&Params::default(), 4);
    let mut s = DrillString::new(cfg).unwrap();
    let e = s.set_start_time(1e17).unwrap_err();
    assert!(
        matches!(e, DrillStringError::ClockResolution { .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("start time nearer zero"), "{e}");
    assert_eq!(s.time(), 0.0);
    // Accepted where the doubles resolve dt, and an advance across the limit is refused.
    let dt = s.config().dt;
    // Below the power of two `edge` doubles are edge * 2^-53 apart, within 1 % of dt; above
    // it twice that, more than 1 % of dt.
    let edge = 2f64.powi((0.01 * dt * 2f64.powi(53)).log2().floor() as i32);
    s.set_start_time(edge - 0.01).unwrap();
    let before = s.save_state();
    let e = s.advance_to(edge + 1.0, &BitLoads::default()).unwrap_err();
    assert!(
        matches!(e, DrillStringError::ClockResolution { .. }),
        "{e:?}"
    );
    assert_eq!(s.save_state(), before);
    s.advance_to(edge - 0.005, &BitLoads::default()).unwrap();
    assert!(s.time() > edge - 0.0051, "{}", s.time());
}

/// Messages once spelt huge values out digit by digit (Rust's `{}` never uses an
/// exponent): `mu = 1e280` failed its first step with "rotation angle theta =
/// -12171128609113042000...0 rad", 282 digits. Values beyond 1e16 (or below 1e-5) in
/// magnitude now read in exponent form, and read back as the same double.
#[test]
fn messages_give_huge_and_tiny_values_in_exponent_form() {
    let longest_digit_run = |s: &str| {
        s.split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0)
    };
    let e = Params {
        m: -1e300,
        ..Params::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert_eq!(e, "parameter m = -1e300 must be greater than zero");
    let mut m = Model::new(Params {
        mu: 1e280,
        ..Params::default()
    })
    .unwrap();
    let e = m.step().unwrap_err().to_string();
    assert!(e.contains("theta = -1.2") && e.contains("e280 rad"), "{e}");
    assert!(longest_digit_run(&e) <= 17, "{e}");
    let e = Params {
        dt: 1e-300,
        ..Params::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("1e-300") && longest_digit_run(&e) <= 17, "{e}");
    // The C API's refusals (found in session 14): an input beyond its range, a target
    // time before the model's, an argument that must be positive.
    let (st, h) = create(&c_defaults());
    assert_eq!(st, dbtd_status::Ok);
    // SAFETY: a live handle.
    let st = unsafe { dbtd_model_set_inputs(h, 1e300, 0.005, 5e4) };
    assert_eq!(st, dbtd_status::InvalidArgument);
    let e = last_error();
    assert!(e.contains("`omega0` = 1e300 rad/s"), "{e}");
    // SAFETY: a live handle.
    let st = unsafe { dbtd_model_advance_to(h, -1e300) };
    assert_eq!(st, dbtd_status::BadDuration);
    let e = last_error();
    assert!(e.contains("target time -1e300 s"), "{e}");
    // SAFETY: owned here.
    unsafe { dbtd_model_free(h) };
    let mut f = 0.0;
    let x = [0.0, 1.0, 0.0, 1.0];
    // SAFETY: four samples and a local output.
    let st = unsafe { dbtd::capi::indices::dbtd_dominant_frequency(x.as_ptr(), 4, -1e300, &mut f) };
    assert_eq!(st, dbtd_status::InvalidArgument);
    let e = last_error();
    assert!(e.contains("`dt` = -1e300 must be greater than zero"), "{e}");
    assert!(longest_digit_run(&e) <= 17, "{e}");
}

/// Found from outside (session 14): a whole number beyond what an integer parameter holds
/// (`regen_order = 1e10` in a parameter file, `n_blades = -3`) was refused as "must be a
/// whole number"; the message now gives the parameter's range (the C API's status stays
/// PARAM_NOT_INTEGER, as tests/c/errors.c has it).
#[test]
fn whole_numbers_beyond_an_integer_parameter_are_out_of_its_range() {
    let mut p = Params::default();
    for (name, v, min, max) in [
        ("regen_order", 1e10, 1.0, 1000.0),
        ("n_blades", -3.0, 1.0, 16.0),
        ("angular_nodes", 1e300, 64.0, 1e6),
    ] {
        match p.set(name, v) {
            Err(e @ ParamError::IntegerOutOfRange { .. }) => {
                let ParamError::IntegerOutOfRange {
                    min: lo, max: hi, ..
                } = e
                else {
                    unreachable!()
                };
                assert_eq!((lo, hi), (min, max), "{name}");
                assert!(!e.to_string().contains("whole"), "{e}");
            }
            other => panic!("{name} = {v}: {other:?}"),
        }
    }
    assert!(matches!(
        p.set("n_blades", 2.5),
        Err(ParamError::NotInteger { .. })
    ));
    assert_eq!(p, Params::default());
}

/// Found from outside (session 14): with the default steady start and imposed ROP, a top
/// drive below about 9.2 r/min under the default 18 m/h (a depth per revolution that grows
/// as 1 / omega0, and past d_ac the penalty force) put the spring beyond the axial
/// runaway limit at t = 0, so the model was created and its first step failed with "the
/// bit bounce grows without bound". Creation now refuses it in its own terms, through the
/// C API with PARAM_OUT_OF_RANGE; every case it accepts takes its first second of steps
/// without that failure, and from rest or with the imposed WOB the refused cases run.
#[test]
fn a_steady_start_out_of_reach_is_refused_at_creation() {
    use dbtd::model::{AxialDrive, ModelError, ModelKind, RPM, StartMode};
    let (mut refused, mut accepted) = (0, 0);
    for model in [ModelKind::Dbtd, ModelKind::Rgd] {
        for quarter in 20..=60 {
            let rpm = quarter as f64 * 0.25;
            let p = Params {
                model,
                omega0: rpm * RPM,
                ..Params::default()
            };
            match Model::new(p) {
                Err(ParamError::SteadyStartOutOfReach { stretch, limit, .. }) => {
                    refused += 1;
                    assert!(stretch.abs() > limit, "{rpm} r/min");
                    for other in [
                        Params {
                            start: StartMode::Rest,
                            ..p
                        },
                        Params {
                            axial_drive: AxialDrive::Wob,
                            ..p
                        },
                    ] {
                        let mut m = Model::new(other).expect("from rest or with the WOB held");
                        m.advance(0.2).expect("runs");
                    }
                }
                Ok(mut m) => {
                    accepted += 1;
                    match m.advance(1.0) {
                        Ok(()) => {}
                        Err(e @ ModelError::AxialRunaway { .. }) => panic!("{rpm} r/min: {e}"),
                        Err(e) => panic!("{rpm} r/min: {e}"),
                    }
                }
                Err(e) => panic!("{rpm} r/min: {e}"),
            }
        }
    }
    assert!(
        refused > 0 && accepted > 0,
        "{refused} refused, {accepted} accepted"
    );
    // Through the C API, in its terms.
    let mut c = c_defaults();
    set(&mut c, "omega0", 5.0 * RPM);
    let (s, h) = create(&c);
    assert_eq!(s, dbtd_status::ParamOutOfRange);
    assert!(h.is_null());
    let msg = last_error();
    assert!(
        msg.contains("(5 r/min)") && msg.contains("start from rest (start = 1)"),
        "{msg}"
    );
}
