//! RGD delay: d = z(t) - z(t - tau) with theta(t) - theta(t - tau) = 2 pi / N for equally
//! spaced blades; with blade angles, one delay per blade, d_i = z(t) - z(t - tau_i) with
//! theta(t) - theta(t - tau_i) the leading gap of blade i ([`super::blades`]).
//!
//! The axial position is recorded at every rotation-angle node the bit crosses (the latest
//! crossing wins after a backward rotation), and z(t - tau) is the linear interpolation of
//! that record at theta(t) minus the delay angle. The ring holds the largest leading gap
//! and a blade spacing plus a margin (two spacings for equal blades), so the memory is
//! fixed; if the bit has turned backwards by more than a blade spacing the query is
//! clamped to the oldest node held.

use super::nodes::{AngleGrid, NodeRing};
use serde::{Deserialize, Serialize};

/// Axial positions at the rotation-angle nodes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DelayLine {
    grid: AngleGrid,
    ring: NodeRing<f64>,
    /// Blade spacing 2 pi / N, rad (derived; NaN after deserialization, when it is
    /// computed at each query instead).
    #[serde(skip, default = "not_derived")]
    spacing: f64,
    /// The rotation angle of the last commit's end (rad) and its node `floor(theta /
    /// delta)`, so that the next commit, which starts there, divides once (derived; the
    /// default (0, 0) is true of theta = 0).
    #[serde(skip)]
    last_end: (f64, i64),
}

fn not_derived() -> f64 {
    f64::NAN
}

/// Blade spacing 2 pi / N of the grid, rad.
fn blade_spacing(grid: &AngleGrid) -> f64 {
    std::f64::consts::TAU / (grid.per_rev / grid.per_blade) as f64
}

/// Nodes a delay line holds for a largest leading gap of `max_gap` nodes.
fn capacity(grid: &AngleGrid, max_gap: i64) -> usize {
    (max_gap + grid.per_blade + 8) as usize
}

impl DelayLine {
    /// A record ending at node `k_hi`, node k holding `z(k)`, for delays of up to
    /// `max_gap` nodes of rotation.
    pub fn new(grid: AngleGrid, max_gap: i64, k_hi: i64, z: impl Fn(i64) -> f64) -> Self {
        let cap = capacity(&grid, max_gap);
        DelayLine {
            grid,
            ring: NodeRing::new(cap, k_hi, z),
            spacing: blade_spacing(&grid),
            last_end: (0.0, 0),
        }
    }

    /// Derives the cached values again (after deserialization).
    pub fn rebuild(&mut self) {
        self.ring.rebuild();
        self.spacing = blade_spacing(&self.grid);
    }

    /// Delayed axial position z(t - tau) for the bit at angle `theta`, m, one blade
    /// spacing back (equally spaced blades).
    #[inline(always)]
    pub fn delayed_z(&self, theta: f64) -> f64 {
        self.delayed_z_by(theta, self.delayed_spacing())
    }

    /// [`Self::delayed_z`] read with a guess `guess` of its node, floor((theta - 2 pi / N)
    /// / delta): the value, the same whatever the guess, and the quotient (theta - 2 pi /
    /// N) / delta. When the node is the guess or the next one (the guess is checked, not
    /// trusted), both candidates are read and interpolated while the quotient is still
    /// being divided out, and the node only picks one: the ring's slot arithmetic and its
    /// reads leave the chain from one step to the next.
    #[inline(always)]
    pub fn delayed_z_guessed(&self, theta: f64, guess: i64) -> (f64, f64) {
        let spacing = self.spacing;
        if let (false, Some([z0, z1, z2])) = (spacing.is_nan(), self.ring.three(guess)) {
            let x = (theta - spacing) / self.grid.delta;
            let k = super::nodes::floor_i64(x);
            // The interpolation of `delayed_z_by` at node k, for k = guess and guess + 1.
            let at_guess = z0 + (x - guess as f64) * (z1 - z0);
            let at_next = z1 + (x - (guess + 1) as f64) * (z2 - z1);
            if k == guess {
                return (at_guess, x);
            }
            if k == guess + 1 {
                return (at_next, x);
            }
            return (self.delayed_z(theta), x);
        }
        (
            self.delayed_z(theta),
            (theta - self.delayed_spacing()) / self.grid.delta,
        )
    }

    /// The blade spacing 2 pi / N, rad.
    #[inline]
    fn delayed_spacing(&self) -> f64 {
        if self.spacing.is_nan() {
            blade_spacing(&self.grid)
        } else {
            self.spacing
        }
    }

    /// Delayed axial position (m) for the bit at angle `theta` when it stood `lag` rad of
    /// rotation earlier (a blade's leading gap, at most the largest the line was made for).
    #[inline(always)]
    pub fn delayed_z_by(&self, theta: f64, lag: f64) -> f64 {
        let q = theta - lag;
        let x = q / self.grid.delta;
        let mut k = super::nodes::floor_i64(x);
        let mut frac = x - k as f64;
        if k < self.ring.k_lo() {
            k = self.ring.k_lo();
            frac = 0.0;
        }
        if k + 1 > self.ring.k_hi() {
            return *self.ring.get(self.ring.k_hi());
        }
        let (&z0, &z1) = self.ring.pair(k);
        z0 + frac * (z1 - z0)
    }

    /// Commits an accepted step from (theta0, z0) to (theta1, z1): every node crossed, in
    /// the order of crossing, takes the axial position interpolated at its crossing (the
    /// crossings of [`AngleGrid::crossings_between`], written out by direction).
    #[inline(always)]
    pub fn commit(&mut self, theta0: f64, theta1: f64, z0: f64, z1: f64) {
        let (end, node) = self.last_end;
        let a = if theta0.to_bits() == end.to_bits() {
            node
        } else {
            self.grid.floor(theta0)
        };
        let b = self.grid.floor(theta1);
        self.last_end = (theta1, b);
        if a == b || theta0 == theta1 {
            return;
        }
        let (span, dz, delta) = (theta1 - theta0, z1 - z0, self.grid.delta);
        let at = |k: i64| z0 + ((k as f64 * delta - theta0) / span).clamp(0.0, 1.0) * dz;
        if b > a {
            // Nodes held are written again (after a backward rotation), newer ones extend
            // the ring.
            for k in a + 1..=b.min(self.ring.k_hi()) {
                self.ring.put(k, at(k));
            }
            self.ring.extend_to(b, at);
        } else {
            for k in (b + 1..=a).rev() {
                self.ring.put(k, at(k));
            }
        }
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.ring.capacity() * std::mem::size_of::<f64>()
    }

    /// Checks a restored delay line against the parameters: grid, ring size, finite
    /// positions.
    pub(crate) fn check(&self, p: &super::params::Params) -> Result<(), String> {
        self.grid.check(p.angular_nodes, p.n_blades)?;
        let cap = capacity(
            &self.grid,
            super::blades::BladeLayout::of(p).max_gap_nodes(),
        );
        self.ring
            .check(cap.max(2), |z| z.is_finite())
            .map_err(|e| format!("delay line: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The guessed read is the plain one bit for bit whatever the guess (right, one
    /// short, wrong, beyond the ring), at the ring's ends too, and before the derived
    /// spacing is known (after a restore).
    #[test]
    fn a_guess_changes_no_delayed_position() {
        let grid = AngleGrid::new(360, 4);
        let mut line = DelayLine::new(grid, grid.per_blade, 200, |k| 1e-3 * k as f64);
        let (mut theta, mut z) = (200.5 * grid.delta, 0.2);
        for i in 0..400 {
            // Forward mostly, now and then back by a few nodes.
            let turn = if i % 37 == 36 { -4.3 } else { 1.7 } * grid.delta;
            let z1 = z + 1e-4 * (i % 5) as f64;
            line.commit(theta, theta + turn, z, z1);
            (theta, z) = (theta + turn, z1);
        }
        let restored: DelayLine =
            postcard::from_bytes(&postcard::to_stdvec(&line).unwrap()).unwrap();
        let (lo, hi) = (line.ring.k_lo(), line.ring.k_hi());
        let spacing = blade_spacing(&grid);
        for l in [&line, &restored] {
            for q in (-40..=(hi - lo + 140) * 4).map(|j| (lo - 10) as f64 + 0.25 * j as f64 + 0.1) {
                let t = q * grid.delta + spacing;
                let want = l.delayed_z(t);
                let node = crate::model::nodes::floor_i64((t - spacing) / grid.delta);
                for guess in [node, node - 1, node + 1, node - 2, lo - 5, hi, hi + 3, 0] {
                    let (got, x) = l.delayed_z_guessed(t, guess);
                    assert_eq!(got.to_bits(), want.to_bits(), "theta {t}, guess {guess}");
                    assert_eq!(x.to_bits(), ((t - spacing) / grid.delta).to_bits());
                }
            }
        }
    }
}
