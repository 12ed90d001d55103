//! Lateral cutting history (Eqs. 12-16): blade-tip trajectories and the lateral depth.
//!
//! **Trajectories.** Every `G`-th rotation-angle node is a lateral node (`G` =
//! [`LateralHistory::stride`], 4 when `angular_nodes` allows it). When the bit crosses
//! lateral node k, the tip of each blade j is recorded at
//! `P_kj = C_k + (r - e_kj) (cos, sin)(theta_k + theta_j)`, where `C_k` is the bit centre
//! at the crossing, `theta_j` the blade's angle on the grid ([`super::blades`]) and `e_kj`
//! the part of that blade's penetration beyond d_lc (not cut, Eq. 9). Blade j's
//! trajectory is the polyline through its tips at consecutive lateral nodes: segments
//! (k, k + G).
//!
//! **The wall, sampled on an angle grid.** The hole's polar angle (about the hole axis) is
//! divided into `M = angular_nodes / G` bins; bin b's ray is the half-line from the axis at
//! polar angle `b G delta`, the angle of lateral node bG. Each trajectory
//! segment that crosses a bin's ray deposits there its distance from the axis at the
//! crossing, tagged with its node k and blade. Blade i's wall at bin b is the largest
//! deposit whose segment lies in blade i's window (below); the wall is the closed polyline
//! through the points `W_b (cos, sin)(b G delta)` of consecutive bins that hold one. For a
//! bit on the axis the tips lie on the rays and the wall is the polyline through them.
//!
//! **Depth.** The lateral depth of blade i is `r - rho`, where rho is the largest distance
//! from the current bit centre at which the blade's ray (direction theta + theta_i) meets
//! its wall. Where the ray meets no wall the depth is minus infinity: no contact.
//!
//! **Window.** A segment (k, k + G) belongs to blade i's window when
//! `k >= k_now - lag_max_i` and `k + G <= k_now - lag_min_i`, `k_now = floor(theta/delta)`.
//! The lags are rotation angles in nodes: `lag_min_i` is half the blade's leading gap (this
//! excludes the blade's own current pass, which lies at radius r and would hide every
//! earlier cut) and `lag_max_i` lies halfway between the s-th and the (s+1)-th earlier pass
//! of a blade over blade i's position (so the s-th earlier pass is held whole).
//!
//! **Cost.** Filing a segment tests the one or two bin rays its angular range can reach.
//! Per bin the deposits are held sorted by node; those old enough to lie below every
//! window's upper end ("final") are kept in a monotone queue (each entry larger than all
//! later ones), so the largest final deposit within a window is the queue's first entry
//! at or above the window's lower end; the one or two newer ("pending") deposits are
//! scanned. A bin's deposits (tag and distance side by side) and its queue (copies of
//! deposits) lie in one block of slots; a deposit newer than the bin's others, the usual
//! case, is filed in one pass over the bin's bookkeeping (expiry, append, promotion). Each
//! tip keeps the first and last bin its polar angle's bounds reach, so filing a segment
//! takes no division and no float-to-integer conversion.
//! A query visits the one or two wall segments its ray can reach at the radii
//! present. Nothing in a query or a filing depends on s, on the number of passes or on
//! where the bit is.
//! [`LateralHistory::depth_brute`] is the oracle: it computes every bin's wall from the
//! window's segments (tips recomputed from the records) and scans every wall segment;
//! the two agree to round-off (tested to 1e-12 m on every query of recorded runs).

use super::blades::BladeLayout;
use super::nodes::{AngleGrid, RingSpan, floor_i64};
use serde::{Deserialize, Serialize};

/// Bits of a deposit's tag that hold the blade: the tag is `(k << BLADE_BITS) | blade`.
const BLADE_BITS: u32 = 4;

// Every blade number fits in the tag's blade bits.
const _: () = assert!(super::params::MAX_BLADES <= 1 << BLADE_BITS);

/// Widening (bins) of a tip's bin coordinate: above the rounding of the coordinate
/// (about 1e-12 bins) and of the atan bound, far below a bin.
const BIN_PAD: f64 = 1e-6;

/// Fraction of a wall segment by which [`ray_hit`] extends it at each end, so that
/// rounding cannot let a ray slip between two segments through their common vertex.
const VERTEX_SLACK: f64 = 1e-9;

/// Margin (m) by which the ray's distance from the axis at a bin ray must lie below the
/// best hit's before the query stops: far above the round-off of the radii (about
/// 1e-17 m), so the farthest hit is found exactly.
const PRUNE_MARGIN: f64 = 1e-15;

/// Relative allowance on the ray's distance from the axis at a bin ray (its round-off is
/// about 1e-15 relative).
const RAY_RADIUS_SLACK: f64 = 1e-9;

/// Fraction of a wall segment within which a hit counts as near its end: a hit farther
/// from the end shared with the next segment a query visits is the farthest (see
/// [`LateralHistory::depth`]).
const NEAR_END: f64 = 1e-6;

/// Where a ray meets a wall segment.
#[derive(Clone, Copy, Debug)]
struct Hit {
    /// Distance along the ray, m.
    rho: f64,
    /// The hit lies within [`NEAR_END`] of the segment's first end (p0) or second (p1).
    near0: bool,
    near1: bool,
}

/// Distance along the ray `c + rho e` (rho > 0) to the segment p0-p1, if they meet.
/// Misses are decided without a division.
#[inline]
fn ray_hit(c: [f64; 2], e: [f64; 2], p0: [f64; 2], p1: [f64; 2]) -> Option<Hit> {
    let w = [p1[0] - p0[0], p1[1] - p0[1]];
    let den = e[0] * w[1] - e[1] * w[0];
    let a = [p0[0] - c[0], p0[1] - c[1]];
    // u = un / den in [0, 1] and rho = rn / den > 0, the range of u widened by
    // VERTEX_SLACK at both ends (a ray through a shared vertex meets one of the two).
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
    inside.then(|| {
        // u = t / |den|, without the division.
        let (t, d) = if den > 0.0 { (un, den) } else { (-un, -den) };
        Hit {
            rho: rn / den,
            near0: t <= NEAR_END * d,
            near1: t >= (1.0 - NEAR_END) * d,
        }
    })
}

/// Distance from the axis at which the segment p0-p1 crosses the half-line from the axis
/// along the unit vector v, if it does: the definition of a deposit, used by the filing
/// and by the oracle alike. With `s = v x p` the segment crosses where s changes sign,
/// at `t = (p0 x p1) / (s1 - s0)`, which must be positive. A tip exactly on the ray
/// (s = 0, every tip of a centred bit may be) counts on the negative side, so that exactly
/// one of its two segments deposits it: the bins then hold one deposit per pass.
#[inline]
pub(crate) fn ray_crossing(v: [f64; 2], p0: [f64; 2], p1: [f64; 2]) -> Option<f64> {
    let s0 = v[0] * p0[1] - v[1] * p0[0];
    let s1 = v[0] * p1[1] - v[1] * p1[0];
    if (s0 > 0.0) == (s1 > 0.0) {
        return None;
    }
    let t = (p0[0] * p1[1] - p0[1] * p1[0]) / (s1 - s0);
    (t > 0.0).then_some(t)
}

/// Bounds of the bin coordinate of the point `p` whose nominal direction is the unit
/// vector `u`, at bin coordinate `base`; `inv_bin` is 1 / bin width (1/rad). In the frame
/// of u the point is (p.u, u x p), its angle from u is atan(x) with x = (u x p) / (p.u),
/// and for |x| < 1 atan(x) lies between the series' partial sums x - x^3/3 and
/// x - x^3/3 + x^5/5.
#[inline(always)]
fn coord_bounds(p: [f64; 2], u: [f64; 2], base: f64, inv_bin: f64) -> [f64; 2] {
    let along = p[0] * u[0] + p[1] * u[1];
    let across = u[0] * p[1] - u[1] * p[0];
    let (lo, hi) = if along > 0.0 && across.abs() <= 0.25 * along {
        let x = across / along;
        let x3 = x * x * x;
        let y3 = x - x3 * (1.0 / 3.0);
        let y5 = y3 + x3 * x * x * 0.2;
        // x^5 / 5 has the sign of x.
        if x >= 0.0 { (y3, y5) } else { (y5, y3) }
    } else {
        let t = across.atan2(along);
        (t, t)
    };
    [base + lo * inv_bin - BIN_PAD, base + hi * inv_bin + BIN_PAD]
}

/// Where a tip lies among the bins, in bin coordinates (its polar angle in bin widths:
/// bin b's ray is at coordinate b, unwrapped from the tip's nominal node): a lower bound
/// `lo` of its coordinate and the first and last bins its coordinate's bounds reach.
#[derive(Clone, Copy, Debug, Default)]
struct Reach {
    lo: f64,
    first: i64,
    last: i64,
}

impl Reach {
    /// The reach of a coordinate within `lo..=hi` (each of magnitude below 2^51; bin
    /// coordinates lie within 1.5 M of zero).
    #[inline(always)]
    fn of([lo, hi]: [f64; 2]) -> Reach {
        Reach {
            lo,
            first: -floor_small(-lo),
            last: floor_small(hi),
        }
    }
}

/// floor(x) for |x| < 2^51, without the range checks of a float-to-integer conversion:
/// adding 1.5 * 2^52 rounds x to the nearest integer, which the sum's low bits then hold.
#[inline(always)]
fn floor_small(x: f64) -> i64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let sum = x + SHIFT;
    let nearest = sum.to_bits() as i64 - SHIFT.to_bits() as i64;
    nearest - ((sum - SHIFT) > x) as i64
}

/// Bin `b` (unwrapped) wrapped into `0..m`, without a division when it lies within one
/// revolution of that range.
#[inline(always)]
fn wrap_bin(b: i64, m: i64) -> usize {
    let w = if b < 0 {
        b + m
    } else if b >= m {
        b - m
    } else {
        b
    };
    (if (0..m).contains(&w) {
        w
    } else {
        b.rem_euclid(m)
    }) as usize
}

/// Rotation-angle nodes per lateral node for `per_rev` nodes per revolution: 4, or 2 or 1
/// when `per_rev` is not a multiple of 4.
fn stride_for(per_rev: u128) -> u128 {
    [4, 2].into_iter().find(|g| per_rev % g == 0).unwrap_or(1)
}

/// Lateral depth r - rho for the farthest hit rho, m; minus infinity (no wall) when
/// nothing met the ray (`best` is minus infinity), never r - (-inf) = +inf.
#[inline]
fn depth_from_hit(r: f64, best: f64) -> f64 {
    if best == f64::NEG_INFINITY {
        f64::NEG_INFINITY
    } else {
        r - best
    }
}

/// One deposit: the tag `(k << BLADE_BITS) | blade` of the segment that filed it and its
/// distance from the hole axis, m.
#[derive(Clone, Copy, Debug, Default)]
struct Deposit {
    tag: i64,
    rad: f64,
}

/// Bookkeeping of one bin: its deposits are slots `head .. head + len` (mod the bin's
/// capacity) sorted by tag, the first `fin` of them final; its monotone queue of final
/// deposits (copies, each larger than all later ones) is `mhead .. mhead + mlen`.
#[derive(Clone, Copy, Debug, Default)]
struct BinState {
    head: u32,
    len: u32,
    fin: u32,
    mhead: u32,
    mlen: u32,
    /// Highest node of a deposit this bin had to drop while a window could still reach
    /// it (the bin overflowed); `i64::MIN` when none. A window reaching down to it is
    /// answered from the segments themselves.
    lossy: i64,
}

/// One bin taken out for an update: its deposit slots and its queue (rings of the bin's
/// capacity, a power of two) and a copy of its bookkeeping, which the caller stores back.
struct BinMut<'a> {
    dep: &'a mut [Deposit],
    mono: &'a mut [Deposit],
    st: BinState,
}

impl BinMut<'_> {
    /// Ring position `from + i`.
    #[inline(always)]
    fn pos(&self, from: u32, i: u32) -> usize {
        (from.wrapping_add(i) as usize) & (self.dep.len() - 1)
    }

    /// The bin's i-th deposit, oldest first.
    #[inline(always)]
    fn nth(&self, i: u32) -> Deposit {
        self.dep[self.pos(self.st.head, i)]
    }

    #[inline(always)]
    fn set_nth(&mut self, i: u32, d: Deposit) {
        let p = self.pos(self.st.head, i);
        self.dep[p] = d;
    }

    /// Drops the oldest deposit (and its queue entry, if it heads the queue) and returns
    /// it. The tags of a bin are distinct: a segment crosses a bin's ray at most once.
    #[inline(always)]
    fn drop_front(&mut self) -> Deposit {
        let d = self.nth(0);
        if self.st.fin > 0 {
            let front = self.pos(self.st.mhead, 0);
            if self.st.mlen > 0 && self.mono[front].tag == d.tag {
                self.st.mhead = self.pos(self.st.mhead, 1) as u32;
                self.st.mlen -= 1;
            }
            self.st.fin -= 1;
        }
        self.st.head = self.pos(self.st.head, 1) as u32;
        self.st.len -= 1;
        d
    }

    /// Drops the deposits tagged below `old_tag` (no window reaches them).
    #[inline(always)]
    fn expire(&mut self, old_tag: i64) {
        while self.st.len > 0 && self.nth(0).tag < old_tag {
            self.drop_front();
        }
    }

    /// Makes room for one more deposit in a full bin by dropping its oldest, which a
    /// window may still need: the bin becomes lossy down to that deposit's node.
    #[inline(always)]
    fn make_room(&mut self) {
        if self.st.len as usize == self.dep.len() {
            let d = self.drop_front();
            self.st.lossy = self.st.lossy.max(d.tag >> BLADE_BITS);
        }
    }

    /// Files `d` in tag order (at the end unless the bit came back). Returns whether it
    /// went among the final deposits, whose queue must then be rebuilt.
    #[inline(always)]
    fn file(&mut self, d: Deposit) -> bool {
        let len = self.st.len;
        if len == 0 || self.nth(len - 1).tag <= d.tag {
            self.set_nth(len, d);
            self.st.len += 1;
            return false;
        }
        let mut i = len;
        while i > 0 && self.nth(i - 1).tag > d.tag {
            let later = self.nth(i - 1);
            self.set_nth(i, later);
            i -= 1;
        }
        self.set_nth(i, d);
        self.st.len += 1;
        let among_final = i < self.st.fin;
        if among_final {
            self.st.fin += 1;
        }
        among_final
    }

    /// Removes the deposit tagged `tag`, if the bin holds it. Returns whether it was
    /// final (the queue must then be rebuilt).
    fn remove(&mut self, tag: i64) -> bool {
        let Some(i) = (0..self.st.len).find(|&i| self.nth(i).tag == tag) else {
            return false;
        };
        for j in i..self.st.len - 1 {
            let later = self.nth(j + 1);
            self.set_nth(j, later);
        }
        self.st.len -= 1;
        let was_final = i < self.st.fin;
        if was_final {
            self.st.fin -= 1;
        }
        was_final
    }

    /// Files `d`, newer than every deposit of the bin, in one pass: drops the deposits
    /// tagged below `old_tag`, appends `d` and makes final the pending deposits tagged at
    /// most `fin_tag`. Returns false, having changed nothing, when `d` is not the newest
    /// or the bin has no room left: [`Wall::insert`]'s general path then files it.
    #[inline(always)]
    fn file_newest(&mut self, d: Deposit, old_tag: i64, fin_tag: i64) -> bool {
        let (dep, mono) = (&mut *self.dep, &mut *self.mono);
        let (cap, mask) = (dep.len(), dep.len().wrapping_sub(1));
        if cap == 0 || mono.len() != cap {
            return false;
        }
        let BinState {
            head,
            len,
            fin,
            mhead,
            mlen,
            lossy,
        } = self.st;
        let (mut head, mut len, mut fin) = (head as usize, len as usize, fin as usize);
        let (mut mhead, mut mlen) = (mhead as usize, mlen as usize);
        while len > 0 {
            let front = dep[head & mask].tag;
            if front >= old_tag {
                break;
            }
            if fin > 0 {
                if mlen > 0 && mono[mhead & mask].tag == front {
                    mhead = (mhead + 1) & mask;
                    mlen -= 1;
                }
                fin -= 1;
            }
            head = (head + 1) & mask;
            len -= 1;
        }
        if len == cap || (len > 0 && dep[(head + len - 1) & mask].tag > d.tag) {
            return false;
        }
        dep[(head + len) & mask] = d;
        len += 1;
        while fin < len {
            let e = dep[(head + fin) & mask];
            if e.tag > fin_tag {
                break;
            }
            while mlen > 0 && mono[(mhead + mlen - 1) & mask].rad <= e.rad {
                mlen -= 1;
            }
            mono[(mhead + mlen) & mask] = e;
            mlen += 1;
            fin += 1;
        }
        self.st = BinState {
            head: head as u32,
            len: len as u32,
            fin: fin as u32,
            mhead: mhead as u32,
            mlen: mlen as u32,
            lossy,
        };
        true
    }

    /// Appends `d` to the queue, dropping the entries it dominates.
    #[inline(always)]
    fn push_mono(&mut self, d: Deposit) {
        while self.st.mlen > 0 {
            let back = self.pos(self.st.mhead, self.st.mlen - 1);
            if self.mono[back].rad <= d.rad {
                self.st.mlen -= 1;
            } else {
                break;
            }
        }
        let end = self.pos(self.st.mhead, self.st.mlen);
        self.mono[end] = d;
        self.st.mlen += 1;
    }

    /// Makes final the pending deposits tagged at most `fin_tag`.
    #[inline(always)]
    fn promote(&mut self, fin_tag: i64) {
        while self.st.fin < self.st.len {
            let d = self.nth(self.st.fin);
            if d.tag > fin_tag {
                break;
            }
            self.push_mono(d);
            self.st.fin += 1;
        }
    }

    /// Rebuilds the queue from the final deposits.
    fn rebuild_mono(&mut self) {
        self.st.mhead = 0;
        self.st.mlen = 0;
        for i in 0..self.st.fin {
            let d = self.nth(i);
            self.push_mono(d);
        }
    }
}

/// The sampled walls: per bin, the deposits and their monotone queue (derived, rebuilt
/// from the recorded nodes; not serialized).
#[derive(Clone, Debug, Default)]
struct Wall {
    /// Bins per revolution.
    m: usize,
    /// Deposit slots per bin (a power of two).
    cap: usize,
    state: Vec<BinState>,
    /// Per bin, `2 cap` slots: its deposits, then its monotone queue.
    slots: Vec<Deposit>,
    /// Unit vector of each bin's ray.
    unit: Vec<[f64; 2]>,
    /// Deposits with node at most `fin_node` are final.
    fin_node: i64,
    /// Bounds of every deposit's distance from the axis, m (they only widen between two
    /// exact recomputations).
    w_min: f64,
    w_max: f64,
    /// cos of half a bin width: a wall segment lies at least this fraction of its ends'
    /// smaller distance from the axis.
    cos_half: f64,
    /// Lower bound of the wall's distance from the axis, `w_min cos_half`, m, and the
    /// reciprocals of it and of `w_max`, 1/m.
    r_lo: f64,
    inv_lo: f64,
    inv_hi: f64,
    /// Newest node when the bounds were last recomputed.
    bounds_at: i64,
}

impl Wall {
    /// Largest tag of a final deposit.
    #[inline]
    fn fin_tag(&self) -> i64 {
        (self.fin_node << BLADE_BITS) | ((1 << BLADE_BITS) - 1)
    }

    /// Bin b's deposit slots and queue.
    #[inline(always)]
    fn bin(&self, b: usize) -> (&[Deposit], &[Deposit]) {
        let cap = self.cap;
        self.slots[2 * b * cap..2 * (b + 1) * cap].split_at(cap)
    }

    /// Bin b taken out for an update ([`Wall::put_back`] stores its bookkeeping).
    #[inline(always)]
    fn take(&mut self, b: usize) -> BinMut<'_> {
        let cap = self.cap;
        let (dep, mono) = self.slots[2 * b * cap..2 * (b + 1) * cap].split_at_mut(cap);
        BinMut {
            dep,
            mono,
            st: self.state[b],
        }
    }

    #[inline(always)]
    fn put_back(&mut self, b: usize, st: BinState) {
        self.state[b] = st;
    }

    /// Makes final bin b's deposits with node at most `fin_node`.
    fn promote(&mut self, b: usize) {
        let fin_tag = self.fin_tag();
        let mut bin = self.take(b);
        bin.promote(fin_tag);
        let st = bin.st;
        self.put_back(b, st);
    }

    /// Files a deposit: distance `rad` (m) of segment `tag` at bin b, after dropping the
    /// bin's deposits tagged below `old_tag`.
    #[inline]
    fn insert(&mut self, b: usize, tag: i64, rad: f64, old_tag: i64) {
        let fin_tag = self.fin_tag();
        let mut bin = self.take(b);
        let d = Deposit { tag, rad };
        if !bin.file_newest(d, old_tag, fin_tag) {
            bin.expire(old_tag);
            bin.make_room();
            if bin.file(d) {
                bin.rebuild_mono();
            }
            bin.promote(fin_tag);
        }
        let st = bin.st;
        self.put_back(b, st);
        if rad < self.w_min || rad > self.w_max {
            self.set_bounds(self.w_min.min(rad), self.w_max.max(rad));
        }
    }

    /// Sets the bounds of the deposits' distance from the axis (m) and what follows.
    fn set_bounds(&mut self, lo: f64, hi: f64) {
        self.w_min = lo;
        self.w_max = hi;
        self.r_lo = lo * self.cos_half;
        self.inv_lo = 1.0 / self.r_lo;
        self.inv_hi = 1.0 / hi;
    }

    /// Removes the deposit of segment `tag` from bin b, if it holds one.
    fn remove(&mut self, b: usize, tag: i64) {
        let mut bin = self.take(b);
        if bin.remove(tag) {
            bin.rebuild_mono();
        }
        let st = bin.st;
        self.put_back(b, st);
    }

    /// Smallest and largest distance from the axis (m) of the deposits tagged at least
    /// `old_tag` (infinite, reversed, when none).
    fn live_bounds(&self, old_tag: i64) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (b, st) in self.state.iter().enumerate() {
            let (dep, _) = self.bin(b);
            let mask = self.cap - 1;
            for i in 0..st.len {
                let d = dep[(st.head.wrapping_add(i) as usize) & mask];
                if d.tag >= old_tag {
                    lo = lo.min(d.rad);
                    hi = hi.max(d.rad);
                }
            }
        }
        (lo, hi)
    }

    /// Largest deposit of bin b whose node lies in `lo..=hi` (minus infinity when none);
    /// `None` when the bin dropped a deposit the window may need.
    #[inline(always)]
    fn max_in(&self, b: usize, lo: i64, hi: i64) -> Option<f64> {
        let st = self.state[b];
        if st.lossy >= lo {
            return None;
        }
        let (dep, mono) = self.bin(b);
        let mask = self.cap - 1;
        let (lo_tag, hi_tag) = (
            lo << BLADE_BITS,
            (hi << BLADE_BITS) | ((1 << BLADE_BITS) - 1),
        );
        let mut best = f64::NEG_INFINITY;
        let first_pending = if hi >= self.fin_node {
            // Every final deposit lies at or below hi: the queue's first entry at or
            // above lo is their largest within the window.
            for i in 0..st.mlen {
                let d = mono[(st.mhead.wrapping_add(i) as usize) & mask];
                if d.tag >= lo_tag {
                    best = d.rad;
                    break;
                }
            }
            st.fin
        } else {
            0
        };
        for i in first_pending..st.len {
            let d = dep[(st.head.wrapping_add(i) as usize) & mask];
            if d.tag > hi_tag {
                break;
            }
            if d.tag >= lo_tag && d.rad > best {
                best = d.rad;
            }
        }
        Some(best)
    }
}

/// What the queries of every blade at one bit state share ([`LateralHistory::depths`]).
struct QueryFrame {
    /// Bit centre, m, and its squared distance from the axis, m^2.
    c: [f64; 2],
    cc: f64,
    /// Rotation angle, rad, and the node at or below it.
    theta: f64,
    k_now: i64,
    /// Lowest node any window may reach and highest first node of a window's segment.
    lo_floor: i64,
    hi_cap: i64,
    /// First bin of the revolution theta lies in, about (unwrapped).
    bin_base: i64,
    /// Whether the bracketed query applies (the centre lies inside the wall).
    fast: bool,
}

/// Derived constants and tables (rebuilt, not serialized).
#[derive(Clone, Debug, Default)]
struct Derived {
    /// cos/sin of each global angle node.
    unit: Vec<[f64; 2]>,
    /// log2 of the stride G.
    shift: u32,
    /// The derived per-lateral-node arrays are a ring of a power-of-two length.
    ring_mask: usize,
    /// Node offset of each blade from the first.
    blade_nodes: Vec<i64>,
    /// Each blade's window `(lag_min_i, lag_max_i)`, nodes.
    windows: Vec<(i64, i64)>,
    /// Largest `lag_min_i`, nodes.
    lag_min_max: i64,
    /// 1 / bin width, rad^-1.
    inv_bin: f64,
    /// 1 / G.
    inv_g: f64,
    /// Bins per revolution M.
    bins: f64,
    /// The last lateral node whose tips were derived and its global angle node.
    last_derived: (i64, i64),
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
    /// The nodes held (ring length, newest lateral node) and the slot of each. Only
    /// lateral nodes are written.
    ring: RingSpan,
    /// Per ring slot: bit centre at the crossing, m.
    centre: Vec<[f64; 2]>,
    /// Per ring slot and blade: pull-back beyond d_lc, m.
    pull: Vec<f64>,
    /// Per lateral node (ring) and blade: the tip, m.
    #[serde(skip)]
    tips: Vec<[f64; 2]>,
    /// Per lateral node (ring) and blade: where the tip lies among the bins.
    #[serde(skip)]
    coord: Vec<Reach>,
    /// Per lateral node (ring): global angle node of blade 0.
    #[serde(skip)]
    anode: Vec<i64>,
    #[serde(skip)]
    wall: Wall,
    #[serde(skip)]
    d: Derived,
}

impl LateralHistory {
    /// A history whose wall is the circle of radius r about the hole axis (every centre
    /// at the origin), with nodes up to `k_hi` written, for the blades of `layout`.
    pub fn new(grid: AngleGrid, layout: &BladeLayout, r: f64, regen_order: u32, k_hi: i64) -> Self {
        let n = layout.n();
        let (lag_min, lag_max, cap) = Self::sizes(&grid, layout, regen_order);
        let slots = cap as usize;
        let g = Self::stride(&grid);
        // A start angle beyond the grid's range (a model that validation then refuses for
        // its non-finite start) must not make the node arithmetic overflow.
        let k_hi = k_hi.clamp(-super::nodes::MAX_NODE, super::nodes::MAX_NODE);
        let mut h = LateralHistory {
            grid,
            n,
            r,
            lag_min,
            lag_max,
            ring: RingSpan::new(cap as usize, k_hi.div_euclid(g) * g),
            centre: vec![[0.0; 2]; slots],
            pull: vec![0.0; slots * n],
            tips: Vec::new(),
            coord: Vec::new(),
            anode: Vec::new(),
            wall: Wall::default(),
            d: Derived::default(),
        };
        h.rebuild(layout, regen_order);
        h
    }

    /// Rotation-angle nodes per lateral node G: 4, or 2 or 1 when `angular_nodes` is not a
    /// multiple of 4.
    pub fn stride(grid: &AngleGrid) -> i64 {
        stride_for(grid.per_rev as u128) as i64
    }

    /// Smallest and largest lag of the blades' windows and the ring length, nodes.
    fn sizes(grid: &AngleGrid, layout: &BladeLayout, regen_order: u32) -> (i64, i64, i64) {
        let (lag_min, lag_max) = layout.lag_bounds(regen_order);
        (lag_min, lag_max, lag_max + grid.per_blade + 4)
    }

    /// Deposit slots per bin for these sizes: every pass over a bin within the ring's span
    /// (`n` per revolution and one more each), with room to spare, as a power of two.
    fn bin_capacity(per_rev: u128, n: u128, ring_cap: u128) -> u128 {
        let passes = n * (ring_cap / per_rev.max(1) + 2);
        (passes + n + 4).next_power_of_two()
    }

    /// Bytes [`LateralHistory::new`] allocates for a grid of `per_rev` nodes, `n` blades,
    /// a largest window end of `lag_max` nodes and `per_blade` nodes per blade spacing
    /// (the memory budget's estimate, [`super::budget`]; no value overflows).
    pub fn bytes_for(per_rev: u128, n: u128, lag_max: u128, per_blade: u128) -> u128 {
        let g = stride_for(per_rev);
        let ring_cap = lag_max + per_blade + 4;
        let bin_cap = Self::bin_capacity(per_rev, n, ring_cap);
        let bins = (per_rev / g).max(1);
        let nodes = ring_cap * (16 + 8 * n);
        let lateral = (ring_cap / g + 2).next_power_of_two();
        let derived =
            lateral * (n * (16 + std::mem::size_of::<Reach>() as u128) + 8) + per_rev * 16;
        let wall = bins * (std::mem::size_of::<BinState>() as u128 + 16 + bin_cap * 32);
        nodes + derived + wall
    }

    #[inline]
    fn g(&self) -> i64 {
        1 << self.d.shift
    }

    /// Slot of node k in the serialized records.
    #[inline]
    fn slot(&self, k: i64) -> usize {
        self.ring.slot(k)
    }

    /// Index of blade j at lateral node k in the derived arrays.
    #[inline]
    fn at(&self, k: i64, blade: usize) -> usize {
        self.lat(k) * self.n + blade
    }

    /// Ring index of lateral node k in the derived arrays.
    #[inline]
    fn lat(&self, k: i64) -> usize {
        ((k >> self.d.shift) as usize) & self.d.ring_mask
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

    /// Recomputes the derived tips and the walls from the recorded nodes, for the blades
    /// of `layout` and regeneration order `regen_order` (after deserialization, or to
    /// reset the bounds).
    pub fn rebuild(&mut self, layout: &BladeLayout, regen_order: u32) {
        self.ring.rebuild();
        let per_rev = self.grid.per_rev as usize;
        let g = Self::stride(&self.grid);
        let unit = (0..per_rev)
            .map(|a| {
                let t = a as f64 * self.grid.delta;
                [t.cos(), t.sin()]
            })
            .collect();
        let windows: Vec<(i64, i64)> = (0..layout.n())
            .map(|i| layout.lag_window(i, regen_order))
            .collect();
        let bin_width = g as f64 * self.grid.delta;
        let lateral = ((self.ring.cap() / g) as usize + 2).next_power_of_two();
        self.d = Derived {
            unit,
            shift: g.trailing_zeros(),
            ring_mask: lateral - 1,
            blade_nodes: layout.nodes().to_vec(),
            lag_min_max: windows.iter().map(|w| w.0).max().unwrap_or(1),
            windows,
            inv_bin: 1.0 / bin_width,
            inv_g: 1.0 / g as f64,
            bins: (self.grid.per_rev / g) as f64,
            last_derived: (i64::MIN, 0),
        };
        let m = (self.grid.per_rev / g) as usize;
        let cap = Self::bin_capacity(
            self.grid.per_rev as u128,
            self.n as u128,
            self.ring.cap() as u128,
        ) as usize;
        self.wall = Wall {
            m,
            cap,
            state: vec![
                BinState {
                    lossy: i64::MIN,
                    ..BinState::default()
                };
                m
            ],
            slots: vec![Deposit::default(); 2 * m * cap],
            // The rays of the lateral nodes' angles, from the node table itself: the tips of
            // a centred bit lie exactly on them.
            unit: (0..m).map(|b| self.d.unit[b * g as usize]).collect(),
            fin_node: self.fin_node(),
            w_min: f64::INFINITY,
            w_max: f64::NEG_INFINITY,
            cos_half: (0.5 * bin_width).cos(),
            r_lo: f64::INFINITY,
            inv_lo: 0.0,
            inv_hi: 0.0,
            bounds_at: self.ring.k_hi(),
        };
        self.tips = vec![[0.0; 2]; lateral * self.n];
        self.coord = vec![Reach::default(); lateral * self.n];
        self.anode = vec![0; lateral];
        let first = self.first_lateral();
        let mut k = first;
        while k <= self.ring.k_hi() {
            self.derive_tips(k);
            k += g;
        }
        let mut k = first;
        while k + g <= self.ring.k_hi() {
            self.deposit(k);
            k += g;
        }
        for b in 0..m {
            self.wall.promote(b);
        }
    }

    /// Lowest lateral node held.
    fn first_lateral(&self) -> i64 {
        let g = self.g();
        let lo = self.ring.k_lo();
        lo.div_euclid(g) * g + if lo.rem_euclid(g) == 0 { 0 } else { g }
    }

    /// Deposits with node at most this are below every fast window's upper end.
    fn fin_node(&self) -> i64 {
        self.ring.k_hi() - self.grid.per_blade - self.d.lag_min_max - self.g()
    }

    /// Derives the tips of lateral node k and their bin-coordinate bounds.
    fn derive_tips(&mut self, k: i64) {
        let s = self.slot(k);
        let c = self.centre[s];
        let g = self.g();
        let per_rev = self.grid.per_rev;
        let (last_k, last_a) = self.d.last_derived;
        let a0 = if k == last_k.wrapping_add(g) {
            let a = last_a + g;
            if a >= per_rev { a - per_rev } else { a }
        } else {
            k.rem_euclid(per_rev)
        };
        self.d.last_derived = (k, a0);
        let l = self.lat(k);
        self.anode[l] = a0;
        let n = self.n;
        let d = &self.d;
        let pull = &self.pull[s * n..(s + 1) * n];
        let tips = &mut self.tips[l * n..(l + 1) * n];
        let coord = &mut self.coord[l * n..(l + 1) * n];
        let rows = tips.iter_mut().zip(coord.iter_mut());
        for (((tip, coord), &node), &pull) in rows.zip(&d.blade_nodes).zip(pull) {
            let mut a = a0 + node;
            if a >= per_rev {
                a -= per_rev;
            }
            let u = d.unit[a as usize];
            let rr = self.r - pull;
            let p = [c[0] + rr * u[0], c[1] + rr * u[1]];
            *tip = p;
            *coord = Reach::of(coord_bounds(p, u, a as f64 * d.inv_g, d.inv_bin));
        }
    }

    /// Blade j's segment (k, k + G): its tips and the bins (unwrapped, `lo..=hi`) whose
    /// rays its polar angles can reach.
    #[inline]
    fn segment(&self, k: i64, j: usize) -> ([f64; 2], [f64; 2], i64, i64) {
        self.segment_at(self.at(k, j), self.at(k + self.g(), j))
    }

    /// The segment between the tips at derived indices i0 and i1, as [`Self::segment`].
    #[inline(always)]
    fn segment_at(&self, i0: usize, i1: usize) -> ([f64; 2], [f64; 2], i64, i64) {
        let (r0, r1) = (self.coord[i0], self.coord[i1]);
        let (m, half) = (self.wall.m as i64, 0.5 * self.d.bins);
        // Unwrap the second tip's bins next to the first one's.
        let shift = if r1.lo < r0.lo - half {
            m
        } else if r1.lo > r0.lo + half {
            -m
        } else {
            0
        };
        let b_lo = r0.first.min(r1.first + shift);
        let b_hi = r0.last.max(r1.last + shift).min(b_lo + m - 1);
        (self.tips[i0], self.tips[i1], b_lo, b_hi)
    }

    /// Bin `b` (unwrapped) wrapped into `0..M`: without a division when it lies within
    /// one revolution of that range.
    #[inline]
    fn wrap(&self, b: i64) -> usize {
        let m = self.wall.m as i64;
        (if b < 0 && b >= -m {
            b + m
        } else if b >= m && b < 2 * m {
            b - m
        } else if (0..m).contains(&b) {
            b
        } else {
            b.rem_euclid(m)
        }) as usize
    }

    /// Deposits the segments (k, k + G) of every blade.
    fn deposit(&mut self, k: i64) {
        let old_tag = self.k_oldest() << BLADE_BITS;
        let n = self.n;
        let (l0, l1) = (self.lat(k) * n, self.lat(k + self.g()) * n);
        let m = self.wall.m;
        for j in 0..n {
            let tag = (k << BLADE_BITS) | j as i64;
            let (p0, p1, b_lo, b_hi) = self.segment_at(l0 + j, l1 + j);
            let mut b = wrap_bin(b_lo, m as i64);
            for _ in b_lo..=b_hi {
                if let Some(t) = ray_crossing(self.wall.unit[b], p0, p1) {
                    self.wall.insert(b, tag, t, old_tag);
                }
                b = if b + 1 == m { 0 } else { b + 1 };
            }
        }
    }

    /// Removes the deposits of the segments (k, k + G) of every blade.
    fn withdraw(&mut self, k: i64) {
        for j in 0..self.n {
            let tag = (k << BLADE_BITS) | j as i64;
            let (p0, p1, b_lo, b_hi) = self.segment(k, j);
            for b in b_lo..=b_hi {
                let bm = self.wrap(b);
                if ray_crossing(self.wall.unit[bm], p0, p1).is_some() {
                    self.wall.remove(bm, tag);
                }
            }
        }
    }

    /// Recomputes the deposit bounds exactly from the live deposits.
    fn recompute_bounds(&mut self) {
        let (lo, hi) = self.wall.live_bounds(self.k_oldest() << BLADE_BITS);
        let lossy = self.wall.state.iter().any(|st| st.lossy >= self.k_oldest());
        if lossy {
            // A dropped deposit may still be answered from its segment: keep its bound.
            self.wall
                .set_bounds(lo.min(self.wall.w_min), hi.max(self.wall.w_max));
        } else {
            self.wall.set_bounds(lo, hi);
        }
        self.wall.bounds_at = self.ring.k_hi();
    }

    /// Records lateral node k: bit centre `c` (m) at the crossing and each blade's
    /// pull-back `pull[j]` (m).
    fn put(&mut self, k: i64, c: [f64; 2], pull: &[f64]) {
        let g = self.g();
        if k > self.ring.k_hi() {
            let s = self.ring.advance(k);
            self.centre[s] = c;
            self.pull[s * self.n..(s + 1) * self.n].copy_from_slice(&pull[..self.n]);
            self.derive_tips(k);
            if self.holds(k - g) {
                self.deposit(k - g);
            }
            // Deposits below the new final node join their bin's queue when the bin is
            // next filed; until then a query scans them with the pending ones.
            self.wall.fin_node = self.fin_node();
            if self.ring.k_hi() - self.wall.bounds_at >= self.ring.cap() {
                self.recompute_bounds();
            }
        } else if self.holds(k) {
            // The bit came back over node k: its two segments change.
            let before = self.holds(k - g);
            let after = k + g <= self.ring.k_hi();
            if before {
                self.withdraw(k - g);
            }
            if after {
                self.withdraw(k);
            }
            let s = self.slot(k);
            self.centre[s] = c;
            self.pull[s * self.n..(s + 1) * self.n].copy_from_slice(&pull[..self.n]);
            self.d.last_derived = (i64::MIN, 0);
            self.derive_tips(k);
            if before {
                self.deposit(k - g);
            }
            if after {
                self.deposit(k);
            }
        }
    }

    /// Commits an accepted step: the bit turned from `theta0` to `theta1` while its centre
    /// moved from `c0` to `c1`; `pull[j]` is blade j's penetration beyond d_lc (m).
    pub fn commit(&mut self, theta0: f64, theta1: f64, c0: [f64; 2], c1: [f64; 2], pull: &[f64]) {
        let (a, b) = (self.grid.floor(theta0), self.grid.floor(theta1));
        // The lateral nodes crossed: multiples of G in (a, b] going forward, in (b, a]
        // going back, in the order of crossing.
        let shift = self.d.shift;
        let (la, lb) = (a >> shift, b >> shift);
        if la == lb || theta0 == theta1 {
            return;
        }
        let g = self.g();
        let span = theta1 - theta0;
        let delta = self.grid.delta;
        let (first, count, step) = if lb > la {
            ((la + 1) * g, lb - la, g)
        } else {
            (la * g, la - lb, -g)
        };
        for i in 0..count {
            let k = first + i * step;
            let l = ((k as f64 * delta - theta0) / span).clamp(0.0, 1.0);
            let c = [c0[0] + l * (c1[0] - c0[0]), c0[1] + l * (c1[1] - c0[1])];
            self.put(k, c, pull);
        }
    }

    /// Wall of bin b (wrapped) for the window `lo..=hi`: the largest deposit, from the
    /// segments themselves where the bin overflowed.
    #[inline(always)]
    fn wall_at(&self, b: usize, lo: i64, hi: i64) -> f64 {
        match self.wall.max_in(b, lo, hi) {
            Some(w) => w,
            None => self.wall_from_segments(b, lo, hi),
        }
    }

    /// Wall of bin b for the window `lo..=hi` from the window's segments (the tips as
    /// derived).
    fn wall_from_segments(&self, b: usize, lo: i64, hi: i64) -> f64 {
        let g = self.g();
        let mut best = f64::NEG_INFINITY;
        let v = self.wall.unit[b];
        let mut k = lo.div_euclid(g) * g;
        if k < lo {
            k += g;
        }
        while k <= hi {
            for j in 0..self.n {
                let (p0, p1) = (self.tips[self.at(k, j)], self.tips[self.at(k + g, j)]);
                if let Some(t) = ray_crossing(v, p0, p1) {
                    best = best.max(t);
                }
            }
            k += g;
        }
        best
    }

    /// Lateral depth (m) of blade `blade`, whose ray leaves the bit centre `c` (m) along
    /// the unit vector `e` of polar angle `phi` (unwrapped, rad), with the bit at rotation
    /// angle `theta` (rad). Minus infinity where the ray meets no wall.
    pub fn depth(&self, c: [f64; 2], theta: f64, e: [f64; 2], phi: f64, blade: usize) -> f64 {
        self.depth_at(&self.frame(c, theta), e, phi, blade)
    }

    /// The lateral depths (m) of blades `0..out.len()` at one state: blade i's ray leaves
    /// the bit centre `c` (m) along `dirs[i]`, of polar angle `theta + phis[i]` (rad), with
    /// the bit at rotation angle `theta` (rad). Each is [`Self::depth`] of that blade, bit for
    /// bit; what the blades share is computed once.
    #[inline]
    pub fn depths(
        &self,
        c: [f64; 2],
        theta: f64,
        dirs: &[[f64; 2]],
        phis: &[f64],
        out: &mut [f64],
    ) {
        let f = self.frame(c, theta);
        for (i, ((d, e), dphi)) in out.iter_mut().zip(dirs).zip(phis).enumerate() {
            *d = self.depth_at(&f, *e, theta + dphi, i);
        }
    }

    /// What every blade's query at the bit centre `c` (m) and rotation angle `theta` (rad)
    /// shares.
    #[inline]
    fn frame(&self, c: [f64; 2], theta: f64) -> QueryFrame {
        let k_now = self.grid.floor(theta);
        let cc = c[0] * c[0] + c[1] * c[1];
        let w = &self.wall;
        QueryFrame {
            c,
            theta,
            k_now,
            cc,
            lo_floor: self.k_oldest(),
            hi_cap: self.ring.k_hi() - self.g(),
            // (a revolution count off by one is fine: `wrap` takes bins within one
            // revolution of 0..M)
            bin_base: floor_i64(theta * (1.0 / std::f64::consts::TAU)) * w.m as i64,
            // The bracket below needs the centre inside every wall point's distance from the
            // axis; otherwise (never in a run: the centre stays within r / 2) the scan.
            fast: w.r_lo > 0.0 && cc < w.r_lo * w.r_lo,
        }
    }

    /// [`Self::depth`] of blade `blade` within the frame `f`.
    #[inline(always)]
    fn depth_at(&self, f: &QueryFrame, e: [f64; 2], phi: f64, blade: usize) -> f64 {
        // Blade `blade`'s window for the bit at node k_now: the segments (k, k + G) with k
        // a lateral node in lo..=hi, both nodes held (the ring's length has 3 nodes to
        // spare below the lowest node a window may reach).
        let (lag_min, lag_max) = self.d.windows[blade];
        let lo = (f.k_now - lag_max).max(f.lo_floor);
        let hi = (f.k_now - lag_min - self.g()).min(f.hi_cap);
        if hi < lo {
            return f64::NEG_INFINITY;
        }
        if !f.fast {
            return self.depth_brute(f.c, f.theta, e, blade);
        }
        let (c, cc) = (f.c, f.cc);
        let w = &self.wall;
        // At distance R from the axis the ray's polar angle is phi + asin(x), x = (e x c) / R;
        // the hits lie between R = r_lo and R = w_max. For |x| <= 1/2, asin(x) - x lies
        // between 0 and x^3 / 5 (the series x^3 / 6 + 3 x^5 / 40 + ... is at most 0.192 x^3
        // there); beyond, x / sqrt(1 - x^2) bounds it. Both bounds have the sign of x and grow
        // with |x|, and |x| is largest at r_lo: the bracket runs from x at w_max to the
        // bound at r_lo, whichever way round the sign of x puts them.
        let across = e[0] * c[1] - e[1] * c[0];
        let (x0, x1) = (across * w.inv_lo, across * w.inv_hi);
        let y0 = if x0.abs() <= 0.5 {
            x0 + 0.2 * x0 * x0 * x0
        } else {
            x0 / (1.0 - x0 * x0).max(0.0).sqrt()
        };
        let (a_min, a_max) = if across >= 0.0 { (x1, y0) } else { (y0, x1) };
        let pad = 1e-9;
        let b_lo = floor_i64((phi + a_min - pad) * self.d.inv_bin);
        let b_hi = floor_i64((phi + a_max + pad) * self.d.inv_bin);
        let m = w.m as i64;
        // Unwrapped bins of the first revolution: b_lo in 0..M, and every bin visited
        // (at most M segments) and its successor below 2 M. The frame's revolution brings
        // b_lo within one revolution of 0..M, where `wrap` needs no division.
        let (b_lo, b_hi) = (b_lo - f.bin_base, b_hi - f.bin_base);
        let turns = b_lo - self.wrap(b_lo) as i64;
        let (b_lo, b_hi) = (b_lo - turns, b_hi - turns);
        if b_hi == b_lo {
            // One wall segment (nearly always): its hit is the answer.
            let u0 = b_lo as usize;
            let u1 = if u0 + 1 == w.m { 0 } else { u0 + 1 };
            let w0 = self.wall_at(u0, lo, hi);
            let best = if w0 == f64::NEG_INFINITY {
                f64::NEG_INFINITY
            } else {
                let w1 = self.wall_at(u1, lo, hi);
                self.segment_hit(c, e, (u0, w0), (u1, w1))
                    .map_or(f64::NEG_INFINITY, |h| h.rho)
            };
            return depth_from_hit(self.r, best);
        }
        let ce = c[0] * e[0] + c[1] * e[1];
        let count = (b_hi - b_lo + 1).min(m);
        // Along the ray the polar angle moves monotonically from its value at r_lo towards
        // phi. Visit the wall segments from the outer end inwards: each later segment lies
        // at polar angles the ray reaches only nearer its start, so the first hit is the
        // farthest unless it lies at the end shared with the next segment (there rounding
        // may give that segment the larger distance); beyond, once the ray's distance from
        // the axis at a bin ray is below the best hit's, no later segment can hold a
        // farther one.
        let up = across >= 0.0;
        let (start, step) = if up { (b_lo, 1i64) } else { (b_hi, -1i64) };
        let q = -across;
        let mut best = f64::NEG_INFINITY;
        let mut prune = f64::NEG_INFINITY;
        let mut b = start;
        // The wall of the bin the next segment shares with this one.
        let mut shared = None;
        for i in 0..count {
            let (u0, u1) = (self.wrap(b), self.wrap(b + 1));
            let last = i + 1 == count;
            let (w0, w1) = if up {
                let w0 = shared.unwrap_or_else(|| self.wall_at(u0, lo, hi));
                (w0, self.wall_at(u1, lo, hi))
            } else {
                let w1 = shared.unwrap_or_else(|| self.wall_at(u1, lo, hi));
                (self.wall_at(u0, lo, hi), w1)
            };
            shared = Some(if up { w1 } else { w0 });
            if let Some(h) = self.segment_hit(c, e, (u0, w0), (u1, w1)) {
                let farther = h.rho > best;
                if farther {
                    best = h.rho;
                }
                if !(if up { h.near1 } else { h.near0 }) {
                    break;
                }
                if farther && !last {
                    prune = (cc + 2.0 * h.rho * ce + h.rho * h.rho).sqrt() - PRUNE_MARGIN;
                }
            }
            if !last {
                // The ray's distance from the axis where it crosses the next bin ray.
                let u = w.unit[if up { u1 } else { u0 }];
                let d = u[0] * e[1] - u[1] * e[0];
                let dot = u[0] * e[0] + u[1] * e[1];
                let cu = c[0] * u[1] - c[1] * u[0];
                let on_ray = dot > 0.0 && q * d > 0.0 && cu * d > 0.0;
                if on_ray && (q / d) * (1.0 + RAY_RADIUS_SLACK) <= prune {
                    break;
                }
            }
            b += step;
        }
        depth_from_hit(self.r, best)
    }

    /// Where the ray `c + rho e` meets the wall segment between bins u0 and u1 (wrapped),
    /// whose walls are w0 and w1 (m; minus infinity: none), if it does.
    #[inline(always)]
    fn segment_hit(
        &self,
        c: [f64; 2],
        e: [f64; 2],
        (u0, w0): (usize, f64),
        (u1, w1): (usize, f64),
    ) -> Option<Hit> {
        if w0 == f64::NEG_INFINITY || w1 == f64::NEG_INFINITY {
            return None;
        }
        let (v0, v1) = (self.wall.unit[u0], self.wall.unit[u1]);
        ray_hit(c, e, [w0 * v0[0], w0 * v0[1]], [w1 * v1[0], w1 * v1[1]])
    }

    /// The same depth from the definition alone (test oracle): the tips are computed
    /// afresh from the recorded centres and pull-backs, every bin's wall from every
    /// segment of blade `blade`'s window taken literally, and every wall segment is met by
    /// solving the 2 x 2 system of ray and segment.
    pub fn depth_brute(&self, c: [f64; 2], theta: f64, e: [f64; 2], blade: usize) -> f64 {
        let g = Self::stride(&self.grid);
        let k_now = (theta / self.grid.delta).floor() as i64;
        let held = |k: i64| k <= self.ring.k_hi() && k > self.ring.k_hi() - self.ring.cap();
        let unit = &self.d.unit;
        let tip = |k: i64, j: usize| {
            let s = k.rem_euclid(self.ring.cap()) as usize;
            let a = (k + self.d.blade_nodes[j]).rem_euclid(self.grid.per_rev);
            let [cos, sin] = unit[a as usize];
            let rr = self.r - self.pull[s * self.n + j];
            [self.centre[s][0] + rr * cos, self.centre[s][1] + rr * sin]
        };
        let oldest = self.ring.k_hi() - self.lag_max - self.grid.per_blade;
        let (lag_min, lag_max) = self.d.windows[blade];
        let m = (self.grid.per_rev / g) as usize;
        let bin_width = g as f64 * self.grid.delta;
        let mut wall = vec![f64::NEG_INFINITY; m];
        for k in (k_now - lag_max)..=(k_now - lag_min - g) {
            if k.rem_euclid(g) != 0 || k < oldest || !held(k) || !held(k + g) {
                continue;
            }
            for j in 0..self.n {
                let (p0, p1) = (tip(k, j), tip(k + g, j));
                // Bins whose rays lie within the segment's polar angles, one more each side.
                let a0 = p0[1].atan2(p0[0]) / bin_width;
                let mut a1 = p1[1].atan2(p1[0]) / bin_width;
                let mf = m as f64;
                if a1 < a0 - 0.5 * mf {
                    a1 += mf;
                } else if a1 > a0 + 0.5 * mf {
                    a1 -= mf;
                }
                let (lo, hi) = (a0.min(a1).floor() as i64 - 1, a0.max(a1).ceil() as i64 + 1);
                for b in lo..=hi {
                    let b = b.rem_euclid(m as i64) as usize;
                    if let Some(t) = ray_crossing(self.wall.unit[b], p0, p1) {
                        wall[b] = wall[b].max(t);
                    }
                }
            }
        }
        let mut best = f64::NEG_INFINITY;
        for b in 0..m {
            let b1 = (b + 1) % m;
            let (w0, w1) = (wall[b], wall[b1]);
            if w0 == f64::NEG_INFINITY || w1 == f64::NEG_INFINITY {
                continue;
            }
            let (v0, v1) = (self.wall.unit[b], self.wall.unit[b1]);
            let (q0, q1) = ([w0 * v0[0], w0 * v0[1]], [w1 * v1[0], w1 * v1[1]]);
            if let Some(rho) = ray_meets_segment(c, e, q0, q1) {
                best = best.max(rho);
            }
        }
        depth_from_hit(self.r, best)
    }

    /// Number of segments of the widest window, of all blades' trajectories (what the
    /// brute-force scan files per query at most).
    pub fn window_segments(&self) -> usize {
        ((self.lag_max - self.lag_min) / Self::stride(&self.grid)) as usize * self.n
    }

    /// Bytes held, including the derived walls.
    pub fn memory_bytes(&self) -> usize {
        let nodes = self.centre.capacity() * 16 + self.pull.capacity() * 8;
        let derived = self.tips.capacity() * 16
            + self.coord.capacity() * std::mem::size_of::<Reach>()
            + self.anode.capacity() * 8
            + self.d.unit.capacity() * 16;
        let w = &self.wall;
        let wall = w.state.capacity() * std::mem::size_of::<BinState>()
            + w.unit.capacity() * 16
            + w.slots.capacity() * std::mem::size_of::<Deposit>();
        nodes + derived + wall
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

/// The query's walk over several wall segments, against the brute-force scan.
#[cfg(test)]
mod query_tests {
    use super::*;
    use crate::model::params::Params;
    use std::f64::consts::TAU;

    /// A history whose bit turned four revolutions about a centre that moved round a
    /// small circle (a wall that is not a circle about the axis), from the defaults.
    fn whirled(s: u32) -> (LateralHistory, Params) {
        let p = Params {
            regen_order: s,
            ..Params::default()
        };
        let grid = AngleGrid::new(p.angular_nodes, p.n_blades);
        let layout = BladeLayout::of(&p);
        let mut h = LateralHistory::new(grid, &layout, p.r, s, 0);
        let pull = vec![0.0; layout.n()];
        let steps = 4 * grid.per_rev;
        let centre = |i: i64| {
            let a = 1.7 * i as f64 * grid.delta;
            [0.004 * a.cos(), 0.003 * a.sin()]
        };
        for i in 0..steps {
            let (t0, t1) = (
                grid.angle(i) + 0.3 * grid.delta,
                grid.angle(i + 1) + 0.3 * grid.delta,
            );
            h.commit(t0, t1, centre(i), centre(i + 1), &pull);
        }
        (h, p)
    }

    /// Rays aimed next to wall vertices (a hit at the end two segments share, where the
    /// walk must go on to the next segment) and at points between, from centres on
    /// both sides of the ray (both directions of the walk): every depth equals the scan's.
    #[test]
    fn rays_through_wall_vertices_and_between_match_the_scan() {
        let (h, p) = whirled(12);
        let theta = h.grid.angle(h.ring.k_hi()) + 0.5 * h.grid.delta;
        let mut checked = 0;
        for b in (0..h.wall.m).step_by(37) {
            let lo_hi = |blade: usize| {
                let (lag_min, lag_max) = h.d.windows[blade];
                let k = h.grid.floor(theta);
                (k - lag_max, k - lag_min - h.g())
            };
            for blade in 0..p.n_blades as usize {
                let (lo, hi) = lo_hi(blade);
                let w = h.wall_at(b, lo, hi);
                if w == f64::NEG_INFINITY {
                    continue;
                }
                let v = h.wall.unit[b];
                let vertex = [w * v[0], w * v[1]];
                for c in [
                    [0.006, 0.002],
                    [-0.004, 0.005],
                    [0.0, -0.007],
                    [0.003, -0.003],
                ] {
                    // Points on the way to the next bin's ray, two within NEAR_END of the
                    // segment's ends (the scan, without the query's slack at the ends, may
                    // miss a ray through a vertex itself by rounding).
                    for along in [1e-7, 0.25, 0.5, 1.0 - 1e-7] {
                        let nb = (b + 1) % h.wall.m;
                        let next = h.wall.unit[nb];
                        let target = [
                            vertex[0] + along * (w * next[0] - vertex[0]),
                            vertex[1] + along * (w * next[1] - vertex[1]),
                        ];
                        let d = [target[0] - c[0], target[1] - c[1]];
                        let len = d[0].hypot(d[1]);
                        let e = [d[0] / len, d[1] / len];
                        // (the ray's polar angle in theta's revolution)
                        let phi = e[1].atan2(e[0]) + TAU * (theta / TAU).floor();
                        let got = h.depth(c, theta, e, phi, blade);
                        let want = h.depth_brute(c, theta, e, blade);
                        assert!(
                            (got - want).abs() <= 1e-12 || got == want,
                            "bin {b}, blade {blade}, c {c:?}, along {along}: {got} != {want}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 500, "only {checked} rays checked");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    /// The initial wall (every centre on the axis) puts every tip exactly on a bin's ray:
    /// each pass must deposit it once, not once per segment, or the bins of a large s
    /// overflow and every query reads the window's segments (0.5 ms a step at s = 48).
    #[test]
    fn a_centred_wall_holds_one_deposit_per_pass_and_no_bin_overflows() {
        for s in [3, 12, 48] {
            let p = Params {
                regen_order: s,
                ..Params::default()
            };
            let grid = AngleGrid::new(p.angular_nodes, p.n_blades);
            let layout = BladeLayout::of(&p);
            let h = LateralHistory::new(grid, &layout, p.r, s, 12_345);
            let passes = (h.ring.cap() - 1) / grid.per_blade + 1;
            for (b, st) in h.wall.state.iter().enumerate() {
                assert_eq!(st.lossy, i64::MIN, "s = {s}: bin {b} overflowed");
                assert!(
                    (st.len as i64) <= passes,
                    "s = {s}: bin {b} holds {} deposits for {passes} passes",
                    st.len
                );
            }
        }
    }

    #[test]
    fn floor_small_is_floor_on_and_near_integers_of_either_sign() {
        for x in [
            0.0f64,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.5,
            -2.5,
            1_799.999_999,
            -1e-300,
            1e-300,
            4_095.5,
            -4_096.0,
            1e15 + 0.5,
            -1e15 - 0.5,
        ] {
            for y in [x, x.next_up(), x.next_down()] {
                assert_eq!(floor_small(y), y.floor() as i64, "{y:e}");
            }
        }
    }

    #[test]
    fn wrap_bin_wraps_one_revolution_either_way_and_far_bins_too() {
        let m = 1800;
        for (b, want) in [
            (0, 0),
            (1799, 1799),
            (1800, 0),
            (3599, 1799),
            (-1, 1799),
            (-1800, 0),
            (-1801, 1799),
            (3600, 0),
            (9001, 1),
        ] {
            assert_eq!(wrap_bin(b, m), want, "{b}");
        }
    }

    /// A bin's deposits as plainly as possible: sorted by tag, the same expiry and
    /// overflow rules.
    #[derive(Default)]
    struct PlainBin {
        dep: Vec<(i64, f64)>,
        lossy: Option<i64>,
    }

    impl PlainBin {
        fn insert(&mut self, tag: i64, rad: f64, old_tag: i64, cap: usize) {
            self.dep.retain(|d| d.0 >= old_tag);
            if self.dep.len() == cap {
                let dropped = self.dep.remove(0).0 >> BLADE_BITS;
                self.lossy = Some(self.lossy.map_or(dropped, |l| l.max(dropped)));
            }
            let i = self.dep.partition_point(|d| d.0 <= tag);
            self.dep.insert(i, (tag, rad));
        }

        fn max_in(&self, lo: i64, hi: i64) -> Option<f64> {
            if self.lossy.is_some_and(|l| l >= lo) {
                return None;
            }
            let (lo_tag, hi_tag) = (lo << BLADE_BITS, (hi << BLADE_BITS) | 15);
            Some(
                self.dep
                    .iter()
                    .filter(|d| (lo_tag..=hi_tag).contains(&d.0))
                    .fold(f64::NEG_INFINITY, |a, d| a.max(d.1)),
            )
        }
    }

    /// Random filings into small bins (so that the rings wrap around and bins fill up),
    /// most in order, some below the newest (a bit that came back) and some withdrawn,
    /// against [`PlainBin`]: every window's largest deposit agrees, and so do the bounds.
    #[test]
    fn the_wall_answers_every_window_as_a_plain_sorted_list_does() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move |n: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % n
        };
        for cap in [4usize, 16] {
            let m = 3;
            let mut wall = Wall {
                m,
                cap,
                state: vec![
                    BinState {
                        lossy: i64::MIN,
                        ..BinState::default()
                    };
                    m
                ],
                slots: vec![Deposit::default(); 2 * m * cap],
                fin_node: -12,
                w_min: f64::INFINITY,
                w_max: f64::NEG_INFINITY,
                cos_half: 1.0,
                ..Wall::default()
            };
            let mut plain: Vec<PlainBin> = (0..m).map(|_| PlainBin::default()).collect();
            let (mut lo_rad, mut hi_rad) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut k = 0i64;
            let mut answered = [0u32; 2];
            for round in 0..20_000 {
                let b = next(m as u64) as usize;
                let rad = 0.1 + next(1000) as f64 * 1e-5;
                let old = k - 40;
                let roll = next(10);
                let node = match roll {
                    0 => k - 4 * next(6) as i64,
                    _ => {
                        if next(3) == 0 {
                            k += 4;
                        }
                        k
                    }
                };
                let tag = (node << BLADE_BITS) | next(4) as i64;
                // Never lowered: a bin's final deposits stay final.
                wall.fin_node = k - 12;
                if roll == 1 {
                    wall.remove(b, tag);
                    plain[b].dep.retain(|d| d.0 != tag);
                } else if !plain[b].dep.iter().any(|d| d.0 == tag) {
                    wall.insert(b, tag, rad, old << BLADE_BITS);
                    plain[b].insert(tag, rad, old << BLADE_BITS, cap);
                    (lo_rad, hi_rad) = (lo_rad.min(rad), hi_rad.max(rad));
                }
                for _ in 0..4 {
                    let lo = old + next(40) as i64;
                    let hi = lo + next(40) as i64 - 8;
                    for (bin, want) in plain.iter().enumerate() {
                        answered[want.max_in(lo, hi).is_some() as usize] += 1;
                        assert_eq!(
                            wall.max_in(bin, lo, hi),
                            want.max_in(lo, hi),
                            "cap {cap} round {round} bin {bin} window {lo}..={hi}"
                        );
                    }
                }
                if round % 7 == 0 {
                    wall.promote(next(m as u64) as usize);
                }
            }
            assert_eq!((wall.w_min, wall.w_max), (lo_rad, hi_rad));
            // Both the answered and the lossy case came up (the small bins overflow).
            assert!(
                answered[1] > 1000 && (cap > 4 || answered[0] > 1000),
                "{answered:?}"
            );
        }
    }
}
