//! Crafted saved states (valid checksum, hostile content) are refused with a status by
//! the one validated decode path, whichever face they arrive through, and old format
//! versions are read or refused with the version status.
//!
//! Each case here reproduced a failure: before the validated decoder, the huge grid
//! aborted the process (a 16 TB allocation), the other crafted states were accepted or
//! reached a caught panic. `DBTD_WRITE_CORPUS=1` also writes them into
//! `tests/fuzz/corpus/`, which `tests/fuzz_state.rs` replays.

#[path = "fuzz/postcard_tokens.rs"]
mod postcard_tokens;

use dbtd::capi::dbtd_status;
use dbtd::capi::model::{dbtd_model, dbtd_model_free, dbtd_model_from_state};
use dbtd::model::persist::FORMAT_VERSION;
use dbtd::model::{BitRock, Model, Params, SnapshotError};
use postcard_tokens::{Tok, emit, tokens, wrap};
use std::path::Path;

fn small() -> Params {
    Params {
        angular_nodes: 720,
        regen_order: 2,
        ..Params::default()
    }
}

fn model() -> Model {
    let mut m = Model::new(small()).unwrap();
    m.advance(0.3).unwrap();
    m
}

/// Positions of the tokens equal to `t`.
fn find(toks: &[Tok], t: Tok) -> Vec<usize> {
    (0..toks.len()).filter(|&i| toks[i] == t).collect()
}

fn corpus(name: &str, bytes: &[u8]) {
    if std::env::var_os("DBTD_WRITE_CORPUS").is_some() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz/corpus");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(name), bytes).unwrap();
    }
}

/// The model state is refused by the core and by the C API with STATE_INVALID and a
/// message containing `needle`.
fn refused(name: &str, bytes: &[u8], needle: &str) {
    corpus(name, bytes);
    let e = Model::load_state(bytes).unwrap_err();
    assert!(matches!(e, SnapshotError::Invalid(_)), "{name}: {e:?}");
    assert!(e.to_string().contains(needle), "{name}: {e}");
    let mut h: *mut dbtd_model = std::ptr::null_mut();
    // SAFETY: a valid buffer and out-pointer.
    let s = unsafe { dbtd_model_from_state(bytes.as_ptr(), bytes.len(), &mut h) };
    assert_eq!(s, dbtd_status::StateInvalid, "{name}");
    assert!(h.is_null());
}

#[test]
fn a_huge_angle_grid_is_refused_before_anything_is_allocated() {
    let m = model();
    let mut toks = tokens(&m);
    // The grids of the profile and of the lateral history hold per_rev = 720.
    let at = find(&toks, Tok::SInt(720));
    assert_eq!(at.len(), 2, "{at:?}");
    toks[at[1]] = Tok::SInt(1 << 40);
    refused(
        "model-lateral-grid-2e40-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "angle grid",
    );
    let mut toks = tokens(&m);
    toks[at[0]] = Tok::SInt(1 << 40);
    refused(
        "model-profile-grid-2e40-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "angle grid",
    );
}

#[test]
fn the_bit_rock_copy_of_the_parameters_must_equal_the_model_s() {
    let m = model();
    let mut toks = tokens(&m);
    // eps and sigma are both 3e7: the model's copy first, then the interaction's.
    let at = find(&toks, Tok::F64(30e6));
    assert_eq!(at.len(), 4, "{at:?}");
    toks[at[2]] = Tok::F64(1e8);
    refused(
        "model-bitrock-eps-1e8-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "copy of the parameters",
    );
}

#[test]
fn trailing_bytes_are_refused() {
    let m = model();
    let mut payload = postcard::to_stdvec(&m).unwrap();
    payload.extend_from_slice(&[0, 1, 2]);
    refused(
        "model-trailing-bytes-refuse.bin",
        &wrap(1, FORMAT_VERSION, &payload),
        "after the end",
    );
}

#[test]
fn non_finite_kinematics_inputs_and_history_are_refused() {
    let m = model();
    let base = tokens(&m);
    let k = m.state().kin;
    // The first token equal to a state value is that value (the parameters come first
    // and hold none of these).
    let cases = [
        (
            "model-nan-theta-refuse.bin",
            Tok::F64(k.theta),
            f64::NAN,
            "theta",
        ),
        (
            "model-inf-omega-refuse.bin",
            Tok::F64(k.omega),
            f64::INFINITY,
            "omega",
        ),
        (
            "model-nan-input-w0-refuse.bin",
            Tok::F64(m.inputs().w0),
            f64::NAN,
            "w0",
        ),
    ];
    for (name, t, v, needle) in cases {
        let mut toks = base.clone();
        let first = toks.iter().position(|x| *x == t).unwrap();
        let first = if needle == "w0" {
            // w0 is also a parameter: its occurrences are the model's parameters, the
            // inputs, the interaction's parameters.
            find(&toks, t)[1]
        } else {
            first
        };
        toks[first] = Tok::F64(v);
        refused(name, &wrap(1, FORMAT_VERSION, &emit(&toks)), needle);
    }
    // A profile height: the first float after the profile's length token.
    let per_rev = find(&base, Tok::SInt(720))[0];
    let len = (per_rev..base.len())
        .find(|&i| base[i] == Tok::Len(720))
        .unwrap();
    let mut toks = base.clone();
    toks[len + 5] = Tok::F64(f64::NAN);
    refused(
        "model-nan-profile-height-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "profile height",
    );
    // One height too few: the count no longer matches angular_nodes.
    let mut toks = base.clone();
    toks[len] = Tok::Len(719);
    toks.remove(len + 1);
    refused(
        "model-short-profile-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "heights",
    );
}

#[test]
fn a_ring_index_out_of_range_is_refused() {
    let m = model();
    let mut toks = tokens(&m);
    // The lateral history's ring capacity: lag_max + per_blade + 4 with per_blade = 180,
    // s = 2: 2 * 180 + 90 + 184 = 634.
    let at = find(&toks, Tok::SInt(634));
    assert_eq!(at.len(), 1, "{at:?}");
    toks[at[0]] = Tok::SInt(1);
    refused(
        "model-lateral-ring-cap-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "sizes",
    );
}

#[test]
fn a_crafted_bit_rock_state_is_refused_by_its_handle() {
    let m = model();
    let b = m.bit_rock();
    let mut toks = tokens(b);
    let at = find(&toks, Tok::SInt(720));
    toks[at[1]] = Tok::SInt(1 << 40);
    let bytes = wrap(2, FORMAT_VERSION, &emit(&toks));
    corpus("bitrock-lateral-grid-2e40-refuse.bin", &bytes);
    let e = BitRock::load_state(&bytes).unwrap_err();
    assert!(e.to_string().contains("angle grid"), "{e}");
}

/// The payload without the last `cut` bytes of each copy of the parameters (the model's
/// and the interaction's): the layout of a format that lacked the parameters' last fields.
fn without_param_tail(m: &Model, cut: usize) -> Vec<u8> {
    let payload = postcard::to_stdvec(m).unwrap();
    let p_len = postcard::to_stdvec(m.params()).unwrap().len();
    let mut old = payload[..p_len - cut].to_vec();
    let rest = &payload[p_len..];
    let b_at = rest
        .windows(p_len)
        .position(|w| w == &payload[..p_len])
        .expect("the interaction carries the same parameters");
    old.extend_from_slice(&rest[..b_at]);
    old.extend_from_slice(&rest[b_at..b_at + p_len - cut]);
    old.extend_from_slice(&rest[b_at + p_len..]);
    old
}

#[test]
fn old_versions_are_read_or_refused_with_the_version_status() {
    // What versions 1 and 2 held: the imposed ROP and no start kick.
    let mut m = Model::new(Params {
        omega_kick: 0.0,
        ..small()
    })
    .unwrap();
    m.advance(0.3).unwrap();
    let payload = postcard::to_stdvec(&m).unwrap();
    // Version 5 lacks lateral_stick (one byte): read as 0, the same model, stepping on
    // bitwise.
    let v5_layout = without_param_tail(&m, 1);
    let mut back = Model::load_state(&wrap(1, 5, &v5_layout)).unwrap();
    assert!(!back.params().lateral_stick);
    assert_eq!(back.save_state(), m.save_state(), "version 5");
    let mut again = Model::load_state(&m.save_state()).unwrap();
    back.advance(0.1).unwrap();
    again.advance(0.1).unwrap();
    assert_eq!(back.save_state(), again.save_state(), "version 5");
    // Versions 4 and 3 also lack the blade angles (an empty list of one byte for equally
    // spaced blades): read, the same model.
    let v4_layout = without_param_tail(&m, 2);
    for version in [3, 4] {
        let back = Model::load_state(&wrap(1, version, &v4_layout)).unwrap();
        assert!(!back.params().lateral_stick);
        assert_eq!(back.save_state(), m.save_state(), "version {version}");
    }
    // The current layout labelled as version 5 or 4 is not theirs: refused as such.
    for version in [4, 5] {
        assert!(matches!(
            Model::load_state(&wrap(1, version, &payload)).unwrap_err(),
            SnapshotError::Version { found, .. } if found == version
        ));
    }
    // Versions 2 (1.2) and 1 (1.1, with zeta_p) also lack axial_drive (one byte) and
    // omega_kick (eight): read, the same model, stepping on bitwise.
    let v2_layout = without_param_tail(&m, 11);
    for version in [1, 2] {
        let old = wrap(1, version, &v2_layout);
        let mut back = Model::load_state(&old).unwrap();
        assert_eq!(back.save_state(), m.save_state(), "version {version}");
        let mut again = Model::load_state(&m.save_state()).unwrap();
        back.advance(0.1).unwrap();
        again.advance(0.1).unwrap();
        assert_eq!(back.save_state(), again.save_state(), "version {version}");
    }
    // A version-2 state whose parameters say nothing of the new fields reads them as
    // that version behaved, not as today's defaults.
    let b = m.bit_rock();
    let b_old = wrap(2, 2, &{
        let mut bp = postcard::to_stdvec(b).unwrap();
        // Nor the contact record of version 4, the interaction's last fields.
        let record = postcard::to_stdvec(&(b.contact_events(), b.in_contact())).unwrap();
        bp.truncate(bp.len() - record.len());
        let p_len = postcard::to_stdvec(b.params()).unwrap().len();
        let at = bp
            .windows(p_len)
            .position(|w| w == postcard::to_stdvec(b.params()).unwrap().as_slice())
            .unwrap();
        [&bp[..at + p_len - 11], &bp[at + p_len..]].concat()
    });
    let back = BitRock::load_state(&b_old).unwrap();
    assert_eq!(back.params().omega_kick, 0.0);
    assert_eq!(back.params(), b.params());
    // The current layout labelled as version 2 is not version 2's: refused as a version
    // mismatch, as is a version-1 state of 1.0 (no zeta_p either).
    let v3_as_2 = wrap(1, 2, &payload);
    assert!(matches!(
        Model::load_state(&v3_as_2).unwrap_err(),
        SnapshotError::Version { found: 2, .. }
    ));
    let v1_0 = wrap(1, 1, &without_param_tail(&m, 19));
    corpus("model-version-1-0-refuse.bin", &v1_0);
    let e = Model::load_state(&v1_0).unwrap_err();
    assert!(
        matches!(e, SnapshotError::Version { found: 1, .. }),
        "{e:?}"
    );
    let mut h: *mut dbtd_model = std::ptr::null_mut();
    // SAFETY: a valid buffer and out-pointer.
    let s = unsafe { dbtd_model_from_state(v1_0.as_ptr(), v1_0.len(), &mut h) };
    assert_eq!(s, dbtd_status::StateVersion);
    // A future version is refused with the version status too.
    let v9 = wrap(1, FORMAT_VERSION + 1, &payload);
    assert!(matches!(
        Model::load_state(&v9).unwrap_err(),
        SnapshotError::Version { .. }
    ));
    // What this library writes is the current version, and reads back.
    assert_eq!(&m.save_state()[8..12], &FORMAT_VERSION.to_le_bytes());
    assert_eq!(FORMAT_VERSION, 6);
    // SAFETY: a valid buffer and out-pointer.
    let s = unsafe {
        let bytes = m.save_state();
        dbtd_model_from_state(bytes.as_ptr(), bytes.len(), &mut h)
    };
    assert_eq!(s, dbtd_status::Ok);
    // SAFETY: owned here.
    unsafe { dbtd_model_free(h) };
}

/// The new parameters a state carries are checked like every other: a drive that is
/// neither 0 nor 1 does not decode, a kick out of range is refused by validation.
#[test]
fn a_state_with_a_bad_drive_or_kick_is_refused() {
    let m = model();
    let payload = postcard::to_stdvec(&m).unwrap();
    let p_len = postcard::to_stdvec(m.params()).unwrap().len();
    // The drive's byte sits before the kick's eight, then the (empty) list of blade
    // angles and the lateral stick's byte, at the end of the parameters.
    let mut bad_drive = payload.clone();
    assert_eq!(bad_drive[p_len - 11], 0);
    bad_drive[p_len - 11] = 7;
    let e = Model::load_state(&wrap(1, FORMAT_VERSION, &bad_drive)).unwrap_err();
    assert!(matches!(e, SnapshotError::Invalid(_)), "{e:?}");
    // The lateral stick's byte ends the parameters: a switch that is neither 0 nor 1.
    let mut bad_stick = payload.clone();
    assert_eq!(bad_stick[p_len - 1], 0);
    bad_stick[p_len - 1] = 2;
    let e = Model::load_state(&wrap(1, FORMAT_VERSION, &bad_stick)).unwrap_err();
    assert!(matches!(e, SnapshotError::Invalid(_)), "{e:?}");
    for (name, kick) in [("kick-huge", 5.0), ("kick-nan", f64::NAN)] {
        let mut bytes = payload.clone();
        bytes[p_len - 10..p_len - 2].copy_from_slice(&kick.to_le_bytes());
        refused(
            &format!("model-omega-{name}-refuse.bin"),
            &wrap(1, FORMAT_VERSION, &bytes),
            "omega_kick",
        );
    }
}

#[test]
fn a_payload_above_the_memory_budget_is_refused_from_its_header() {
    let m = model();
    let mut bytes = m.save_state();
    bytes[16..24].copy_from_slice(&(4u64 << 30).to_le_bytes());
    let e = Model::load_state(&bytes).unwrap_err();
    assert!(e.to_string().contains("memory budget"), "{e}");
}

/// A saved state whose parameters carry dt = 1e-12 s (both copies, the model's and the bit-
/// rock's) decoded, and the next 2 ms advance ran for over an hour: the state fuzzer's random
/// seeds found it. dt below the core's MIN_DT is refused by the one validation both faces use.
/// A saved state whose step count is near 2^64 (the time about 3.7e15 s at dt = 0.2 ms)
/// decoded, and its next advance never ended: there the doubles are 0.5 s apart, adding dt
/// leaves the time where it was, and the stepping loop waited for it to move. The state
/// fuzzer's random seeds found it (one run in five). A clock that cannot count steps of dt
/// is refused when the state is decoded, and an advance to such a time is refused too.
#[test]
fn a_state_whose_clock_cannot_count_its_steps_is_refused() {
    let m = model();
    let steps = (m.elapsed() / small().dt).round() as u64;
    let mut toks = tokens(&m);
    let at = find(&toks, Tok::Int(steps));
    assert_eq!(at.len(), 1, "{at:?}");
    toks[at[0]] = Tok::Int(u64::MAX - 7);
    refused(
        "model-clock-steps-2e64-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "too large for dt",
    );
    // Just resolvable: 2^40 steps at 0.2 ms is 2.2e8 s, where doubles are 3e-8 s apart.
    toks[at[0]] = Tok::Int(1 << 40);
    let mut far = Model::load_state(&wrap(1, FORMAT_VERSION, &emit(&toks))).unwrap();
    let t0 = far.time();
    far.advance(1e-3).unwrap();
    assert!((far.time() - t0 - 1e-3).abs() < 1e-6, "{} {t0}", far.time());
    // 10 ms before 2^34 s the doubles are 1.9e-6 s apart, within 1 % of dt; past 2^34 s
    // they are 3.8e-6 s apart. An advance across it is refused, the model unchanged.
    let dt = small().dt;
    toks[at[0]] = Tok::Int(((2f64.powi(34) - 0.01) / dt) as u64);
    let mut far = Model::load_state(&wrap(1, FORMAT_VERSION, &emit(&toks))).unwrap();
    let before = far.save_state();
    let e = far.advance(0.1).unwrap_err();
    assert!(
        matches!(e, dbtd::model::ModelError::ClockResolution { .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("too large for dt"), "{e}");
    assert_eq!(far.save_state(), before);
}

#[test]
fn a_state_with_a_tiny_time_step_is_refused() {
    let m = model();
    let mut toks = tokens(&m);
    let at = find(&toks, Tok::F64(small().dt));
    assert_eq!(at.len(), 2, "{at:?}");
    for i in at {
        toks[i] = Tok::F64(1e-12);
    }
    refused(
        "model-dt-1e-12-refuse.bin",
        &wrap(1, FORMAT_VERSION, &emit(&toks)),
        "dt",
    );
}

/// A drill string's saved state was decoded without a look at its values: a NaN energy
/// flow or a clock that cannot count steps of dt came back as a string that reported NaN
/// or never finished its next advance. Both are refused on decode, naming the value.
#[test]
fn a_drill_string_state_with_bad_values_is_refused() {
    use dbtd::model::drill_string::{BitLoads, DrillString, DrillStringError, StringConfig};
    let mut s = DrillString::new(StringConfig::from_params(&small(), 4)).unwrap();
    let loads = BitLoads {
        fz: 30e3,
        tb: 1.5e3,
        ..BitLoads::default()
    };
    s.advance_to(0.1, &loads).unwrap();
    let good = s.save_state();
    assert!(DrillString::load_state(&good).is_ok());
    let top = s.energy_flows().top;
    let toks = tokens(&s);
    let at = find(&toks, Tok::F64(top));
    assert_eq!(at.len(), 1, "{at:?}");
    let mut bad = toks.clone();
    bad[at[0]] = Tok::F64(f64::NAN);
    let Err(e) = DrillString::load_state(&wrap(3, FORMAT_VERSION, &emit(&bad))) else {
        panic!("a NaN energy flow was accepted")
    };
    assert!(e.to_string().contains("top-drive work"), "{e}");
    let steps = (s.time() / s.config().dt).round() as u64;
    let at = find(&toks, Tok::Int(steps));
    assert_eq!(at.len(), 1, "{at:?}");
    let mut bad = toks.clone();
    bad[at[0]] = Tok::Int(u64::MAX - 7);
    let Err(e) = DrillString::load_state(&wrap(3, FORMAT_VERSION, &emit(&bad))) else {
        panic!("a clock of 2^64 steps was accepted")
    };
    assert!(
        matches!(e, DrillStringError::ClockResolution { .. }),
        "{e:?}"
    );
}
