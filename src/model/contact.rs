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

use super::params::{MAX_BLADES, ParamError, Params};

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

/// `x.min(y)` for `x` not NaN and `y` positive, without the NaN test of f64::min (no tie of
/// zeros of unlike sign can occur).
#[inline(always)]
fn min_pos(x: f64, y: f64) -> f64 {
    if y < x { y } else { x }
}

/// `x.max(0.0)` for `x` neither NaN nor -0, without the NaN test of f64::max.
#[inline(always)]
fn max_zero(x: f64) -> f64 {
    if x > 0.0 { x } else { 0.0 }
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
    /// The blade's axial law `l` (its penalty damping included) at depth `da` (m) and axial
    /// speed `vz` (m/s); `None` off bottom (`da < 0`).
    #[inline(always)]
    pub fn of(l: &Law, da: f64, vz: f64) -> Option<AxialBlade> {
        if da.is_nan() || da < 0.0 {
            return None;
        }
        let cut = min_pos(da, l.d_ac);
        let la = min_pos(l.kappa * da, l.l_am);
        Some(AxialBlade {
            fz_cut: l.zeta_eps_r * cut,
            fz_pen: if da > l.d_ac {
                // (positive plus any finite value: not -0)
                max_zero(l.k_p * (da - l.d_ac) + l.c_pen * vz)
            } else {
                0.0
            },
            fz_fric: l.r * la * l.sigma,
            t_cut: l.half_eps_r2 * cut,
            t_fric: l.half_gms * la * l.r2,
            ft_cut: l.eps_r * cut,
            ft_fric: l.gms * la * l.r,
        })
    }
}

/// Penalty damping coefficient 2 zeta_p sqrt(k_p m), N s/m.
#[inline]
pub fn penalty_damping(p: &Params) -> f64 {
    2.0 * p.zeta_p * (p.k_p * p.m).sqrt()
}

/// The parameters of the law of Eqs. 2-9 and the products of them it takes, once per
/// parameter set. Each product is the left-most factors of the expression it enters
/// (`p.zeta * p.eps * p.r` of `p.zeta * p.eps * p.r * cut`), so the law gives the same
/// values bit for bit as with the parameters themselves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Law {
    /// Bit radius r, m.
    pub r: f64,
    /// r^2, m^2.
    pub r2: f64,
    /// Axial cutting limit d_ac, m.
    pub d_ac: f64,
    /// Wear-flat growth kappa (length per depth of cut).
    pub kappa: f64,
    /// Largest axial wear-flat length l_am, m.
    pub l_am: f64,
    /// Penalty stiffness k_p, N/m.
    pub k_p: f64,
    /// Penalty damping coefficient [`penalty_damping`], N s/m.
    pub c_pen: f64,
    /// Contact stress sigma, Pa.
    pub sigma: f64,
    /// zeta eps r, N/m.
    pub zeta_eps_r: f64,
    /// 0.5 eps r^2, N.
    pub half_eps_r2: f64,
    /// 0.5 gamma mu sigma, Pa.
    pub half_gms: f64,
    /// eps r, N/m.
    pub eps_r: f64,
    /// gamma mu sigma, Pa.
    pub gms: f64,
    /// Lateral cutting limit d_lc, m.
    pub d_lc: f64,
    /// Largest lateral wear-flat length l_lm, m.
    pub l_lm: f64,
    /// Blade width b, m.
    pub b: f64,
    /// zeta eps b, N/m.
    pub zeta_eps_b: f64,
    /// eps b, N/m.
    pub eps_b: f64,
    /// Lateral contact damping c_contact, N s/m.
    pub c_contact: f64,
    /// gamma mu.
    pub gamma_mu: f64,
}

impl Law {
    /// The law of the parameters `p` with the penalty damping coefficient `c_pen` (N s/m).
    pub fn of(p: &Params, c_pen: f64) -> Law {
        Law {
            r: p.r,
            r2: p.r * p.r,
            d_ac: p.d_ac,
            kappa: p.kappa,
            l_am: p.l_am,
            k_p: p.k_p,
            c_pen,
            sigma: p.sigma,
            zeta_eps_r: p.zeta * p.eps * p.r,
            half_eps_r2: 0.5 * p.eps * (p.r * p.r),
            half_gms: 0.5 * p.gamma * p.mu * p.sigma,
            eps_r: p.eps * p.r,
            gms: p.gamma * p.mu * p.sigma,
            d_lc: p.d_lc,
            l_lm: p.l_lm,
            b: p.b,
            zeta_eps_b: p.zeta * p.eps * p.b,
            eps_b: p.eps * p.b,
            c_contact: p.c_contact,
            gamma_mu: p.gamma * p.mu,
        }
    }
}

/// Room (a factor) that each of `law_extremes` must leave below the largest double, per
/// blade: the law adds the blades' forces and torques, the string's loads and the
/// friction range about them (`t_lat + t_fric + t_cut`), and each sum must stay finite.
const LAW_ROOM: f64 = 1e3;

/// The largest force (N) or torque (N m) of each term of one blade's law at the law's
/// own limits (the wear flats at `l_am` and `l_lm`, the cuts at `d_ac` and `d_lc`), with
/// what it is and the parameters it is the product of. The penalty beyond the limits
/// grows with the depth, which the stability rule bounds through `k_p`.
fn law_extremes(p: &Params) -> [(&'static str, &'static str, f64); 8] {
    let l = Law::of(p, 0.0);
    let fric_lat = l.b * l.l_lm * l.sigma;
    [
        (
            "the axial wear-flat force",
            "r, l_am, sigma",
            l.r * l.l_am * l.sigma,
        ),
        (
            "the friction torque",
            "gamma, mu, sigma, l_am, r",
            l.half_gms * l.l_am * l.r2,
        ),
        (
            "the tangential friction force",
            "gamma, mu, sigma, l_am, r",
            l.gms * l.l_am * l.r,
        ),
        (
            "the axial cutting force",
            "zeta, eps, r, d_ac",
            l.zeta_eps_r * l.d_ac,
        ),
        ("the cutting torque", "eps, r, d_ac", l.half_eps_r2 * l.d_ac),
        (
            "the lateral cutting force",
            "zeta, eps, b, d_lc",
            l.zeta_eps_b * l.d_lc,
        ),
        ("the lateral wear-flat force", "b, l_lm, sigma", fric_lat),
        (
            "the lateral friction force",
            "gamma, mu, b, l_lm, sigma",
            l.gamma_mu * fric_lat,
        ),
    ]
}

/// Refuses parameters for which a term of the law at its limits (`law_extremes`) times
/// the blade count and `LAW_ROOM` (1000) is not a finite number: the law's sums would overflow (an
/// infinite friction torque times a zero share is NaN), however physical each value is
/// on its own.
pub fn check_law(p: &Params) -> Result<(), ParamError> {
    let room = LAW_ROOM * p.n_blades.max(1) as f64;
    for (what, from, value) in law_extremes(p) {
        if !(value * room).is_finite() {
            return Err(ParamError::LawOverflow { what, from, value });
        }
    }
    Ok(())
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
        c.apply(&Law::of(p, penalty_damping(p)), kin, dirs);
        c
    }

    /// Evaluates Eqs. 2-9 of the law `l` in place for the depths already in `self.d_a` and
    /// `self.d_l` (blades `0..dirs.len()`), whose unit radial directions are `dirs`. Every
    /// force, torque and pull-back is overwritten.
    #[inline(always)]
    pub fn apply(&mut self, l: &Law, kin: &Kinematics, dirs: &[[f64; 2]]) {
        let c = self;
        c.n = dirs.len();
        let (mut fz_cut, mut fz_pen, mut fz_fric) = (0.0, 0.0, 0.0);
        let (mut t_cut_sum, mut t_fric, mut t_lat) = (0.0, 0.0, 0.0);
        let (mut f_fixed, mut f_cut, mut f_fric) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let r = l.r;
        let blades = dirs.iter().zip(&c.d_a).zip(c.d_l.iter().zip(&mut c.pull));
        for ((e, &da), (&dl, pull)) in blades {
            let et = [-e[1], e[0]];
            let (mut f_t_cut, mut f_t_fric) = (0.0, 0.0);
            if let Some(a) = AxialBlade::of(l, da, kin.vz) {
                fz_cut += a.fz_cut;
                fz_pen += a.fz_pen;
                fz_fric += a.fz_fric;
                t_cut_sum += a.t_cut;
                t_fric += a.t_fric;
                f_t_cut += a.ft_cut;
                f_t_fric += a.ft_fric;
            }
            *pull = 0.0;
            if dl >= 0.0 {
                let vn = kin.vx * e[0] + kin.vy * e[1];
                let vt = kin.vx * et[0] + kin.vy * et[1];
                let tip = r * kin.omega + vt;
                let cut = min_pos(dl, l.d_lc);
                let ll = min_pos(l.kappa * dl, l.l_lm);
                let h_tip = heaviside(tip);
                let f_n_cut = l.zeta_eps_b * cut * h_tip;
                let t_cut = l.eps_b * cut * h_tip;
                f_t_cut += t_cut;
                t_cut_sum += r * t_cut;
                let fric = l.b * ll * l.sigma * heaviside(vn);
                // (a difference with a positive subtrahend: not -0)
                let excess = max_zero(dl - l.d_lc);
                let collision = if excess > 0.0 {
                    max_zero(l.k_p * excess + l.c_pen * vn)
                } else {
                    0.0
                };
                let f_n_fixed = fric + collision + l.c_contact * vn;
                let f_t_fixed = l.gamma_mu * fric * sign(tip);
                t_lat += r * f_t_fixed;
                *pull = excess;
                for a in 0..2 {
                    f_fixed[a] += f_n_fixed * e[a] + f_t_fixed * et[a];
                    f_cut[a] += f_n_cut * e[a] + f_t_cut * et[a];
                }
            } else {
                // Without lateral contact the normal and fixed parts are zero: the sums
                // take only the tangential cutting force (adding a zero product changes no
                // sum, which is never -0).
                f_cut[0] += f_t_cut * et[0];
                f_cut[1] += f_t_cut * et[1];
            }
            f_fric[0] += f_t_fric * et[0];
            f_fric[1] += f_t_fric * et[1];
        }
        (c.fz_cut, c.fz_pen, c.fz_fric) = (fz_cut, fz_pen, fz_fric);
        (c.t_cut, c.t_fric, c.t_lat) = (t_cut_sum, t_fric, t_lat);
        (c.f_fixed, c.f_cut, c.f_fric) = (f_fixed, f_cut, f_fric);
    }

    /// Resolves the switching factors for the bit speeds `omega` (rad/s) and `vz` (m/s),
    /// the axial force `f_drive` (N, down) and torque `t_drive` (N m) that the string
    /// applies to the bit.
    ///
    /// Moving, the factors take their values. At zero speed they take the value that
    /// balances the drive if the drive lies within the static range (the motion is held),
    /// and their limit in the direction of the drive otherwise (the motion starts). The
    /// axial factor is resolved first, since the friction torque scales with it.
    #[inline]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_terms_beyond_what_doubles_can_sum_are_refused_by_name() {
        assert_eq!(check_law(&Params::default()), Ok(()));
        // One factor of a term at the largest double: refused by validation, naming the
        // factor (by this check, or by the stability rule where the factor also sets a
        // stiffness, as sigma and eps do); mu and gamma only by this check.
        for name in [
            "mu", "gamma", "sigma", "l_am", "l_lm", "eps", "d_ac", "d_lc", "b", "r",
        ] {
            let mut p = Params::default();
            p.set(name, f64::MAX).unwrap();
            let e = p.validate().expect_err(name).to_string();
            let words: Vec<&str> = e
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .collect();
            assert!(words.contains(&name), "{name}: {e}");
        }
        for name in ["mu", "gamma"] {
            let mut p = Params::default();
            p.set(name, f64::MAX).unwrap();
            let e = check_law(&p).expect_err(name);
            assert!(matches!(e, ParamError::LawOverflow { .. }), "{name}: {e}");
        }
        // The room scales with the blade count: the largest mu that passes (by bisection
        // on its exponent) is smaller for sixteen blades than for one.
        let largest_mu = |n_blades: u32| {
            let (mut lo, mut hi) = (0.0f64, 308.0f64);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let p = Params {
                    mu: 10f64.powf(mid),
                    n_blades,
                    ..Params::default()
                };
                if check_law(&p).is_ok() {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            lo
        };
        let (one, sixteen) = (largest_mu(1), largest_mu(16));
        assert!(one > 250.0 && sixteen < one - 0.3, "{one} {sixteen}");
    }
}
