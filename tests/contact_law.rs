//! The bit-rock interaction law (Eqs. 2-9, Table 1 of the paper, as read in docs/model.md)
//! checked against values derived by hand.
//!
//! Every expected value is written as the formula with the numbers of the default
//! parameters (Appendix B): r = 0.108 m, b = 0.100 m, eps = sigma = 30 MPa, zeta = 0.6,
//! mu = 0.6, gamma = 1, kappa = 14, l_am = 1.2 mm, l_lm = 2 mm, d_ac = 8 mm, d_lc = 2 mm,
//! k_p = 1e9 N/m, m = 42 t, zeta_p = 1, c_contact = 0. Most cases use one blade along +x
//! (e_n = (1, 0), e_t = (0, 1)), so that a normal force is Fx and a tangential one Fy.

use dbtd::model::{Contact, Kinematics, Loads, MAX_BLADES, Params};

/// Relative agreement to 1e-12 (the hand values are exact decimals; the code's products
/// round differently in the last bits).
fn close(have: f64, want: f64, what: &str) {
    let tol = 1e-12 * want.abs().max(1e-9);
    assert!(
        (have - want).abs() <= tol,
        "{what}: code gives {have}, hand value {want}"
    );
}

fn depths(values: &[f64], fill: f64) -> [f64; MAX_BLADES] {
    let mut d = [fill; MAX_BLADES];
    d[..values.len()].copy_from_slice(values);
    d
}

/// Moving forward and down: omega = 1 rad/s, vz = 1 mm/s, no lateral velocity.
fn drilling() -> Kinematics {
    Kinematics {
        omega: 1.0,
        vz: 1e-3,
        ..Kinematics::default()
    }
}

/// One blade along +x with axial depth `d_a` and no lateral wall.
fn axial_only(p: &Params, kin: &Kinematics, d_a: f64) -> Contact {
    Contact::evaluate(
        p,
        kin,
        &[[1.0, 0.0]],
        &depths(&[d_a], 0.0),
        &depths(&[], f64::NEG_INFINITY),
    )
}

/// One blade along `e` off bottom (axial depth -1 m) with lateral depth `d_l`.
fn lateral_only(p: &Params, kin: &Kinematics, e: [f64; 2], d_l: f64) -> Contact {
    Contact::evaluate(
        p,
        kin,
        &[e],
        &depths(&[-1.0], 0.0),
        &depths(&[d_l], f64::NEG_INFINITY),
    )
}

fn loads_moving(c: &Contact, kin: &Kinematics) -> Loads {
    // Moving: the drive does not matter.
    c.resolve(kin.omega, kin.vz, 1e9, 1e9)
}

#[test]
fn cutting_alone_without_wear_flat() {
    // kappa = 0 makes the wear-flat length l = min(kappa d, l_am) zero: pure cutting.
    let p = Params {
        kappa: 0.0,
        ..Params::default()
    };
    let kin = drilling();
    let c = axial_only(&p, &kin, 1e-3);
    // Eq. 2: F_z = zeta eps r d = 0.6 * 30e6 * 0.108 * 1e-3 = 1944 N.
    close(c.fz_cut, 1944.0, "axial cutting force");
    close(c.fz_fric, 0.0, "axial friction force");
    close(c.fz_pen, 0.0, "axial penalty force");
    // Eq. 8: T = 0.5 eps r^2 d = 0.5 * 30e6 * 0.108^2 * 1e-3 = 174.96 N m.
    close(c.t_cut, 174.96, "cutting torque");
    close(c.t_fric, 0.0, "friction torque");
    let l = loads_moving(&c, &kin);
    close(l.fz, 1944.0, "WOB");
    close(l.tb, 174.96, "TOB");
    // Eq. 4: the tangential cutting force eps r d = 30e6 * 0.108 * 1e-3 = 3240 N along
    // e_t = (0, 1); no normal force from axial cutting.
    close(l.fx, 0.0, "Fx");
    close(l.fy, 3240.0, "Fy");
    assert!(!l.held_rotation && !l.held_axial);
}

#[test]
fn cutting_plus_wear_flat_friction() {
    let p = Params::default();
    let kin = drilling();
    // d = 0.05 mm: l = kappa d = 14 * 5e-5 = 0.7 mm, below l_am = 1.2 mm.
    let c = axial_only(&p, &kin, 5e-5);
    // zeta eps r d = 0.6 * 30e6 * 0.108 * 5e-5 = 97.2 N.
    close(c.fz_cut, 97.2, "axial cutting force");
    // r l sigma = 0.108 * 7e-4 * 30e6 = 2268 N.
    close(c.fz_fric, 2268.0, "wear-flat contact force");
    // 0.5 eps r^2 d = 0.5 * 30e6 * 0.011664 * 5e-5 = 8.748 N m.
    close(c.t_cut, 8.748, "cutting torque");
    // 0.5 gamma mu sigma l r^2 = 0.5 * 1 * 0.6 * 30e6 * 7e-4 * 0.011664 = 73.4832 N m.
    close(c.t_fric, 73.4832, "friction torque");
    let l = loads_moving(&c, &kin);
    close(l.fz, 97.2 + 2268.0, "WOB");
    close(l.tb, 8.748 + 73.4832, "TOB");
    // Tangential: eps r d + gamma mu sigma l r = 162 + 0.6 * 30e6 * 7e-4 * 0.108 = 162 + 1360.8.
    close(l.fy, 162.0 + 1360.8, "Fy");
    close(l.fx, 0.0, "Fx");

    // d = 1 mm: the wear flat saturates at l_am = 1.2 mm (14 mm > 1.2 mm).
    let c = axial_only(&p, &kin, 1e-3);
    // r l_am sigma = 0.108 * 1.2e-3 * 30e6 = 3888 N; 0.5 mu sigma l_am r^2 = 125.9712 N m.
    close(c.fz_fric, 3888.0, "saturated wear-flat force");
    close(c.t_fric, 125.9712, "saturated friction torque");
    // zeta eps r d = 1944 N and 0.5 eps r^2 d = 174.96 N m as without the wear flat.
    close(c.fz_cut, 1944.0, "axial cutting force at 1 mm");
    close(c.t_cut, 174.96, "cutting torque at 1 mm");

    // Moving up (vz < 0): H(z_dot) = 0 removes the wear-flat terms, cutting remains.
    let up = Kinematics { vz: -1e-3, ..kin };
    let l = axial_only(&p, &up, 5e-5).resolve(up.omega, up.vz, 0.0, 0.0);
    close(l.fz, 97.2, "WOB moving up");
    close(l.tb, 8.748, "TOB moving up");
    close(l.fy, 162.0, "Fy moving up");

    // Off bottom (d < 0): nothing.
    let l = loads_moving(&axial_only(&p, &kin, -1e-4), &kin);
    assert_eq!([l.fx, l.fy, l.fz, l.tb], [0.0; 4]);
}

#[test]
fn axial_penalty_beyond_the_cutter_exposure() {
    let p = Params::default();
    let kin = Kinematics {
        vz: 5e-3,
        ..drilling()
    };
    // d = 9 mm > d_ac = 8 mm: cutting uses d_ac, the wear flat is saturated, and the
    // penalty is k_p (d - d_ac) + 2 zeta_p sqrt(k_p m) vz.
    let c = axial_only(&p, &kin, 9e-3);
    // 0.6 * 30e6 * 0.108 * 8e-3 = 15552 N; 0.5 * 30e6 * 0.011664 * 8e-3 = 1399.68 N m.
    close(c.fz_cut, 15552.0, "cutting force at d_ac");
    close(c.t_cut, 1399.68, "cutting torque at d_ac");
    // 1e9 * 1e-3 + 2 * sqrt(1e9 * 4.2e4) * 5e-3 = 1e6 + 2 * 6480740.698407860 * 5e-3.
    close(c.fz_pen, 1e6 + 64807.4069840786, "axial penalty");
    let l = loads_moving(&c, &kin);
    close(l.fz, 15552.0 + 3888.0 + 1e6 + 64807.4069840786, "WOB");
    // The penalty has no torque.
    close(l.tb, 1399.68 + 125.9712, "TOB");
    // Leaving the rock fast enough, the damped penalty would pull: it is cut at zero.
    let away = Kinematics { vz: -0.1, ..kin };
    // 1e6 - 2 * 6480740.7 * 0.1 < 0.
    assert_eq!(axial_only(&p, &away, 9e-3).fz_pen, 0.0);
    // The literal elastic collision (zeta_p = 0) is the spring alone.
    let literal = Params { zeta_p: 0.0, ..p };
    close(
        axial_only(&literal, &kin, 9e-3).fz_pen,
        1e6,
        "elastic penalty",
    );
}

#[test]
fn backward_rotation() {
    let p = Params::default();
    let kin = Kinematics {
        omega: -0.5,
        ..drilling()
    };
    let c = axial_only(&p, &kin, 5e-5);
    let l = c.resolve(kin.omega, kin.vz, 0.0, 0.0);
    // H(theta_dot) = 0 removes every cutting term; sign(theta_dot) = -1 turns the
    // friction torque and the tangential friction force against the backward motion:
    // F_z = r l sigma = 2268 N, T_b = -73.4832 N m, F_t = -1360.8 N.
    close(l.fz, 2268.0, "WOB turning backwards");
    close(l.tb, -73.4832, "TOB turning backwards");
    close(l.fy, -1360.8, "Fy turning backwards");
    close(l.fx, 0.0, "Fx turning backwards");
    assert!(!l.held_rotation);
}

#[test]
fn axial_stick_band_edges() {
    let p = Params::default();
    // At vz = 0 the factor H(z_dot) takes any value in [0, 1]: the static axial range is
    // [zeta eps r d, zeta eps r d + r l sigma] = [97.2, 97.2 + 2268] N (d = 0.05 mm).
    let kin = Kinematics {
        vz: 0.0,
        ..drilling()
    };
    let c = axial_only(&p, &kin, 5e-5);
    let l = c.resolve(kin.omega, 0.0, 0.0, 0.0);
    close(l.force_range[0], 97.2, "lower edge");
    close(l.force_range[1], 2365.2, "upper edge");

    // Just inside the lower edge: held, the factor is (F - 97.2) / 2268.
    let f = 97.2 + 0.01;
    let l = c.resolve(kin.omega, 0.0, f, 0.0);
    assert!(l.held_axial);
    assert_eq!(l.fz, f, "held: the rock takes exactly the drive");
    let s = 0.01 / 2268.0;
    close(
        l.tb,
        8.748 + s * 73.4832,
        "TOB with a partial friction factor",
    );
    close(
        l.fy,
        162.0 + s * 1360.8,
        "Fy with a partial friction factor",
    );
    // Just below it: released upwards, factor 0.
    let l = c.resolve(kin.omega, 0.0, 97.2 - 0.01, 0.0);
    assert!(!l.held_axial);
    close(l.fz, 97.2, "WOB released upwards");
    close(l.tb, 8.748, "TOB released upwards");
    // Just inside the upper edge: held, factor (2365.19 - 97.2) / 2268.
    let f = 2365.2 - 0.01;
    let l = c.resolve(kin.omega, 0.0, f, 0.0);
    assert!(l.held_axial);
    assert_eq!(l.fz, f);
    let s = (2365.19 - 97.2) / 2268.0;
    close(l.tb, 8.748 + s * 73.4832, "TOB near the upper edge");
    // Just above it: released downwards, factor 1.
    let l = c.resolve(kin.omega, 0.0, 2365.2 + 0.01, 0.0);
    assert!(!l.held_axial);
    close(l.fz, 2365.2, "WOB released downwards");
    close(l.tb, 8.748 + 73.4832, "TOB released downwards");
}

#[test]
fn torsional_stick_band_edges() {
    let p = Params::default();
    // At theta_dot = 0 (moving down, so H(z_dot) = 1) the cutting factor takes any value
    // in [0, 1] and the friction factor any in [-1, 1]: the static torque range is
    // [-0.5 mu sigma l r^2, 0.5 mu sigma l r^2 + 0.5 eps r^2 d] = [-73.4832, 82.2312] N m.
    let kin = Kinematics {
        omega: 0.0,
        ..drilling()
    };
    let c = axial_only(&p, &kin, 5e-5);
    let l = c.resolve(0.0, kin.vz, 0.0, 0.0);
    close(l.torque_range[0], -73.4832, "lower torque edge");
    close(l.torque_range[1], 82.2312, "upper torque edge");
    // The axial cutting force keeps H = 1 at zero speed: F_z = 97.2 + 2268 N.
    close(l.fz, 2365.2, "WOB while stuck");

    // Inside, above the friction part: friction factor 1, cutting factor (T - 73.4832) /
    // 8.748 (also on the tangential cutting force, 162 N).
    let l = c.resolve(0.0, kin.vz, 0.0, 80.0);
    assert!(l.held_rotation);
    assert_eq!(l.tb, 80.0);
    let s_c = (80.0 - 73.4832) / 8.748;
    close(l.fy, 1360.8 + s_c * 162.0, "Fy stuck near the upper edge");
    // Inside, within the friction part: cutting factor 0, friction factor T / 73.4832.
    let l = c.resolve(0.0, kin.vz, 0.0, 10.0);
    assert!(l.held_rotation);
    assert_eq!(l.tb, 10.0);
    close(l.fy, 10.0 / 73.4832 * 1360.8, "Fy stuck at a small torque");
    // Just above the upper edge: released forwards, every factor 1.
    let l = c.resolve(0.0, kin.vz, 0.0, 82.2312 + 0.01);
    assert!(!l.held_rotation);
    close(l.tb, 82.2312, "TOB released forwards");
    close(l.fy, 1522.8, "Fy released forwards");
    // Just below the lower edge: released backwards, friction factor -1.
    let l = c.resolve(0.0, kin.vz, 0.0, -73.4832 - 0.01);
    assert!(!l.held_rotation);
    close(l.tb, -73.4832, "TOB released backwards");
    close(l.fy, -1360.8, "Fy released backwards");

    // Both speeds zero: the axial factor is resolved first and scales the friction torque.
    // F = 97.2 + 0.5 * 2268 = 1231.2 N gives H(z_dot) = 0.5, so the torque range is
    // [-36.7416, 36.7416 + 8.748] N m.
    let l = c.resolve(0.0, 0.0, 1231.2, 40.0);
    assert!(l.held_axial && l.held_rotation);
    close(l.torque_range[0], -36.7416, "lower edge at half friction");
    close(l.torque_range[1], 45.4896, "upper edge at half friction");
    assert_eq!((l.fz, l.tb), (1231.2, 40.0));
    let s_c = (40.0 - 36.7416) / 8.748;
    close(
        l.fy,
        0.5 * 1360.8 + s_c * 162.0,
        "Fy with both factors partial",
    );
}

#[test]
fn lateral_contact_without_collision() {
    let p = Params::default();
    // Blade along +x, off bottom, lateral depth 0.05 mm (< d_lc = 2 mm): lateral wear flat
    // l = kappa d = 0.7 mm (< l_lm = 2 mm). Tip speed r omega + v_t = 0.108 m/s > 0 and
    // v_n = 0, so H(v_n) = 1.
    let kin = Kinematics {
        omega: 1.0,
        ..Kinematics::default()
    };
    let c = lateral_only(&p, &kin, [1.0, 0.0], 5e-5);
    let l = loads_moving(&c, &kin);
    // Normal: zeta eps b d + b l sigma = 0.6 * 30e6 * 0.1 * 5e-5 + 0.1 * 7e-4 * 30e6
    //       = 90 + 2100 N.
    close(l.fx, 90.0 + 2100.0, "normal force");
    // Tangential: eps b d + gamma mu b l sigma = 150 + 0.6 * 2100 = 150 + 1260 N.
    close(l.fy, 150.0 + 1260.0, "tangential force");
    // Torque at r: 0.108 * (150 + 1260) = 16.2 + 136.08 N m.
    close(l.tb, 16.2 + 136.08, "lateral torque");
    close(l.fz, 0.0, "no axial force off bottom");
    assert_eq!(c.pull[0], 0.0, "nothing beyond d_lc");

    // The same blade at 90 degrees (e_n = (0, 1), e_t = (-1, 0)): the forces rotate.
    let c = lateral_only(&p, &kin, [0.0, 1.0], 5e-5);
    let l = loads_moving(&c, &kin);
    close(l.fx, -1410.0, "Fx of a blade along +y");
    close(l.fy, 2190.0, "Fy of a blade along +y");

    // Moving away from the wall (v_n = -1 cm/s): H(v_n) = 0 removes the wear-flat force
    // and its friction; cutting remains (90 N, 150 N, 16.2 N m).
    let away = Kinematics { vx: -0.01, ..kin };
    let l = loads_moving(&lateral_only(&p, &away, [1.0, 0.0], 5e-5), &away);
    close(l.fx, 90.0, "normal force moving away");
    close(l.fy, 150.0, "tangential force moving away");
    close(l.tb, 16.2, "torque moving away");

    // Turning backwards (tip speed -0.108 m/s): no cutting, friction reversed:
    // F_n = 2100 N, F_t = -1260 N, T = -136.08 N m.
    let back = Kinematics { omega: -1.0, ..kin };
    let l = loads_moving(&lateral_only(&p, &back, [1.0, 0.0], 5e-5), &back);
    close(l.fx, 2100.0, "normal force turning backwards");
    close(l.fy, -1260.0, "tangential force turning backwards");
    close(l.tb, -136.08, "torque turning backwards");

    // Optional contact damping c_contact = 3e6 N s/m at v_n = 1 cm/s adds 3e4 N normal.
    let damped = Params {
        c_contact: 3e6,
        ..p
    };
    let into = Kinematics { vx: 0.01, ..kin };
    let l = loads_moving(&lateral_only(&damped, &into, [1.0, 0.0], 5e-5), &into);
    close(
        l.fx,
        90.0 + 2100.0 + 3e4,
        "normal force with contact damping",
    );
    // A wall that is not there (depth minus infinity) or not reached (negative) acts not.
    for d in [f64::NEG_INFINITY, -1e-6] {
        let l = loads_moving(&lateral_only(&p, &kin, [1.0, 0.0], d), &kin);
        assert_eq!([l.fx, l.fy, l.fz, l.tb], [0.0; 4], "depth {d}");
    }
}

#[test]
fn lateral_contact_with_collision() {
    let p = Params::default();
    // Lateral depth 2.5 mm > d_lc = 2 mm: cutting uses d_lc, the wear flat saturates at
    // l_lm = 2 mm (14 * 2.5 mm = 35 mm), and 0.5 mm beyond d_lc is a collision.
    let kin = Kinematics {
        omega: 1.0,
        vx: 0.01,
        ..Kinematics::default()
    };
    let c = lateral_only(&p, &kin, [1.0, 0.0], 2.5e-3);
    close(c.pull[0], 5e-4, "penetration beyond d_lc");
    let l = loads_moving(&c, &kin);
    // Cutting: zeta eps b d_lc = 0.6 * 30e6 * 0.1 * 2e-3 = 3600 N normal, eps b d_lc = 6000 N
    // tangential. Wear flat: b l_lm sigma = 0.1 * 2e-3 * 30e6 = 6000 N normal, friction
    // mu 6000 = 3600 N tangential. Collision: k_p 5e-4 + 2 zeta_p sqrt(k_p m) v_n
    // = 5e5 + 2 * sqrt(4.2e13) * 0.01 = 5e5 + 129614.8139681572 N.
    close(
        l.fx,
        3600.0 + 6000.0 + 5e5 + 129614.8139681572,
        "normal force with collision",
    );
    close(l.fy, 6000.0 + 3600.0, "tangential force with collision");
    // Torque at r = 0.108 m: 0.108 * 9600 = 1036.8 N m (the collision has no torque).
    close(l.tb, 1036.8, "torque with collision");

    // The literal elastic collision (zeta_p = 0): the spring alone, whatever v_n.
    let literal = Params { zeta_p: 0.0, ..p };
    let l = loads_moving(&lateral_only(&literal, &kin, [1.0, 0.0], 2.5e-3), &kin);
    close(
        l.fx,
        3600.0 + 6000.0 + 5e5,
        "normal force, elastic collision",
    );

    // Leaving the wall at 0.1 m/s the damped collision would pull (5e5 - 1296148 < 0): it
    // is cut at zero, and H(v_n) = 0 removes the wear flat; cutting remains.
    let away = Kinematics { vx: -0.1, ..kin };
    let l = loads_moving(&lateral_only(&p, &away, [1.0, 0.0], 2.5e-3), &away);
    close(l.fx, 3600.0, "normal force leaving the wall");
    close(l.fy, 6000.0, "tangential force leaving the wall");
}

#[test]
fn equal_blades_cancel_their_lateral_forces() {
    let p = Params::default();
    let kin = drilling();
    // Four blades at 0, 90, 180, 270 degrees with the same axial depth 0.05 mm: four times
    // the one-blade WOB and TOB, and the tangential forces cancel.
    let dirs = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
    let c = Contact::evaluate(
        &p,
        &kin,
        &dirs,
        &depths(&[5e-5; 4], 0.0),
        &depths(&[], f64::NEG_INFINITY),
    );
    let l = loads_moving(&c, &kin);
    close(l.fz, 4.0 * 2365.2, "WOB of four blades");
    close(l.tb, 4.0 * 82.2312, "TOB of four blades");
    assert!(l.fx.abs() < 1e-9 && l.fy.abs() < 1e-9, "{} {}", l.fx, l.fy);
}
