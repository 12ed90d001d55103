//! The stepping hot path changes speed, never results: trajectories hashed bit for bit
//! against recorded hashes (RGD from 78dd971, before the performance work; DBTD from the
//! curved trajectories at stride 16 and the blade directions' table sine, session 11,
//! which changed the lateral depth's definition and the directions' last bits), a restored model continuing bitwise as an uninterrupted one (derived
//! caches rebuilt), and an interaction evaluated in place equal to a fresh one whatever the
//! buffer held.
//!
//! A change of the physics that is meant to move trajectories changes these hashes: record
//! the new ones (`cargo bench --bench steps -- MODEL RPM 4 S [centred]` prints them) in the
//! same commit and say so in its message.

#[path = "shared/trajectory.rs"]
mod trajectory;

use dbtd::model::{Contact, Kinematics, Model, ModelKind, Params, RPM};
use trajectory::{FNV_START, hash_steps};

fn params(model: ModelKind, rpm: f64, s: u32, centred: bool) -> Params {
    let mut p = Params {
        model,
        omega0: rpm * RPM,
        regen_order: s,
        ..Params::default()
    };
    if centred {
        (p.x0, p.y0) = (0.0, 0.0);
    }
    p
}

#[test]
fn trajectories_are_bitwise_those_recorded_before_the_speed_work() {
    // (model, r/min, s, centred bit, hash of 4 s = 20,000 steps: RGD recorded on 78dd971,
    // DBTD on curved trajectories at stride 16 with the table sine, session 11)
    let cases = [
        (ModelKind::Dbtd, 40.0, 12, false, 0xf63f660fc041d2eau64),
        (ModelKind::Dbtd, 120.0, 12, false, 0x038ff25e49151531),
        (ModelKind::Dbtd, 270.0, 12, false, 0x50c6e279b2aef658),
        (ModelKind::Rgd, 40.0, 12, false, 0x6e2e578c2669cc8a),
        (ModelKind::Rgd, 120.0, 12, false, 0x0974cc00b9776381),
        (ModelKind::Dbtd, 120.0, 3, false, 0x95332b5eda0e281d),
        (ModelKind::Dbtd, 120.0, 48, false, 0x038ff25e49151531),
        (ModelKind::Dbtd, 120.0, 12, true, 0x2c4ed73cd1af48cf),
    ];
    let mut wrong = Vec::new();
    for (model, rpm, s, centred, want) in cases {
        let p = params(model, rpm, s, centred);
        let mut m = Model::new(p).unwrap();
        let got = hash_steps(&mut m, 20_000, FNV_START);
        if got != want {
            wrong.push(format!(
                "{model:?} {rpm} r/min s = {s} centred = {centred}: {got:016x}, recorded {want:016x}"
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "trajectories changed:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn restored_models_continue_bitwise_with_their_caches_rebuilt() {
    for (model, rpm) in [
        (ModelKind::Rgd, 120.0),
        (ModelKind::Dbtd, 120.0),
        (ModelKind::Dbtd, 40.0),
    ] {
        let mut m = Model::new(params(model, rpm, 12, false)).unwrap();
        hash_steps(&mut m, 7_000, FNV_START);
        let mut restored = Model::load_state(&m.save_state()).unwrap();
        let a = hash_steps(&mut m, 5_000, 1);
        let b = hash_steps(&mut restored, 5_000, 1);
        assert_eq!(a, b, "{model:?} at {rpm} r/min after a restore");
        assert_eq!(
            format!("{:?}", m.outputs()),
            format!("{:?}", restored.outputs())
        );
    }
}

#[test]
fn an_interaction_evaluated_in_place_does_not_depend_on_what_the_buffer_held() {
    for model in [ModelKind::Rgd, ModelKind::Dbtd] {
        let mut m = Model::new(params(model, 120.0, 12, false)).unwrap();
        m.advance(1.0).unwrap();
        let bit = m.bit_rock();
        let kin = m.state().kin;
        let fresh = bit.evaluate(&kin);
        // A buffer full of another state's values, and one of garbage of another shape.
        let mut other = bit.evaluate(&Kinematics {
            z: kin.z + 1e-3,
            x: 0.0,
            y: 0.0,
            ..kin
        });
        let mut garbage = Contact {
            n: 16,
            d_a: [7.0; 16],
            d_l: [7.0; 16],
            pull: [7.0; 16],
            fz_cut: 7.0,
            fz_pen: 7.0,
            fz_fric: 7.0,
            t_cut: 7.0,
            t_fric: 7.0,
            t_lat: 7.0,
            f_fixed: [7.0; 2],
            f_cut: [7.0; 2],
            f_fric: [7.0; 2],
        };
        for buf in [&mut other, &mut garbage] {
            bit.evaluate_into(&kin, buf);
            assert_eq!(format!("{buf:?}"), format!("{fresh:?}"), "{model:?}");
        }
    }
}

#[test]
fn a_rotation_too_large_to_record_is_refused_as_before() {
    // A top drive far too fast: the first step that turns the bit by more than a
    // revolution is refused and named (DBTD: the motion's angle tests after the step's
    // own checks of the values and the centre; RGD: the kernel hands it to the general
    // step). Messages as on main before the kernel.
    for model in [ModelKind::Dbtd, ModelKind::Rgd] {
        let mut m = Model::new(params(model, 120.0, 12, false)).unwrap();
        m.set_inputs(1e7, 0.005, 5e4).unwrap();
        let e = (0..1000).find_map(|_| m.step().err()).expect("refused");
        let msg = e.to_string();
        assert!(
            msg.contains("in one step is too large to commit: the largest is one revolution"),
            "{model:?}: {msg}"
        );
        let before = m.save_state();
        assert!(m.step().is_err());
        assert_eq!(
            m.save_state(),
            before,
            "{model:?}: a refused step changes nothing"
        );
    }
}
