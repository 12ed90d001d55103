//! Lateral cutting history (Eqs. 12-16): blade-tip trajectories and the lateral depth.
//!
//! At every rotation-angle node k the bit crosses, the tip of each blade j is recorded at
//! `C_k + (r - e_kj) (cos, sin)(theta_k + theta_j)`, where `C_k` is the bit centre at the
//! crossing, `theta_j` the blade's angle on the grid ([`super::blades`]) and `e_kj` the part
//! of that blade's penetration beyond d_lc (not cut, Eq. 9).
//! Blade j's trajectory is the polyline through its tips at consecutive nodes.
//!
//! The lateral depth of blade i is `r - rho`, where rho is the largest distance from the
//! current bit centre at which the blade's ray (direction theta + theta_i) meets a
//! trajectory segment of blade i's window. A segment (k, k+1) belongs to the window when
//! `k >= k_now - lag_max_i` and `k + 1 <= k_now - lag_min_i` with `k_now = floor(theta/delta)`.
//! The lags are rotation angles, in nodes: `lag_min_i` is half the blade's leading gap
//! (this excludes the blade's own current pass, which lies at radius r and would hide
//! every earlier cut) and `lag_max_i` lies halfway between the s-th and the (s+1)-th
//! earlier pass of a blade over blade i's position (so the s-th earlier pass is held
//! whole). For equally spaced blades these are half a spacing and s spacings and a half.
//! Where no segment meets the ray the depth is minus infinity: no wall, no contact.
//!
//! Query cost. Segments are filed in buckets by the polar angle (about the hole axis) that
//! they span, each bucket sorted by the largest distance of its segments from the axis. A
//! query visits only the buckets that its ray can cross at the radii present in the
//! history and stops in each as soon as no remaining segment can lie farther out than the
//! best hit found (less a margin far above round-off, so the exact maximum is found
//! whatever the visiting order); within a filed chunk only the segments whose ends lie on
//! both sides of the ray's line get the full intersection test. The derived per-node
//! arrays are a power-of-two ring (no division per access).
//! [`LateralHistory::depth_brute`] is the test oracle: it scans every segment of the
//! window with its own geometry (tips recomputed from the records, Cramer's rule) and
//! agrees with the index to round-off (tested to 1e-12 m on every query of recorded runs).

use super::blades::BladeLayout;
use super::nodes::{AngleGrid, RingSpan};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Segments filed under one index entry.
const CHUNK: i64 = 8;

/// Bits of an entry's key that hold the blade: the key is `(c << BLADE_BITS) | blade`.
const BLADE_BITS: u32 = 4;

// Every blade number fits in the key's blade bits.
const _: () = assert!(super::params::MAX_BLADES <= 1 << BLADE_BITS);

/// One filed chunk: blade `key & 15`'s trajectory over the segments (k, k+1) for k in
/// `c * CHUNK .. (c + 1) * CHUNK`, `c = key >> 4` (an arithmetic shift: the floor, also
/// for the negative chunks of a bit turned back before its start). A node rewritten after a backward rotation files its segments again; the
/// stale entries stay until purged, which is harmless: a query always tests the current
/// geometry, and the fresh entry carries the current bound.
#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    /// Largest distance of the segment from the hole axis when filed, m.
    hi: f64,
    key: i64,
    /// Polar-angle range of the chunk's first segment, relative to the lower boundary of
    /// the bucket this copy is filed in (rad, rounded outwards): segment `k0 + i` lies
    /// within `[seg_lo, seg_hi] + i delta`, so a query passes over the segments whose range
    /// misses the ray's part inside the bucket without touching their tips.
    seg_lo: f32,
    seg_hi: f32,
}

impl Entry {
    #[inline]
    fn chunk(&self) -> i64 {
        self.key >> BLADE_BITS
    }
    #[inline]
    fn blade(&self) -> usize {
        (self.key & ((1 << BLADE_BITS) - 1)) as usize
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
    /// Lower bound of the distance from the hole axis of any filed segment, m (from
    /// `c_max`, `pull_max` and `span_max`; kept so that a query takes no cosine).
    r_lo: f64,
    /// 1 / bucket_width, rad^-1.
    inv_width: f64,
    /// Bucket width, rad.
    width: f64,
    /// 1 / node spacing, rad^-1.
    inv_delta: f64,
    /// Unit vector of each bucket's lower boundary (polar angle b * bucket_width).
    bound_unit: Vec<[f64; 2]>,
    /// The last node whose tips were derived and its global angle node (k mod
    /// angular_nodes): the next node's follows without a division.
    last_derived: (i64, usize),
    /// The derived per-node arrays (tips, radii, offsets) are a ring of a power-of-two
    /// length: node k lives in slot `k & ring_mask` (no division).
    ring_mask: usize,
    /// Node offset of each blade from the first.
    blade_nodes: Vec<usize>,
    /// Each blade's window `(lag_min_i, lag_max_i)`, nodes.
    windows: Vec<(i64, i64)>,
}

/// The trajectory history of all blades.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LateralHistory {
    grid: AngleGrid,
    n: usize,
    r: f64,
    /// Smallest `lag_min_i` of the blades, nodes.
    lag_min: i64,
    /// Largest `lag_max_i` of the blades, nodes.
    lag_max: i64,
    /// The nodes held (ring length, newest node) and the slot of each.
    ring: RingSpan,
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

/// Side of the ray's line on which `p` lies: `(p - c) x e` computed exactly as the `un` of
/// [`ray_hit`] (so `ray_hit` can only accept the segment p0-p1 when `side(p0) >= 0` and
/// `side(p1) <= 0` up to round-off, or the mirror case).
#[inline]
fn side(c: [f64; 2], e: [f64; 2], p: [f64; 2]) -> f64 {
    let a = [p[0] - c[0], p[1] - c[1]];
    a[0] * e[1] - a[1] * e[0]
}

/// Round-off allowance (m) of the straddle test against `ray_hit`'s own (`un <= den`): the
/// two differ by a few units in the last place of lengths of about 0.1 m (1e-17 m).
const SIDE_SLACK: f64 = 1e-15;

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
    if let Some(e) = slice.last() {
        std::hint::black_box(e.hi);
    }
}

/// Widening (rad) of an entry's segment ranges when filed: above the rounding of the
/// angles (unwrapped angles of up to 1e6 rad are exact to 1e-10 rad) and of their f32
/// storage (a few 1e-7 rad for the ranges of up to 2 pi + 1 that occur), far below the
/// node spacing.
const SEG_PAD: f64 = 1e-5;

/// Margin (m) by which a bound must lie below the best hit's distance from the axis before
/// it is skipped: far above the round-off of the radii (about 1e-17 m), so the query
/// finds the exact maximum over the segments whatever order it visits them in.
const PRUNE_MARGIN: f64 = 1e-15;

/// Relative allowance on the ray's distance from the axis at a bucket boundary (its
/// round-off is about 1e-15 relative): a bucket or an entry is passed over only when the
/// ray lies beyond its bound by more than this.
const RAY_RADIUS_SLACK: f64 = 1e-9;

impl LateralHistory {
    /// A history whose wall is the circle of radius r about the hole axis (every centre
    /// at the origin), with nodes up to `k_hi` written, for the blades of `layout`.
    pub fn new(grid: AngleGrid, layout: &BladeLayout, r: f64, regen_order: u32, k_hi: i64) -> Self {
        let n = layout.n();
        let (lag_min, lag_max, cap) = Self::sizes(&grid, layout, regen_order);
        let slots = cap as usize;
        let mut h = LateralHistory {
            grid,
            n,
            r,
            lag_min,
            lag_max,
            ring: RingSpan::new(cap as usize, k_hi),
            centre: vec![[0.0; 2]; slots],
            pull: vec![0.0; slots * n],
            tips: Vec::new(),
            tip_offset: Vec::new(),
            radius: Vec::new(),
            index: Index::default(),
        };
        h.rebuild(layout, regen_order);
        h
    }

    /// Smallest and largest lag of the blades' windows and the ring length, nodes.
    fn sizes(grid: &AngleGrid, layout: &BladeLayout, regen_order: u32) -> (i64, i64, i64) {
        let (lag_min, lag_max) = layout.lag_bounds(regen_order);
        (lag_min, lag_max, lag_max + grid.per_blade + 4)
    }

    /// Slot of node k in the serialized records.
    #[inline]
    fn slot(&self, k: i64) -> usize {
        self.ring.slot(k)
    }

    /// Index of blade j at node k in the derived arrays (a power-of-two ring).
    #[inline]
    fn at(&self, k: i64, blade: usize) -> usize {
        ((k as usize) & self.index.ring_mask) * self.n + blade
    }

    #[inline]
    fn holds(&self, k: i64) -> bool {
        self.ring.holds(k)
    }

    /// Oldest node any window can reach: a backward rotation may bring the window back by
    /// at most one blade spacing below the newest node.
    #[inline]
    fn k_oldest(&self) -> i64 {
        self.ring.k_hi() - self.lag_max - self.grid.per_blade
    }

    /// The first segments (k, k+1) of blade `blade`'s window for the bit at node `k_now`:
    /// k runs over `lo..end`. Both nodes of each are held.
    #[inline]
    fn window(&self, k_now: i64, blade: usize) -> (i64, i64) {
        let (lag_min, lag_max) = self.index.windows[blade];
        let lo = (k_now - lag_max)
            .max(self.k_oldest())
            .max(self.ring.k_hi() - self.ring.cap() + 1);
        let end = (k_now - lag_min).min(self.ring.k_hi());
        (lo, end)
    }

    /// Global node of blade `blade` given the first blade's global node `a0`.
    #[inline]
    fn blade_node(&self, a0: usize, blade: usize) -> usize {
        let a = a0 + self.index.blade_nodes[blade];
        let per_rev = self.grid.per_rev as usize;
        if a >= per_rev { a - per_rev } else { a }
    }

    /// Recomputes the derived tips and the search index from the recorded nodes, for the
    /// blades of `layout` and regeneration order `regen_order` (after deserialization, or
    /// to reset the bounds).
    pub fn rebuild(&mut self, layout: &BladeLayout, regen_order: u32) {
        self.ring.rebuild();
        let per_rev = self.grid.per_rev as usize;
        let unit = (0..per_rev)
            .map(|a| {
                let t = a as f64 * self.grid.delta;
                [t.cos(), t.sin()]
            })
            .collect();
        let n_buckets = (per_rev / CHUNK as usize).max(8);
        // A bucket spans one chunk of nodes: about two entries of each pass in the window.
        let passes = (self.lag_max + self.grid.per_blade) / self.grid.per_blade + 1;
        let bucket_cap = (4 * passes as usize).max(16);
        let ring = (self.ring.cap() as usize).next_power_of_two();
        let bound_unit = (0..n_buckets)
            .map(|b| {
                let t = b as f64 * TAU / n_buckets as f64;
                [t.cos(), t.sin()]
            })
            .collect();
        self.index = Index {
            bound_unit,
            last_derived: (i64::MIN, 0),
            unit,
            entries: vec![Entry::default(); n_buckets * bucket_cap],
            lens: vec![0; n_buckets],
            purge_at: vec![(bucket_cap as u32 * 2) / 3; n_buckets],
            n_buckets,
            bucket_cap,
            chunk_filed: (self.ring.k_hi() - self.ring.cap()).div_euclid(CHUNK) - 1,
            c_max: 0.0,
            pull_max: 0.0,
            span_max: 0.0,
            bounds_at: self.ring.k_hi(),
            r_lo: 0.0,
            inv_width: n_buckets as f64 / TAU,
            width: TAU / n_buckets as f64,
            inv_delta: 1.0 / self.grid.delta,
            ring_mask: ring - 1,
            blade_nodes: layout.nodes().iter().map(|&o| o as usize).collect(),
            windows: (0..layout.n())
                .map(|i| layout.lag_window(i, regen_order))
                .collect(),
        };
        self.tips = vec![[0.0; 2]; ring * self.n];
        self.tip_offset = vec![[0.0; 2]; ring * self.n];
        self.radius = vec![0.0; ring * self.n];
        for k in self.ring.k_hi() - self.ring.cap() + 1..=self.ring.k_hi() {
            self.derive_tips(k);
        }
        self.recompute_bounds();
        self.file_up_to(self.ring.k_hi() - self.lag_min - 1);
        self.update_r_lo();
    }

    fn derive_tips(&mut self, k: i64) {
        let s = self.slot(k);
        let c = self.centre[s];
        let per_rev = self.grid.per_rev as usize;
        let (last_k, last_a) = self.index.last_derived;
        let a0 = if k == last_k.wrapping_add(1) {
            if last_a + 1 == per_rev { 0 } else { last_a + 1 }
        } else {
            k.rem_euclid(self.grid.per_rev) as usize
        };
        self.index.last_derived = (k, a0);
        for j in 0..self.n {
            let a = self.blade_node(a0, j);
            let u = self.index.unit[a];
            let rr = self.r - self.pull[s * self.n + j];
            let p = [c[0] + rr * u[0], c[1] + rr * u[1]];
            let i = self.at(k, j);
            self.tips[i] = p;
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
            self.tip_offset[i] = if x.abs() <= 1.0 {
                let y = x - x * x * x / 3.0;
                [x.min(y), x.max(y)]
            } else {
                [-PI, PI]
            };
            self.radius[i] = (p[0] * p[0] + p[1] * p[1]).sqrt();
        }
    }

    /// Upper bound of the polar-angle span (rad) of blade j's segment (k, k+1).
    #[inline]
    fn span(&self, k: i64, blade: usize) -> f64 {
        let lo = self.tip_offset[self.at(k, blade)][0];
        let hi = self.tip_offset[self.at(k + 1, blade)][1];
        self.grid.delta + hi - lo
    }

    /// Recomputes the bounds exactly from the held nodes (they only grow in between, so
    /// one excursion widens the queries for at most one ring length).
    fn recompute_bounds(&mut self) {
        let mut c2_max = 0.0f64;
        let mut pull_max = 0.0f64;
        for s in 0..self.ring.cap() as usize {
            let [x, y] = self.centre[s];
            c2_max = c2_max.max(x * x + y * y);
            for j in 0..self.n {
                pull_max = pull_max.max(self.pull[s * self.n + j]);
            }
        }
        let mut span_max = 0.0f64;
        for k in self.ring.k_hi() - self.ring.cap() + 1..self.ring.k_hi() {
            for j in 0..self.n {
                span_max = span_max.max(self.span(k, j));
            }
        }
        self.index.c_max = c2_max.sqrt();
        self.index.pull_max = pull_max;
        self.index.span_max = span_max;
        self.index.bounds_at = self.ring.k_hi();
    }

    /// Refreshes the cached lower bound of the segments' distance from the axis.
    fn update_r_lo(&mut self) {
        let ix = &mut self.index;
        ix.r_lo = (self.r - ix.c_max - ix.pull_max) * (0.5 * ix.span_max).min(1.0).cos();
    }

    /// Files the chunks of every blade whose first segment is at most `k_last`.
    fn file_up_to(&mut self, k_last: i64) {
        let first = self
            .index
            .chunk_filed
            .max((self.ring.k_hi() - self.ring.cap() + 1).div_euclid(CHUNK) - 1)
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
        if !(self.holds(k0) && self.holds(k0 + CHUNK)) {
            return;
        }
        let base = k0 as f64 * self.grid.delta;
        for j in 0..self.n {
            let mut hi = 0.0f64;
            let (mut lo, mut top) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut prev_lo = f64::NAN;
            let (mut o_lo, mut o_hi) = (f64::INFINITY, f64::NEG_INFINITY);
            let nominal0 = base + self.index.blade_nodes[j] as f64 * self.grid.delta;
            for (step, k) in (k0..=k0 + CHUNK).enumerate() {
                let i = self.at(k, j);
                hi = hi.max(self.radius[i]);
                let nominal = nominal0 + step as f64 * self.grid.delta;
                let [olo, ohi] = self.tip_offset[i];
                o_lo = o_lo.min(olo);
                o_hi = o_hi.max(ohi);
                let (a_lo, a_hi) = (nominal + olo, nominal + ohi);
                if prev_lo.is_finite() {
                    self.index.span_max = self.index.span_max.max(a_hi - prev_lo);
                }
                prev_lo = a_lo;
                lo = lo.min(a_lo);
                top = top.max(a_hi);
            }
            let pad = 1e-9;
            let key = (c << BLADE_BITS) | j as i64;
            // Segment i of the chunk lies within [nominal0 + i delta + o_lo, nominal0 +
            // (i + 1) delta + o_hi] for the chunk's smallest and largest tip offsets.
            let (first_lo, first_hi) = (nominal0 + o_lo, nominal0 + self.grid.delta + o_hi);
            let width = self.index.width;
            self.for_buckets(lo - pad, top + pad, |h, b, unwrapped| {
                let origin = unwrapped as f64 * width;
                h.insert(
                    b,
                    Entry {
                        hi,
                        key,
                        seg_lo: (first_lo - origin - SEG_PAD) as f32,
                        seg_hi: (first_hi - origin + SEG_PAD) as f32,
                    },
                )
            });
        }
    }

    /// Bucket of the polar angle `a` (rad, unwrapped), before wrapping.
    #[inline]
    fn bucket_of(&self, a: f64) -> i64 {
        super::nodes::floor_i64(a * self.index.inv_width)
    }

    /// Calls `f` for every bucket overlapping the polar-angle range [lo, top] (rad).
    #[inline]
    fn for_buckets(&mut self, lo: f64, top: f64, mut f: impl FnMut(&mut Self, usize, i64)) {
        let nb = self.index.n_buckets;
        let b0 = self.bucket_of(lo);
        let b1 = self.bucket_of(top);
        let mut b = b0.rem_euclid(nb as i64) as usize;
        for unwrapped in b0..=b1.min(b0 + nb as i64 - 1) {
            f(self, b, unwrapped);
            b += 1;
            if b == nb {
                b = 0;
            }
        }
    }

    /// The filed entries of bucket b, by increasing bound (a new pass, usually the
    /// outermost, is filed at the end with few entries to move).
    #[inline]
    fn bucket(&self, b: usize) -> &[Entry] {
        let start = b * self.index.bucket_cap;
        &self.index.entries[start..start + self.index.lens[b] as usize]
    }

    fn insert(&mut self, b: usize, entry: Entry) {
        let ix = &mut self.index;
        if ix.lens[b] >= ix.purge_at[b] {
            let oldest = self.ring.k_hi() - self.lag_max - self.grid.per_blade;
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
        // Insertion from the end: before every entry of a larger bound.
        let mut at = len;
        while at > 0 && list[at - 1].hi > entry.hi {
            list[at] = list[at - 1];
            at -= 1;
        }
        list[at] = entry;
        ix.lens[b] += 1;
    }

    /// Doubles the capacity of every bucket.
    fn grow(&mut self) {
        let ix = &mut self.index;
        let cap = ix.bucket_cap * 2;
        let mut entries = vec![Entry::default(); ix.n_buckets * cap];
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
        let s = if k > self.ring.k_hi() {
            self.ring.advance(k)
        } else if self.holds(k) {
            self.slot(k)
        } else {
            return;
        };
        self.centre[s] = c;
        self.pull[s * self.n..(s + 1) * self.n].copy_from_slice(&pull[..self.n]);
        self.derive_tips(k);
        let c2 = c[0] * c[0] + c[1] * c[1];
        if c2 > self.index.c_max * self.index.c_max {
            self.index.c_max = c2.sqrt();
        }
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
        let mut crossed = false;
        let before = (self.index.c_max, self.index.pull_max, self.index.span_max);
        for (k, l) in self.grid.crossings(theta0, theta1) {
            let c = [c0[0] + l * (c1[0] - c0[0]), c0[1] + l * (c1[1] - c0[1])];
            self.put(k, c, pull);
            crossed = true;
        }
        if !crossed {
            return;
        }
        if self.ring.k_hi() - self.index.bounds_at >= self.ring.cap() {
            self.recompute_bounds();
        }
        self.file_up_to(self.ring.k_hi() - self.lag_min - 1);
        if (self.index.c_max, self.index.pull_max, self.index.span_max) != before {
            self.update_r_lo();
        }
    }

    /// Lateral depth (m) of blade `blade`, whose ray leaves the bit centre `c` (m) along
    /// the unit vector `e` of polar angle `phi` (unwrapped, rad), with the bit at rotation
    /// angle `theta` (rad), by the index. Minus infinity where no history meets the ray.
    pub fn depth(&self, c: [f64; 2], theta: f64, e: [f64; 2], phi: f64, blade: usize) -> f64 {
        let k_now = self.grid.floor(theta);
        let ix = &self.index;
        let r_hi = self.r + ix.c_max;
        let r_lo = ix.r_lo;
        let cc = c[0] * c[0] + c[1] * c[1];
        let ce = c[0] * e[0] + c[1] * e[1];
        if r_lo * r_lo <= cc {
            return self.depth_brute(c, theta, e, blade);
        }
        let (k_lo, k_end) = self.window(k_now, blade);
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
        let (width, inv_delta) = (ix.width, ix.inv_delta);
        let nb = ix.n_buckets;
        let (b0, b1) = (self.bucket_of(lo), self.bucket_of(top));
        let count = b1.min(b0 + nb as i64 - 1) - b0 + 1;
        // Along the ray the polar angle moves monotonically from its value at r_lo (the
        // inner end) towards phi, and beyond r_lo the distance from the axis grows with
        // it. Visit the buckets from the outer end inwards: the farthest hit comes early,
        // and once the ray's distance from the axis at a bucket boundary is below the
        // best hit's, no later bucket can hold a farther one.
        let inward_down = across < 0.0;
        let (start, step) = if inward_down { (b1, -1i64) } else { (b0, 1) };
        let q = -across;
        // Distance from the axis of the ray's point on the polar half-line of the unit
        // vector u, where that point lies ahead of c on the growing branch; NaN otherwise.
        let ray_radius = |u: [f64; 2]| {
            let d = u[0] * e[1] - u[1] * e[0];
            let dot = u[0] * e[0] + u[1] * e[1];
            let cu = c[0] * u[1] - c[1] * u[0];
            if dot > 0.0 && q * d > 0.0 && cu * d > 0.0 {
                q / d
            } else {
                f64::NAN
            }
        };
        let mut best = f64::NEG_INFINITY;
        let mut prune = f64::NEG_INFINITY;
        let mut b = start.rem_euclid(nb as i64) as usize;
        // The boundary between this bucket and the next one inwards: the upper one when
        // going up, the lower one when going down.
        let inner_of = |b: usize| {
            if step > 0 {
                if b + 1 == nb { 0 } else { b + 1 }
            } else {
                b
            }
        };
        // The blades sweep forward: warm the next buckets for the coming steps.
        touch(self.bucket(((b1 + 1).rem_euclid(nb as i64)) as usize));
        let mut r_outer = f64::INFINITY;
        let mut unwrapped = start;
        for i in 0..count {
            if r_outer * (1.0 + RAY_RADIUS_SLACK) <= prune {
                break;
            }
            let r_inner = if i + 1 < count {
                ray_radius(ix.bound_unit[inner_of(b)])
            } else {
                f64::NAN
            };
            let list = self.bucket(b);
            // Within this bucket the ray lies at least r_inner from the axis.
            let floor = r_inner * (1.0 - RAY_RADIUS_SLACK);
            // The ray's polar angles inside this bucket, relative to its lower boundary (a
            // hit lies in the bucket of its polar angle, whose list holds its segment).
            let origin = unwrapped as f64 * width;
            let clip = 1e-7;
            let (t_lo, t_top) = ((lo - origin).max(-clip), (top - origin).min(width + clip));
            for entry in list.iter().rev() {
                if entry.hi <= prune.max(floor) {
                    break;
                }
                let k0 = entry.chunk() * CHUNK;
                // The chunk's segments whose polar-angle range meets the ray's: i from
                // ceil(a) to floor(b), widened to the truncations (no libm call; one more
                // segment at most is tested, none missed).
                let a = (t_lo - entry.seg_hi as f64) * inv_delta;
                let b = (t_top - entry.seg_lo as f64) * inv_delta;
                if b.is_nan() || b < 0.0 {
                    continue;
                }
                let (s_lo, s_end) = (a.max(0.0) as i64, (b as i64 + 1).min(CHUNK));
                let (first, end) = ((k0 + s_lo).max(k_lo), (k0 + s_end).min(k_end));
                if first >= end {
                    continue;
                }
                let j = entry.blade();
                let mut i0 = self.at(first, j);
                let mut g0 = side(c, e, self.tips[i0]);
                for k in first..end {
                    let i1 = self.at(k + 1, j);
                    let g1 = side(c, e, self.tips[i1]);
                    // Only a segment whose ends lie on both sides of the ray's line (up to
                    // round-off) can meet it; `ray_hit` decides.
                    let straddles =
                        (g0 >= 0.0 && g1 <= SIDE_SLACK) || (g0 <= 0.0 && g1 >= -SIDE_SLACK);
                    if straddles && self.radius[i0].max(self.radius[i1]) > prune {
                        if let Some(rho) = ray_hit(c, e, self.tips[i0], self.tips[i1]) {
                            if rho > best {
                                best = rho;
                                prune = (cc + 2.0 * rho * ce + rho * rho).sqrt() - PRUNE_MARGIN;
                            }
                        }
                    }
                    i0 = i1;
                    g0 = g1;
                }
            }
            r_outer = r_inner;
            unwrapped += step;
            b = if step > 0 {
                if b + 1 == nb { 0 } else { b + 1 }
            } else if b == 0 {
                nb - 1
            } else {
                b - 1
            };
        }
        depth_from_hit(self.r, best)
    }

    /// The same depth by scanning every segment of the window (test oracle), written from
    /// the definition alone: the tips are computed afresh from the recorded centres and
    /// pull-backs (with the grid's table of unit vectors), blade `blade`'s window is taken
    /// literally node by node, and each segment is met by solving the 2 x 2 system of ray
    /// and segment.
    pub fn depth_brute(&self, c: [f64; 2], theta: f64, e: [f64; 2], blade: usize) -> f64 {
        let k_now = (theta / self.grid.delta).floor() as i64;
        let held = |k: i64| k <= self.ring.k_hi() && k > self.ring.k_hi() - self.ring.cap();
        // The unit vectors of the grid angles: the table of (cos, sin)(a delta).
        let unit = &self.index.unit;
        let tip = |k: i64, j: usize| {
            let s = k.rem_euclid(self.ring.cap()) as usize;
            let a = (k + self.index.blade_nodes[j] as i64).rem_euclid(self.grid.per_rev);
            let [cos, sin] = unit[a as usize];
            let rr = self.r - self.pull[s * self.n + j];
            [self.centre[s][0] + rr * cos, self.centre[s][1] + rr * sin]
        };
        // Oldest node a window may reach: one blade spacing of backward rotation.
        let oldest = self.ring.k_hi() - self.lag_max - self.grid.per_blade;
        let (lag_min, lag_max) = self.index.windows[blade];
        let mut best = f64::NEG_INFINITY;
        for k in k_now - lag_max..=k_now - lag_min - 1 {
            if k < oldest || !held(k) || !held(k + 1) {
                continue;
            }
            for j in 0..self.n {
                if let Some(rho) = ray_meets_segment(c, e, tip(k, j), tip(k + 1, j)) {
                    best = best.max(rho);
                }
            }
        }
        depth_from_hit(self.r, best)
    }
    /// Number of segments of the widest window, of all blades' trajectories (what the
    /// brute-force scan tests per query at most).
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
            + (self.index.lens.capacity() + self.index.purge_at.capacity())
                * std::mem::size_of::<u32>();
        nodes + derived + filed
    }

    /// Checks a restored history against the parameters before anything is derived from
    /// it: grid, blade count, radius, window and ring sizes as [`LateralHistory::new`]
    /// makes them, a newest node within range, centres finite, pull-backs in [0, r].
    pub(crate) fn check(&self, p: &super::params::Params) -> Result<(), String> {
        self.grid.check(p.angular_nodes, p.n_blades)?;
        let layout = BladeLayout::of(p);
        let (lag_min, lag_max, cap) = Self::sizes(&self.grid, &layout, p.regen_order);
        let sizes = (self.n, self.lag_min, self.lag_max, self.ring.cap());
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
        if self.ring.k_hi().abs() > super::nodes::MAX_NODE {
            return Err(format!(
                "lateral history node {} is out of range",
                self.ring.k_hi()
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

/// Oracle geometry: the distance rho > 0 at which the ray c + rho e meets the segment
/// p0 + u (p1 - p0), u in [0, 1], from Cramer's rule on rho e - u (p1 - p0) = p0 - c.
fn ray_meets_segment(c: [f64; 2], e: [f64; 2], p0: [f64; 2], p1: [f64; 2]) -> Option<f64> {
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    let b = [p0[0] - c[0], p0[1] - c[1]];
    // Columns of the matrix: e and -d.
    let det = e[0] * -d[1] - -d[0] * e[1];
    if det == 0.0 {
        return None;
    }
    let rho = (b[0] * -d[1] - -d[0] * b[1]) / det;
    let u = (e[0] * b[1] - b[0] * e[1]) / det;
    (rho > 0.0 && (0.0..=1.0).contains(&u)).then_some(rho)
}
