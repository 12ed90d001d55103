//! The indexed lateral-depth query against the crate's brute-force scan
//! (`LateralHistory::depth_brute`, its own geometry), on every step of recorded runs:
//! 40, 120 and 270 r/min, a centred bit (every pass the same circle), a backward rotation
//! that rewrites the recorded nodes, and s = 3 and 48. (`lateral_oracle.rs` checks the
//! public query against a trajectory rebuilt outside the crate.)

use dbtd::model::{Kinematics, Model, Params, RPM};

/// Steps `m` for `seconds`, comparing the four blades' lateral depths at every step.
/// Returns (comparisons, comparisons in contact, steps with backward rotation).
fn compare(m: &mut Model, seconds: f64, label: &str) -> (u64, u64, u64) {
    let steps = (seconds / m.params().dt).round() as u64;
    let (mut compared, mut touching, mut backward) = (0, 0, 0);
    for _ in 0..steps {
        m.step().expect("step");
        let kin: Kinematics = m.state().kin;
        backward += (kin.omega < 0.0) as u64;
        let fast = m.bit_rock().evaluate(&kin).d_l;
        let slow = m.bit_rock().lateral_depths_brute(&kin);
        for b in 0..m.params().n_blades as usize {
            assert!(
                (fast[b] - slow[b]).abs() <= 1e-12 || fast[b] == slow[b],
                "{label} t = {} blade {b}: index {} vs scan {}",
                m.time(),
                fast[b],
                slow[b]
            );
            compared += 1;
            touching += (slow[b] > 0.0) as u64;
        }
    }
    (compared, touching, backward)
}

fn at(rpm: f64, s: u32) -> Params {
    Params {
        omega0: rpm * RPM,
        regen_order: s,
        ..Params::default()
    }
}

#[test]
fn index_equals_oracle_at_40_120_270_rpm() {
    for rpm in [40.0, 120.0, 270.0] {
        let mut m = Model::new(at(rpm, 12)).unwrap();
        let (n, touching, _) = compare(&mut m, 0.6, &format!("{rpm} r/min, start"));
        assert!(n >= 9_000, "{rpm}: {n}");
        m.advance(2.0).unwrap();
        let (n, touching_later, _) = compare(&mut m, 0.6, &format!("{rpm} r/min, later"));
        assert!(
            n >= 9_000 && touching + touching_later > 0,
            "{rpm}: {n} / {touching} + {touching_later}"
        );
    }
}

#[test]
fn index_equals_oracle_for_s_3_and_48() {
    for (s, seconds) in [(3, 1.0), (48, 0.3)] {
        let mut m = Model::new(at(120.0, s)).unwrap();
        m.advance(2.0).unwrap();
        let (n, touching, _) = compare(&mut m, seconds, &format!("s = {s}"));
        assert!(n >= 4_000 && touching > 0, "s = {s}: {n} / {touching}");
    }
}

#[test]
fn index_equals_oracle_for_a_centred_bit() {
    // No initial offset: the bit stays on the axis and every pass is the same circle, so
    // all passes tie along every ray.
    let p = Params {
        x0: 0.0,
        y0: 0.0,
        ..at(120.0, 12)
    };
    let mut m = Model::new(p).unwrap();
    let (n, _, _) = compare(&mut m, 0.5, "centred");
    assert!(n >= 9_000);
    let k = m.state().kin;
    assert!(
        k.x.hypot(k.y) < 1e-9,
        "the bit left the axis: {} {}",
        k.x,
        k.y
    );
}

#[test]
fn index_equals_oracle_through_a_backward_rotation() {
    // Drilling with a whirl, then the top drive reversed for a while: the bit turns
    // backwards over recorded nodes (rewriting them with new centres), then forwards again.
    let mut m = Model::new(at(120.0, 12)).unwrap();
    m.advance(3.0).unwrap();
    m.set_inputs(-60.0 * RPM, 0.0, 50_000.0).unwrap();
    let (_, _, backward) = compare(&mut m, 1.0, "reversed");
    assert!(backward > 500, "only {backward} steps turned backwards");
    m.set_inputs(120.0 * RPM, 0.005, 50_000.0).unwrap();
    let (n, _, _) = compare(&mut m, 0.5, "forward again");
    assert!(n >= 9_000, "{n}");
}
