//! Blade angles (Eq. 6's theta_i): equal angles given explicitly are today's model bit for
//! bit, unequal angles move the axial profile, the RGD delays and the lateral windows with
//! the blades, the rules are enforced by name, and snapshots carry the angles.
//!
//! Steady drilling with blade angles: the blade ahead of blade i (the next by angle) cut
//! the rock under blade i when the bit stood its leading gap g_i earlier, so blade i's
//! depth of cut is the axial advance over that rotation, `v0 g_i / omega0`: proportional
//! to its leading gap, the gaps summing to a revolution (the depths to `2 pi v0 / omega0`).

#[path = "shared/cli.rs"]
mod cli;
#[path = "shared/trajectory.rs"]
mod trajectory;

use cli::dbtd;
use dbtd::model::{MAX_BLADES, Model, ModelKind, ParamError, Params, RPM, SnapshotError};
use std::process::Command;

/// The unequal layout of the issue: blades at 0, 85, 180 and 275 degrees; leading gaps
/// 85, 95, 95 and 85 degrees.
const UNEQUAL: [f64; 4] = [0.0, 85.0, 180.0, 275.0];
const UNEQUAL_GAPS_DEG: [f64; 4] = [85.0, 95.0, 95.0, 85.0];

fn with_angles(mut p: Params, angles: &[f64]) -> Params {
    p.blade_angles_deg = [0.0; MAX_BLADES];
    p.blade_angles_deg[..angles.len()].copy_from_slice(angles);
    p
}

fn case(model: ModelKind, rpm: f64, s: u32) -> Params {
    Params {
        model,
        omega0: rpm * RPM,
        regen_order: s,
        ..Params::default()
    }
}

/// The trajectory hash of `steps` steps from the model's state.
fn hash_steps(m: &mut Model, steps: u64) -> u64 {
    trajectory::hash_steps(m, steps, trajectory::FNV_START)
}

#[test]
fn equal_angles_given_explicitly_reproduce_the_recorded_trajectories_bitwise() {
    // Hashes of 4 s (20,000 steps) of equally spaced blades: RGD recorded on 78dd971,
    // before blade angles existed, DBTD on curved trajectories at stride 16 with the table
    // sine, session 11 (tests/hot_path.rs holds the same).
    let quarter = [0.0, 90.0, 180.0, 270.0];
    for (model, rpm, want) in [
        (ModelKind::Dbtd, 40.0, 0xf63f660fc041d2eau64),
        (ModelKind::Dbtd, 120.0, 0x038ff25e49151531),
        (ModelKind::Dbtd, 270.0, 0x50c6e279b2aef658),
        (ModelKind::Rgd, 120.0, 0x0974cc00b9776381),
    ] {
        let p = with_angles(case(model, rpm, 12), &quarter);
        let got = hash_steps(&mut Model::new(p).unwrap(), 20_000);
        assert_eq!(got, want, "{model:?} {rpm} r/min: {got:016x}");
    }
    // Three blades at 0/120/240 are the default three-bladed bit, step for step.
    let three = Params {
        n_blades: 3,
        ..case(ModelKind::Dbtd, 120.0, 12)
    };
    let a = hash_steps(&mut Model::new(three).unwrap(), 5_000);
    let b = hash_steps(
        &mut Model::new(with_angles(three, &[0.0, 120.0, 240.0])).unwrap(),
        5_000,
    );
    assert_eq!(a, b);
}

#[test]
fn unequal_angles_change_the_trajectory() {
    // The test above could pass if the angles were ignored: they are not.
    let p = case(ModelKind::Dbtd, 120.0, 12);
    let a = hash_steps(&mut Model::new(p).unwrap(), 2_000);
    let b = hash_steps(&mut Model::new(with_angles(p, &UNEQUAL)).unwrap(), 2_000);
    assert_ne!(a, b);
}

/// Mean axial depth of cut of each of the four blades over the second half of `seconds`
/// of simulated time, m.
fn mean_depths(m: &mut Model, seconds: f64) -> [f64; 4] {
    let steps = (seconds / m.params().dt).round() as usize;
    let mut sum = [0.0; 4];
    for i in 0..steps {
        m.step().unwrap();
        if i >= steps / 2 {
            let d = m.outputs().d_a;
            for (s, d) in sum.iter_mut().zip(d) {
                *s += d;
            }
        }
    }
    sum.map(|s| s / (steps - steps / 2) as f64)
}

#[test]
fn steady_depth_of_cut_per_blade_is_proportional_to_its_leading_gap() {
    // 120 r/min, 18 m/h: no stick-slip; 2.5 mm of advance per revolution.
    for model in [ModelKind::Dbtd, ModelKind::Rgd] {
        let p = with_angles(case(model, 120.0, 12), &UNEQUAL);
        let mut m = Model::new(p).unwrap();
        // At the steady start: the advance over each blade's gap, to within one angular
        // node (the depth is read at the next node ahead of the blade); the start kick
        // turns the bit slightly faster than the history did.
        let node = std::f64::consts::TAU / p.angular_nodes as f64;
        let speed = p.omega0 + p.omega_kick;
        let d0 = m.outputs().d_a;
        for (i, gap) in UNEQUAL_GAPS_DEG.iter().enumerate() {
            let want = p.v0 * gap.to_radians() / p.omega0;
            let slack = p.v0 * node / speed + want * p.omega_kick / speed + 1e-12;
            assert!(
                (d0[i] - want).abs() <= slack,
                "{model:?} blade {}: {} mm at the start, want {} mm",
                i + 1,
                d0[i] * 1e3,
                want * 1e3
            );
        }
        // Drilling on: the mean depths keep the proportions of the gaps.
        let mean = mean_depths(&mut m, 4.0);
        let total: f64 = mean.iter().sum();
        let per_rev = std::f64::consts::TAU * p.v0 / p.omega0;
        assert!(
            (total - per_rev).abs() < 0.05 * per_rev,
            "{model:?}: the blades cut {total} m per revolution in all, the hook advances {per_rev} m"
        );
        for (i, gap) in UNEQUAL_GAPS_DEG.iter().enumerate() {
            let share = mean[i] / total * 360.0;
            assert!(
                (share - gap).abs() < 0.05,
                "{model:?} blade {}: {share} deg of the advance, leading gap {gap} deg",
                i + 1
            );
        }
        // And they differ: the two gaps are 10 degrees apart.
        assert!(mean[1] > mean[0] * 1.1, "{mean:?}");
    }
}

#[test]
fn blade_angles_are_refused_by_name() {
    let base = Params::default();
    let refused = |angles: &[f64], needle: &str| {
        let p = with_angles(base, angles);
        let e = p.validate().expect_err(needle);
        let text = e.to_string();
        assert!(text.contains(needle), "{angles:?}: {text}");
        e
    };
    let e = refused(&[0.0, 120.0, 240.0], "for n_blades = 4");
    assert_eq!(
        e,
        ParamError::BladeAngleCount {
            given: 3,
            n_blades: 4
        }
    );
    refused(&[0.0, 90.0, 180.0, 270.0, 300.0], "gives 5 blade angles");
    refused(
        &[10.0, 90.0, 180.0, 270.0],
        "blade_angle_deg[1] = 10 deg must be 0",
    );
    refused(
        &[0.0, 180.0, 90.0, 270.0],
        "blade_angle_deg[3] = 90 deg must be greater than blade_angle_deg[2] = 180",
    );
    refused(
        &[0.0, 90.0, 90.0, 270.0],
        "blade_angle_deg[3] = 90 deg must be greater",
    );
    refused(
        &[0.0, 90.0, 180.0, 360.0],
        "blade_angle_deg[4] = 360 deg must be below 360",
    );
    refused(
        &[0.0, 90.0, 90.01, 270.0],
        "blade_angle_deg[3] = 90.01 deg lies on the same angular node as blade_angle_deg[2]",
    );
    refused(
        &[0.0, 90.0, 180.0, 359.99],
        "lies on the same angular node as blade_angle_deg[1]",
    );
    refused(&[0.0, 90.0, f64::NAN, 270.0], "blade_angle_deg[3] = NaN");
    // Accepted: the layout, and an explicit equal one.
    with_angles(base, &UNEQUAL).validate().unwrap();
    with_angles(base, &[0.0, 90.0, 180.0, 270.0])
        .validate()
        .unwrap();
}

#[test]
fn a_snapshot_carries_the_blade_angles() {
    let p = with_angles(case(ModelKind::Dbtd, 120.0, 3), &UNEQUAL);
    let mut m = Model::new(p).unwrap();
    m.advance(0.2).unwrap();
    let bytes = m.save_state();
    let mut back = Model::load_state(&bytes).unwrap();
    assert_eq!(back.params().blade_angles_deg, p.blade_angles_deg);
    assert_eq!(
        back.bit_rock().params().blade_angles_deg,
        p.blade_angles_deg
    );
    assert_eq!(hash_steps(&mut back, 1_000), hash_steps(&mut m, 1_000));
    // The same for the RGD model's per-blade delays.
    let mut r = Model::new(with_angles(case(ModelKind::Rgd, 120.0, 12), &UNEQUAL)).unwrap();
    r.advance(0.2).unwrap();
    let mut back = Model::load_state(&r.save_state()).unwrap();
    assert_eq!(hash_steps(&mut back, 1_000), hash_steps(&mut r, 1_000));
}

#[test]
fn a_snapshot_whose_angles_break_the_rules_is_refused() {
    // The angles sit at the end of each copy of the parameters: a list of the angles
    // given, here the four of UNEQUAL (a length byte and four f64).
    let p = with_angles(case(ModelKind::Dbtd, 120.0, 3), &UNEQUAL);
    let m = Model::new(p).unwrap();
    let payload = postcard::to_stdvec(&m).unwrap();
    let tail = postcard::to_stdvec(&p.blade_angles_deg[..4].to_vec()).unwrap();
    let at = payload
        .windows(tail.len())
        .position(|w| w == tail.as_slice())
        .expect("the model's parameters end with the angles");
    // Blade 3 moved behind blade 2 in the model's copy.
    let mut bad = payload.clone();
    let third = at + 1 + 2 * 8;
    bad[third..third + 8].copy_from_slice(&50.0f64.to_le_bytes());
    let e = Model::load_state(&wrap_model(&bad))
        .unwrap_err()
        .to_string();
    assert!(e.contains("blade_angle_deg[3] = 50"), "{e}");
    // Seventeen angles: more than a bit may have, refused while decoding (and the same
    // bytes with sixteen angles decode, so it is the count that is refused).
    let with = |count: u8| {
        let mut long = payload[..at].to_vec();
        long.push(count);
        for i in 0..count {
            long.extend_from_slice(&(i as f64).to_le_bytes());
        }
        long.extend_from_slice(&payload[at + tail.len()..]);
        Model::load_state(&wrap_model(&long))
    };
    assert!(matches!(with(17), Err(SnapshotError::Invalid(_))));
    let e = with(16).unwrap_err().to_string();
    assert!(e.contains("gives 16 blade angles"), "{e}");
}

/// A whole-model snapshot of the current format around `payload`.
fn wrap_model(payload: &[u8]) -> Vec<u8> {
    use dbtd::model::persist::{FORMAT_VERSION, MAGIC};
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

#[test]
fn the_command_line_takes_blade_angles_and_records_them() {
    let dir = std::env::temp_dir().join(format!("dbtd-blades-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let (ok, _, stderr) = dbtd(&[
        "simulate",
        "--rpm",
        "120",
        "--duration",
        "0.5",
        "--blade-angles",
        "0,85,180,275",
        "--out",
        csv.to_str().unwrap(),
        "-q",
    ]);
    assert!(ok, "{stderr}");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.meta.json")).unwrap()).unwrap();
    let text = meta.to_string();
    assert!(
        text.contains("\"blade_angle_deg[2]\":85.0")
            && text.contains("\"blade_angle_deg[4]\":275.0"),
        "{text}"
    );
    // A parameter file takes the list.
    let file = dir.join("p.toml");
    std::fs::write(&file, "blade_angles_deg = [0, 85, 180, 275]\nrpm = 120\n").unwrap();
    let (ok, stdout, stderr) = dbtd(&[
        "simulate",
        "--params",
        file.to_str().unwrap(),
        "--duration",
        "0.5",
        "--summary",
        "-",
        "-q",
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("mean_rop_m_per_h"), "{stdout}");
    // Bad lists are refused by name, with status 2.
    for (list, needle) in [
        ("0,90,180", "gives 3 blade angles"),
        ("0,90,x,270", "\"x\" is not a number of degrees"),
        (
            "0,200,100,300",
            "blade_angle_deg[3] = 100 deg must be greater",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_dbtd"))
            .args([
                "simulate",
                "--duration",
                "0.1",
                "--blade-angles",
                list,
                "-q",
            ])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{list}: {stderr}");
        assert!(stderr.contains(needle), "{list}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
