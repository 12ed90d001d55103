//! Axial cutting profile U(Phi) (Eqs. 10-11): the bottom-hole height at each global angle.
//!
//! `U[a]` is the deepest axial position (z, positive down, m) cut so far at the global
//! angle node `a` (a = 0..angular_nodes). A blade's axial depth of cut is `z - U` read at
//! the next node ahead of it in the direction of rotation, which that blade has not yet
//! crossed on its current pass: the value left by the passes before. When a blade crosses a
//! node (during an accepted step, in either direction) the node is raised to the blade's
//! height at the crossing, but by no more than `d_ac` per crossing: penetration beyond the
//! cutter exposure makes a penalty force and is not cut (Eq. 9).

use super::nodes::AngleGrid;
use serde::{Deserialize, Serialize};

/// The axial cutting profile.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AxialProfile {
    grid: AngleGrid,
    n_blades: i64,
    /// Bottom height per global angle node, m (z positive down).
    u: Vec<f64>,
}

impl AxialProfile {
    /// A profile from `height(a)` for every global node a.
    pub fn new(grid: AngleGrid, n_blades: u32, height: impl Fn(i64) -> f64) -> Self {
        let u = (0..grid.per_rev).map(height).collect();
        AxialProfile {
            grid,
            n_blades: n_blades as i64,
            u,
        }
    }

    /// Global node index of blade `i` standing at rotation node `k`.
    #[inline]
    fn node(&self, k: i64, blade: i64) -> usize {
        (k + blade * self.grid.per_blade).rem_euclid(self.grid.per_rev) as usize
    }

    /// Axial depth of cut of blade `i` with the bit at rotation angle `theta` (rad) and
    /// axial position `z` (m): z minus the profile at the next node ahead of the blade.
    #[inline]
    pub fn depth(&self, theta: f64, z: f64, blade: usize) -> f64 {
        let k = self.grid.floor(theta) + 1;
        z - self.u[self.node(k, blade as i64)]
    }

    /// Commits an accepted step: the bit turned from `theta0` to `theta1` while moving
    /// axially from `z0` to `z1`; every node each blade crossed is cut (limited to d_ac).
    pub fn commit(&mut self, theta0: f64, theta1: f64, z0: f64, z1: f64, d_ac: f64) {
        let (per_rev, per_blade) = (self.grid.per_rev as usize, self.grid.per_blade as usize);
        for (k, lambda) in self.grid.crossings(theta0, theta1) {
            let z = z0 + lambda * (z1 - z0);
            let mut a = self.node(k, 0);
            for _ in 0..self.n_blades {
                let u = self.u[a];
                if z > u {
                    self.u[a] = z.min(u + d_ac);
                }
                a += per_blade;
                if a >= per_rev {
                    a -= per_rev;
                }
            }
        }
    }

    /// Axial depths of cut of the first `out.len()` blades (as [`Self::depth`]), m.
    #[inline]
    pub fn depths(&self, theta: f64, z: f64, out: &mut [f64]) {
        let (per_rev, per_blade) = (self.grid.per_rev as usize, self.grid.per_blade as usize);
        let mut a = self.node(self.grid.floor(theta) + 1, 0);
        for d in out {
            *d = z - self.u[a];
            a += per_blade;
            if a >= per_rev {
                a -= per_rev;
            }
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
