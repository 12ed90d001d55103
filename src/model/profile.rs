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
use super::num::Num;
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
    /// The rotation angle of the last commit's end (rad), its node `floor(theta / delta)`
    /// and that node's global node, so that the next commit, which starts there, and the
    /// depths read there divide by neither delta nor the node count (derived; the default
    /// (0, 0, 0) is true of theta = 0).
    #[serde(skip)]
    last_end: (f64, i64, usize),
    /// Longest commit (nodes crossed) taken by blade runs ([`Self::commit`]): the smallest
    /// rotation in nodes from one blade to another, at most [`RUN_NODES`] (derived).
    #[serde(skip)]
    run_max: usize,
    /// The heights of the nodes of a commit taken by blade runs, m (scratch).
    #[serde(skip)]
    run_z: [f64; RUN_NODES],
}

/// Most nodes one commit takes by blade runs (a step at about 600 r/min); a longer commit
/// takes the node by node loop.
const RUN_NODES: usize = 16;

/// A blade run is cut by blocks of this many nodes (padded with heights that cut nothing).
const RUN_BLOCK: usize = 2;

/// Fewest nodes one commit takes by blade runs (a shorter one costs less node by node).
const RUN_MIN: u64 = 4;

/// The height (m) a node at height `u` keeps after a blade at height `z` crosses it: `u`
/// if `z <= u`, else `z.min(u + d_ac)`, for finite `u`, `z` finite or minus infinity (which
/// leaves `u`) and `d_ac > 0` (m). Written as `max(min(u + d_ac, z), u)` by selects, which
/// compile to one `minsd` and one `maxsd` without a branch: for `z > u` the minimum exceeds
/// `u` (or equals it in value and bits, when `d_ac` is below u's resolution), for `z <= u`
/// it is at most `u`, and ties keep `u`.
#[inline(always)]
fn cut(u: f64, z: f64, d_ac: f64) -> f64 {
    let w = u + d_ac;
    let m = if w < z { w } else { z };
    if m > u { m } else { u }
}

/// Cuts the heights `u` (m) at the blade heights `z` (m), each by no more than `d_ac` (m):
/// what the node by node commit does at each node ([`cut`]). A height `z` of minus
/// infinity leaves its node as it is.
#[inline(always)]
fn cut_run(u: &mut [f64], z: &[f64], d_ac: f64) {
    for (u, &z) in u.iter_mut().zip(z) {
        *u = cut(*u, z, d_ac);
    }
}

/// Cuts the heights `u` (m, one per global node) where the blades at node `offsets` from
/// the first blade's global node `g` cross at the height `z` (m), each by no more than
/// `d_ac` (m) ([`cut`]).
#[inline(always)]
fn cut_blades(u: &mut [f64], offsets: &[usize], g: usize, z: f64, d_ac: f64) {
    let per_rev = u.len();
    for &o in offsets {
        let i = if g + o >= per_rev {
            g + o - per_rev
        } else {
            g + o
        };
        u[i] = cut(u[i], z, d_ac);
    }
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
            last_end: (0.0, 0, 0),
            run_max: 0,
            run_z: [0.0; RUN_NODES],
        };
        p.rebuild(layout);
        p
    }

    /// Derives the blade offsets again (after deserialization).
    pub fn rebuild(&mut self, layout: &BladeLayout) {
        self.offsets = layout.nodes().iter().map(|&o| o as usize).collect();
        self.last_end = (0.0, 0, self.global(0));
        // Two blades' runs of one commit can share a node only if the commit spans the
        // rotation from one blade to another (or a revolution, for one blade).
        let per_rev = self.grid.per_rev;
        let nodes = layout.nodes();
        let mut gap = per_rev;
        for (i, &a) in nodes.iter().enumerate() {
            for (j, &b) in nodes.iter().enumerate() {
                if i != j {
                    gap = gap.min((b - a).rem_euclid(per_rev));
                }
            }
        }
        self.run_max = (gap.max(0) as usize).min(RUN_NODES);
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

    /// Global node of the first blade at the rotation node `k` (as [`Self::node`]).
    #[inline]
    fn global(&self, k: i64) -> usize {
        self.node(k, 0)
    }

    /// The global node `d` nodes of rotation from the global node `g`.
    #[inline]
    fn moved(&self, g: usize, d: i64) -> usize {
        let per_rev = self.grid.per_rev;
        let m = g as i64 + d;
        if (0..per_rev).contains(&m) {
            m as usize
        } else if (0..per_rev).contains(&(m + per_rev)) {
            (m + per_rev) as usize
        } else if (0..per_rev).contains(&(m - per_rev)) {
            (m - per_rev) as usize
        } else {
            m.rem_euclid(per_rev) as usize
        }
    }

    /// The node and global node of the rotation angle `theta` (rad): from the last
    /// commit's end when `theta` is that angle, else by division.
    #[inline]
    fn node_of(&self, theta: f64) -> (i64, usize) {
        let (end, k, a) = self.last_end;
        if theta.to_bits() == end.to_bits() {
            (k, a)
        } else {
            let k = self.grid.floor(theta);
            (k, self.global(k))
        }
    }

    /// The global node after `a`, round the revolution.
    #[inline]
    fn next_global(&self, a: usize) -> usize {
        if a + 1 == self.grid.per_rev as usize {
            0
        } else {
            a + 1
        }
    }

    /// Commits an accepted step: the bit turned from `theta0` to `theta1` while moving
    /// axially from `z0` to `z1`; every node each blade crossed is cut (limited to d_ac).
    /// The crossings are those of [`AngleGrid::crossings_between`] in their order, their
    /// global nodes stepped one by one from the first; a commit of [`RUN_MIN`] nodes or
    /// more that no two blades can cut at one node goes blade by blade instead (the same
    /// cuts: the order of cuts at distinct nodes does not matter).
    #[inline]
    pub fn commit(&mut self, theta0: f64, theta1: f64, z0: f64, z1: f64, d_ac: f64) {
        let (a, g_a) = self.node_of(theta0);
        let b = self.grid.floor(theta1);
        // (b's global node from a's: no division for a move within a revolution)
        let mut g = self.moved(g_a, b - a);
        self.last_end = (theta1, b, g);
        if a == b || theta0 == theta1 {
            return;
        }
        let (span, dz, delta) = (theta1 - theta0, z1 - z0, self.grid.delta);
        let per_rev = self.grid.per_rev as usize;
        // Forward the nodes a + 1 ..= b, backward a, a - 1, ..., b + 1.
        let (first, step_back) = if b > a { (a + 1, false) } else { (a, true) };
        let count = (a - b).unsigned_abs();
        if count as usize <= self.run_max && count >= RUN_MIN {
            let lo = if step_back { b + 1 } else { first };
            let g_lo = self.moved(g, lo - b);
            self.commit_runs(lo, g_lo, count as usize, [theta0, span, z0, dz, d_ac]);
            return;
        }
        g = self.moved(g, first - b);
        let mut k = first;
        for _ in 0..count {
            let lambda = ((k as f64 * delta - theta0) / span).clamp(0.0, 1.0);
            let z = z0 + lambda * dz;
            match self.offsets.len() {
                // (the default count, the loop unrolled)
                4 => cut_blades(&mut self.u, &self.offsets[..4], g, z, d_ac),
                _ => cut_blades(&mut self.u, &self.offsets, g, z, d_ac),
            }
            if step_back {
                k -= 1;
                g = if g == 0 { per_rev - 1 } else { g - 1 };
            } else {
                k += 1;
                g = self.next_global(g);
            }
        }
    }

    /// [`Self::commit`] of `count` nodes from the node `lo` up (global node `g_lo`), no
    /// two (node, blade) pairs on one global node: the order of the cuts does not matter,
    /// and each blade cuts one run of the ring, ascending from its global node at `lo`.
    /// `mv` is theta0 (rad), theta1 - theta0 (rad), z0 (m), z1 - z0 (m) and d_ac (m).
    #[inline(always)]
    fn commit_runs(&mut self, lo: i64, g_lo: usize, count: usize, mv: [f64; 5]) {
        let [theta0, span, z0, dz, d_ac] = mv;
        let delta = self.grid.delta;
        for (t, z) in self.run_z[..count].iter_mut().enumerate() {
            let lambda = (((lo + t as i64) as f64 * delta - theta0) / span).clamp(0.0, 1.0);
            *z = z0 + lambda * dz;
        }
        // Up to whole blocks with heights that cut nothing (nodes beyond a blade's run
        // keep their heights, whichever blade's run they are in).
        let padded = count.next_multiple_of(RUN_BLOCK);
        self.run_z[count..padded].fill(f64::NEG_INFINITY);
        let per_rev = self.grid.per_rev as usize;
        for &o in &self.offsets {
            let s = if g_lo + o >= per_rev {
                g_lo + o - per_rev
            } else {
                g_lo + o
            };
            if s + padded <= per_rev {
                cut_run(&mut self.u[s..s + padded], &self.run_z[..padded], d_ac);
            } else {
                let zs = &self.run_z[..count];
                let head = (per_rev - s).min(count);
                cut_run(&mut self.u[s..s + head], &zs[..head], d_ac);
                cut_run(&mut self.u[..count - head], &zs[head..], d_ac);
            }
        }
    }

    /// Axial depths of cut of the first `out.len()` blades (as [`Self::depth`]), m.
    #[inline]
    pub fn depths(&self, theta: f64, z: f64, out: &mut [f64]) {
        let (_, a) = self.node_of(theta);
        let a0 = self.next_global(a);
        let depth = |(blade, d): (usize, &mut f64)| {
            *d = z - self.u[self.node_after_first(a0, blade)];
        };
        match out.len() {
            // (the default count, the loop unrolled)
            4 => out[..4].iter_mut().enumerate().for_each(depth),
            _ => out.iter_mut().enumerate().for_each(depth),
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
            return Err(format!("axial profile height {i} is {}", Num(self.u[i])));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;

    /// A node's cut by selects ([`cut`]) is bit for bit the definition's branch, `u` if
    /// `z <= u`, else `z.min(u + d_ac)`: on ties, zeros of both signs, minus infinity,
    /// exposures below the height's resolution, and random values.
    #[test]
    fn the_cut_by_selects_is_the_definitions_branch() {
        let definition = |u: f64, z: f64, d_ac: f64| if z > u { z.min(u + d_ac) } else { u };
        let mut cases = Vec::new();
        for u in [0.0f64, -0.0, 1.0, -1.0, 2.5e-3, -7.3, 1e6] {
            for d_ac in [8e-3, 1e-9, 1e-300, 5e-324] {
                for z in [
                    u,
                    u + d_ac,
                    u + 0.5 * d_ac,
                    u + 2.0 * d_ac,
                    u - d_ac,
                    f64::from_bits(u.to_bits() + 1),
                    f64::from_bits(u.to_bits() ^ (1 << 63)),
                    0.0,
                    -0.0,
                    f64::NEG_INFINITY,
                ] {
                    cases.push((u, z, d_ac));
                }
            }
        }
        let mut rng = crate::model::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
        for _ in 0..20_000 {
            let u = (rng.unit() - 0.5) * 10f64.powi(rng.below(7) as i32 - 4);
            let z = u + (rng.unit() - 0.4) * 10f64.powi(rng.below(9) as i32 - 6);
            cases.push((u, z, 10f64.powi(-(rng.below(12) as i32))));
        }
        for (u, z, d_ac) in cases {
            let (got, want) = (cut(u, z, d_ac), definition(u, z, d_ac));
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "u {u:e}, z {z:e}, d_ac {d_ac:e}"
            );
        }
    }

    /// The depths of every blade at once (the 4-blade count by its own loop) are the
    /// depths blade by blade, for 1 to 6 blades, equal and unequal, after random commits.
    #[test]
    fn the_depths_at_once_are_the_depths_blade_by_blade() {
        let unequal = [0.0, 85.0, 180.0, 275.0];
        for (n_blades, angles) in (1..=6).map(|n| (n, None)).chain([(4, Some(unequal))]) {
            let mut params = Params {
                angular_nodes: 720,
                n_blades,
                ..Params::default()
            };
            if let Some(a) = angles {
                params.blade_angles_deg[..4].copy_from_slice(&a);
            }
            let layout = BladeLayout::of(&params);
            let grid = AngleGrid::new(720, n_blades);
            let mut u = AxialProfile::new(grid, &layout, |a| -1e-3 * (a % 11) as f64);
            let mut rng = crate::model::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
            let (mut theta, mut z) = (0.3, 0.0);
            for i in 0..500 {
                let (theta1, z1) = (theta + (rng.unit() - 0.2) * 0.1, z + 1e-4 * rng.unit());
                u.commit(theta, theta1, z, z1, 2e-4);
                (theta, z) = (theta1, z1);
                // (also at an angle that is not the last commit's end)
                for t in [theta, theta + 0.01 * rng.unit()] {
                    let mut d = vec![0.0; n_blades as usize];
                    u.depths(t, z, &mut d);
                    for (b, d) in d.iter().enumerate() {
                        let want = u.depth(t, z, b);
                        assert_eq!(d.to_bits(), want.to_bits(), "{n_blades} blades, move {i}");
                    }
                }
            }
        }
    }

    /// The cut of the profile as the crossings and the ring arithmetic of the definition
    /// give it: every node of `AngleGrid::crossings`, each blade's global node by `rem_euclid`.
    fn cut_by_definition(p: &mut [f64], grid: &AngleGrid, offsets: &[i64], mv: [f64; 5]) {
        let [theta0, theta1, z0, z1, d_ac] = mv;
        for (k, lambda) in grid.crossings(theta0, theta1) {
            let z = z0 + lambda * (z1 - z0);
            for &o in offsets {
                let a = (k + o).rem_euclid(grid.per_rev) as usize;
                if z > p[a] {
                    p[a] = z.min(p[a] + d_ac);
                }
            }
        }
    }

    /// Commits forward and backward, by less than a node, by many nodes, past a whole
    /// revolution's worth and across theta = 0, with equal and unequal blades, cut the
    /// profile bit for bit as the definition does, and read the same depths.
    #[test]
    fn the_stepped_commit_cuts_as_the_definition_does() {
        for angles in [[0.0; 4], [0.0, 85.0, 180.0, 275.0]] {
            let mut params = Params {
                angular_nodes: 72,
                ..Params::default()
            };
            params.blade_angles_deg[..4].copy_from_slice(&angles);
            let layout = BladeLayout::of(&params);
            let grid = AngleGrid::new(72, 4);
            let height = |a: i64| -1e-3 * (a % 7) as f64;
            let mut fast = AxialProfile::new(grid, &layout, height);
            let mut slow: Vec<f64> = (0..72).map(height).collect();
            let (mut theta, mut z) = (-3.3 * grid.delta, 0.0);
            let turns = [
                0.4, 1.0, 2.5, -0.3, -7.2, 30.0, 0.0, 71.0, -75.5, 144.2, 3.0, -1.0,
            ];
            for (i, &t) in turns.iter().cycle().take(120).enumerate() {
                let (theta1, z1) = (theta + t * grid.delta, z + 1e-4 * (i % 3) as f64);
                fast.commit(theta, theta1, z, z1, 2e-4);
                let offsets = layout.nodes();
                cut_by_definition(&mut slow, &grid, offsets, [theta, theta1, z, z1, 2e-4]);
                (theta, z) = (theta1, z1);
                let bits = |u: &[f64]| u.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(fast.heights()), bits(&slow), "move {i}");
                let mut d = [0.0; 4];
                fast.depths(theta, z, &mut d);
                for (b, d) in d.iter().enumerate() {
                    assert_eq!(d.to_bits(), fast.depth(theta, z, b).to_bits());
                }
            }
        }
    }

    /// Random commits, forward and backward, across theta = 0 and the ring's end, short
    /// (node by node), within the smallest blade gap (blade runs) and beyond it (node by
    /// node again), cut the profile bit for bit as the node by node loop alone does.
    #[test]
    fn the_blade_runs_cut_as_the_node_by_node_loop_does() {
        let cases: [(u32, u32, [f64; 4]); 4] = [
            (72, 4, [0.0; 4]),
            (72, 4, [0.0, 85.0, 180.0, 275.0]),
            (24, 1, [0.0; 4]),
            (7200, 4, [0.0; 4]),
        ];
        for (nodes, n_blades, angles) in cases {
            let mut params = Params {
                angular_nodes: nodes,
                n_blades,
                ..Params::default()
            };
            params.blade_angles_deg[..4].copy_from_slice(&angles);
            let layout = BladeLayout::of(&params);
            let grid = AngleGrid::new(nodes, n_blades);
            let height = |a: i64| -1e-3 * (a % 7) as f64;
            let mut runs = AxialProfile::new(grid, &layout, height);
            let mut stepped = runs.clone();
            stepped.run_max = 0;
            let limit = runs.run_max as i64;
            assert!(limit >= RUN_MIN as i64, "{nodes} nodes: runs of {limit}");
            let (mut theta, mut z) = (-2.7 * grid.delta, 0.0);
            let mut rng = crate::model::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
            let mut uniform = || rng.unit();
            // Commits taken by runs, by runs across the ring's end, by the loop when longer.
            let (mut by_runs, mut wrapped, mut longer) = (0, 0, 0);
            for i in 0..3000 {
                let reach = [3.0, limit as f64 + 0.99, 2.0 * limit as f64][i % 3];
                let t = (2.0 * uniform() - 1.0) * reach;
                let (theta1, z1) = (theta + t * grid.delta, z + 3e-4 * (uniform() - 0.3));
                let (a, b) = (grid.floor(theta), grid.floor(theta1));
                let count = (a - b).abs();
                if count >= RUN_MIN as i64 && count <= limit {
                    by_runs += 1;
                    let lo = a.min(b) + 1;
                    let ends = |o: i64| {
                        (
                            (lo + o).div_euclid(grid.per_rev),
                            (lo + o + count - 1).div_euclid(grid.per_rev),
                        )
                    };
                    if layout.nodes().iter().any(|&o| ends(o).0 != ends(o).1) {
                        wrapped += 1;
                    }
                } else if count > limit {
                    longer += 1;
                }
                runs.commit(theta, theta1, z, z1, 2e-4);
                stepped.commit(theta, theta1, z, z1, 2e-4);
                (theta, z) = (theta1, z1);
                let bits = |u: &[f64]| u.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(runs.heights()),
                    bits(stepped.heights()),
                    "{nodes} nodes, move {i}"
                );
            }
            assert!(
                by_runs > 100 && wrapped > 5 && longer > 100,
                "{by_runs} {wrapped} {longer}"
            );
        }
    }
}
