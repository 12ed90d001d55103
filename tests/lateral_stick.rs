//! The lateral sticking state (option `lateral_stick`, docs/model.md): the bit centre held
//! exactly still while stuck, released when the force on it leaves the static range, a
//! state saved while stuck stepping on bitwise, and the runaway it removes.

use dbtd::model::lateral_stick::{in_static_range, resolve};
use dbtd::model::{Model, ModelError, Params, RPM};

fn stick(rpm: f64) -> Params {
    Params {
        omega0: rpm * RPM,
        lateral_stick: true,
        ..Params::default()
    }
}

/// Steps `m` until its lateral motion is stuck, at most `max` steps; the steps taken.
fn until_stuck(m: &mut Model, max: u64) -> u64 {
    for i in 0..max {
        if m.stuck_lateral() {
            return i;
        }
        m.step().unwrap();
    }
    panic!("no lateral stick within {max} steps");
}

/// What DBTD.fmu's output `stuck_lateral` and the CSV column `stuck_lateral [-]` read for
/// the model now.
fn reported(m: &Model) -> (f64, String) {
    let table = dbtd::fmi2::dbtd::outputs();
    let at = table
        .variables()
        .position(|v| v.name == "stuck_lateral")
        .expect("DBTD.fmu has the output stuck_lateral");
    let n = m.params().n_blades as usize;
    let fmu = table.values(&dbtd::fmi2::dbtd::View {
        o: m.outputs(),
        n_blades: n,
    })[at];
    let header = dbtd::run::csv_header(n);
    let col = header
        .split(',')
        .position(|c| c == "stuck_lateral [-]")
        .expect("the CSV has the column stuck_lateral");
    let row = dbtd::run::csv_row(&m.outputs(), n);
    (fmu, row.trim_end().split(',').nth(col).unwrap().to_string())
}

/// The static range as derived in docs/model.md, checked at its boundary: at rest, a centre
/// whose rotation is held stays put while the force on it is at most the face's friction
/// F; against one rigid wall (unit normal e toward the wall, tangent t) it stays put while
/// G.e >= 0 and |G.t| <= mu G.e; released just beyond, in the direction of the force.
#[test]
fn the_static_range_is_the_derived_one_at_its_boundary() {
    let (m, h, mu) = (4.2e4, 2e-4, 0.6);
    // The face alone: |G| <= F.
    for (g, held) in [([3.0e3, 4.0e3], true), ([3.0e3, 4.001e3], false)] {
        let r = resolve([0.0; 2], g, m, h, &[], mu, 5.0e3);
        assert_eq!(r.held, held, "{g:?}");
        if held {
            assert_eq!(r.v, [0.0; 2]);
        } else {
            assert!(
                r.v[0] > 0.0 && r.v[1] > 0.0,
                "released along the force: {:?}",
                r.v
            );
        }
    }
    // One wall at 30 degrees, no face friction: the friction cone about its normal.
    let (s, c) = 30f64.to_radians().sin_cos();
    let e = [c, s];
    let t = [-s, c];
    let at = |n: f64, tang: f64| [n * e[0] + tang * t[0], n * e[1] + tang * t[1]];
    for (g, held) in [
        (at(1e4, 0.59e4), true),
        (at(1e4, -0.59e4), true),
        (at(1e4, 0.61e4), false),
        (at(-1e3, 0.0), false),
    ] {
        assert_eq!(in_static_range(g, &[e], mu), held, "{g:?}");
        let r = resolve([0.0; 2], g, m, h, &[e], mu, 0.0);
        assert_eq!(r.held, held, "{g:?}");
        if !held {
            // Released: it does not move into the wall.
            assert!(r.v[0] * e[0] + r.v[1] * e[1] <= 1e-15, "{:?}", r.v);
            assert_ne!(r.v, [0.0; 2]);
        }
    }
}

/// At 40 r/min the torsional stick holds the centre by the face's friction: every stuck
/// step leaves it bitwise where it was, at zero speed; it is released when the rotation
/// turns again (the static range of the face is gone) and moves off.
#[test]
fn a_stuck_centre_stays_exactly_still_and_is_released_with_the_rotation() {
    let mut m = Model::new(stick(40.0)).unwrap();
    until_stuck(&mut m, 200_000);
    // DBTD.fmu's output and the CSV column say so too.
    assert_eq!(reported(&m), (1.0, "1".to_string()));
    let mut held_steps = 0;
    let mut holds = 0;
    let mut released = 0;
    for _ in 0..100_000 {
        let before = m.state().kin;
        let was = m.stuck_lateral();
        m.step().unwrap();
        let k = m.state().kin;
        if was && before.omega == 0.0 && k.omega == 0.0 {
            // Held over the whole step: exactly still.
            assert_eq!((k.x, k.y, k.vx, k.vy), (before.x, before.y, 0.0, 0.0));
            held_steps += 1;
        }
        if was && !m.stuck_lateral() {
            released += 1;
            assert_eq!(reported(&m), (0.0, "0".to_string()));
            // Released: the rotation turns again (or a wall gave way), the centre moves on
            // within a few steps.
            let mut moved = false;
            for _ in 0..5 {
                m.step().unwrap();
                let k2 = m.state().kin;
                moved |= (k2.x, k2.y) != (before.x, before.y);
            }
            assert!(moved, "released at t = {} s but did not move", m.time());
        }
        if !was && m.stuck_lateral() {
            holds += 1;
        }
    }
    assert!(held_steps > 1000, "{held_steps} held steps");
    assert!(
        holds >= 2 && released >= 2,
        "{holds} holds, {released} releases"
    );
}

/// A state saved while the centre is stuck restores to a model that steps on bitwise, the
/// stick and its release included.
#[test]
fn a_state_saved_while_stuck_steps_on_bitwise() {
    let mut m = Model::new(stick(40.0)).unwrap();
    // A stick that lasts: the first one held for at least 50 steps, saved in its middle.
    loop {
        until_stuck(&mut m, 200_000);
        let mut probe = m.clone();
        let lasts = (0..100).all(|_| {
            probe.step().unwrap();
            probe.stuck_lateral()
        });
        if lasts {
            break;
        }
        m.step().unwrap();
    }
    for _ in 0..50 {
        m.step().unwrap();
    }
    assert!(m.stuck_lateral());
    let mut back = Model::load_state(&m.save_state()).unwrap();
    assert!(back.stuck_lateral());
    assert_eq!(back.params(), m.params());
    let mut released = false;
    for _ in 0..20_000 {
        m.step().unwrap();
        back.step().unwrap();
        assert_eq!(m.state(), back.state());
        assert_eq!(m.stuck_lateral(), back.stuck_lateral());
        released |= !m.stuck_lateral();
    }
    assert!(released, "the run should leave the stick within 4 s");
    assert_eq!(m.save_state(), back.save_state());
}

/// With the default start kick, s = 48 at 120 r/min ran away laterally at 13.9 s although
/// zeta_p = 1, and the message blamed "the literal model's elastic collision". The cause is
/// the penalty spring (docs/model.md): the rotation carries a blade into wall that stands
/// beyond its cutting limit, the overlap grows by the rotation (which zeta_p does not damp)
/// and the radial penalty force costs no torque. The message now says so, and the rigid
/// wall of the lateral stick bounds the same case.
#[test]
fn the_penalty_runaway_is_named_and_the_rigid_wall_bounds_it() {
    let err = ModelError::LateralRunaway {
        time: 13.9,
        offset: 0.054,
        wall: dbtd::model::LateralWall::of(&Params::default()),
    }
    .to_string();
    assert!(!err.contains("elastic collision"), "{err}");
    assert!(err.contains("lateral_stick = 1"), "{err}");
    let literal = Params {
        zeta_p: 0.0,
        ..Params::default()
    };
    let err = ModelError::LateralRunaway {
        time: 1.0,
        offset: 0.054,
        wall: dbtd::model::LateralWall::of(&literal),
    }
    .to_string();
    assert!(err.contains("elastic collision"), "{err}");

    let p = Params {
        regen_order: 48,
        ..stick(120.0)
    };
    let mut m = Model::new(p).unwrap();
    m.advance(16.0).unwrap();
    let k = m.state().kin;
    assert!(k.x.hypot(k.y) < 0.25 * p.r, "offset {} m", k.x.hypot(k.y));
}
