//! Where the blades sit on the bit (the angles theta_i of Eq. 6), on the angular grid.
//!
//! Blade i (0-based here, `blade_angle_deg[i + 1]` in the parameter names) sits at the angle
//! theta_i from the first blade, in the direction of rotation, taken at the nearest node of
//! the angular grid: `node(i) = round(theta_i / delta)` with `delta = 2 pi / angular_nodes`.
//! Every history reads the blades at these nodes, so blades and histories share one grid
//! exactly. Equal spacing (the default, `blade_angles_deg` all zero) puts blade i at
//! `i * per_blade` nodes; every quantity below then reduces bitwise to the expression the
//! equally spaced model always used (positions `i` and gaps `1` in blade spacings are exact).
//!
//! The leading gap of blade i is the rotation from blade i to the next blade ahead of it
//! (blade i + 1, and from the last blade round to the first): that blade cut the rock at
//! blade i's position when the bit stood that gap earlier, so in steady drilling the depth
//! of cut of blade i is the axial advance over its leading gap, `v0 gap_i / omega0`.

use super::params::{MAX_BLADES, Params};

/// The blade layout of a parameter set, in grid nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeLayout {
    n: usize,
    per_rev: i64,
    per_blade: i64,
    /// Node offset of each blade from the first (`nodes[0] = 0`, increasing).
    nodes: [i64; MAX_BLADES],
    equal: bool,
}

/// Grid node nearest to `deg` degrees on a grid of `per_rev` nodes per revolution.
pub fn node_of_angle(deg: f64, per_rev: u32) -> i64 {
    (deg / 360.0 * per_rev as f64).round() as i64
}

/// Number of blade angles a parameter set gives: one past the last non-zero entry of
/// `blade_angles_deg` (0: none given, equal spacing).
pub fn angles_given(p: &Params) -> usize {
    p.blade_angles_deg
        .iter()
        .rposition(|&a| a != 0.0)
        .map_or(0, |i| i + 1)
}

impl BladeLayout {
    /// The layout of `p`. Total for any values (clamped into the grid), so that the memory
    /// budget may size it before validation; exact for parameters that validate.
    pub fn of(p: &Params) -> BladeLayout {
        let n = (p.n_blades as usize).clamp(1, MAX_BLADES);
        let per_rev = (p.angular_nodes as i64).max(1);
        let per_blade = (per_rev / n as i64).max(1);
        let mut nodes = [0i64; MAX_BLADES];
        let given = angles_given(p) == n && n > 1;
        for (i, node) in nodes.iter_mut().enumerate().take(n) {
            *node = if given {
                let a = p.blade_angles_deg[i];
                let a = if a.is_finite() { a } else { 0.0 };
                node_of_angle(a, per_rev as u32).clamp(0, per_rev - 1)
            } else {
                i as i64 * per_blade
            };
        }
        let equal = (0..n).all(|i| nodes[i] == i as i64 * per_blade);
        BladeLayout {
            n,
            per_rev,
            per_blade,
            nodes,
            equal,
        }
    }

    /// Number of blades.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Whether the blades are equally spaced (explicitly or by default).
    pub fn is_equal(&self) -> bool {
        self.equal
    }

    /// Node offset of blade i from the first blade.
    #[inline]
    pub fn node(&self, i: usize) -> i64 {
        self.nodes[i]
    }

    /// Node offsets of all blades.
    pub fn nodes(&self) -> &[i64] {
        &self.nodes[..self.n]
    }

    /// Leading gap of blade i in nodes: from blade i to the next blade ahead.
    #[inline]
    pub fn gap_nodes(&self, i: usize) -> i64 {
        if i + 1 < self.n {
            self.nodes[i + 1] - self.nodes[i]
        } else {
            self.per_rev - self.nodes[i]
        }
    }

    /// Largest leading gap, nodes.
    pub fn max_gap_nodes(&self) -> i64 {
        (0..self.n).map(|i| self.gap_nodes(i)).max().unwrap_or(1)
    }

    /// Position of blade i in nominal blade spacings (2 pi / N): exactly i when equally
    /// spaced.
    #[inline]
    pub fn position_in_spacings(&self, i: usize) -> f64 {
        self.nodes[i] as f64 / self.per_blade as f64
    }

    /// Leading gap of blade i in nominal blade spacings: exactly 1 when equally spaced.
    #[inline]
    pub fn gap_in_spacings(&self, i: usize) -> f64 {
        self.gap_nodes(i) as f64 / self.per_blade as f64
    }

    /// Angle of blade i from the first blade, rad, as the blade directions use it:
    /// `2 pi q / N` with q its position in spacings (`2 pi i / N` when equally spaced).
    pub fn angle(&self, i: usize) -> f64 {
        std::f64::consts::TAU * self.position_in_spacings(i) / self.n as f64
    }

    /// Leading gap of blade i, rad: `q (2 pi / N)` with q the gap in spacings (the blade
    /// spacing itself when equally spaced).
    pub fn gap(&self, i: usize) -> f64 {
        self.gap_in_spacings(i) * (std::f64::consts::TAU / self.n as f64)
    }

    /// Rotation (nodes) from blade i back to the m-th earlier pass over its position: the
    /// sum of the m leading gaps from blade i on.
    fn lag_of_pass(&self, i: usize, m: u64) -> i64 {
        let n = self.n as u64;
        let whole = (m / n) as i64 * self.per_rev;
        let part: i64 = (0..m % n)
            .map(|k| self.gap_nodes(((i as u64 + k) % n) as usize))
            .sum();
        whole + part
    }

    /// Lateral window of blade i for regeneration order s, nodes of rotation back from the
    /// bit's node: from half its leading gap (past its own current pass) to halfway between
    /// the s-th and the (s+1)-th earlier pass over its position (so the s-th pass is held
    /// whole). Equally spaced: half a spacing to s spacings and a half.
    pub fn lag_window(&self, i: usize, s: u32) -> (i64, i64) {
        let lag_min = (self.gap_nodes(i) / 2).max(1);
        let s = s as u64;
        let next = self.gap_nodes(((i as u64 + s) % self.n as u64) as usize);
        (lag_min, self.lag_of_pass(i, s) + next / 2)
    }

    /// Smallest start and largest end of the blades' lateral windows, nodes.
    pub fn lag_bounds(&self, s: u32) -> (i64, i64) {
        (0..self.n)
            .map(|i| self.lag_window(i, s))
            .fold((i64::MAX, i64::MIN), |(lo, hi), (a, b)| {
                (lo.min(a), hi.max(b))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(angles: &[f64]) -> BladeLayout {
        let mut p = Params {
            n_blades: angles.len() as u32,
            ..Params::default()
        };
        p.blade_angles_deg[..angles.len()].copy_from_slice(angles);
        BladeLayout::of(&p)
    }

    #[test]
    fn equal_angles_given_are_the_equal_layout() {
        let given = layout(&[0.0, 90.0, 180.0, 270.0]);
        assert!(given.is_equal());
        assert_eq!(given, BladeLayout::of(&Params::default()));
        for i in 0..4 {
            assert_eq!(given.position_in_spacings(i), i as f64);
            assert_eq!(given.gap_in_spacings(i), 1.0);
            assert_eq!(given.lag_window(i, 12), (900, 12 * 1800 + 900));
        }
    }

    #[test]
    fn unequal_gaps_and_windows_follow_the_angles() {
        // 7200 nodes: 20 per degree.
        let l = layout(&[0.0, 85.0, 180.0, 275.0]);
        assert!(!l.is_equal());
        assert_eq!(l.nodes(), &[0, 1700, 3600, 5500]);
        let gaps: Vec<i64> = (0..4).map(|i| l.gap_nodes(i)).collect();
        assert_eq!(gaps, [1700, 1900, 1900, 1700]);
        // Blade 2 (index 1): passes over it by blades 3, 4, 1, 2, ... at 1900, 3800, 5500,
        // 7200 nodes; s = 2 ends halfway to the third pass (gap 1700 of blade 4).
        assert_eq!(l.lag_window(1, 2), (950, 3800 + 850));
        assert_eq!(l.lag_window(1, 4), (950, 7200 + 950));
        assert_eq!(l.lag_bounds(1), (850, 1900 + 950));
    }
}
