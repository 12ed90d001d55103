//! Axial cutting profile U(Phi) (Eqs. 10-11): the bottom-hole height at each global angle.
//!
//! `U[a]` is the deepest axial position (z, positive down, m) cut so far at the global
//! angle node `a` (a = 0..angular_nodes). Blade i stands at the global node `k + node_i`
//! with the bit at rotation node k (`node_i` its offset from the first blade,
//! [`super::blades`]). A blade's axial depth of cut is `z - U` read at
//! the next node ahead of it in the direction of rotation, which that blade has not yet
//! crossed on its current pass: the value left by the passes before. When a blade crosses a
//! node (during an accepted step, in either direction) the node is raised to the blade's
//! height at the crossing, but by no more than `d_ac` per crossing: penetration beyond the
//! cutter exposure makes a penalty force and is not cut (Eq. 9).

use super::blades::BladeLayout;
use super::nodes::AngleGrid;
use serde::{Deserialize, Serialize};

/// The axial cutting profile.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AxialProfile {
    grid: AngleGrid,
    n_blades: i64,
    /// Bottom height per global angle node, m (z positive down).
    u: Vec<f64>,
    /// Node offset of each blade from the first (derived from the parameters; set by
    /// [`Self::rebuild`] after deserialization).
    #[serde(skip)]
    offsets: Vec<usize>,
}

impl AxialProfile {
    /// A profile from `height(a)` for every global node a, for the blades of `layout`.
    pub fn new(grid: AngleGrid, layout: &BladeLayout, height: impl Fn(i64) -> f64) -> Self {
        let u = (0..grid.per_rev).map(height).collect();
        let mut p = AxialProfile {
            grid,
            n_blades: layout.n() as i64,
            u,
            offsets: Vec::new(),
        };
        p.rebuild(layout);
        p
    }

    /// Derives the blade offsets again (after deserialization).
    pub fn rebuild(&mut self, layout: &BladeLayout) {
        self.offsets = layout.nodes().iter().map(|&o| o as usize).collect();
    }

    /// Global node index of blade `i` standing at rotation node `k`.
    #[inline]
    fn node(&self, k: i64, blade: usize) -> usize {
        (k + self.offsets[blade] as i64).rem_euclid(self.grid.per_rev) as usize
    }

    /// Global node of blade `blade` given the first blade's global node `a0`.
    #[inline]
    fn node_after_first(&self, a0: usize, blade: usize) -> usize {
        let a = a0 + self.offsets[blade];
        let per_rev = self.grid.per_rev as usize;
        if a >= per_rev { a - per_rev } else { a }
    }

    /// Axial depth of cut of blade `i` with the bit at rotation angle `theta` (rad) and
    /// axial position `z` (m): z minus the profile at the next node ahead of the blade.
    #[inline]
    pub fn depth(&self, theta: f64, z: f64, blade: usize) -> f64 {
        let k = self.grid.floor(theta) + 1;
        z - self.u[self.node(k, blade)]
    }

    /// Commits an accepted step: the bit turned from `theta0` to `theta1` while moving
    /// axially from `z0` to `z1`; every node each blade crossed is cut (limited to d_ac).
    pub fn commit(&mut self, theta0: f64, theta1: f64, z0: f64, z1: f64, d_ac: f64) {
        for (k, lambda) in self.grid.crossings(theta0, theta1) {
            let z = z0 + lambda * (z1 - z0);
            let a0 = self.node(k, 0);
            for blade in 0..self.offsets.len() {
                let a = self.node_after_first(a0, blade);
                let u = self.u[a];
                if z > u {
                    self.u[a] = z.min(u + d_ac);
                }
            }
        }
    }

    /// Axial depths of cut of the first `out.len()` blades (as [`Self::depth`]), m.
    #[inline]
    pub fn depths(&self, theta: f64, z: f64, out: &mut [f64]) {
        let a0 = self.node(self.grid.floor(theta) + 1, 0);
        for (blade, d) in out.iter_mut().enumerate() {
            *d = z - self.u[self.node_after_first(a0, blade)];
        }
    }

    /// Profile heights, one per global node, m.
    pub fn heights(&self) -> &[f64] {
        &self.u
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.u.capacity() * std::mem::size_of::<f64>()
    }

    /// Checks a restored profile against the parameters: grid, blade count, one finite
    /// height per node.
    pub(crate) fn check(&self, p: &super::params::Params) -> Result<(), String> {
        self.grid.check(p.angular_nodes, p.n_blades)?;
        if self.n_blades != p.n_blades as i64 {
            return Err(format!(
                "axial profile is for {} blades, not n_blades = {}",
                self.n_blades, p.n_blades
            ));
        }
        if self.u.len() != self.grid.per_rev as usize {
            return Err(format!(
                "axial profile holds {} heights, not angular_nodes = {}",
                self.u.len(),
                p.angular_nodes
            ));
        }
        if let Some(i) = self.u.iter().position(|u| !u.is_finite()) {
            return Err(format!("axial profile height {i} is {}", self.u[i]));
        }
        Ok(())
    }
}
