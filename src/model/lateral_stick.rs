//! The lateral sticking state (option `lateral_stick`): a rigid wall at the lateral cutting
//! limit, with the set-valued stick of the bit centre against it.
//!
//! With the option on, a blade whose lateral depth has reached the limit `d_lc` meets the
//! wall as a rigid body instead of the penalty spring of Eq. 9: the wall pushes back with
//! whatever normal reaction keeps the blade from moving deeper (never pulling), and resists
//! the centre sliding along it with up to `mu_w` times that reaction (Coulomb, `mu_w =
//! gamma mu`, the law's own lateral friction coefficient). Over one step of length h the
//! centre's velocity is resolved at the velocity level (no spring, so no energy is stored
//! in an overlap and handed back later):
//!
//! - `v_free = v + h G / m`, G the lateral force on the bit without the wall's reaction;
//! - if no blade at the limit sees `v_free` moving into the wall, the motion is free;
//! - if `v_free` lies in the wall's static range (the sum of the friction cones of the
//!   blades at the limit: `v_free . e >= 0` and `|v_free . t| <= mu_w v_free . e` for one
//!   blade), the centre **stops**: its velocity is exactly zero after the step. At rest
//!   (v = 0) this is `G` in that range: the centre is **held** while the force on it presses
//!   it into the wall within the friction cone, and **released** when the force leaves it,
//!   in the direction of the force (the set-valued stick of the rotation, in two
//!   dimensions). Moving, it is the rigid-body collision: a centre that hits the wall
//!   nearly head on stops there;
//! - otherwise the blade slides along the wall: the normal velocity into it is removed and
//!   the tangential one reduced by `mu_w` times it (an inelastic collision with sliding).
//!
//! While the rotation is held, the bit's face does not turn on the bottom: the friction of
//! its wear flats (the law's `gamma mu` times their axial force, the force whose torque
//! holds the rotation) then resists the centre's sliding too, with the same magnitude
//! static and sliding. It is applied first, implicitly (it stops the centre within the
//! step when it can), and a blade touching the wall meets it as a rigid wall (it cannot
//! cut without turning): the torsional stick leads to the lateral one.
//!
//! Pure functions of plane vectors (m/s, N, kg, s); the model supplies the blades.

/// How one step ends for the lateral motion of the bit centre at the wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// Lateral velocity of the centre after the step, m/s.
    pub v: [f64; 2],
    /// The centre was stopped (velocity exactly zero): the lateral sticking state.
    pub held: bool,
    /// Reaction of the wall on the bit over the step, N (zero when the motion is free).
    pub reaction: [f64; 2],
}

#[inline]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// `u` lies in the convex cone spanned by the friction cones of half-angle `atan(mu)` about
/// the unit normals `normals` (`u = 0` lies in every cone). In two dimensions it does when
/// one cone holds it, or when a generator lies less than half a turn counter-clockwise
/// from it and another less than half a turn clockwise, closer together than half a turn.
pub fn in_static_range(u: [f64; 2], normals: &[[f64; 2]], mu: f64) -> bool {
    if u == [0.0, 0.0] {
        return true;
    }
    let half = mu.atan();
    let (mut ccw, mut cw) = (f64::INFINITY, f64::NEG_INFINITY);
    for e in normals {
        // Angle from u to the normal, in (-pi, pi].
        let a = (u[0] * e[1] - u[1] * e[0]).atan2(dot(u, *e));
        if a.abs() <= half {
            return true;
        }
        for g in [a - half, a + half] {
            // Wrapped into (-pi, pi].
            let g = if g > std::f64::consts::PI {
                g - std::f64::consts::TAU
            } else if g <= -std::f64::consts::PI {
                g + std::f64::consts::TAU
            } else {
                g
            };
            if g > 0.0 {
                ccw = ccw.min(g);
            } else if g < 0.0 {
                cw = cw.max(g);
            } else {
                return true;
            }
        }
    }
    ccw - cw < std::f64::consts::PI
}

/// The centre's velocity after a step of `h` s from velocity `v` under the force `g` (N) on
/// a bit of mass `mass` (kg), with the blades against a rigid wall pointing along the unit
/// `normals` (from the centre toward the wall), the wall's friction coefficient `mu` and
/// the static and sliding friction `face` (N) of a bit face that does not turn (0 when it
/// turns); see the module documentation.
pub fn resolve(
    v: [f64; 2],
    g: [f64; 2],
    mass: f64,
    h: f64,
    normals: &[[f64; 2]],
    mu: f64,
    face: f64,
) -> Resolution {
    // The same expression as the free update of the bit node, so that a free step is
    // bitwise the step without the wall.
    let vf = [v[0] + h * g[0] / mass, v[1] + h * g[1] / mass];
    let reaction = |v1: [f64; 2]| [mass * (v1[0] - vf[0]) / h, mass * (v1[1] - vf[1]) / h];
    // The face's friction first (implicit Coulomb: it stops the centre within the step if
    // it can, else takes its full value off the speed), then the walls.
    let (vf, face_stop) = if face > 0.0 {
        let speed = vf[0].hypot(vf[1]);
        let dv = h * face / mass;
        if speed <= dv {
            ([0.0; 2], true)
        } else {
            let k = 1.0 - dv / speed;
            ([vf[0] * k, vf[1] * k], false)
        }
    } else {
        (vf, false)
    };
    if normals.iter().all(|e| dot(vf, *e) <= 0.0) {
        return Resolution {
            v: vf,
            held: face_stop,
            reaction: reaction(vf),
        };
    }
    let stop = Resolution {
        v: [0.0; 2],
        held: true,
        reaction: reaction([0.0; 2]),
    };
    if in_static_range(vf, normals, mu) {
        return stop;
    }
    // Sliding along the wall of one blade, if that leaves every other blade at its limit
    // not moving into the wall.
    let scale = vf[0].abs() + vf[1].abs();
    for e in normals {
        let vn = dot(vf, *e);
        if vn <= 0.0 {
            continue;
        }
        let t = [-e[1], e[0]];
        let vt = dot(vf, t);
        let slid = vt.signum() * (vt.abs() - mu * vn).max(0.0);
        let v1 = [slid * t[0], slid * t[1]];
        if normals.iter().all(|o| dot(v1, *o) <= 1e-12 * scale) {
            return Resolution {
                v: v1,
                held: false,
                reaction: reaction(v1),
            };
        }
    }
    // Wedged between blades at their limits: the centre stops.
    stop
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_static_range_of_one_blade_is_its_friction_cone() {
        let e = [[1.0, 0.0]];
        assert!(in_static_range([1.0, 0.5], &e, 0.6));
        assert!(in_static_range([1.0, -0.59], &e, 0.6));
        assert!(!in_static_range([1.0, 0.61], &e, 0.6));
        assert!(!in_static_range([-1.0, 0.0], &e, 0.6));
        assert!(in_static_range([0.0, 0.0], &e, 0.6));
    }

    #[test]
    fn two_blades_span_the_cone_between_them() {
        // Normals 90 degrees apart, frictionless: the quarter plane between them.
        let e = [[1.0, 0.0], [0.0, 1.0]];
        assert!(in_static_range([1.0, 1.0], &e, 0.0));
        assert!(in_static_range([1.0, 1e-3], &e, 0.0));
        assert!(!in_static_range([1.0, -1e-3], &e, 0.0));
        assert!(!in_static_range([-1.0, -1.0], &e, 0.0));
        // Opposite normals: frictionless, only forces along the normals are held; with
        // friction the two cones sum to the whole plane (the bit is jammed between rigid
        // walls), so a force along the walls is held too.
        let o = [[1.0, 0.0], [-1.0, 0.0]];
        assert!(in_static_range([1.0, 0.0], &o, 0.0));
        assert!(in_static_range([-1.0, 0.0], &o, 0.0));
        assert!(!in_static_range([0.0, 1.0], &o, 0.0));
        assert!(!in_static_range([1.0, 1e-3], &o, 0.0));
        assert!(in_static_range([1.0, 0.5], &o, 0.6));
        assert!(in_static_range([0.0, 1.0], &o, 0.6));
        assert!(in_static_range([-0.2, -1.0], &o, 0.6));
    }

    #[test]
    fn a_head_on_collision_stops_and_a_glancing_one_slides() {
        let e = [[1.0, 0.0]];
        let r = resolve([0.3, 0.1], [0.0; 2], 1.0, 1e-3, &e, 0.6, 0.0);
        assert_eq!((r.v, r.held), ([0.0, 0.0], true));
        let r = resolve([0.3, 0.5], [0.0; 2], 1.0, 1e-3, &e, 0.6, 0.0);
        assert!(!r.held);
        assert_eq!(r.v[0], 0.0);
        assert!((r.v[1] - (0.5 - 0.6 * 0.3)).abs() < 1e-15, "{:?}", r.v);
        // Moving away from the wall: free, bitwise the update without it.
        let r = resolve([-0.3, 0.5], [2.0, 0.0], 4.0, 1e-3, &e, 0.6, 0.0);
        assert_eq!(r.v, [-0.3 + 1e-3 * 2.0 / 4.0, 0.5]);
        assert!(!r.held);
    }

    #[test]
    fn the_face_friction_stops_a_slow_centre_and_brakes_a_fast_one() {
        // 1 kg, 1 ms, 100 N: 0.1 m/s per step.
        let r = resolve([0.05, 0.05], [0.0; 2], 1.0, 1e-3, &[], 0.6, 100.0);
        assert_eq!((r.v, r.held), ([0.0; 2], true));
        let r = resolve([0.3, 0.4], [0.0; 2], 1.0, 1e-3, &[], 0.6, 100.0);
        assert!(!r.held);
        assert!((r.v[0] - 0.3 * 0.8).abs() < 1e-15 && (r.v[1] - 0.4 * 0.8).abs() < 1e-15);
        // At rest: held while the force is within the friction, released beyond it.
        let r = resolve([0.0; 2], [60.0, 80.0], 1.0, 1e-3, &[], 0.6, 100.0);
        assert_eq!((r.v, r.held), ([0.0; 2], true));
        let r = resolve([0.0; 2], [60.0, 81.0], 1.0, 1e-3, &[], 0.6, 100.0);
        assert!(!r.held && r.v[1] > 0.0);
    }
}
