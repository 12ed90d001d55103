//! The imposed-WOB drive: the bit carries W0, the rate of penetration follows from the rock.

use dbtd::model::{AxialDrive, ModelKind, Params, RPM, steady_drilling, steady_rop};
use dbtd::run::{RunConfig, Summary, simulate};

fn run(model: ModelKind, drive: AxialDrive, rpm: f64, w0: f64, duration: f64) -> Summary {
    let p = Params {
        model,
        axial_drive: drive,
        omega0: rpm * RPM,
        w0,
        ..Params::default()
    };
    simulate(p, RunConfig::new(duration), None, |_| {})
        .expect("run")
        .summary
}

#[test]
fn wob_mode_holds_w0_and_the_rop_rises_with_it() {
    for model in [ModelKind::Rgd, ModelKind::Dbtd] {
        let mut last_rop = 0.0;
        for w0 in [20e3, 50e3, 70e3] {
            let s = run(model, AxialDrive::Wob, 60.0, w0, 30.0);
            let wob = s.mean_wob_kn * 1e3;
            assert!(
                (wob - w0).abs() < 0.02 * w0,
                "{model:?} W0 {w0} N: mean WOB {wob} N"
            );
            assert!(
                s.mean_rop_m_per_h > 1.2 * last_rop,
                "{model:?} W0 {w0} N: ROP {} m/h after {last_rop}",
                s.mean_rop_m_per_h
            );
            last_rop = s.mean_rop_m_per_h;
            assert_eq!(s.axial_drive, "wob");
        }
    }
}

#[test]
fn rop_mode_wob_follows_the_hook_speed_not_w0() {
    // With the hook speed imposed, W0 only sets the spring's static stretch.
    let a = run(ModelKind::Rgd, AxialDrive::Rop, 60.0, 20e3, 30.0);
    let b = run(ModelKind::Rgd, AxialDrive::Rop, 60.0, 80e3, 30.0);
    assert!((a.mean_wob_kn - b.mean_wob_kn).abs() < 0.02 * a.mean_wob_kn);
    assert!((a.mean_rop_m_per_h - 18.0).abs() < 0.02 * 18.0);
}

#[test]
fn steady_wob_start_is_the_equilibrium_that_carries_w0() {
    let p = Params {
        axial_drive: AxialDrive::Wob,
        omega0: 60.0 * RPM,
        w0: 40e3,
        ..Params::default()
    };
    let (d, fz, tb) = steady_drilling(&p);
    assert!((fz - 40e3).abs() < 1e-6 * 40e3, "{fz}");
    assert!(d > 0.0 && d < p.d_ac);
    let v = steady_rop(&p);
    assert!((v - 4.0 * d * p.omega0 / std::f64::consts::TAU).abs() < 1e-15);
    // Beyond the depth-of-cut limit the rock takes the extra weight by the penalty
    // contact: the depth, and so the ROP, saturates at d_ac.
    let heavy = Params { w0: 120e3, ..p };
    let (d_heavy, fz_heavy, _) = steady_drilling(&heavy);
    assert!((fz_heavy - 120e3).abs() < 1e-6 * 120e3);
    assert!(d_heavy > p.d_ac && d_heavy < p.d_ac * 1.01, "{d_heavy}");
    // Teale's MSE in steady drilling: WOB / A + T omega / (A ROP).
    let a = std::f64::consts::PI * p.r * p.r;
    let mse = (fz / a + tb * p.omega0 / (a * v)) * 1e-6;
    let s = simulate(
        Params {
            model: ModelKind::Rgd,
            omega_kick: 0.0,
            ..p
        },
        RunConfig::new(4.0),
        None,
        |_| {},
    )
    .unwrap()
    .summary;
    let got = s.mse_mpa.unwrap();
    assert!((got - mse).abs() < 1e-3 * mse, "{got} vs {mse}");
    assert!((s.mean_rop_m_per_h - v * 3600.0).abs() < 1e-3 * v * 3600.0);
    assert!((s.mean_doc_mm_per_rev.unwrap() - 4.0 * d * 1e3).abs() < 1e-3 * 4.0 * d * 1e3);
}

#[test]
fn the_drill_string_holds_the_hook_load_like_the_core() {
    use dbtd::model::drill_string::{DrillString, StringConfig};
    use dbtd::model::{BitRock, Model};
    // One element under the held hook load follows the core's imposed-WOB model: the top
    // spring keeps its stretch, so the string delivers W0 to the bit at every step.
    let p = Params {
        axial_drive: AxialDrive::Wob,
        omega0: 60.0 * RPM,
        w0: 50e3,
        ..Params::default()
    };
    let mut model = Model::new(p).unwrap();
    let mut s = DrillString::new(StringConfig::from_params(&p, 1)).unwrap();
    assert_eq!(s.bit(), model.state().kin, "the same steady start");
    let mut bit = BitRock::new(p, s.bit().theta, s.bit().z);
    let mut contact = bit.evaluate(&s.bit());
    let mut worst = 0.0f64;
    for _ in 0..(3.0 / p.dt) as usize {
        let (f, t) = s.bit_drive();
        worst = worst.max((f - p.w0).abs());
        let k0 = s.bit();
        let loads = contact.resolve(k0.omega, k0.vz, f, t);
        s.step(&loads.into()).unwrap();
        let k1 = s.bit();
        bit.commit(&k0, &k1, &contact).unwrap();
        contact = bit.evaluate(&k1);
        model.step().unwrap();
    }
    assert!(
        worst < 1e-6,
        "the string's axial drive left W0 by {worst} N"
    );
    let (a, b) = (s.bit(), model.state().kin);
    assert!(
        (a.z - b.z).abs() < 1e-9 && (a.theta - b.theta).abs() < 1e-9,
        "{a:?} {b:?}"
    );
    let steady = 3.0 * steady_rop(&p);
    assert!(
        a.z > 0.5 * steady,
        "the bit drills: {} m in 3 s, steady {steady} m",
        a.z
    );
    // The hook follows the bit and carries the constant hook load (zero stretch here).
    assert!(s.hook_force().abs() < 1e-6, "{}", s.hook_force());
}
