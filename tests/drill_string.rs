//! The multi-element drill string (`dbtd::model::drill_string`): one element against the
//! core's own string, wave travel, static stretch, energy, stick, snapshots, refusals.

use dbtd::model::drill_string::{
    BitLoads, Build, DrillString, DrillStringError, Section, StaticRanges, StringConfig,
};
use dbtd::model::{BitRock, Contact, Kinematics, Model, ModelKind, Params, RPM, StartMode};

fn bits(k: &Kinematics) -> [u64; 8] {
    [k.x, k.y, k.z, k.theta, k.vx, k.vy, k.vz, k.omega].map(f64::to_bits)
}

/// Steps the string with the bit-rock law fed through, as Model::step does; returns the
/// number of steps the bit was stuck.
fn coupled_steps(
    s: &mut DrillString,
    bit: &mut BitRock,
    contact: &mut Contact,
    mut each: impl FnMut(&DrillString),
    steps: usize,
) -> usize {
    let mut stuck = 0;
    for _ in 0..steps {
        let (f, t) = s.bit_drive();
        let k0 = s.bit();
        let loads = contact.resolve(k0.omega, k0.vz, f, t);
        s.step(&loads.into()).expect("string step");
        let k1 = s.bit();
        *contact = bit.commit(&k0, &k1, contact).expect("commit");
        stuck += (k1.omega == 0.0) as usize;
        each(s);
    }
    stuck
}

fn one_element_matches(p: Params, seconds: f64) -> usize {
    let mut model = Model::new(p).unwrap();
    let mut s = DrillString::new(StringConfig::from_params(&p, 1)).unwrap();
    assert_eq!(s.substeps(), 1);
    assert_eq!(bits(&s.bit()), bits(&model.state().kin), "initial state");
    let mut bit = BitRock::new(p, s.bit().theta, s.bit().z);
    let mut contact = bit.evaluate(&s.bit());
    let steps = (seconds / p.dt).round() as usize;
    let mut n = 0;
    let stuck = coupled_steps(
        &mut s,
        &mut bit,
        &mut contact,
        |s| {
            model.step().unwrap();
            n += 1;
            let m = model.state();
            assert_eq!(bits(&s.bit()), bits(&m.kin), "bit state after step {n}");
            assert_eq!(s.state().phi.to_bits(), m.phi.to_bits());
            assert_eq!(s.state().z_hook.to_bits(), m.z_hook.to_bits());
            assert_eq!(s.time().to_bits(), model.time().to_bits());
            let o = model.outputs();
            assert_eq!(s.top_torque().to_bits(), o.top_torque.to_bits());
        },
        steps,
    );
    assert_eq!(n, steps);
    stuck
}

#[test]
fn one_element_is_the_core_string_bitwise_with_stick_slip() {
    let p = Params {
        omega0: 20.0 * RPM,
        ..Params::default()
    };
    // The comparison must pass through stuck phases: 290 stuck steps in these 16 s since
    // session 11 (the table sine moved this chaotic run; over 1000 before it).
    let stuck = one_element_matches(p, 16.0);
    assert!(stuck > 100, "the case must stick-slip: {stuck} stuck steps");
}

#[test]
fn one_element_is_the_core_string_bitwise_baseline_rgd_and_rest() {
    one_element_matches(Params::default(), 3.0);
    one_element_matches(
        Params {
            model: ModelKind::Rgd,
            omega0: 30.0 * RPM,
            ..Params::default()
        },
        3.0,
    );
    one_element_matches(
        Params {
            start: StartMode::Rest,
            ..Params::default()
        },
        2.0,
    );
}

fn undamped(mut s: Section) -> Section {
    s.tau_axial = 0.0;
    s.tau_torsional = 0.0;
    s
}

/// Time at which the bit node first exceeds `level` after a step of the top drive (or the
/// hook) from rest, with the bit free.
fn first_arrival(config: StringConfig, torsional: bool, level: f64) -> f64 {
    let mut s = DrillString::new(config).unwrap();
    if torsional {
        s.set_inputs(1.0, 0.0, 0.0).unwrap();
    } else {
        s.set_inputs(0.0, 1.0, 0.0).unwrap();
    }
    let free = BitLoads::default();
    while s.time() < 5.0 {
        s.step(&free).unwrap();
        let b = s.bit();
        if (if torsional { b.omega } else { b.vz }) > level {
            return s.time();
        }
    }
    panic!("no arrival within 5 s");
}

#[test]
fn waves_travel_the_string_at_the_material_speeds() {
    let pipe = undamped(Section::drill_pipe(4000.0));
    let p = Params {
        start: StartMode::Rest,
        x0: 0.0,
        ..Params::default()
    };
    let config = StringConfig::from_sections(&p, vec![pipe], 200);
    // A step of speed reaches the free end and doubles there: half the doubled speed
    // marks the front.
    let t_tors = first_arrival(config.clone(), true, 1.0);
    let expected = 4000.0 / pipe.torsional_wave_speed();
    assert!(
        (t_tors / expected - 1.0).abs() < 0.02,
        "torsional front at {t_tors} s, L / sqrt(G / rho) = {expected} s"
    );
    let t_ax = first_arrival(config, false, 1.0);
    let expected = 4000.0 / pipe.axial_wave_speed();
    assert!(
        (t_ax / expected - 1.0).abs() < 0.02,
        "axial front at {t_ax} s, L / sqrt(E / rho) = {expected} s"
    );
}

fn realistic(n: u32, p: &Params) -> StringConfig {
    StringConfig::from_sections(
        p,
        vec![Section::drill_pipe(4000.0), Section::collars(200.0)],
        n,
    )
}

#[test]
fn static_stretch_under_w0_is_the_series_compliance() {
    let p = Params {
        start: StartMode::Rest,
        x0: 0.0,
        ..Params::default()
    };
    let mut config = realistic(20, &p);
    if let Build::Sections(s) = &mut config.build {
        for sec in s.iter_mut() {
            sec.mud_axial = 150.0; // settles the first axial mode within seconds
        }
    }
    let mut s = DrillString::new(config).unwrap();
    let w0 = 5e4;
    s.set_inputs(0.0, 0.0, w0).unwrap();
    let free = BitLoads::default();
    s.advance_to(30.0, &free).unwrap();
    let pipe = Section::drill_pipe(4000.0);
    let collars = Section::collars(200.0);
    let compliance = 4000.0 / (pipe.young * pipe.area()) + 200.0 / (collars.young * collars.area());
    let stretch = s.bit().z - s.state().z_hook;
    assert!(
        (stretch / (w0 * compliance) - 1.0).abs() < 1e-4,
        "stretch {stretch} m, W0 sum L / (E A) = {} m",
        w0 * compliance
    );
    assert!((s.elements().axial_stiffness() * compliance - 1.0).abs() < 1e-12);
}

#[test]
fn sections_keep_their_mass_and_inertia() {
    let p = Params::default();
    let pipe = Section::drill_pipe(4000.0);
    let collars = Section::collars(200.0);
    let total_m = pipe.density * pipe.area() * 4000.0 + collars.density * collars.area() * 200.0;
    let total_j = pipe.density * pipe.polar_moment() * 4000.0
        + collars.density * collars.polar_moment() * 200.0;
    for n in [1, 7, 20, 333] {
        let e = DrillString::new(realistic(n, &p))
            .unwrap()
            .elements()
            .clone();
        // The top drive carries the upper half of the first element (pipe for n > 1).
        let (top_m, top_j) = if n == 1 {
            (0.5 * total_m, 0.5 * total_j)
        } else {
            let l = 4200.0 / n as f64;
            (
                0.5 * pipe.density * pipe.area() * l,
                0.5 * pipe.density * pipe.polar_moment() * l,
            )
        };
        let m: f64 = e.mass.iter().sum();
        let j: f64 = e.inertia.iter().sum();
        assert!(((m + top_m) / total_m - 1.0).abs() < 1e-9, "n = {n}");
        assert!(((j + top_j) / total_j - 1.0).abs() < 1e-9, "n = {n}");
        // Series compliance independent of n.
        let c = 4000.0 / (pipe.shear * pipe.polar_moment())
            + 200.0 / (collars.shear * collars.polar_moment());
        assert!((e.torsional_stiffness() * c - 1.0).abs() < 1e-9, "n = {n}");
    }
}

#[test]
fn energy_is_accounted_for() {
    let p = Params {
        start: StartMode::Rest,
        x0: 1e-3,
        ..Params::default()
    };
    let mut s = DrillString::new(realistic(20, &p)).unwrap();
    s.set_inputs(60.0 * RPM, 0.01, 5e4).unwrap();
    let e0 = s.stored_energy();
    // A bit load that depends on the bit's motion (viscous rock), with a lateral spring.
    for _ in 0..20_000 {
        let b = s.bit();
        let loads = BitLoads {
            fx: 1e5 * b.x,
            fy: 1e5 * b.y,
            fz: 1e6 * b.vz,
            tb: 800.0 * b.omega,
            ..BitLoads::default()
        };
        s.step(&loads).unwrap();
    }
    let f = s.energy_flows();
    let input = f.top + f.weight;
    let balance = s.stored_energy() - e0 - (input - f.rock - f.dissipated);
    assert!(f.rock > 0.0 && f.dissipated > 0.0 && input > 0.0);
    assert!(
        balance.abs() < 2e-3 * input,
        "energy balance off by {balance} J of {input} J put in ({f:?})"
    );
}

#[test]
fn held_bit_stays_put_while_the_string_winds_up() {
    let p = Params::default();
    let mut s = DrillString::new(realistic(50, &p)).unwrap();
    // Hold from a standstill: set the bit speeds to zero through a stop first.
    let stop = BitLoads {
        tb: 1e9,
        fz: 1e12,
        ..BitLoads::default()
    };
    s.advance_to(0.001, &stop).unwrap();
    let b = s.bit();
    assert_eq!(
        (b.omega, b.vz),
        (0.0, 0.0),
        "a bit speed reaching zero is held"
    );
    let held = BitLoads {
        held_rotation: true,
        held_axial: true,
        ..BitLoads::default()
    };
    let top0 = s.top_torque();
    // The stop travels up the string and back (2 x 1.3 s) before the top feels it.
    s.advance_to(3.0, &held).unwrap();
    let b1 = s.bit();
    assert_eq!((b1.omega, b1.vz), (0.0, 0.0));
    assert_eq!((b1.theta, b1.z), (b.theta, b.z));
    assert!(
        s.top_torque() > top0 + 1.0,
        "the string winds up above the held bit"
    );
}

#[test]
fn snapshots_round_trip_and_refuse_other_bytes() {
    let p = Params::default();
    let mut a = DrillString::new(realistic(30, &p)).unwrap();
    let loads = BitLoads {
        tb: 1500.0,
        fz: 4e4,
        ..BitLoads::default()
    };
    a.advance_to(0.1, &loads).unwrap();
    let bytes = a.save_state();
    let mut b = DrillString::load_state(&bytes).unwrap();
    a.advance_to(0.2, &loads).unwrap();
    b.advance_to(0.2, &loads).unwrap();
    assert_eq!(bits(&a.bit()), bits(&b.bit()));
    assert_eq!(a.state(), b.state());
    let mut bad = bytes.clone();
    bad[40] ^= 1;
    assert!(DrillString::load_state(&bad).is_err());
    assert!(DrillString::load_state(&bytes[..bytes.len() - 1]).is_err());
    let model = Model::new(p).unwrap().save_state();
    let e = DrillString::load_state(&model).unwrap_err();
    assert!(e.to_string().contains("kind"), "{e}");
}

#[test]
fn bad_parameters_and_inputs_are_refused_with_messages() {
    let p = Params::default();
    let msg = |c: StringConfig| DrillString::new(c).unwrap_err().to_string();
    let mut c = realistic(0, &p);
    assert!(msg(c.clone()).contains("n_elements"));
    c.n_elements = 20_000;
    assert!(msg(c.clone()).contains("n_elements"));
    c.n_elements = 10;
    if let Build::Sections(s) = &mut c.build {
        s[1].id = s[1].od;
    }
    let m = msg(c.clone());
    assert!(m.contains("section 2 inner diameter"), "{m}");
    let mut c = realistic(10, &p);
    if let Build::Sections(s) = &mut c.build {
        s[0].density = -1.0;
    }
    assert!(msg(c).contains("section 1 density"));
    let mut c = realistic(10, &p);
    c.dt = f64::NAN;
    assert!(msg(c).contains("dt"));
    let mut c = realistic(10, &p);
    c.build = Build::Sections(vec![]);
    assert!(msg(c).contains("sections"));
    // Too stiff: 10000 elements of 0.42 m need far more than 1000 sub-steps of 1 ms.
    let mut c = realistic(10_000, &p);
    c.dt = 1e-3;
    let e = DrillString::new(c).unwrap_err();
    assert!(matches!(e, DrillStringError::TooStiff { .. }));
    assert!(e.to_string().contains("sub-steps"), "{e}");

    let mut s = DrillString::new(realistic(10, &p)).unwrap();
    assert!(s.set_inputs(f64::NAN, 0.0, 0.0).is_err());
    let before = s.state().clone();
    let nan = BitLoads {
        tb: f64::NAN,
        ..BitLoads::default()
    };
    assert!(
        s.advance_to(0.01, &nan)
            .unwrap_err()
            .to_string()
            .contains("TOB")
    );
    assert!(s.advance_to(-1.0, &BitLoads::default()).is_err());
    // A target 1e300 s away is refused at once (it looped for ever before).
    let e = s.advance_to(1e300, &BitLoads::default()).unwrap_err();
    assert!(matches!(e, DrillStringError::TooManySteps { .. }), "{e}");
    assert_eq!(s.state(), &before);
    assert_eq!(s.time(), 0.0);
}

#[test]
fn a_non_finite_step_keeps_the_state() {
    let p = Params {
        start: StartMode::Rest,
        ..Params::default()
    };
    let mut c = StringConfig::from_params(&p, 3);
    if let Build::Lumped(l) = &mut c.build {
        l.m = 1e-6;
        l.k_a = 1e-9;
        l.c_a = 0.0;
    }
    let mut s = DrillString::new(c).unwrap();
    let before = s.state().clone();
    let huge = BitLoads {
        fz: -f64::MAX,
        ..BitLoads::default()
    };
    let e = s.advance_to(p.dt, &huge).unwrap_err();
    assert!(matches!(e, DrillStringError::NonFinite { .. }), "{e}");
    assert_eq!(s.state(), &before);
    assert_eq!(s.time(), 0.0);
}

/// The realistic string coupled to the bit-rock interaction in Rust (no FMU): stick-slip
/// grows in the coupled system at a speed where the steady state is unstable (the first
/// stick comes after about 27 s at 20 r/min).
#[test]
fn realistic_string_on_the_bit_rock_law_stick_slips() {
    let p = Params {
        omega0: 20.0 * RPM,
        lateral_cutting: false,
        ..Params::default()
    };
    let mut s = DrillString::new(realistic(20, &p)).unwrap();
    let mut bit = BitRock::new(p, s.bit().theta, s.bit().z);
    let mut contact = bit.evaluate(&s.bit());
    let stuck = coupled_steps(&mut s, &mut bit, &mut contact, |_| {}, 160_000);
    assert!(stuck > 1000, "stuck steps {stuck} of 160000");
}

/// The appendix-B string at rest (bit stopped, springs relaxed) with the top drive at
/// `rpm`.
fn at_rest(rpm: f64) -> DrillString {
    let p = Params {
        start: StartMode::Rest,
        x0: 0.0,
        ..Params::default()
    };
    let mut s = DrillString::new(StringConfig::from_params(&p, 1)).unwrap();
    s.set_inputs(rpm * RPM, 0.0, 0.0).unwrap();
    s
}

/// BitRock's stick contract with the static ranges: a bit at rest whose drive lies within
/// the range stays held even when the loads handed over are those of a moving bit (a
/// Jacobi master gives the loads of the previous communication point): the string must
/// not apply a kinetic torque to a bit at rest and turn it backward.
#[test]
fn a_bit_at_rest_within_the_static_range_is_held_whatever_stale_loads_say() {
    let mut s = at_rest(0.0);
    let stale = BitLoads {
        fz: 0.0,
        tb: 3000.0, // the kinetic torque of the bit before it stopped
        held_rotation: false,
        held_axial: true,
        ranges: Some(StaticRanges {
            torque: [-500.0, 3000.0],
            force: [-1e5, 1e5],
        }),
        ..BitLoads::default()
    };
    s.advance_to(0.01, &stale).unwrap();
    assert_eq!(
        s.bit().omega,
        0.0,
        "held: the drive (0) is within [-500, 3000]"
    );
    assert_eq!(s.bit().theta, 0.0);
    // Without the ranges the stale kinetic torque turns the bit backward (the old flicker).
    let mut old = at_rest(0.0);
    let flags_only = BitLoads {
        ranges: None,
        ..stale
    };
    old.advance_to(0.01, &flags_only).unwrap();
    assert!(old.bit().omega < 0.0);
}

/// Within one communication step the string applies the contract at every internal
/// step: a held bit is released as soon as its drive leaves the static range (with the
/// range's bound as the rock's torque), not one communication step later.
#[test]
fn a_held_bit_is_released_within_the_call_when_the_drive_leaves_the_range() {
    let held = BitLoads {
        held_rotation: true,
        held_axial: true,
        ranges: Some(StaticRanges {
            torque: [-100.0, 100.0],
            force: [-1e5, 1e5],
        }),
        ..BitLoads::default()
    };
    // The top drive at 40 r/min winds the spring (690 N m/rad): 100 N m after 0.035 s.
    let mut s = at_rest(40.0);
    s.advance_to(0.1, &held).unwrap();
    let k = s.bit();
    assert!(
        k.omega > 0.0 && k.theta > 0.0,
        "released within the call: {k:?}"
    );
    // With the flags alone the bit is held for the whole call.
    let mut old = at_rest(40.0);
    old.advance_to(
        0.1,
        &BitLoads {
            ranges: None,
            ..held
        },
    )
    .unwrap();
    assert_eq!(old.bit().omega, 0.0);
}

/// The axial motion follows the same contract: held while the axial drive lies within
/// the range, released (downward, against the range's upper bound) when it exceeds it.
#[test]
fn the_axial_motion_is_held_within_its_range_and_released_beyond_it() {
    let mut s = at_rest(0.0);
    let loads = |f_max| BitLoads {
        fz: 9e9, // a stale load that is not the rock's at rest
        held_rotation: true,
        ranges: Some(StaticRanges {
            torque: [-100.0, 100.0],
            force: [0.0, f_max],
        }),
        ..BitLoads::default()
    };
    s.set_inputs(0.0, 0.0, 5e4).unwrap();
    s.advance_to(0.01, &loads(6e4)).unwrap();
    assert_eq!(
        (s.bit().vz, s.bit().z),
        (0.0, 0.0),
        "W0 = 50 kN within [0, 60 kN]"
    );
    s.advance_to(0.02, &loads(4e4)).unwrap();
    assert!(s.bit().vz > 0.0, "W0 beyond 40 kN drives the bit down");
}

/// A bit bounce that grows without bound (as libcosim's one-step-late loads made it at
/// 1 ms and 20 r/min, to 1e11 m) stops the string with an error instead of running on
/// with a finite but meaningless state; the state is kept.
#[test]
fn an_axial_runaway_is_an_error_not_a_number() {
    let mut s = at_rest(0.0);
    // A rock that pushes the bit up with 1 MN: the bit leaves the hook by metres.
    let lift = BitLoads {
        fz: 1e6,
        ..BitLoads::default()
    };
    let e = s.advance_to(10.0, &lift).unwrap_err();
    let DrillStringError::AxialRunaway { time, stretch } = e else {
        panic!("{e}")
    };
    assert!(stretch < -1.0 && time < 10.0, "{e}");
    assert!(e.to_string().contains("grows without bound"), "{e}");
    assert!((s.bit().z - s.state().z_hook).abs() <= 1.0 + 1e-12);
    assert!((s.time() - time).abs() < 1e-9);
}

/// Found from outside (session 14), as for the core (tests/limits.rs): a steady start out
/// of reach (5 r/min under 18 m/h) is refused when the string is made, not by its first
/// step; from rest the same string runs.
#[test]
fn a_steady_start_out_of_reach_is_refused_when_the_string_is_made() {
    let p = Params {
        omega0: 5.0 * RPM,
        ..Params::default()
    };
    for n in [1, 8] {
        match DrillString::new(StringConfig::from_params(&p, n)) {
            Err(e @ DrillStringError::SteadyStartOutOfReach { .. }) => {
                let msg = e.to_string();
                assert!(
                    msg.contains("(5 r/min)") && msg.contains("start from rest"),
                    "{msg}"
                );
            }
            Err(e) => panic!("{n} elements: {e}"),
            Ok(_) => panic!("{n} elements: made"),
        }
        let rest = Params {
            start: StartMode::Rest,
            ..p
        };
        assert!(DrillString::new(StringConfig::from_params(&rest, n)).is_ok());
        let fine = Params {
            omega0: 40.0 * RPM,
            ..p
        };
        assert!(DrillString::new(StringConfig::from_params(&fine, n)).is_ok());
    }
}
