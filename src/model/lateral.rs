//! Lateral cutting history (Eqs. 12-16): blade-tip trajectories and the lateral depth.
//!
//! At every rotation-angle node k the bit crosses, the tip of each blade j is recorded at
//! `C_k + (r - e_kj) (cos, sin)(theta_k + theta_j)`, where `C_k` is the bit centre at the
//! crossing and `e_kj` the part of that blade's penetration beyond d_lc (not cut, Eq. 9).
//! Blade j's trajectory is the polyline through its tips at consecutive nodes.
//!
//! The lateral depth of blade i is `r - rho`, where rho is the largest distance from the
//! current bit centre at which the blade's ray (direction theta + theta_i) meets a
//! trajectory segment of the window. A segment (k, k+1) belongs to the window when
//! `k >= k_now - lag_max` and `k + 1 <= k_now - lag_min` with `k_now = floor(theta/delta)`,
//! `lag_min` = half a blade spacing (this excludes the blade's own current pass, which lies
//! at radius r and would hide every earlier cut) and `lag_max` = s blade spacings plus half
//! a spacing (so the s-th earlier pass is held whole). Where no segment meets the ray the
//! depth is minus infinity: no wall, no contact.
//!
//! Query cost. Segments are filed in buckets by the polar angle (about the hole axis) that
//! they span, each bucket sorted by the largest distance of its segments from the axis. A
//! query visits only the buckets that its ray can cross at the radii present in the
//! history and stops in each as soon as no remaining segment can lie farther out than the
//! best hit found: a handful of segment tests, whatever s is. [`LateralHistory::depth_brute`]
//! scans every segment of the window and is kept as the test oracle: both give the same
//! segment maximum (up to the last bit of round-off in the stopping test).

use super::nodes::AngleGrid;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Segments filed under one index entry.
const CHUNK: i64 = 4;

/// One filed chunk: blade `key % 16`'s trajectory over the segments (k, k+1) for k in
/// `c * CHUNK .. (c + 1) * CHUNK`, `c = key / 16`. A node rewritten after a backward rotation files its segments again; the
/// stale entries stay until purged, which is harmless: a query always tests the current
/// geometry, and the fresh entry carries the current bound.
#[derive(Clone, Copy, Debug)]
struct Entry {
    /// Largest distance of the segment from the hole axis when filed, m.
    hi: f64,
    key: i64,
}

impl Entry {
    #[inline]
    fn chunk(&self) -> i64 {
        self.key >> 4
    }
    #[inline]
    fn blade(&self) -> usize {
        (self.key & 15) as usize
    }
}

/// Derived, rebuildable search structures (not part of the serialized state).
#[derive(Clone, Debug, Default)]
struct Index {
    /// cos/sin of each global angle node.
    unit: Vec<[f64; 2]>,
    /// All buckets in one arena, `bucket_cap` entries each, so that buckets adjacent in
    /// angle are adjacent in memory (the sweep of the blades is then a streaming access).
    entries: Vec<Entry>,
    lens: Vec<u32>,
    purge_at: Vec<u32>,
    n_buckets: usize,
    bucket_cap: usize,
    bucket_width: f64,
    /// Highest chunk filed.
    chunk_filed: i64,
    /// Upper bound of |C_k| over the ring, m.
    c_max: f64,
    /// Upper bound of the pull-back e_kj over the ring, m.
    pull_max: f64,
    /// Largest polar-angle span of a filed segment, rad.
    span_max: f64,
    /// k_hi when the bounds were last recomputed exactly.
    bounds_at: i64,
}

/// The trajectory history of all blades.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LateralHistory {
    grid: AngleGrid,
    n: usize,
    r: f64,
    lag_min: i64,
    lag_max: i64,
    cap: i64,
    /// Highest node written.
    k_hi: i64,
    /// Per ring slot: bit centre at the crossing, m.
    centre: Vec<[f64; 2]>,
    /// Per ring slot and blade: pull-back beyond d_lc, m.
    pull: Vec<f64>,
    #[serde(skip)]
    tips: Vec<[f64; 2]>,
    /// Bounds [lo, hi] of each tip's polar angle about the hole axis minus its nominal
    /// angle `theta_k + theta_j`, rad (derived, without trigonometry).
    #[serde(skip)]
    tip_offset: Vec<[f64; 2]>,
    #[serde(skip)]
    radius: Vec<f64>,
    #[serde(skip)]
    index: Index,
}

/// Fraction of a segment by which [`ray_hit`] extends it at each end, so that rounding
/// cannot let a ray slip between two segments through their common vertex.
const VERTEX_SLACK: f64 = 1e-9;

/// Distance along the ray `c + rho e` (rho > 0) to the segment p0-p1, if they meet.
/// Misses are decided without a division.
#[inline]
fn ray_hit(c: [f64; 2], e: [f64; 2], p0: [f64; 2], p1: [f64; 2]) -> Option<f64> {
    let w = [p1[0] - p0[0], p1[1] - p0[1]];
    let den = e[0] * w[1] - e[1] * w[0];
    let a = [p0[0] - c[0], p0[1] - c[1]];
    // u = un / den in [0, 1] and rho = rn / den > 0. The range of u is widened by
    // VERTEX_SLACK of the segment at both ends: a ray through a shared vertex (a centred
    // bit whose blade points exactly at a node) must meet at least one of the two
    // segments, whatever the rounding of un in each.
    let un = a[0] * e[1] - a[1] * e[0];
    let rn = a[0] * w[1] - a[1] * w[0];
    let slack = VERTEX_SLACK * den.abs();
    let inside = if den > 0.0 {
        un >= -slack && un <= den + slack && rn > 0.0
    } else if den < 0.0 {
        un <= slack && un >= den - slack && rn < 0.0
    } else {
        false
    };
    inside.then(|| rn / den)
}

/// Lateral depth r - rho for the farthest hit rho, m; minus infinity (no wall) when no
/// segment met the ray (`best` is minus infinity), never r - (-inf) = +inf.
#[inline]
fn depth_from_hit(r: f64, best: f64) -> f64 {
    if best == f64::NEG_INFINITY {
        f64::NEG_INFINITY
    } else {
        r - best
    }
}

/// Reads the first cache line of `slice` so that a later access finds it in cache (a safe
/// stand-in for a prefetch: the value is discarded).
#[inline]
fn touch(slice: &[Entry]) {
    if let Some(e) = slice.first() {
        std::hint::black_box(e.hi);
    }
}

impl LateralHistory {
    /// A history whose wall is the circle of radius r about the hole axis (every centre
    /// at the origin), with nodes up to `k_hi` written.
    pub fn new(grid: AngleGrid, n_blades: u32, r: f64, regen_order: u32, k_hi: i64) -> Self {
        let n = n_blades as usize;
        let lag_min = (grid.per_blade / 2).max(1);
        let lag_max = regen_order as i64 * grid.per_blade + grid.per_blade / 2;
        let cap = lag_max + grid.per_blade + 4;
        let slots = cap as usize;
        let mut h = LateralHistory {
            grid,
            n,
            r,
            lag_min,
            lag_max,
            cap,
            k_hi,
            centre: vec![[0.0; 2]; slots],
            pull: vec![0.0; slots * n],
            tips: Vec::new(),
            tip_offset: Vec::new(),
            radius: Vec::new(),
            index: Index::default(),
        };
        h.rebuild();
        h
    }

    #[inline]
    fn slot(&self, k: i64) -> usize {
        k.rem_euclid(self.cap) as usize
    }

    #[inline]
    fn holds(&self, k: i64) -> bool {
        k <= self.k_hi && k > self.k_hi - self.cap
    }

    /// Tip of blade j at node k (both held), m.
    #[inline]
    fn tip(&self, k: i64, blade: usize) -> [f64; 2] {
        self.tips[self.slot(k) * self.n + blade]
    }

    /// Oldest node any window can reach: a backward rotation may bring the window back by
    /// at most one blade spacing below the newest node.
    #[inline]
    fn k_oldest(&self) -> i64 {
        self.k_hi - self.lag_max - self.grid.per_blade
    }

    #[inline]
    fn in_window(&self, k: i64, k_now: i64) -> bool {
        k >= (k_now - self.lag_max).max(self.k_oldest())
            && k < k_now - self.lag_min
            && self.holds(k)
            && self.holds(k + 1)
    }

    /// Recomputes the derived tips and the search index from the recorded nodes (after
    /// deserialization, or to reset the bounds).
    pub fn rebuild(&mut self) {
        let per_rev = self.grid.per_rev as usize;
        let unit = (0..per_rev)
            .map(|a| {
                let t = a as f64 * self.grid.delta;
                [t.cos(), t.sin()]
            })
            .collect();
        let n_buckets = (per_rev / 4).max(8);
        // A bucket spans two nodes: about three segments of each pass in the window.
        let passes = (self.lag_max + self.grid.per_blade) / self.grid.per_blade + 1;
        let bucket_cap = (4 * passes as usize).max(16);
        self.index = Index {
            unit,
            entries: vec![Entry { hi: 0.0, key: 0 }; n_buckets * bucket_cap],
            lens: vec![0; n_buckets],
            purge_at: vec![(bucket_cap as u32 * 2) / 3; n_buckets],
            n_buckets,
            bucket_cap,
            bucket_width: TAU / n_buckets as f64,
            chunk_filed: (self.k_hi - self.cap).div_euclid(CHUNK) - 1,
            c_max: 0.0,
            pull_max: 0.0,
            span_max: 0.0,
            bounds_at: self.k_hi,
        };
        let slots = self.cap as usize;
        self.tips = vec![[0.0; 2]; slots * self.n];
        self.tip_offset = vec![[0.0; 2]; slots * self.n];
        self.radius = vec![0.0; slots * self.n];
        for k in self.k_hi - self.cap + 1..=self.k_hi {
            self.derive_tips(k);
        }
        self.recompute_bounds();
        self.file_up_to(self.k_hi - self.lag_min - 1);
    }

    fn derive_tips(&mut self, k: i64) {
        let s = self.slot(k);
        let c = self.centre[s];
        for j in 0..self.n {
            let a = (k + j as i64 * self.grid.per_blade).rem_euclid(self.grid.per_rev) as usize;
            let u = self.index.unit[a];
            let rr = self.r - self.pull[s * self.n + j];
            let p = [c[0] + rr * u[0], c[1] + rr * u[1]];
            self.tips[s * self.n + j] = p;
            // In the frame of the nominal direction u the tip is (rr + C.u, u x C): its angle
            // is atan(x) with x = (u x C) / (rr + C.u), and atan(x) lies between x and
            // x - x^3/3 for |x| <= 1.
            let along = rr + c[0] * u[0] + c[1] * u[1];
            let across = u[0] * c[1] - u[1] * c[0];
            let x = if along > 0.0 {
                across / along
            } else {
                f64::INFINITY
            };
            self.tip_offset[s * self.n + j] = if x.abs() <= 1.0 {
                let y = x - x * x * x / 3.0;
                [x.min(y), x.max(y)]
            } else {
                [-PI, PI]
            };
            self.radius[s * self.n + j] = (p[0] * p[0] + p[1] * p[1]).sqrt();
        }
    }

    fn recompute_bounds(&mut self) {
        let mut c_max = 0.0f64;
        let mut pull_max = 0.0f64;
        for s in 0..self.cap as usize {
            c_max = c_max.max(self.centre[s][0].hypot(self.centre[s][1]));
            for j in 0..self.n {
                pull_max = pull_max.max(self.pull[s * self.n + j]);
            }
        }
        self.index.c_max = c_max;
        self.index.pull_max = pull_max;
        self.index.bounds_at = self.k_hi;
    }

    /// Files the chunks of every blade whose first segment is at most `k_last`.
    fn file_up_to(&mut self, k_last: i64) {
        let first = self
            .index
            .chunk_filed
            .max((self.k_hi - self.cap + 1).div_euclid(CHUNK) - 1)
            + 1;
        let last = k_last.div_euclid(CHUNK);
        for c in first..=last {
            self.file_chunk(c);
        }
        self.index.chunk_filed = self.index.chunk_filed.max(last);
    }

    /// Files chunk `c`: segments (k, k+1) for k in c*CHUNK .. (c+1)*CHUNK, of every blade,
    /// under one entry per blade bounded by the largest tip radius of its nodes.
    fn file_chunk(&mut self, c: i64) {
        let k0 = c * CHUNK;
        let nodes = k0..=k0 + CHUNK;
        if !nodes.clone().all(|k| self.holds(k)) {
            return;
        }
        for j in 0..self.n {
            let mut hi = 0.0f64;
            let (mut lo, mut top) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut prev_lo = f64::NAN;
            for k in nodes.clone() {
                let i = self.slot(k) * self.n + j;
                hi = hi.max(self.radius[i]);
                let nominal = (k + j as i64 * self.grid.per_blade) as f64 * self.grid.delta;
                let [olo, ohi] = self.tip_offset[i];
                let (a_lo, a_hi) = (nominal + olo, nominal + ohi);
                if prev_lo.is_finite() {
                    self.index.span_max = self.index.span_max.max(a_hi - prev_lo);
                }
                prev_lo = a_lo;
                lo = lo.min(a_lo);
                top = top.max(a_hi);
            }
            let pad = 1e-9;
            let entry = Entry {
                hi,
                key: (c << 4) | j as i64,
            };
            self.for_buckets(lo - pad, top + pad, |h, b| h.insert(b, entry));
        }
    }

    /// Calls `f` for every bucket overlapping the polar-angle range [lo, top] (rad).
    #[inline]
    fn for_buckets(&mut self, lo: f64, top: f64, mut f: impl FnMut(&mut Self, usize)) {
        let nb = self.index.n_buckets as i64;
        let w = self.index.bucket_width;
        let b0 = super::nodes::floor_i64(lo / w);
        let b1 = super::nodes::floor_i64(top / w);
        for b in b0..=b1.min(b0 + nb - 1) {
            f(self, b.rem_euclid(nb) as usize);
        }
    }

    /// The filed entries of bucket b, by decreasing bound.
    #[inline]
    fn bucket(&self, b: usize) -> &[Entry] {
        let start = b * self.index.bucket_cap;
        &self.index.entries[start..start + self.index.lens[b] as usize]
    }

    fn insert(&mut self, b: usize, entry: Entry) {
        let ix = &mut self.index;
        if ix.lens[b] >= ix.purge_at[b] {
            let oldest = self.k_hi - self.lag_max - self.grid.per_blade;
            let start = b * ix.bucket_cap;
            let mut kept = 0;
            for i in 0..ix.lens[b] as usize {
                let e = ix.entries[start + i];
                if (e.chunk() + 1) * CHUNK >= oldest {
                    ix.entries[start + kept] = e;
                    kept += 1;
                }
            }
            ix.lens[b] = kept as u32;
            if kept + 1 >= ix.bucket_cap {
                self.grow();
            }
            let ix = &mut self.index;
            let len = ix.lens[b];
            ix.purge_at[b] = (len + (len / 2).max(8)).min(ix.bucket_cap as u32 - 1);
        }
        let ix = &mut self.index;
        let start = b * ix.bucket_cap;
        let len = ix.lens[b] as usize;
        let list = &mut ix.entries[start..start + len + 1];
        let at = list[..len].partition_point(|e| e.hi > entry.hi);
        list.copy_within(at..len, at + 1);
        list[at] = entry;
        ix.lens[b] += 1;
    }

    /// Doubles the capacity of every bucket.
    fn grow(&mut self) {
        let ix = &mut self.index;
        let cap = ix.bucket_cap * 2;
        let mut entries = vec![Entry { hi: 0.0, key: 0 }; ix.n_buckets * cap];
        for b in 0..ix.n_buckets {
            let len = ix.lens[b] as usize;
            let (from, to) = (b * ix.bucket_cap, b * cap);
            entries[to..to + len].copy_from_slice(&ix.entries[from..from + len]);
        }
        ix.entries = entries;
        ix.bucket_cap = cap;
    }

    /// Records node k: bit centre `c` (m) at the crossing and each blade's pull-back
    /// `pull[j]` (m).
    fn put(&mut self, k: i64, c: [f64; 2], pull: &[f64]) {
        if k > self.k_hi {
            self.k_hi = k;
        } else if !self.holds(k) {
            return;
        }
        let s = self.slot(k);
        self.centre[s] = c;
        self.pull[s * self.n..(s + 1) * self.n].copy_from_slice(&pull[..self.n]);
        self.derive_tips(k);
        self.index.c_max = self.index.c_max.max(c[0].hypot(c[1]));
        for &p in &pull[..self.n] {
            self.index.pull_max = self.index.pull_max.max(p);
        }
        // A rewritten node (the bit came back over it) changes chunks already filed.
        let (c0, c1) = ((k - 1).div_euclid(CHUNK), k.div_euclid(CHUNK));
        if c0 <= self.index.chunk_filed {
            self.file_chunk(c0);
        }
        if c1 != c0 && c1 <= self.index.chunk_filed {
            self.file_chunk(c1);
        }
    }

    /// Commits an accepted step: the bit turned from `theta0` to `theta1` while its centre
    /// moved from `c0` to `c1`; `pull[j]` is blade j's penetration beyond d_lc (m).
    pub fn commit(&mut self, theta0: f64, theta1: f64, c0: [f64; 2], c1: [f64; 2], pull: &[f64]) {
        for (k, l) in self.grid.crossings(theta0, theta1) {
            let c = [c0[0] + l * (c1[0] - c0[0]), c0[1] + l * (c1[1] - c0[1])];
            self.put(k, c, pull);
        }
        if self.k_hi - self.index.bounds_at >= self.cap {
            self.recompute_bounds();
        }
        self.file_up_to(self.k_hi - self.lag_min - 1);
    }

    /// Lateral depth (m) of a blade whose ray leaves the bit centre `c` (m) along the unit
    /// vector `e` of polar angle `phi` (unwrapped, rad), with the bit at rotation angle
    /// `theta` (rad), by the index. Minus infinity where no history meets the ray.
    pub fn depth(&self, c: [f64; 2], theta: f64, e: [f64; 2], phi: f64) -> f64 {
        let k_now = self.grid.floor(theta);
        let ix = &self.index;
        let r_hi = self.r + ix.c_max;
        let r_lo = (self.r - ix.c_max - ix.pull_max) * (0.5 * ix.span_max).min(1.0).cos();
        let cc = c[0] * c[0] + c[1] * c[1];
        let ce = c[0] * e[0] + c[1] * e[1];
        if r_lo * r_lo <= cc {
            return self.depth_brute(c, theta, e);
        }
        // At distance R from the axis the ray's polar angle is phi + asin(x), x = (e x c) / R,
        // and asin(x) lies between x and x / sqrt(1 - x^2).
        let across = e[0] * c[1] - e[1] * c[0];
        let (mut lo, mut top) = (f64::INFINITY, f64::NEG_INFINITY);
        for rad in [r_lo, r_hi] {
            let x = across / rad;
            let y = x / (1.0 - x * x).sqrt();
            lo = lo.min(x.min(y));
            top = top.max(x.max(y));
        }
        let pad = 1e-9;
        let (lo, top) = (phi + lo - pad, phi + top + pad);
        let nb = ix.n_buckets as i64;
        let w = ix.bucket_width;
        let (b0, b1) = (
            super::nodes::floor_i64(lo / w),
            super::nodes::floor_i64(top / w),
        );
        let mut best = f64::NEG_INFINITY;
        let mut best_r = f64::NEG_INFINITY;
        // The blades sweep forward: warm the next buckets for the coming steps.
        let ahead = (b1 + 1).rem_euclid(nb) as usize;
        touch(self.bucket(ahead));
        for b in b0..=b1.min(b0 + nb - 1) {
            for entry in self.bucket(b.rem_euclid(nb) as usize) {
                if entry.hi <= best_r {
                    break;
                }
                let j = entry.blade();
                let k0 = entry.chunk() * CHUNK;
                let whole = self.in_window(k0, k_now) && self.in_window(k0 + CHUNK - 1, k_now);
                for k in k0..k0 + CHUNK {
                    if !whole && !self.in_window(k, k_now) {
                        continue;
                    }
                    let (i0, i1) = (self.slot(k) * self.n + j, self.slot(k + 1) * self.n + j);
                    if self.radius[i0].max(self.radius[i1]) <= best_r {
                        continue;
                    }
                    if let Some(rho) = ray_hit(c, e, self.tips[i0], self.tips[i1]) {
                        if rho > best {
                            best = rho;
                            best_r = (cc + 2.0 * rho * ce + rho * rho).sqrt();
                        }
                    }
                }
            }
        }
        depth_from_hit(self.r, best)
    }

    /// The same depth by scanning every segment of the window (test oracle).
    pub fn depth_brute(&self, c: [f64; 2], theta: f64, e: [f64; 2]) -> f64 {
        let k_now = self.grid.floor(theta);
        let mut best = f64::NEG_INFINITY;
        for k in (k_now - self.lag_max).max(self.k_oldest())..k_now - self.lag_min {
            if !self.in_window(k, k_now) {
                continue;
            }
            for j in 0..self.n {
                if let Some(rho) = ray_hit(c, e, self.tip(k, j), self.tip(k + 1, j)) {
                    best = best.max(rho);
                }
            }
        }
        depth_from_hit(self.r, best)
    }

    /// Number of segments of the window (what the brute-force scan tests per blade).
    pub fn window_segments(&self) -> usize {
        (self.lag_max - self.lag_min) as usize * self.n
    }

    /// Bytes held, including the derived index.
    pub fn memory_bytes(&self) -> usize {
        let nodes = self.centre.capacity() * 16 + self.pull.capacity() * 8;
        let derived = self.tips.capacity() * 16
            + self.radius.capacity() * 8
            + self.tip_offset.capacity() * 16
            + self.index.unit.capacity() * 16;
        let filed = self.index.entries.capacity() * std::mem::size_of::<Entry>()
            + self.index.lens.capacity() * 8;
        nodes + derived + filed
    }

    /// Checks a restored history against the parameters before anything is derived from
    /// it: grid, blade count, radius, window and ring sizes as [`LateralHistory::new`]
    /// makes them, a newest node within range, centres finite, pull-backs in [0, r].
    pub(crate) fn check(&self, p: &super::params::Params) -> Result<(), String> {
        self.grid.check(p.angular_nodes, p.n_blades)?;
        let per_blade = self.grid.per_blade;
        let lag_min = (per_blade / 2).max(1);
        let lag_max = p.regen_order as i64 * per_blade + per_blade / 2;
        let cap = lag_max + per_blade + 4;
        let sizes = (self.n, self.lag_min, self.lag_max, self.cap);
        if sizes != (p.n_blades as usize, lag_min, lag_max, cap) {
            return Err(format!(
                "lateral history sizes (blades, window, ring) {sizes:?} do not match the \
                 parameters ({}, {lag_min}, {lag_max}, {cap})",
                p.n_blades
            ));
        }
        if self.r.to_bits() != p.r.to_bits() {
            return Err(format!(
                "lateral history radius {} is not r = {}",
                self.r, p.r
            ));
        }
        let slots = cap as usize;
        if self.centre.len() != slots || self.pull.len() != slots * self.n {
            return Err(format!(
                "lateral history holds {} centres and {} pull-backs (expected {slots} and {})",
                self.centre.len(),
                self.pull.len(),
                slots * self.n
            ));
        }
        if self.k_hi.abs() > super::nodes::MAX_NODE {
            return Err(format!(
                "lateral history node {} is out of range",
                self.k_hi
            ));
        }
        let finite = |c: &[f64; 2]| c[0].is_finite() && c[1].is_finite();
        if let Some(i) = self.centre.iter().position(|c| !finite(c)) {
            return Err(format!(
                "lateral history centre {i} is {:?}",
                self.centre[i]
            ));
        }
        if let Some(i) = self.pull.iter().position(|&e| !(0.0..=p.r).contains(&e)) {
            return Err(format!("lateral history pull-back {i} is {}", self.pull[i]));
        }
        Ok(())
    }
}
