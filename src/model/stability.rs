//! Stability rule for the internal time step: the largest dt at which the stepper's
//! scheme stays bounded on the stiffest and most damped modes the parameters give.
//!
//! The stepper advances every degree of freedom by semi-implicit (symplectic) Euler,
//! `v' = v + h a(q, v)`, `q' = q + h v'`, with the damping taken at the old speed. On a
//! mode `M q'' + C q' + K q = 0` (`w^2 = K / M`, `g = C / M`) one step maps (v, q) by the
//! matrix `[[1 - h g, -h w^2], [h (1 - h g), 1 - h^2 w^2]]`, of determinant `1 - h g` and
//! trace `2 - h g - h^2 w^2`. Both eigenvalues lie inside the unit circle exactly when
//! `h^2 w^2 + 2 h g < 4` (which implies `h g < 2`), that is for
//! `h < h_max = 4 / (g + sqrt(g^2 + 4 w^2))` (`2 / w` undamped, `2 / g` without
//! stiffness). Beyond it the run grows without bound, and the stepper's zeroing of speeds
//! that change sign would hide the growth behind plausible-looking numbers.
//!
//! Modes checked (n = `n_blades`): torsional `k_t / j`, `c_t / j`; axial
//! `(k_a + n K_ax) / m`, `(c_a + n c_pen) / m`; lateral `(k_b + n K_lat) / m`,
//! `(c_b + n (c_pen + c_contact)) / m`. The rock adds per blade, in its stiffest regime,
//! `K_ax = max(zeta eps r + kappa sigma r, k_p)` (cutting and wear flat below the
//! exposure, the penalty beyond it) and `K_lat = max(zeta eps b + kappa sigma b, k_p)`;
//! `c_pen = 2 zeta_p sqrt(k_p m)` is the penalty's damping. Counting every blade at once is
//! the worst case (all blades on the bottom, or in the wall).

use super::params::{ParamError, Params};

/// One mode of the lumped model: inertia, stiffness and damping in consistent units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// Name for messages ("torsional", "axial", "lateral").
    pub name: &'static str,
    /// Which parameters set it, for messages.
    pub from: &'static str,
    /// Inertia (kg or kg m^2).
    pub inertia: f64,
    /// Stiffness (N/m or N m/rad).
    pub stiffness: f64,
    /// Damping (N s/m or N m s/rad).
    pub damping: f64,
}

impl Mode {
    /// Largest stable step of the semi-implicit Euler scheme on this mode, s (infinite
    /// for a mode with neither stiffness nor damping).
    pub fn max_dt(&self) -> f64 {
        let w2 = self.stiffness / self.inertia;
        let g = self.damping / self.inertia;
        let den = g + (g * g + 4.0 * w2).sqrt();
        if den > 0.0 { 4.0 / den } else { f64::INFINITY }
    }
}

/// The torsional, axial and lateral modes of `p`, stiffest regime of the rock included.
pub fn modes(p: &Params) -> [Mode; 3] {
    let n = p.n_blades as f64;
    let c_pen = 2.0 * p.zeta_p * (p.k_p * p.m).sqrt();
    let k_ax = (p.zeta * p.eps * p.r + p.kappa * p.sigma * p.r).max(p.k_p);
    let k_lat = (p.zeta * p.eps * p.b + p.kappa * p.sigma * p.b).max(p.k_p);
    [
        Mode {
            name: "torsional",
            from: "k_t, c_t, j",
            inertia: p.j,
            stiffness: p.k_t,
            damping: p.c_t,
        },
        Mode {
            name: "axial",
            from: "k_a, c_a, m, the rock's k_p, eps, sigma, zeta_p",
            inertia: p.m,
            stiffness: p.k_a + n * k_ax,
            damping: p.c_a + n * c_pen,
        },
        Mode {
            name: "lateral",
            from: "k_b, c_b, m, the rock's k_p, eps, sigma, zeta_p, c_contact",
            inertia: p.m,
            stiffness: p.k_b + n * k_lat,
            damping: p.c_b + n * (c_pen + p.c_contact),
        },
    ]
}

/// The largest stable dt over every mode, s, and the mode that sets it.
pub fn max_dt(p: &Params) -> (f64, Mode) {
    let m = modes(p);
    let mut best = (m[0].max_dt(), m[0]);
    for mode in &m[1..] {
        let h = mode.max_dt();
        // A NaN limit (from overflowing products) counts as the tightest.
        if h < best.0 || h.is_nan() {
            best = (h, *mode);
        }
    }
    best
}

/// Refuses a dt at or above the stability limit, giving the largest stable dt.
pub fn check(p: &Params) -> Result<(), ParamError> {
    let (limit, mode) = max_dt(p);
    if p.dt < limit {
        return Ok(());
    }
    Err(ParamError::UnstableStep {
        dt: p.dt,
        max_dt: if limit.is_nan() { 0.0 } else { limit },
        mode: mode.name,
        from: mode.from,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steps one linear mode by the stepper's scheme and returns the amplitude growth.
    fn growth(mode: &Mode, h: f64, steps: usize) -> f64 {
        let (w2, g) = (mode.stiffness / mode.inertia, mode.damping / mode.inertia);
        let (mut q, mut v) = (1.0f64, 1.0f64);
        for _ in 0..steps {
            v += h * (-g * v - w2 * q);
            q += h * v;
            if !(q.abs() < 1e100 && v.abs() < 1e100) {
                return f64::INFINITY;
            }
        }
        q.hypot(v / w2.sqrt().max(1.0))
    }

    #[test]
    fn the_limit_separates_bounded_from_growing_runs() {
        for (k, c) in [
            (690.0, 8.74),
            (690.0, 1e6),
            (1e9, 0.0),
            (0.0, 50.0),
            (1e6, 1e4),
        ] {
            let mode = Mode {
                name: "t",
                from: "",
                inertia: 184.0,
                stiffness: k,
                damping: c,
            };
            let h = mode.max_dt();
            assert!(growth(&mode, 0.95 * h, 20_000) < 10.0, "{k} {c}: {h}");
            assert!(growth(&mode, 1.05 * h, 20_000) > 1e3, "{k} {c}: {h}");
        }
    }

    #[test]
    fn defaults_pass_and_the_issue_case_is_refused() {
        assert!(check(&Params::default()).is_ok());
        let p = Params {
            c_t: 1e9,
            ..Params::default()
        };
        let e = check(&p).unwrap_err();
        let ParamError::UnstableStep { max_dt, mode, .. } = e else {
            panic!("{e:?}")
        };
        assert_eq!(mode, "torsional");
        assert!((max_dt - 2.0 * 184.0 / 1e9).abs() < 1e-9, "{max_dt}");
        assert!(e.to_string().contains("largest stable dt"), "{e}");
    }
}
