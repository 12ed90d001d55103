//! One step of the bit node: the semi-implicit Euler update of the bit's axial, torsional
//! and lateral motion under the string's drive and the rock's loads, with the stick rules
//! (a held speed stays zero, a speed that would change sign stops at zero).
//!
//! It is the one copy of that update: [`super::Model`] (the paper's single element) and
//! [`super::DrillString`] (its bottom node) both call [`step`], so that one element of the
//! drill string is the core's string bitwise by construction.

use super::contact::{Kinematics, Loads};

/// The lateral spring, damper and mass of the bit node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LateralSupport {
    /// Lateral stiffness, N/m.
    pub k: f64,
    /// Lateral damping, N s/m.
    pub c: f64,
    /// Mass of the lateral motion, kg.
    pub mass: f64,
}

/// The bit node's inertia.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BitNode {
    /// Axial mass, kg.
    pub mass: f64,
    /// Moment of inertia, kg m^2.
    pub inertia: f64,
    /// The lateral motion, if the node has one (DBTD; RGD keeps the bit on the axis).
    pub lateral: Option<LateralSupport>,
}

/// What acts on the bit node over one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NodeLoads {
    /// Axial force of the string on the bit, down, N (W0 included).
    pub f_drive: f64,
    /// Torque of the string on the bit, N m.
    pub t_drive: f64,
    /// Lateral force of the bit on the rock, N.
    pub fx: f64,
    /// Lateral force of the bit on the rock, N.
    pub fy: f64,
    /// Axial force of the bit on the rock, N.
    pub fz: f64,
    /// Torque of the bit on the rock, N m.
    pub tb: f64,
    /// The rotation is held at zero speed.
    pub held_rotation: bool,
    /// The axial motion is held at zero speed.
    pub held_axial: bool,
}

impl NodeLoads {
    /// The resolved rock loads `l` with the string's drive `f_drive` (N), `t_drive` (N m).
    #[inline]
    pub fn from_loads(l: &Loads, f_drive: f64, t_drive: f64) -> NodeLoads {
        NodeLoads {
            f_drive,
            t_drive,
            fx: l.fx,
            fy: l.fy,
            fz: l.fz,
            tb: l.tb,
            held_rotation: l.held_rotation,
            held_axial: l.held_axial,
        }
    }
}

/// A speed after a step of `h` s at acceleration `a`: a held speed stays zero; one that
/// would change sign stops at zero; one at zero moves off in the direction of `a`.
#[inline]
pub fn advance_speed(v: f64, a: f64, held: bool, h: f64) -> f64 {
    if held {
        return 0.0;
    }
    let v1 = v + h * a;
    if v != 0.0 && v1 * v <= 0.0 { 0.0 } else { v1 }
}

/// The bit's kinematics after a step of `h` s from `k0`: speeds from the forces at the
/// start of the step, then positions from the new speeds. Without lateral support the
/// lateral state is left as it is.
#[inline]
pub fn step(k0: &Kinematics, node: &BitNode, l: &NodeLoads, h: f64) -> Kinematics {
    let mut k1 = *k0;
    k1.vz = advance_speed(k0.vz, (l.f_drive - l.fz) / node.mass, l.held_axial, h);
    k1.omega = advance_speed(
        k0.omega,
        (l.t_drive - l.tb) / node.inertia,
        l.held_rotation,
        h,
    );
    if let Some(s) = node.lateral {
        k1.vx = k0.vx + h * (-s.c * k0.vx - s.k * k0.x - l.fx) / s.mass;
        k1.vy = k0.vy + h * (-s.c * k0.vy - s.k * k0.y - l.fy) / s.mass;
        k1.x = k0.x + h * k1.vx;
        k1.y = k0.y + h * k1.vy;
    }
    k1.z = k0.z + h * k1.vz;
    k1.theta = k0.theta + h * k1.omega;
    k1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_speed_stops_at_zero_and_a_held_one_stays() {
        assert_eq!(advance_speed(1.0, -20.0, false, 0.1), 0.0);
        assert_eq!(advance_speed(-1.0, 20.0, false, 0.1), 0.0);
        assert_eq!(advance_speed(0.0, -20.0, false, 0.1), -2.0);
        assert_eq!(advance_speed(3.0, 5.0, true, 0.1), 0.0);
        assert_eq!(advance_speed(1.0, 5.0, false, 0.1), 1.5);
    }
}
