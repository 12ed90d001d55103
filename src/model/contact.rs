//! The bit-rock interaction law (Eqs. 2-9, Table 1) for given depths of cut.
//!
//! Sign conventions: z grows downward; theta grows with the top drive's rotation (counter-
//! clockwise seen from above, about +z); blade i points along `e_n = (cos, sin)(theta +
//! theta_i)` with `e_t` 90 degrees ahead in the direction of rotation. `(F_x, F_y)` is the
//! force the bit applies to the rock, F_z and T_b its axial force and torque on the rock;
//! Eq. 1 applies them to the bit with a minus sign. A positive normal force therefore
//! pushes the bit away from the wall, a positive tangential force opposes its rotation.
//!
//! The law is split by its switching factors so that the stuck phase can be resolved: at
//! zero angular speed the cutting factor H(theta_dot) and the friction factor
//! sign(theta_dot) may take any value in [0, 1] and [-1, 1]; at zero axial speed the
//! friction factor H(z_dot) any value in [0, 1] (see [`Contact::resolve`]).

use super::params::{MAX_BLADES, Params};

/// Kinematics of the bit centre, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Kinematics {
    /// Lateral position, m.
    pub x: f64,
    /// Lateral position, m.
    pub y: f64,
    /// Axial position, m (down).
    pub z: f64,
    /// Rotation angle, rad (unwrapped).
    pub theta: f64,
    /// Lateral velocity, m/s.
    pub vx: f64,
    /// Lateral velocity, m/s.
    pub vy: f64,
    /// Axial velocity, m/s.
    pub vz: f64,
    /// Angular velocity, rad/s.
    pub omega: f64,
}

/// The interaction at one state, by switching factor, plus the depths it came from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contact {
    /// Blade count.
    pub n: usize,
    /// Axial depth of cut per blade, m (negative: off bottom).
    pub d_a: [f64; MAX_BLADES],
    /// Lateral depth of cut per blade, m (minus infinity: no wall, or lateral cutting off).
    pub d_l: [f64; MAX_BLADES],
    /// Lateral penetration beyond d_lc per blade, m (not cut).
    pub pull: [f64; MAX_BLADES],
    /// Axial cutting force, carries H(theta_dot) (taken as 1 at zero speed), N.
    pub fz_cut: f64,
    /// Axial penalty force, N.
    pub fz_pen: f64,
    /// Axial wear-flat friction force, carries H(z_dot), N.
    pub fz_fric: f64,
    /// Cutting torque (axial and lateral), carries H(theta_dot), N m.
    pub t_cut: f64,
    /// Axial friction torque, carries sign(theta_dot) H(z_dot), N m.
    pub t_fric: f64,
    /// Lateral friction torque, no set-valued factor, N m.
    pub t_lat: f64,
    /// Lateral force without set-valued factor (lateral friction, penalty, damping), N.
    pub f_fixed: [f64; 2],
    /// Lateral force carrying H(theta_dot) (cutting), N.
    pub f_cut: [f64; 2],
    /// Lateral force carrying sign(theta_dot) H(z_dot) (axial friction), N.
    pub f_fric: [f64; 2],
}

/// Forces and torque on the rock after the switching factors are resolved.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Loads {
    /// Lateral force, N.
    pub fx: f64,
    /// Lateral force, N.
    pub fy: f64,
    /// Axial force (weight on bit taken by the rock), N.
    pub fz: f64,
    /// Torque on bit, N m.
    pub tb: f64,
    /// The rotation is held stuck (zero speed, driving torque within the static range).
    pub held_rotation: bool,
    /// The axial motion is held stuck (zero speed, driving force within the static range).
    pub held_axial: bool,
    /// Static torque range at zero angular speed, N m.
    pub torque_range: [f64; 2],
    /// Static axial force range at zero axial speed, N.
    pub force_range: [f64; 2],
}

#[inline]
fn heaviside(x: f64) -> f64 {
    if x >= 0.0 { 1.0 } else { 0.0 }
}

#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The axial part of one blade's law (Eqs. 2, 3, 8, 9) at axial depth of cut `d_a` (m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxialBlade {
    /// Axial cutting force, N.
    pub fz_cut: f64,
    /// Axial penalty force, N.
    pub fz_pen: f64,
    /// Axial wear-flat friction force, N.
    pub fz_fric: f64,
    /// Cutting torque, N m.
    pub t_cut: f64,
    /// Friction torque, N m.
    pub t_fric: f64,
    /// Tangential cutting force, N.
    pub ft_cut: f64,
    /// Tangential friction force, N.
    pub ft_fric: f64,
}

impl AxialBlade {
    /// The blade's axial law at depth `da` (m), axial speed `vz` (m/s) and penalty damping
    /// coefficient `c_pen` (N s/m); `None` off bottom (`da < 0`).
    #[inline]
    pub fn new(p: &Params, da: f64, vz: f64, c_pen: f64) -> Option<AxialBlade> {
        if da.is_nan() || da < 0.0 {
            return None;
        }
        let r = p.r;
        let r2 = r * r;
        let cut = da.min(p.d_ac);
        let la = (p.kappa * da).min(p.l_am);
        Some(AxialBlade {
            fz_cut: p.zeta * p.eps * r * cut,
            fz_pen: if da > p.d_ac {
                (p.k_p * (da - p.d_ac) + c_pen * vz).max(0.0)
            } else {
                0.0
            },
            fz_fric: r * la * p.sigma,
            t_cut: 0.5 * p.eps * r2 * cut,
            t_fric: 0.5 * p.gamma * p.mu * p.sigma * la * r2,
            ft_cut: p.eps * r * cut,
            ft_fric: p.gamma * p.mu * p.sigma * la * r,
        })
    }
}

/// Penalty damping coefficient 2 zeta_p sqrt(k_p m), N s/m.
#[inline]
pub fn penalty_damping(p: &Params) -> f64 {
    2.0 * p.zeta_p * (p.k_p * p.m).sqrt()
}

impl Contact {
    /// Evaluates Eqs. 2-9 for the depths `d_a`, `d_l` of each blade, whose unit radial
    /// directions are `dirs`.
    pub fn evaluate(
        p: &Params,
        kin: &Kinematics,
        dirs: &[[f64; 2]],
        d_a: &[f64; MAX_BLADES],
        d_l: &[f64; MAX_BLADES],
    ) -> Contact {
        let mut c = Contact {
            n: dirs.len(),
            d_a: *d_a,
            d_l: *d_l,
            ..Contact::default()
        };
        c.apply_law(p, kin, dirs, penalty_damping(p));
        c
    }

    /// Evaluates Eqs. 2-9 in place for the depths already in `self.d_a` and `self.d_l`
    /// (blades `0..dirs.len()`), whose unit radial directions are `dirs`; `c_pen` is
    /// [`penalty_damping`] (N s/m). Every force, torque and pull-back is overwritten.
    #[inline]
    pub fn apply_law(&mut self, p: &Params, kin: &Kinematics, dirs: &[[f64; 2]], c_pen: f64) {
        let c = self;
        c.n = dirs.len();
        (c.fz_cut, c.fz_pen, c.fz_fric, c.t_cut, c.t_fric, c.t_lat) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        (c.f_fixed, c.f_cut, c.f_fric) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let r = p.r;
        for (i, e) in dirs.iter().enumerate() {
            let et = [-e[1], e[0]];
            let (mut f_t_cut, mut f_t_fric) = (0.0, 0.0);
            if let Some(a) = AxialBlade::new(p, c.d_a[i], kin.vz, c_pen) {
                c.fz_cut += a.fz_cut;
                c.fz_pen += a.fz_pen;
                c.fz_fric += a.fz_fric;
                c.t_cut += a.t_cut;
                c.t_fric += a.t_fric;
                f_t_cut += a.ft_cut;
                f_t_fric += a.ft_fric;
            }
            let dl = c.d_l[i];
            c.pull[i] = 0.0;
            if dl >= 0.0 {
                let vn = kin.vx * e[0] + kin.vy * e[1];
                let vt = kin.vx * et[0] + kin.vy * et[1];
                let tip = r * kin.omega + vt;
                let cut = dl.min(p.d_lc);
                let ll = (p.kappa * dl).min(p.l_lm);
                let h_tip = heaviside(tip);
                let f_n_cut = p.zeta * p.eps * p.b * cut * h_tip;
                let t_cut = p.eps * p.b * cut * h_tip;
                f_t_cut += t_cut;
                c.t_cut += r * t_cut;
                let fric = p.b * ll * p.sigma * heaviside(vn);
                let excess = (dl - p.d_lc).max(0.0);
                let collision = if excess > 0.0 {
                    (p.k_p * excess + c_pen * vn).max(0.0)
                } else {
                    0.0
                };
                let f_n_fixed = fric + collision + p.c_contact * vn;
                let f_t_fixed = p.gamma * p.mu * fric * sign(tip);
                c.t_lat += r * f_t_fixed;
                c.pull[i] = excess;
                for a in 0..2 {
                    c.f_fixed[a] += f_n_fixed * e[a] + f_t_fixed * et[a];
                    c.f_cut[a] += f_n_cut * e[a] + f_t_cut * et[a];
                }
            } else {
                // Without lateral contact the normal and fixed parts are zero: the sums
                // take only the tangential cutting force (adding a zero product changes no
                // sum, which is never -0).
                c.f_cut[0] += f_t_cut * et[0];
                c.f_cut[1] += f_t_cut * et[1];
            }
            c.f_fric[0] += f_t_fric * et[0];
            c.f_fric[1] += f_t_fric * et[1];
        }
    }

    /// Resolves the switching factors for the bit speeds `omega` (rad/s) and `vz` (m/s),
    /// the axial force `f_drive` (N, down) and torque `t_drive` (N m) that the string
    /// applies to the bit.
    ///
    /// Moving, the factors take their values. At zero speed they take the value that
    /// balances the drive if the drive lies within the static range (the motion is held),
    /// and their limit in the direction of the drive otherwise (the motion starts). The
    /// axial factor is resolved first, since the friction torque scales with it.
    pub fn resolve(&self, omega: f64, vz: f64, f_drive: f64, t_drive: f64) -> Loads {
        let (mut loads, s_c, sf) = self.face().resolve(omega, vz, f_drive, t_drive);
        loads.fx = self.f_fixed[0] + s_c * self.f_cut[0] + sf * self.f_fric[0];
        loads.fy = self.f_fixed[1] + s_c * self.f_cut[1] + sf * self.f_fric[1];
        loads
    }

    /// Sets the axial force and torque parts of the interaction (the other fields are
    /// left as they are).
    #[inline]
    pub fn set_face(&mut self, f: &FaceLaw) {
        (self.fz_cut, self.fz_pen, self.fz_fric) = (f.fz_cut, f.fz_pen, f.fz_fric);
        (self.t_cut, self.t_fric, self.t_lat) = (f.t_cut, f.t_fric, f.t_lat);
    }

    /// The axial force and torque parts of the interaction (what the switching factors
    /// act on).
    #[inline]
    pub fn face(&self) -> FaceLaw {
        FaceLaw {
            fz_cut: self.fz_cut,
            fz_pen: self.fz_pen,
            fz_fric: self.fz_fric,
            t_cut: self.t_cut,
            t_fric: self.t_fric,
            t_lat: self.t_lat,
        }
    }
}

/// The axial force and torque of an interaction by switching factor (the scalar fields of
/// [`Contact`]): all that the resolution of the factors needs, and all of the RGD law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FaceLaw {
    /// Axial cutting force, carries H(theta_dot), N.
    pub fz_cut: f64,
    /// Axial penalty force, N.
    pub fz_pen: f64,
    /// Axial wear-flat friction force, carries H(z_dot), N.
    pub fz_fric: f64,
    /// Cutting torque, carries H(theta_dot), N m.
    pub t_cut: f64,
    /// Axial friction torque, carries sign(theta_dot) H(z_dot), N m.
    pub t_fric: f64,
    /// Lateral friction torque, no set-valued factor, N m.
    pub t_lat: f64,
}

impl FaceLaw {
    /// `n` equal blades each with the axial law `a` (none: off bottom), no lateral torque.
    #[inline]
    pub fn of_equal_blades(a: Option<AxialBlade>, n: f64) -> FaceLaw {
        match a {
            Some(a) => FaceLaw {
                fz_cut: n * a.fz_cut,
                fz_pen: n * a.fz_pen,
                fz_fric: n * a.fz_fric,
                t_cut: n * a.t_cut,
                t_fric: n * a.t_fric,
                t_lat: 0.0,
            },
            None => FaceLaw::default(),
        }
    }

    /// [`Contact::resolve`] without the lateral forces: the loads with `fx`, `fy` zero,
    /// and the resolved factors H(theta_dot) and sign(theta_dot) H(z_dot) that the lateral
    /// forces carry.
    #[inline(always)]
    pub fn resolve(&self, omega: f64, vz: f64, f_drive: f64, t_drive: f64) -> (Loads, f64, f64) {
        let fz_reg = heaviside(omega) * self.fz_cut + self.fz_pen;
        let force_range = [fz_reg, fz_reg + self.fz_fric];
        let mut held_axial = false;
        let s_z = if vz > 0.0 {
            1.0
        } else if vz < 0.0 {
            0.0
        } else if f_drive <= force_range[0] {
            held_axial = f_drive == force_range[0];
            0.0
        } else if f_drive >= force_range[1] {
            held_axial = f_drive == force_range[1];
            1.0
        } else {
            held_axial = true;
            (f_drive - fz_reg) / self.fz_fric
        };
        let t_fric = s_z * self.t_fric;
        let torque_range = [self.t_lat - t_fric, self.t_lat + t_fric + self.t_cut];
        let mut held_rotation = false;
        let (s_c, s_f) = if omega > 0.0 {
            (1.0, 1.0)
        } else if omega < 0.0 {
            (0.0, -1.0)
        } else {
            let tb = t_drive.clamp(torque_range[0], torque_range[1]);
            held_rotation = tb == t_drive;
            if tb >= self.t_lat + t_fric {
                let s_c = if self.t_cut > 0.0 {
                    ((tb - self.t_lat - t_fric) / self.t_cut).min(1.0)
                } else {
                    0.0
                };
                (s_c, 1.0)
            } else {
                (
                    0.0,
                    if t_fric > 0.0 {
                        ((tb - self.t_lat) / t_fric).max(-1.0)
                    } else {
                        0.0
                    },
                )
            }
        };
        let tb = if held_rotation {
            t_drive
        } else {
            self.t_lat + s_f * t_fric + s_c * self.t_cut
        };
        let fz = if held_axial {
            f_drive
        } else {
            fz_reg + s_z * self.fz_fric
        };
        let loads = Loads {
            fx: 0.0,
            fy: 0.0,
            fz,
            tb,
            held_rotation,
            held_axial,
            torque_range,
            force_range,
        };
        (loads, s_c, s_f * s_z)
    }
}
