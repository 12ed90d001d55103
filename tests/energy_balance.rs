//! Energy checks over whole runs, derived from Eq. 1 and the interaction law, that use only
//! the model's public outputs and state.
//!
//! Eq. 1 with E = kinetic energy (m (vx^2 + vy^2 + vz^2) + J omega^2) / 2 plus the spring
//! energies (k_a s_a^2 + k_t s_t^2 + k_b (x^2 + y^2)) / 2, s_a = z - z_hook,
//! s_t = theta - phi, gives
//!   dE/dt = T_top omega0 + F_s v0 + W0 vz
//!           - (F_z vz + T_b omega + F_x vx + F_y vy)
//!           - c_a (vz - v0)^2 - c_t (omega - omega0)^2 - c_b (vx^2 + vy^2),
//! where T_top is the torque the string applies at the top drive and F_s the string's
//! force on the bit (`top_torque`, `string_force`): the work of the top drive, the hook and
//! the weight goes into the rock, the dampers and the stored energy.

use dbtd::model::{Model, Params, RPM, StartMode};

/// Stored energy of the string and bit, J.
fn stored(m: &Model) -> f64 {
    let p = m.params();
    let s = m.state();
    let k = s.kin;
    let kinetic =
        0.5 * p.m * (k.vx * k.vx + k.vy * k.vy + k.vz * k.vz) + 0.5 * p.j * k.omega * k.omega;
    let (sa, st) = (k.z - s.z_hook, k.theta - s.phi);
    let springs = 0.5 * (p.k_a * sa * sa + p.k_t * st * st + p.k_b * (k.x * k.x + k.y * k.y));
    kinetic + springs
}

#[derive(Default, Debug)]
struct Ledger {
    top_drive: f64,
    hook: f64,
    weight: f64,
    rock: f64,
    dampers: f64,
}

/// Runs `m` for `seconds` and books every step: each force as it acted during the step
/// (the outputs at the step's start) times the displacement at the step's mean velocity
/// (v_n + v_n+1) / 2, which books the change of kinetic energy of the scheme
/// v_n+1 = v_n + h a_n exactly; the top drive and the hook move at omega0 and v0.
fn book(m: &mut Model, seconds: f64) -> Ledger {
    let p = *m.params();
    let (omega0, v0, w0) = (p.omega0, p.v0, p.w0);
    let h = p.dt;
    let mut l = Ledger::default();
    for _ in 0..(seconds / h).round() as u64 {
        let o = m.outputs();
        let a = o.kin;
        m.step().expect("step");
        let b = m.state().kin;
        let mean = |u: f64, v: f64| 0.5 * (u + v) * h;
        let (dx, dy, dz, dth) = (
            mean(a.vx, b.vx),
            mean(a.vy, b.vy),
            mean(a.vz, b.vz),
            mean(a.omega, b.omega),
        );
        l.top_drive += o.top_torque * omega0 * h;
        l.hook += o.string_force * v0 * h;
        l.weight += w0 * dz;
        l.rock += o.wob * dz + o.tob * dth + o.fx * dx + o.fy * dy;
        l.dampers += p.c_a * (a.vz - v0) * (dz - v0 * h)
            + p.c_t * (a.omega - omega0) * (dth - omega0 * h)
            + p.c_b * (a.vx * dx + a.vy * dy);
    }
    l
}

#[test]
fn the_drives_work_goes_into_rock_dampers_and_storage() {
    // The default model at 40 r/min (stick-slip, backward whirl with collisions) and at
    // 120 r/min, 20 s each.
    for rpm in [40.0, 120.0] {
        let mut m = Model::new(Params {
            omega0: rpm * RPM,
            ..Params::default()
        })
        .unwrap();
        let e0 = stored(&m);
        let l = book(&mut m, 20.0);
        let de = stored(&m) - e0;
        let input = l.top_drive + l.hook + l.weight;
        let residual = input - (l.rock + l.dampers + de);
        eprintln!(
            "{rpm} r/min: input {input:.1} J (top drive {:.1}, hook {:.1}, weight {:.1}), rock {:.1}, \
             dampers {:.1}, stored {de:.1}, residual {residual:.3} J = {:.2e} of the input",
            l.top_drive,
            l.hook,
            l.weight,
            l.rock,
            l.dampers,
            residual / input
        );
        // The rock takes most of it. What the booking leaves (measured: 2.3e-6 of the
        // input at 40 r/min, 2.6e-7 at 120) comes from the string springs, booked at the
        // step's start, and the stops at zero speed; 1e-5 leaves a margin of four.
        assert!(l.rock > 0.9 * input, "{l:?}");
        assert!(l.dampers > 0.0, "{l:?}");
        assert!(
            residual.abs() < 1e-5 * input,
            "{rpm} r/min: residual {residual} J of {input} J ({l:?}, stored {de} J)"
        );
    }
}

#[test]
fn cutting_work_is_the_specific_energy_times_the_volume_cut() {
    // The torque of the cutting terms, 0.5 eps r^2 d per blade (Eq. 8), times the angle
    // turned is eps times the volume that blade removes (a sector of radius r and depth d
    // per radian: r^2 d / 2). Summed over the run this is eps pi r^2 times the mean
    // lowering of the bottom, read from the profile. Lateral cutting off, so that the
    // cutting torque is the axial one; 40 r/min from rest on a flat bottom, a violent start
    // into stick-slip with bit lift-off.
    let p = Params {
        lateral_cutting: false,
        x0: 0.0,
        start: StartMode::Rest,
        ..Params::default()
    };
    let mut m = Model::new(p).unwrap();
    let mean = |m: &Model| {
        let u = m.bit_rock().profile().unwrap().heights();
        u.iter().sum::<f64>() / u.len() as f64
    };
    let u0 = mean(&m);
    let (mut work, mut lifted, mut stuck) = (0.0, 0, 0);
    for _ in 0..(30.0 / p.dt).round() as u64 {
        let before = m.state().kin.theta;
        let t_cut = m.contact().t_cut;
        let d_a = m.outputs().d_a;
        lifted += (d_a[0] < 0.0) as u32;
        m.step().expect("step");
        let turned = m.state().kin.theta - before;
        assert!(turned >= 0.0, "this run turns forwards only");
        stuck += (turned == 0.0) as u32;
        work += t_cut * turned;
    }
    let volume = std::f64::consts::PI * p.r * p.r * (mean(&m) - u0);
    let want = p.eps * volume;
    eprintln!(
        "cutting work {work:.1} J, eps times volume {want:.1} J ({:.2e} apart); {stuck} steps stuck, {lifted} lifted",
        (work - want) / want
    );
    assert!(
        stuck > 100 && lifted > 100,
        "{stuck} stuck, {lifted} lifted"
    );
    // Measured 2.8e-4 apart: the depth is read at the node ahead of the blade, half a node
    // (1/3600 of the depth of cut) from where it is cut.
    assert!(
        (work - want).abs() < 1e-3 * want,
        "cutting work {work} J, eps times volume {want} J"
    );
}
