//! Lateral cutting history (Eqs. 12-16): blade-tip trajectories and the lateral depth.
//!
//! **Trajectories.** Every `G`-th rotation-angle node is a lateral node (`G` =
//! [`LateralHistory::stride`], 16 when `angular_nodes` allows it). When the bit crosses
//! lateral node k, the tip of each blade j is recorded at
//! `P_kj = C_k + (r - e_kj) (cos, sin)(theta_k + theta_j)`, where `C_k` is the bit centre
//! at the crossing, `theta_j` the blade's angle on the grid ([`super::blades`]) and `e_kj`
//! the part of that blade's penetration beyond d_lc (not cut, Eq. 9). Blade j's
//! trajectory runs through its tips at consecutive lateral nodes, segments (k, k + G):
//! between `p0 = P_kj` and `p1 = P_(k+G)j` it is the parabola
//! `p(u) = p0 + u w + kappa u (1 - u) (w_y, -w_x)`, `w = p1 - p0`, u in [0, 1],
//! `kappa = 2 tan(G delta / 4)`, which bulges away from the bit centre (the tips turn
//! counter-clockwise about it, whatever the sense of rotation): for equal pull-backs and a
//! fixed centre its middle lies on the tip's circle, so a bit off the axis leaves no sag
//! between its tips (the chord's would be `R (1 - cos(G delta / 2))`, 2.6 um at G = 16).
//!
//! **The wall, sampled on an angle grid.** The hole's polar angle (about the hole axis) is
//! divided into `M = angular_nodes / G` bins; bin b's ray is the half-line from the axis at
//! polar angle `b G delta`, the angle of lateral node bG. Each trajectory
//! segment that crosses a bin's ray (its tips on either side, [`ray_crossing`]) deposits
//! there its curve's distance from the axis at the crossing, tagged with its node k and
//! blade. Blade i's wall at bin b is the largest
//! deposit whose segment lies in blade i's window (below). Between the points
//! `W_b (cos, sin)(b G delta)` of two consecutive bins that hold one, the wall is the
//! parabola through them that bulges away from the axis by `kappa u (1 - u)` times their
//! chord's length, `kappa = 2 tan(G delta / 4)`: for equal walls its middle lies on their
//! circle, so a round hole's wall has no sag between the bins (the chord's would be
//! `W (1 - cos(G delta / 2))`, 2.6 um at the default grid). For a bit on the axis the tips
//! lie on the rays and the wall is the curve through them.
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
//! case, is filed in one pass over the bin's bookkeeping (expiry, append, promotion), the
//! rest (a bit that came back, a full bin) by the general path. Each tip keeps its bin
//! (the bin ray it lies beyond and the next it does not), found by testing the sides of
//! the rays from the bin one past its blade's previous tip's, two tests nearly always;
//! a tip beyond the search's reach keeps the first and last bin the bounds of its polar
//! angle reach instead. A segment then tests only the bin rays between its tips' bins
//! (one, nearly always), with no float-to-integer conversion and no division but its
//! crossing's, and a new node's tips are derived and their segments filed in one pass; a
//! commit that starts where the last ended takes that end's node instead of a division.
//! A query visits the one or two wall segments its ray can reach at the radii
//! present. Each blade keeps the walls of the last two bins its queries met, with the
//! windows each holds for (`BinMemo`): while the blade stays in a bin (about 17 steps
//! at 40 r/min) a wall costs a few comparisons instead of the queue's and the pending
//! scan; when the last step turned the bit through 1.5 bins or more (24 nodes at G = 16,
//! beyond the 6.5 a step of 270 r/min), the queries neither look the memos up nor keep
//! them. Nothing in a query or a filing depends on s, on the number of passes or on where
//! the bit is, and no answer on the queries made before.
//! [`LateralHistory::depth_brute`] is the oracle: it computes every bin's wall from the
//! window's segments (tips recomputed from the records) and scans every wall segment;
//! the two agree to round-off (tested to 1e-12 m on every query of recorded runs).

use super::blades::BladeLayout;
use super::nodes::{AngleGrid, RingSpan, floor_i64, nearest_small};
use super::num::Num;
use super::params::MAX_BLADES;
use serde::{Deserialize, Serialize};
use std::cell::Cell;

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

/// Where the ray `c + rho e` (rho > 0) meets the wall curve between two bin points p0 and
/// p1 (p1 the next bin's, counter-clockwise), farthest first, if they meet. The curve is
/// the parabola `p(u) = p0 + u w + kappa u (1 - u) n`, u in [0, 1], with `w = p1 - p0` and
/// `n = (w_y, -w_x)` (w turned a quarter turn away from the axis): for two equal walls it
/// bulges out by the sagitta of their circle, so that a circular hole's wall has no sag.
/// Putting the ray into it gives `kappa we u^2 + (den - kappa we) u - un = 0`
/// (`den = e x w`, `we = w . e`, `un = (p0 - c) x e`), whose root near the chord's
/// `un / den` is taken in the form that does not cancel; the other root lies within reach
/// only for a ray within about `3 kappa` of the chord's direction ([`ray_hit_grazing`]).
/// The range of u is widened by [`VERTEX_SLACK`] at both ends (a ray through a shared
/// vertex meets one of the two).
#[inline]
fn ray_hit(c: [f64; 2], e: [f64; 2], p0: [f64; 2], p1: [f64; 2], kappa: f64) -> Option<Hit> {
    let w = [p1[0] - p0[0], p1[1] - p0[1]];
    let den = e[0] * w[1] - e[1] * w[0];
    let we = w[0] * e[0] + w[1] * e[1];
    let a = [p0[0] - c[0], p0[1] - c[1]];
    let un = a[0] * e[1] - a[1] * e[0];
    let qa = kappa * we;
    let qb = den - qa;
    let disc = qb * qb + 4.0 * qa * un;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let q = if qb >= 0.0 { qb + root } else { qb - root };
    let u = 2.0 * un / q;
    // The distance along the ray of the curve's point u is (p(u) - c) . e, with n . e = den.
    let ae = a[0] * e[0] + a[1] * e[1];
    // The roots sum to -qb / qa: the other lies within [-1, 2] only if |qb| <= 3 |qa|.
    if qb.abs() <= 3.0 * qa.abs() {
        return ray_hit_grazing([u, -qb / qa - u], [ae, we, kappa * den]);
    }
    // (q = 0 gives an infinite or NaN u, outside)
    curve_hit(u, [ae, we, kappa * den])
}

/// The hit at the curve's point u, if u lies on the curve (within [`VERTEX_SLACK`]) and
/// ahead on the ray, its distance along the ray being `ae + u we + kd u (1 - u)`.
#[inline(always)]
fn curve_hit(u: f64, [ae, we, kd]: [f64; 3]) -> Option<Hit> {
    if !(-VERTEX_SLACK..=1.0 + VERTEX_SLACK).contains(&u) {
        return None;
    }
    let rho = ae + u * we + kd * (u * (1.0 - u));
    (rho > 0.0).then_some(Hit {
        rho,
        near0: u <= NEAR_END,
        near1: u >= 1.0 - NEAR_END,
    })
}

/// [`ray_hit`] for a ray that may meet the curve twice, at its roots `us`, the distance
/// along the ray of the curve's point u being `ae + u we + kd u (1 - u)`: the farther hit.
#[cold]
#[inline(never)]
fn ray_hit_grazing(us: [f64; 2], along: [f64; 3]) -> Option<Hit> {
    match us.map(|u| curve_hit(u, along)) {
        [Some(a), Some(b)] => Some(if b.rho > a.rho { b } else { a }),
        [a, b] => a.or(b),
    }
}

/// Distance from the axis (m) at which a blade's trajectory between its tips p0 and p1
/// (m; p1 the tip G nodes later, counter-clockwise about the bit centre) crosses the
/// half-line from the axis along the unit vector v, if it does: the definition of a
/// deposit, used by the filing, by [`LateralHistory::withdraw`] and by the oracle alike.
/// Between the tips the trajectory is the wall's parabola ([`ray_hit`]),
/// `p(u) = p0 + u w + kappa u (1 - u) n`, `w = p1 - p0`, `n = (w_y, -w_x)`: for equal
/// pull-backs about a fixed centre its middle lies on the tip's circle. The gate is the
/// sides of the tips, `s = v x p`: the trajectory crosses where s changes sign. A tip exactly
/// on the ray (s = 0, every tip of a centred bit may be) counts on the negative side, so
/// that exactly one of its two segments deposits it, the tip itself (u = 0): the bins then
/// hold one deposit per pass. There `v x p(u) = kappa (v.w) u^2 + (s1 - s0 - kappa (v.w)) u
/// + s0` vanishes; u is its root in the form that does not cancel (the one near the chord's
/// crossing, within [`VERTEX_SLACK`] of [0, 1]; else [`crossing_far_root`]), clamped to
/// [0, 1], and the distance `p(u) . v`, which must be positive.
#[inline]
pub(crate) fn ray_crossing(v: [f64; 2], p0: [f64; 2], p1: [f64; 2], kappa: f64) -> Option<f64> {
    let s0 = v[0] * p0[1] - v[1] * p0[0];
    let s1 = v[0] * p1[1] - v[1] * p1[0];
    if (s0 > 0.0) == (s1 > 0.0) {
        return None;
    }
    let w = [p1[0] - p0[0], p1[1] - p0[1]];
    let vw = v[0] * w[0] + v[1] * w[1];
    // v x w, and n . v: f(1) = s1.
    let ds = s1 - s0;
    let qa = kappa * vw;
    let qb = ds - qa;
    let root = (qb * qb - 4.0 * qa * s0).max(0.0).sqrt();
    let q = if qb >= 0.0 { qb + root } else { qb - root };
    let near = -2.0 * s0 / q;
    let u = if (-VERTEX_SLACK..=1.0 + VERTEX_SLACK).contains(&near) {
        near.clamp(0.0, 1.0)
    } else {
        crossing_far_root(near, q, qa)
    };
    let t = (p0[0] * v[0] + p0[1] * v[1]) + u * vw + kappa * (u * (1.0 - u)) * ds;
    (t > 0.0).then_some(t)
}

/// [`ray_crossing`]'s root when the one near the chord's crossing, `near`, lies off
/// [0, 1] (a trajectory nearly along the ray; `near` NaN for a tip on it with q = 0): the
/// other, `-q / (2 qa)`, or whichever lies nearer [0, 1], clamped to it.
#[cold]
#[inline(never)]
fn crossing_far_root(near: f64, q: f64, qa: f64) -> f64 {
    let near = if near.is_nan() { 0.0 } else { near };
    let far = -0.5 * q / qa;
    let off = |u: f64| (-u).max(u - 1.0);
    let u = if far.is_nan() || off(near) <= off(far) {
        near
    } else {
        far
    };
    u.clamp(0.0, 1.0)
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
/// bin b's ray is at coordinate b, unwrapped from the tip's nominal node): the first and
/// last bins its coordinate's bounds reach. A tip whose bin is known exactly, strictly
/// beyond ray f and not beyond ray f + 1 (the sides [`ray_crossing`] tells apart), has
/// `first = f + 1` and `last = f`: no bin.
#[derive(Clone, Copy, Debug, Default)]
struct Reach {
    first: i64,
    last: i64,
}

impl Reach {
    /// The reach of a coordinate within `lo..=hi` (of magnitude below 2^51; bin
    /// coordinates lie within 1.5 M of zero).
    #[inline(always)]
    fn of([lo, hi]: [f64; 2]) -> Reach {
        let first = -floor_small(-lo);
        let above = hi - first as f64;
        // Nearly always no bin or one lies within lo..=hi (a small part of a bin wide).
        let last = if above < 0.0 {
            first - 1
        } else if above < 1.0 {
            first
        } else {
            floor_small(hi)
        };
        Reach { first, last }
    }

    /// The reach of a tip strictly beyond bin f's ray and not beyond bin f + 1's.
    #[inline(always)]
    fn between(f: i64) -> Reach {
        Reach {
            first: f + 1,
            last: f,
        }
    }
}

/// Bins on either side of a tip's nominal bin within which [`bin_below`] looks for the
/// tip's bin.
const WALK_BINS: usize = 2;

/// Fewest bins per revolution for which [`bin_below`] is used (its bins then lie well
/// within a quarter turn of the tip's nominal direction).
const WALK_MIN_BINS: usize = 16;

/// Whether the point p lies strictly beyond the ray of the unit vector v: `v x p > 0`,
/// the very expression and side of [`ray_crossing`].
#[inline(always)]
fn beyond(v: [f64; 2], p: [f64; 2]) -> bool {
    v[0] * p[1] - v[1] * p[0] > 0.0
}

/// The bin f (unwrapped, within [`WALK_BINS`] of bin `b`, whose wrapped index is `w`)
/// such that the point p lies beyond f's ray and not beyond f + 1's (`rays`: the bins'
/// unit vectors), found by testing the sides of the rays from bin b on; `None` when it is
/// not within reach. Going round, the rays' sides change from beyond to not beyond once,
/// where the ray passes p's polar angle (for p away from the axis; p = 0 is beyond no
/// ray): the f found is p's bin, and a segment meets the ray of bin b on its near side
/// only if f0 < b <= f1 for its tips' bins, one way round or the other.
#[inline(always)]
fn bin_below(p: [f64; 2], b: i64, w: usize, rays: &[[f64; 2]]) -> Option<i64> {
    let m = rays.len();
    let (mut f, mut w) = (b, w);
    if beyond(rays[w], p) {
        for _ in 0..WALK_BINS {
            let up = if w + 1 == m { 0 } else { w + 1 };
            if !beyond(rays[up], p) {
                return Some(f);
            }
            (f, w) = (f + 1, up);
        }
    } else {
        for _ in 0..WALK_BINS {
            (f, w) = (f - 1, if w == 0 { m - 1 } else { w - 1 });
            if beyond(rays[w], p) {
                return Some(f);
            }
        }
    }
    None
}

/// floor(x) for |x| < 2^51, without the range checks of a float-to-integer conversion
/// ([`nearest_small`], one less when the nearest integer lies above x).
#[inline(always)]
fn floor_small(x: f64) -> i64 {
    let (near, nearest) = nearest_small(x);
    nearest - (near > x) as i64
}

/// Bin `b` (unwrapped) wrapped into `0..m`, without a division when it lies within one
/// revolution of that range.
#[inline(always)]
fn wrap_bin(b: i64, m: i64) -> usize {
    // (selects, not branches: which way a bin lies is as likely as not)
    let w = b + if b < 0 { m } else { 0 } - if b >= m { m } else { 0 };
    if (w as u64) < m as u64 {
        w as usize
    } else {
        b.rem_euclid(m) as usize
    }
}

/// Node `a` (`0..2 per_rev`) wrapped into `0..per_rev`.
#[inline(always)]
fn wrap_node(a: i64, per_rev: i64) -> i64 {
    if a >= per_rev { a - per_rev } else { a }
}

/// The tip of a blade at global angle node a (`0..per_rev`) of the bit centred at `c`
/// (m) with the blade pulled back by `pull` (m), for a bit of radius r (m), and where it
/// lies among the bins (`rays`: their unit vectors): from the sides of the rays next to
/// bin `guess` (unwrapped from a's bin, within a quarter turn of it), else from the
/// bounds of its polar angle.
#[inline(always)]
fn tip_at(
    d: &Derived,
    rays: &[[f64; 2]],
    r: f64,
    (c, pull): ([f64; 2], f64),
    a: i64,
    guess: i64,
) -> ([f64; 2], Reach) {
    let u = d.unit[a as usize];
    let rr = r - pull;
    let p = [c[0] + rr * u[0], c[1] + rr * u[1]];
    let found = if d.walk {
        bin_below(p, guess, wrap_bin(guess, rays.len() as i64), rays)
    } else {
        None
    };
    let reach = match found {
        Some(f) => Reach::between(f),
        None => Reach::of(coord_bounds(p, u, a as f64 * d.inv_g, d.inv_bin)),
    };
    (p, reach)
}

/// The bins (unwrapped, `lo..=hi`, at most `m` of them) whose rays a segment between
/// tips of reaches r0 and r1 can meet, the second tip's bins unwrapped next to the
/// first's.
#[inline(always)]
fn bins_between(r0: Reach, r1: Reach, m: i64) -> (i64, i64) {
    let apart = 2 * (r1.first - r0.first);
    let shift = if apart < -m {
        m
    } else if apart > m {
        -m
    } else {
        0
    };
    let b_lo = r0.first.min(r1.first + shift);
    let b_hi = r0.last.max(r1.last + shift).min(b_lo + m - 1);
    (b_lo, b_hi)
}

/// Rotation-angle nodes per lateral node for `per_rev` nodes per revolution: 16 when it
/// divides `per_rev` and leaves at least 8 bins (at most 45 degrees each, see
/// [`LateralHistory::frame`]), else the largest of 8, 4, 2 and 1 that divides `per_rev`.
fn stride_for(per_rev: u128) -> u128 {
    if per_rev % 16 == 0 && per_rev / 16 >= 8 {
        return 16;
    }
    [8, 4, 2]
        .into_iter()
        .find(|g| per_rev % g == 0)
        .unwrap_or(1)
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
    /// Returns whether it dropped one.
    #[inline(always)]
    fn make_room(&mut self) -> bool {
        let full = self.st.len as usize == self.dep.len();
        if full {
            let d = self.drop_front();
            self.st.lossy = self.st.lossy.max(d.tag >> BLADE_BITS);
        }
        full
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

/// Files `d`, newer than every deposit of a bin, in one pass: drops the deposits tagged
/// below `old_tag`, appends `d` and makes final the pending deposits tagged at most
/// `fin_tag`. `dep` and `mono` are the bin's slots and queue (rings of one power-of-two
/// length), `st` its bookkeeping. Returns false, having changed nothing, when `d` is not
/// the newest or the bin has no room left: [`Wall::insert`]'s general path then files it.
#[inline(always)]
fn file_newest(
    dep: &mut [Deposit],
    mono: &mut [Deposit],
    st: &mut BinState,
    d: Deposit,
    old_tag: i64,
    fin_tag: i64,
) -> bool {
    let cap = dep.len();
    if cap == 0 || mono.len() != cap {
        return false;
    }
    let mask = cap - 1;
    let (mut head, mut len, mut fin) = (st.head as usize, st.len as usize, st.fin as usize);
    let (mut mhead, mut mlen) = (st.mhead as usize, st.mlen as usize);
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
    (st.head, st.len, st.fin) = (head as u32, len as u32, fin as u32);
    (st.mhead, st.mlen) = (mhead as u32, mlen as u32);
    true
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
    /// cos of half a bin width: a wall's chord between two bins lies at least this
    /// fraction of its ends' smaller distance from the axis, and the curve lies beyond it.
    cos_half: f64,
    /// The wall curve's bulge, `2 tan(bin width / 4)` ([`ray_hit`]).
    kappa: f64,
    /// Lower bound of the wall's distance from the axis, `w_min cos_half`, m, and the
    /// reciprocals of it and of an upper bound, `w_max (1 + kappa / 2)`, 1/m (the curve
    /// lies within `kappa |w| / 4 <= kappa w_max / 2` beyond its chord).
    r_lo: f64,
    inv_lo: f64,
    inv_hi: f64,
    /// Newest node when the bounds were last recomputed.
    bounds_at: i64,
    /// A full bin dropped a deposit a window may need since the walls' memos were last
    /// forgotten ([`BinMemo`]).
    dropped: bool,
}

impl Wall {
    /// A wall of `m` bins of `cap` slots each (a power of two) holding no deposit, with the
    /// bins' rays `unit`, `bin_width` (rad) apart, and final deposits up to node `fin_node`.
    fn empty(m: usize, cap: usize, unit: Vec<[f64; 2]>, fin_node: i64, bin_width: f64) -> Wall {
        debug_assert!(cap.is_power_of_two() && unit.len() == m);
        Wall {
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
            unit,
            fin_node,
            w_min: f64::INFINITY,
            w_max: f64::NEG_INFINITY,
            cos_half: (0.5 * bin_width).cos(),
            kappa: 2.0 * (0.25 * bin_width).tan(),
            r_lo: f64::INFINITY,
            inv_lo: 0.0,
            inv_hi: 0.0,
            bounds_at: i64::MIN,
            dropped: false,
        }
    }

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
    #[inline(always)]
    fn insert(&mut self, b: usize, tag: i64, rad: f64, old_tag: i64) {
        let fin_tag = self.fin_tag();
        let d = Deposit { tag, rad };
        let cap = self.cap;
        let (dep, mono) = self.slots[2 * b * cap..2 * (b + 1) * cap].split_at_mut(cap);
        if !file_newest(dep, mono, &mut self.state[b], d, old_tag, fin_tag) {
            self.insert_general(b, d, old_tag, fin_tag);
        }
        if rad < self.w_min || rad > self.w_max {
            self.set_bounds(self.w_min.min(rad), self.w_max.max(rad));
        }
    }

    /// Files the deposits of segment `tag` from p0 to p1 (m) at the bins `b_lo..=b_hi`
    /// (unwrapped, at most M) whose rays it crosses, after dropping their deposits tagged
    /// below `old_tag`.
    #[inline(always)]
    fn file_segment(
        &mut self,
        tag: i64,
        p0: [f64; 2],
        p1: [f64; 2],
        b_lo: i64,
        b_hi: i64,
        old_tag: i64,
    ) {
        let m = self.m;
        let mut b = wrap_bin(b_lo, m as i64);
        for _ in 0..b_hi - b_lo + 1 {
            if let Some(t) = ray_crossing(self.unit[b], p0, p1, self.kappa) {
                self.insert(b, tag, t, old_tag);
            }
            b = if b + 1 == m { 0 } else { b + 1 };
        }
    }

    /// Files `d` at bin b wherever it goes among the deposits (a bit that came back, a
    /// full bin).
    #[cold]
    fn insert_general(&mut self, b: usize, d: Deposit, old_tag: i64, fin_tag: i64) {
        let mut bin = self.take(b);
        bin.expire(old_tag);
        let dropped = bin.make_room();
        if bin.file(d) {
            bin.rebuild_mono();
        }
        bin.promote(fin_tag);
        let st = bin.st;
        self.put_back(b, st);
        self.dropped |= dropped;
    }

    /// Sets the bounds of the deposits' distance from the axis (m) and what follows.
    fn set_bounds(&mut self, lo: f64, hi: f64) {
        self.w_min = lo;
        self.w_max = hi;
        self.r_lo = lo * self.cos_half;
        self.inv_lo = 1.0 / self.r_lo;
        self.inv_hi = 1.0 / (hi * (1.0 + 0.5 * self.kappa));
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
            if dep.is_empty() {
                continue;
            }
            let mask = dep.len() - 1;
            for i in 0..st.len as usize {
                let d = dep[(st.head as usize + i) & mask];
                // The distances are positive numbers: plain comparisons are min and max.
                if d.tag >= old_tag {
                    lo = if d.rad < lo { d.rad } else { lo };
                    hi = if d.rad > hi { d.rad } else { hi };
                }
            }
        }
        (lo, hi)
    }

    /// Largest deposit of bin b whose node lies in `lo..=hi` (minus infinity when none);
    /// `None` when the bin dropped a deposit the window may need.
    #[cfg(test)]
    fn max_in(&self, b: usize, lo: i64, hi: i64) -> Option<f64> {
        self.window_wall::<false>(b, lo, hi).map(|w| w.wall)
    }

    /// [`Wall::max_in`] with what tells for which other windows it holds: the node of the
    /// deposit that gave the wall and of the first deposit above `hi` the search met.
    /// Without `TRACK` only the wall is found (`at` and `above` are left at `i64::MAX >>
    /// BLADE_BITS`).
    #[inline(always)]
    fn window_wall<const TRACK: bool>(&self, b: usize, lo: i64, hi: i64) -> Option<WindowWall> {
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
        let mut best_tag = i64::MAX;
        let first_pending = if hi >= self.fin_node {
            // Every final deposit lies at or below hi: the queue's first entry at or
            // above lo is their largest within the window.
            for i in 0..st.mlen {
                let d = mono[(st.mhead.wrapping_add(i) as usize) & mask];
                if d.tag >= lo_tag {
                    best = d.rad;
                    if TRACK {
                        best_tag = d.tag;
                    }
                    break;
                }
            }
            st.fin
        } else {
            0
        };
        let mut above_tag = i64::MAX;
        for i in first_pending..st.len {
            let d = dep[(st.head.wrapping_add(i) as usize) & mask];
            if d.tag > hi_tag {
                if TRACK {
                    above_tag = d.tag;
                }
                break;
            }
            if d.tag >= lo_tag && d.rad > best {
                best = d.rad;
                if TRACK {
                    best_tag = d.tag;
                }
            }
        }
        Some(WindowWall {
            wall: best,
            at: best_tag >> BLADE_BITS,
            above: above_tag >> BLADE_BITS,
        })
    }
}

/// A bin's wall for one window and what bounds the windows it holds for
/// ([`Wall::window_wall`]).
#[derive(Clone, Copy, Debug)]
struct WindowWall {
    /// The largest deposit in the window, m (minus infinity when none).
    wall: f64,
    /// Node of the deposit that is the wall (`i64::MAX >> BLADE_BITS`, above every
    /// window, when none).
    at: i64,
    /// Node of the first deposit above the window the search met (`i64::MAX >>
    /// BLADE_BITS` when none): every deposit between the window's upper end and it is
    /// newer than the newest segment filed.
    above: i64,
}

/// A bin's wall as a blade's query last found it, with the windows `lo..=hi` it holds
/// for: `lo` in `lo_min..=at` and `hi` in `at..=hi_max`, `at` the node of the deposit that
/// is the wall (kept as `at` and the two ranges' lengths). Such a window holds that deposit, gains none that the window found lacked
/// (none lies between the found window's upper end and `hi_max`, and `hi_max` is at most
/// the newest segment's node when found: later filings lie above it) and holds no
/// deposit that expired (those lie below every window). Only a withdrawal (the bit came
/// back), an overflow of the bin or a rebuild of the walls changes that; a withdrawal or
/// an overflow forgets the memos ([`Wall::dropped`]), a rebuild starts afresh. A bin
/// without a deposit in the window (or whose range for `hi` is empty) is not kept.
#[derive(Clone, Copy, Debug)]
struct BinMemo {
    /// Bin (wrapped), `usize::MAX` when the memo holds nothing.
    bin: usize,
    /// Its wall, m.
    wall: f64,
    at: i64,
    /// `at - lo_min` and `hi_max - at`, nodes.
    lo_span: u64,
    hi_span: u64,
}

impl Default for BinMemo {
    fn default() -> Self {
        BinMemo {
            bin: usize::MAX,
            wall: f64::NEG_INFINITY,
            at: 0,
            lo_span: 0,
            hi_span: 0,
        }
    }
}

impl BinMemo {
    /// The memo of the wall `w` of bin b found for a window from `lo` up, with the newest
    /// segment filed at node `newest`.
    #[inline(always)]
    fn of(b: usize, w: WindowWall, lo: i64, newest: i64) -> BinMemo {
        let hi_max = (w.above - 1).min(newest);
        if w.at < lo || hi_max < w.at {
            // (no deposit in the window, or no window above it that gains none)
            return BinMemo::default();
        }
        BinMemo {
            bin: b,
            wall: w.wall,
            at: w.at,
            lo_span: (w.at - lo) as u64,
            hi_span: (hi_max - w.at) as u64,
        }
    }

    /// Whether the memo holds bin b's wall for the window `lo..=hi`: `lo` in
    /// `at - lo_span..=at` and `hi` in `at..=at + hi_span` (one unsigned comparison each).
    #[inline(always)]
    fn holds(&self, b: usize, lo: i64, hi: i64) -> bool {
        self.bin == b
            && (self.at.wrapping_sub(lo) as u64) <= self.lo_span
            && (hi.wrapping_sub(self.at) as u64) <= self.hi_span
    }
}

/// Per blade, the walls of the last two bins its queries met, by the bins' parity
/// (derived, not serialized; see [`BinMemo`]).
#[derive(Clone, Debug, Default)]
struct WallMemos([[Cell<BinMemo>; 2]; MAX_BLADES]);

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

/// A blade query's answer, or the one wall segment (its ends, m) its ray can meet, whose
/// hit is left to the caller.
#[derive(Clone, Copy, Debug)]
enum Query {
    Depth(f64),
    Segment([f64; 2], [f64; 2]),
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
    /// Whether a tip's bin is searched for from its nominal bin ([`bin_below`]): M is at
    /// least [`WALK_MIN_BINS`].
    walk: bool,
    /// The last lateral node whose tips were derived and its global angle node.
    last_derived: (i64, i64),
    /// The bits of the last rotation angle a commit ended at (rad) and its node: the
    /// next commit's start, nearly always, and the angle of the queries after it.
    floor_at: (u64, i64),
    /// Nodes the last commit turned through (either way), and the count from which the
    /// queries after it skip the memos, 1.5 G ([`LateralHistory::memo_on`]).
    last_span: i64,
    memo_off: i64,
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
    #[serde(skip)]
    wall: Wall,
    #[serde(skip)]
    d: Derived,
    /// The walls the queries last met, per blade.
    #[serde(skip)]
    memo: WallMemos,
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
            wall: Wall::default(),
            d: Derived::default(),
            memo: WallMemos::default(),
        };
        h.rebuild(layout, regen_order);
        h
    }

    /// Rotation-angle nodes per lateral node G ([`stride_for`]): 16, or 8, 4, 2 or 1 when
    /// `angular_nodes` is not a multiple of 16 or has fewer than 128 nodes.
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
        let derived = lateral * n * (16 + std::mem::size_of::<Reach>() as u128) + per_rev * 16;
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
            walk: (self.grid.per_rev / g) as usize >= WALK_MIN_BINS,
            last_derived: (i64::MIN, 0),
            floor_at: (0f64.to_bits(), self.grid.floor(0.0)),
            last_span: 0,
            memo_off: g + g / 2,
        };
        let m = (self.grid.per_rev / g) as usize;
        let cap = Self::bin_capacity(
            self.grid.per_rev as u128,
            self.n as u128,
            self.ring.cap() as u128,
        ) as usize;
        // The rays of the lateral nodes' angles, from the node table itself: the tips of a
        // centred bit lie exactly on them.
        let rays = (0..m).map(|b| self.d.unit[b * g as usize]).collect();
        self.wall = Wall::empty(m, cap, rays, self.fin_node(), bin_width);
        self.wall.bounds_at = self.ring.k_hi();
        self.tips = vec![[0.0; 2]; lateral * self.n];
        self.coord = vec![Reach::default(); lateral * self.n];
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
        self.wall.dropped = false;
        self.forget_walls();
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

    /// Global angle node (`0..per_rev`) of lateral node k, the next one's from the last
    /// without a division.
    #[inline(always)]
    fn node_angle(&mut self, k: i64) -> i64 {
        let per_rev = self.grid.per_rev;
        let (last_k, last_a) = self.d.last_derived;
        let a = if k == last_k.wrapping_add(self.g()) {
            let a = last_a + self.g();
            if a >= per_rev { a - per_rev } else { a }
        } else {
            k.rem_euclid(per_rev)
        };
        self.d.last_derived = (k, a);
        a
    }

    /// Derives the tips of lateral node k and where they lie among the bins.
    fn derive_tips(&mut self, k: i64) {
        let s = self.slot(k);
        let c = self.centre[s];
        let a0 = self.node_angle(k);
        let (l, n, per_rev) = (self.lat(k), self.n, self.grid.per_rev);
        let d = &self.d;
        let pull = &self.pull[s * n..(s + 1) * n];
        let tips = &mut self.tips[l * n..(l + 1) * n];
        let coord = &mut self.coord[l * n..(l + 1) * n];
        let rows = tips.iter_mut().zip(coord.iter_mut());
        for (((tip, coord), &node), &pull) in rows.zip(&d.blade_nodes).zip(pull) {
            let a = wrap_node(a0 + node, per_rev);
            (*tip, *coord) = tip_at(d, &self.wall.unit, self.r, (c, pull), a, a >> d.shift);
        }
    }

    /// Records the new lateral node k, whose predecessor k - G is held, from slot s of
    /// the records (its centre `c`, m, stored there) and the pull-backs `pull` (m): stores
    /// the pull-backs, derives the node's tips and deposits the segments (k - G, k) of
    /// every blade, blade by blade ([`Self::derive_tips`] of k and [`Self::deposit`] of
    /// k - G in one pass, the deposits filed in the same order).
    fn derive_and_deposit(&mut self, k: i64, s: usize, c: [f64; 2], pull: &[f64]) {
        let g = self.g();
        let old_tag = self.k_oldest() << BLADE_BITS;
        let a0 = self.node_angle(k);
        let (n, per_rev) = (self.n, self.grid.per_rev);
        let (l0, l1) = (self.lat(k - g) * n, self.lat(k) * n);
        let m = self.wall.m as i64;
        let tag0 = (k - g) << BLADE_BITS;
        let pulls = &mut self.pull[s * n..(s + 1) * n];
        for (j, (stored, &pull)) in pulls.iter_mut().zip(&pull[..n]).enumerate() {
            *stored = pull;
            let a = wrap_node(a0 + self.d.blade_nodes[j], per_rev);
            let (p0, r0) = (self.tips[l0 + j], self.coord[l0 + j]);
            // The tip's bin is searched for from the bin one past the previous tip's
            // (the previous node is G nodes back: its nominal bin is one bin back).
            let prev = wrap_node(a - g + per_rev, per_rev) >> self.d.shift;
            let guess = (a >> self.d.shift) + (r0.last - prev);
            let (p1, r1) = tip_at(&self.d, &self.wall.unit, self.r, (c, pull), a, guess);
            self.tips[l1 + j] = p1;
            self.coord[l1 + j] = r1;
            let (b_lo, b_hi) = bins_between(r0, r1, m);
            self.wall
                .file_segment(tag0 | j as i64, p0, p1, b_lo, b_hi, old_tag);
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
        let (b_lo, b_hi) = bins_between(self.coord[i0], self.coord[i1], self.wall.m as i64);
        (self.tips[i0], self.tips[i1], b_lo, b_hi)
    }

    /// Bin `b` (unwrapped) wrapped into `0..M`: without a division when it lies within
    /// one revolution of that range.
    #[inline(always)]
    fn wrap(&self, b: i64) -> usize {
        wrap_bin(b, self.wall.m as i64)
    }

    /// Deposits the segments (k, k + G) of every blade.
    fn deposit(&mut self, k: i64) {
        let old_tag = self.k_oldest() << BLADE_BITS;
        let n = self.n;
        let (l0, l1) = (self.lat(k) * n, self.lat(k + self.g()) * n);
        for j in 0..n {
            let tag = (k << BLADE_BITS) | j as i64;
            let (p0, p1, b_lo, b_hi) = self.segment_at(l0 + j, l1 + j);
            self.wall.file_segment(tag, p0, p1, b_lo, b_hi, old_tag);
        }
    }

    /// Removes the deposits of the segments (k, k + G) of every blade.
    fn withdraw(&mut self, k: i64) {
        self.forget_walls();
        for j in 0..self.n {
            let tag = (k << BLADE_BITS) | j as i64;
            let (p0, p1, b_lo, b_hi) = self.segment(k, j);
            for b in b_lo..=b_hi {
                let bm = self.wrap(b);
                if ray_crossing(self.wall.unit[bm], p0, p1, self.wall.kappa).is_some() {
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
            if self.holds(k - g) {
                self.derive_and_deposit(k, s, c, pull);
            } else {
                self.pull[s * self.n..(s + 1) * self.n].copy_from_slice(&pull[..self.n]);
                self.derive_tips(k);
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
        if self.wall.dropped {
            self.wall.dropped = false;
            self.forget_walls();
        }
    }

    /// The node at or below the angle `theta` (rad): the one the last commit ended at when
    /// theta is its angle (nearly always, for the next commit and the queries), else
    /// computed and kept within twice [`super::nodes::MAX_NODE`] of zero (an angle beyond
    /// the nodes any history holds has an empty window; the clamp keeps the window
    /// arithmetic from overflowing).
    #[inline(always)]
    fn node_at(&self, theta: f64) -> i64 {
        if theta.to_bits() == self.d.floor_at.0 {
            self.d.floor_at.1
        } else {
            let far = 2 * super::nodes::MAX_NODE;
            self.grid.floor(theta).clamp(-far, far)
        }
    }

    /// Commits an accepted step: the bit turned from `theta0` to `theta1` while its centre
    /// moved from `c0` to `c1`; `pull[j]` is blade j's penetration beyond d_lc (m).
    pub fn commit(&mut self, theta0: f64, theta1: f64, c0: [f64; 2], c1: [f64; 2], pull: &[f64]) {
        let a = self.node_at(theta0);
        let b = self.grid.floor(theta1);
        self.d.floor_at = (theta1.to_bits(), b);
        self.d.last_span = (b - a).abs();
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
    #[cfg(test)]
    fn wall_at(&self, b: usize, lo: i64, hi: i64) -> f64 {
        match self.wall.max_in(b, lo, hi) {
            Some(w) => w,
            None => self.wall_from_segments(b, lo, hi),
        }
    }

    /// [`Self::wall_at`] through the memo `memo` of a blade's queries: the memo's wall
    /// where it holds for bin b and the window `lo..=hi` (and the bin kept every deposit
    /// the window may need), else the wall found, then kept. `newest` is the newest
    /// segment's node.
    #[inline(always)]
    fn wall_memo<const MEMO: bool>(
        &self,
        memo: &[Cell<BinMemo>; 2],
        b: usize,
        lo: i64,
        hi: i64,
        newest: i64,
    ) -> f64 {
        if !MEMO {
            return match self.wall.window_wall::<false>(b, lo, hi) {
                Some(w) => w.wall,
                None => self.wall_from_segments(b, lo, hi),
            };
        }
        let slot = &memo[b & 1];
        let m = slot.get();
        if m.holds(b, lo, hi) {
            return m.wall;
        }
        match self.wall.window_wall::<true>(b, lo, hi) {
            Some(w) => {
                slot.set(BinMemo::of(b, w, lo, newest));
                w.wall
            }
            None => self.wall_from_segments(b, lo, hi),
        }
    }

    /// Forgets the walls the queries met (a deposit was withdrawn).
    fn forget_walls(&mut self) {
        self.memo = WallMemos::default();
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
                if let Some(t) = ray_crossing(v, p0, p1, self.wall.kappa) {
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
        let f = self.frame(c, theta);
        let query = if self.memo_on() {
            self.query_at::<true>(&f, e, phi, blade)
        } else {
            self.query_at::<false>(&f, e, phi, blade)
        };
        match query {
            Query::Depth(d) => d,
            Query::Segment(p0, p1) => self.segment_depth(c, e, p0, p1),
        }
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
        match out.len() {
            // (the default count: room for the segments of four blades only)
            4 => self.depths_upto::<4>(c, theta, dirs, phis, out),
            _ => self.depths_upto::<MAX_BLADES>(c, theta, dirs, phis, out),
        }
    }

    /// [`Self::depths`] of at most N blades: the blades' walls first, then the hits of
    /// the rays that meet one wall segment each, side by side. The hit's square root and
    /// division are the longest chain of a query; the blades' chains overlap only when
    /// they are issued together.
    #[inline(always)]
    fn depths_upto<const N: usize>(
        &self,
        c: [f64; 2],
        theta: f64,
        dirs: &[[f64; 2]],
        phis: &[f64],
        out: &mut [f64],
    ) {
        let f = self.frame(c, theta);
        let mut segs = [None; N];
        let rows = out
            .iter_mut()
            .zip(dirs)
            .zip(phis)
            .zip(&mut segs)
            .enumerate();
        let keep = |d: &mut f64, seg: &mut Option<_>, q| match q {
            Query::Depth(v) => *d = v,
            Query::Segment(p0, p1) => *seg = Some((p0, p1)),
        };
        if self.memo_on() {
            for (i, (((d, e), dphi), seg)) in rows {
                keep(d, seg, self.query_at::<true>(&f, *e, theta + dphi, i));
            }
        } else {
            for (i, (((d, e), dphi), seg)) in rows {
                keep(d, seg, self.query_at::<false>(&f, *e, theta + dphi, i));
            }
        }
        for ((d, e), seg) in out.iter_mut().zip(dirs).zip(&segs) {
            if let Some((p0, p1)) = *seg {
                *d = self.segment_depth(c, *e, p0, p1);
            }
        }
    }

    /// What every blade's query at the bit centre `c` (m) and rotation angle `theta` (rad)
    /// shares.
    #[inline]
    fn frame(&self, c: [f64; 2], theta: f64) -> QueryFrame {
        let k_now = self.node_at(theta);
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
            // (wrapping: an angle far beyond the nodes held has an empty window, and
            // depth_at returns before it uses the base)
            bin_base: floor_i64(theta * (1.0 / std::f64::consts::TAU)).wrapping_mul(w.m as i64),
            // The bracket below needs the centre inside every wall point's distance from the
            // axis; otherwise (never in a run: the centre stays within r / 2) the scan. (The
            // walk needs each wall curve within its two bins' rays, which holds for any two
            // walls: along the curve `p x p'` is at least `W0 W1 sin(g)` inside and stays
            // positive at its ends while `tan g > kappa`, for bins g up to 45 degrees.)
            fast: w.r_lo > 0.0 && cc < w.r_lo * w.r_lo,
        }
    }

    /// Whether the queries go through the memos: not when the last commit turned the bit
    /// through one and a half bins or more (a blade then meets new bins nearly every step
    /// and the bookkeeping costs more than the few hits save; the memos kept stay valid,
    /// neither looked up nor updated).
    #[inline(always)]
    fn memo_on(&self) -> bool {
        self.d.last_span < self.d.memo_off
    }

    /// The depth from the one wall segment, between the points p0 and p1 (m), that a
    /// query's ray can meet ([`Query::Segment`]).
    #[inline(always)]
    fn segment_depth(&self, c: [f64; 2], e: [f64; 2], p0: [f64; 2], p1: [f64; 2]) -> f64 {
        let best = ray_hit(c, e, p0, p1, self.wall.kappa).map_or(f64::NEG_INFINITY, |h| h.rho);
        depth_from_hit(self.r, best)
    }

    /// [`Self::depth`] of blade `blade` within the frame `f`, through the memos if `MEMO`,
    /// but for the hit of a ray that can meet one wall segment only, which is left to the
    /// caller ([`Query::Segment`]).
    #[inline(always)]
    fn query_at<const MEMO: bool>(
        &self,
        f: &QueryFrame,
        e: [f64; 2],
        phi: f64,
        blade: usize,
    ) -> Query {
        // Blade `blade`'s window for the bit at node k_now: the segments (k, k + G) with k
        // a lateral node in lo..=hi, both nodes held (the ring's length has 3 nodes to
        // spare below the lowest node a window may reach).
        let (lag_min, lag_max) = self.d.windows[blade];
        let lo = (f.k_now - lag_max).max(f.lo_floor);
        let hi = (f.k_now - lag_min - self.g()).min(f.hi_cap);
        if hi < lo {
            return Query::Depth(f64::NEG_INFINITY);
        }
        if !f.fast {
            return Query::Depth(self.depth_brute(f.c, f.theta, e, blade));
        }
        let (c, cc) = (f.c, f.cc);
        let w = &self.wall;
        let memo = &self.memo.0[blade];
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
        // (the window is not empty: theta lies near the nodes held, within 2^50 nodes of
        // zero, so the bin coordinates lie well within floor_small's range)
        let b_lo = floor_small((phi + a_min - pad) * self.d.inv_bin);
        let b_hi = floor_small((phi + a_max + pad) * self.d.inv_bin);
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
            let w0 = self.wall_memo::<MEMO>(memo, u0, lo, hi, f.hi_cap);
            if w0 == f64::NEG_INFINITY {
                return Query::Depth(f64::NEG_INFINITY);
            }
            let w1 = self.wall_memo::<MEMO>(memo, u1, lo, hi, f.hi_cap);
            return match self.segment_ends((u0, w0), (u1, w1)) {
                Some((p0, p1)) => Query::Segment(p0, p1),
                None => Query::Depth(f64::NEG_INFINITY),
            };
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
                let w0 =
                    shared.unwrap_or_else(|| self.wall_memo::<MEMO>(memo, u0, lo, hi, f.hi_cap));
                (w0, self.wall_memo::<MEMO>(memo, u1, lo, hi, f.hi_cap))
            } else {
                let w1 =
                    shared.unwrap_or_else(|| self.wall_memo::<MEMO>(memo, u1, lo, hi, f.hi_cap));
                (self.wall_memo::<MEMO>(memo, u0, lo, hi, f.hi_cap), w1)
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
        Query::Depth(depth_from_hit(self.r, best))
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
        let (p0, p1) = self.segment_ends((u0, w0), (u1, w1))?;
        ray_hit(c, e, p0, p1, self.wall.kappa)
    }

    /// The ends (m) of the wall segment between bins u0 and u1 (wrapped), whose walls are
    /// w0 and w1 (m), if both bins hold one (minus infinity: none).
    #[inline(always)]
    fn segment_ends(
        &self,
        (u0, w0): (usize, f64),
        (u1, w1): (usize, f64),
    ) -> Option<([f64; 2], [f64; 2])> {
        if w0 == f64::NEG_INFINITY || w1 == f64::NEG_INFINITY {
            return None;
        }
        let (v0, v1) = (self.wall.unit[u0], self.wall.unit[u1]);
        Some(([w0 * v0[0], w0 * v0[1]], [w1 * v1[0], w1 * v1[1]]))
    }

    /// The same depth from the definition alone (test oracle): the tips are computed
    /// afresh from the recorded centres and pull-backs, every bin's wall from every
    /// segment of blade `blade`'s window taken literally, and every wall curve is met by
    /// the quadratic formula on its side of the ray, sampled ([`ray_meets_curve`]).
    pub fn depth_brute(&self, c: [f64; 2], theta: f64, e: [f64; 2], blade: usize) -> f64 {
        let g = Self::stride(&self.grid);
        let far = 2 * super::nodes::MAX_NODE;
        let k_now = ((theta / self.grid.delta).floor() as i64).clamp(-far, far);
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
                    if let Some(t) = ray_crossing(self.wall.unit[b], p0, p1, self.wall.kappa) {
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
            if let Some(rho) = ray_meets_curve(c, e, q0, q1, self.wall.kappa) {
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
            return Err(format!(
                "lateral history pull-back {i} is {}",
                Num(self.pull[i])
            ));
        }
        Ok(())
    }
}

/// Oracle geometry: the largest distance rho > 0 at which the ray c + rho e meets the wall
/// curve `p(u) = p0 + u d + kappa u (1 - u) (d_y, -d_x)`, d = p1 - p0, u in [0, 1]. The
/// curve's side of the ray, `f(u) = (p(u) - c) x e`, is a quadratic in u: its coefficients
/// from its values at 0, 1/2 and 1, its roots by the quadratic formula (each in the form
/// that does not cancel), each polished by two steps of Newton's method on f itself, and
/// rho = (p(u) - c) . e.
fn ray_meets_curve(
    c: [f64; 2],
    e: [f64; 2],
    p0: [f64; 2],
    p1: [f64; 2],
    kappa: f64,
) -> Option<f64> {
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    let b = [p0[0] - c[0], p0[1] - c[1]];
    let n = [d[1], -d[0]];
    let at = |u: f64| {
        let q = kappa * u * (1.0 - u);
        [b[0] + u * d[0] + q * n[0], b[1] + u * d[1] + q * n[1]]
    };
    let f = |u: f64| {
        let p = at(u);
        p[0] * e[1] - p[1] * e[0]
    };
    let polish = |mut u: f64| {
        for _ in 0..2 {
            let dq = kappa * (1.0 - 2.0 * u);
            let dp = [d[0] + dq * n[0], d[1] + dq * n[1]];
            let slope = dp[0] * e[1] - dp[1] * e[0];
            if slope != 0.0 {
                u -= f(u) / slope;
            }
        }
        u
    };
    let (f0, fh, f1) = (f(0.0), f(0.5), f(1.0));
    let alpha = 2.0 * (f0 - 2.0 * fh + f1);
    let beta = f1 - f0 - alpha;
    // (NaN: no root; it fails the range test below)
    let roots = if alpha == 0.0 {
        if beta == 0.0 {
            return None;
        }
        [-f0 / beta, f64::NAN]
    } else {
        let disc = beta * beta - 4.0 * alpha * f0;
        if disc < 0.0 {
            return None;
        }
        let q = -0.5 * (beta + disc.sqrt().copysign(beta));
        if q == 0.0 {
            [0.0, f64::NAN]
        } else {
            [q / alpha, f0 / q]
        }
    };
    roots
        .into_iter()
        .map(polish)
        .filter(|u| (0.0..=1.0).contains(u))
        .map(|u| {
            let p = at(u);
            p[0] * e[0] + p[1] * e[1]
        })
        .filter(|&rho| rho > 0.0)
        .fold(None, |best: Option<f64>, rho| {
            Some(best.map_or(rho, |b| b.max(rho)))
        })
}

/// The tests' common set-up: the angle grid, the blade layout and a history of the blades
/// of `p` at its regeneration order, nodes up to `k_hi` written.
#[cfg(test)]
fn test_history(p: &super::params::Params, k_hi: i64) -> (AngleGrid, BladeLayout, LateralHistory) {
    let grid = AngleGrid::new(p.angular_nodes, p.n_blades);
    let layout = BladeLayout::of(p);
    let h = LateralHistory::new(grid, &layout, p.r, p.regen_order, k_hi);
    (grid, layout, h)
}

#[cfg(test)]
mod query_tests {
    use super::*;
    use crate::model::params::Params;
    use std::f64::consts::TAU;

    /// A history whose bit turned four revolutions about a centre that moved round a
    /// small circle (a wall that is not a circle about the axis), from the defaults.
    fn whirled(s: u32) -> (LateralHistory, Params) {
        whirled_on(s, [0.004, 0.003], 1.7, 4)
    }

    /// A history whose bit turned `turns` revolutions, 0.3 of a node past the nodes, about
    /// a centre that moved round the ellipse of half-axes `radii` (m), `rate` times as fast
    /// as the bit turned.
    fn whirled_on(s: u32, radii: [f64; 2], rate: f64, turns: i64) -> (LateralHistory, Params) {
        let p = Params {
            regen_order: s,
            ..Params::default()
        };
        let (grid, layout, mut h) = test_history(&p, 0);
        let pull = vec![0.0; layout.n()];
        let steps = turns * grid.per_rev;
        let centre = |i: i64| {
            let a = rate * i as f64 * grid.delta;
            [radii[0] * a.cos(), radii[1] * a.sin()]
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

    /// A round hole's wall has no sag between its bins: a ray from the axis, or from a
    /// centre off it, meets the curve through the bin points of a circle of radius R at the
    /// circle itself (the parabola's own error, about R h^4 / 8 for half a bin h, is below
    /// 1e-11 m here), where the chord would lie up to R (1 - cos h), 0.66 um, inside.
    #[test]
    fn a_round_wall_has_no_sag_between_its_bins() {
        let (rr, m) = (0.108, 900usize);
        let width = TAU / m as f64;
        let kappa = 2.0 * (0.25 * width).tan();
        let at = |b: usize| {
            let t = b as f64 * width;
            [rr * t.cos(), rr * t.sin()]
        };
        let mut worst: f64 = 0.0;
        for b in [0usize, 1, 223, 450, 899] {
            let (p0, p1) = (at(b), at((b + 1) % m));
            for i in 0..=20 {
                let phi = (b as f64 + i as f64 / 20.0) * width;
                for c in [[0.0, 0.0], [2e-4, -1e-4], [-3e-3, 2e-3]] {
                    // The ray from c through the circle's point at polar angle phi.
                    let x = [rr * phi.cos() - c[0], rr * phi.sin() - c[1]];
                    let len = x[0].hypot(x[1]);
                    let e = [x[0] / len, x[1] / len];
                    let Some(h) = ray_hit(c, e, p0, p1, kappa) else {
                        panic!("bin {b}, i {i}, c {c:?}: no hit");
                    };
                    worst = worst.max((h.rho - len).abs());
                    assert_eq!((h.near0, h.near1), (i == 0, i == 20), "bin {b}, i {i}");
                }
            }
        }
        assert!(worst < 1e-11, "{worst:e} m off the circle");
        // The chord alone sags by the sagitta at the middle.
        let (p0, p1) = (at(0), at(1));
        let mid = 0.5 * width;
        let chord = ray_hit([0.0; 2], [mid.cos(), mid.sin()], p0, p1, 0.0).unwrap();
        assert!((rr - chord.rho - rr * (1.0 - mid.cos())).abs() < 1e-15);
    }

    /// The query's closed form meets the wall curve where the oracle's sampled quadratic
    /// does, on random walls (unequal, up to three times each other), centres and rays through
    /// the segment and near its ends, for bins from 0.05 to 45 degrees, to 1e-14 m times
    /// the hit's condition (1 / the sine of the angle between ray and chord; a ray along a
    /// nearly radial chord is met only to round-off over that sine); and rays that pass
    /// beside the segment meet it in neither.
    #[test]
    fn the_closed_form_meets_the_curve_where_the_sampled_quadratic_does() {
        let mut rng = crate::model::test_rng::XorShift(0x5851_f42d_4c95_7f2d);
        let (mut hits, mut misses) = (0, 0);
        for round in 0..20_000 {
            let width = [TAU / 7200.0, TAU / 900.0, TAU / 64.0, TAU / 8.0][round % 4];
            let kappa = 2.0 * (0.25 * width).tan();
            let b0 = rng.unit() * TAU;
            let w0 = 0.05 + 0.1 * rng.unit();
            let w1 = w0 * (0.3 + 2.7 * rng.unit());
            let p0 = [w0 * b0.cos(), w0 * b0.sin()];
            let p1 = [w1 * (b0 + width).cos(), w1 * (b0 + width).sin()];
            let cr = 0.4 * w0.min(w1) * rng.unit();
            let ca = rng.unit() * TAU;
            let c = [cr * ca.cos(), cr * ca.sin()];
            // A target point on the chord from slightly before p0 to slightly after p1.
            let u = -0.05 + 1.1 * rng.unit();
            let x = [
                p0[0] + u * (p1[0] - p0[0]) - c[0],
                p0[1] + u * (p1[1] - p0[1]) - c[1],
            ];
            let len = x[0].hypot(x[1]);
            let e = [x[0] / len, x[1] / len];
            let fast = ray_hit(c, e, p0, p1, kappa);
            let slow = ray_meets_curve(c, e, p0, p1, kappa);
            let w = [p1[0] - p0[0], p1[1] - p0[1]];
            let sine = (e[0] * w[1] - e[1] * w[0]).abs() / w[0].hypot(w[1]);
            match (fast, slow) {
                (Some(h), Some(rho)) => {
                    let tol = 1e-14 / sine.min(1.0);
                    assert!(
                        (h.rho - rho).abs() <= tol,
                        "round {round}: {} {rho}, c {c:?} e {e:?} p0 {p0:?} p1 {p1:?} sine {sine}",
                        h.rho
                    );
                    hits += 1;
                }
                (None, None) => misses += 1,
                // Within the vertex slack of an end only the closed form counts a hit.
                (Some(_), None) => assert!(!(0.0..=1.0).contains(&u), "round {round}: u {u}"),
                (None, Some(rho)) => {
                    panic!("round {round}: only the oracle met it at {rho}, u {u}")
                }
            }
        }
        assert!(
            hits > 15_000 && misses > 500,
            "{hits} hits, {misses} misses"
        );
    }

    /// A bit whirling 45 mm off the axis (near the r / 2 at which a run stops) leaves walls
    /// from about 63 to 153 mm, one more than twice another: the queries stay on the
    /// bracketed walk (a scan of every bin and segment per query had made such a run take
    /// minutes instead of a tenth of a second) and agree with the scan.
    #[test]
    fn walls_far_apart_keep_the_fast_query_and_agree_with_the_scan() {
        let (h, _) = whirled_on(12, [0.045, 0.045], 0.9, 3);
        assert!(
            h.wall.w_max > 2.0 * h.wall.r_lo,
            "{} {}",
            h.wall.w_min,
            h.wall.w_max
        );
        // The last commit's end: the bit's angle and its centre there.
        let steps = 3 * h.grid.per_rev;
        let theta = h.grid.angle(steps) + 0.3 * h.grid.delta;
        let a = 0.9 * steps as f64 * h.grid.delta;
        let c = [0.045 * a.cos(), 0.045 * a.sin()];
        assert!(h.frame(c, theta).fast);
        let mut met = 0;
        for i in 0..360 {
            let phi = theta + i as f64 * TAU / 360.0;
            let e = [phi.cos(), phi.sin()];
            let (fast, slow) = (h.depth(c, theta, e, phi, 0), h.depth_brute(c, theta, e, 0));
            assert!(
                fast == slow || (fast - slow).abs() <= 1e-12,
                "{i}: {fast} {slow}"
            );
            met += (fast > f64::NEG_INFINITY) as u32;
        }
        assert!(met > 300, "{met} rays met the wall");
    }

    /// An angle far beyond the nodes held (as an importer's input may be) has an empty
    /// window: no wall, for the fast query and the oracle alike, and no overflow.
    #[test]
    fn far_angles_meet_no_wall() {
        let (h, _) = whirled(12);
        let e = [1.0, 0.0];
        for theta in [1e30, -1e30, 1e17, -1e17, 1e9, f64::MAX, -f64::MAX] {
            for c in [[0.0, 0.0], [1e-3, -2e-3]] {
                let mut out = [0.0; 1];
                h.depths(c, theta, &[e], &[0.0], &mut out);
                assert_eq!(out[0], f64::NEG_INFINITY, "theta {theta:e} c {c:?}");
                assert_eq!(h.depth_brute(c, theta, e, 0), f64::NEG_INFINITY);
            }
        }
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
    use crate::model::test_rng::XorShift;
    use std::f64::consts::TAU;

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
            let (grid, _, h) = test_history(&p, 12_345);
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

    /// The trajectory's point at u between tips p0 and p1 ([`ray_crossing`]'s parabola).
    fn trajectory_at(p0: [f64; 2], p1: [f64; 2], kappa: f64, u: f64) -> [f64; 2] {
        let w = [p1[0] - p0[0], p1[1] - p0[1]];
        let b = kappa * u * (1.0 - u);
        [p0[0] + u * w[0] + b * w[1], p0[1] + u * w[1] - b * w[0]]
    }

    /// A bit at a fixed centre with equal pull-backs leaves trajectories on the tip's
    /// circle: the curve's middle lies on it, and so does every deposit, from centres on the
    /// axis to r / 2 off it (to the parabola's own error, about R (G delta / 2)^4 / 8, 3e-11
    /// m at the default grid), where the chord's would lie up to its sagitta (2.6 um)
    /// inside. The bins met are those between the tips' (the gate is the tips' sides).
    #[test]
    fn a_round_trajectory_has_no_sag_between_its_tips() {
        let p = Params::default();
        let (grid, _, h) = test_history(&p, 0);
        let (g, kappa, m) = (h.g(), h.wall.kappa, h.wall.m);
        let (mut worst, mut chord_worst, mut deposits): (f64, f64, usize) = (0.0, 0.0, 0);
        for (i, c) in [[0.0, 0.0], [3e-4, -1e-4], [-0.02, 0.03], [0.054, 0.0]]
            .into_iter()
            .enumerate()
        {
            let rr = p.r - [0.0, 1e-4, 1e-3, 0.0][i];
            let tip = |k: i64| {
                let t = (k as f64 + 0.37 * i as f64) * grid.delta;
                [c[0] + rr * t.cos(), c[1] + rr * t.sin()]
            };
            for k in (0..grid.per_rev).step_by(g as usize) {
                let (p0, p1) = (tip(k), tip(k + g));
                let mid = trajectory_at(p0, p1, kappa, 0.5);
                let off = ((mid[0] - c[0]).hypot(mid[1] - c[1]) - rr).abs();
                assert!(off < 1e-16 * rr * 8.0, "middle {off:e} m off the circle");
                for b in 0..m {
                    let v = h.wall.unit[b];
                    let circle = |t: f64| ([t * v[0] - c[0], t * v[1] - c[1]]).map(|x| x * x);
                    if let Some(t) = ray_crossing(v, p0, p1, kappa) {
                        let d = circle(t);
                        worst = worst.max(((d[0] + d[1]).sqrt() - rr).abs());
                        deposits += 1;
                        let chord = ray_crossing(v, p0, p1, 0.0).unwrap();
                        let d = circle(chord);
                        chord_worst = chord_worst.max(((d[0] + d[1]).sqrt() - rr).abs());
                    }
                }
            }
        }
        assert!(deposits >= 4 * m, "{deposits} deposits");
        assert!(worst < 1e-10, "a deposit {worst:e} m off the tip's circle");
        assert!(chord_worst > 1e-6, "the chord's sag {chord_worst:e} m");
    }

    /// Two tips of a blade, 0.108 m less up to 1 mm each from a centre `rad` (m) off the
    /// axis in a random direction, `g` nodes of 7200 apart from a random angle.
    fn random_tips(rng: &mut XorShift, rad: f64, g: f64) -> ([f64; 2], [f64; 2]) {
        let (r, delta) = (0.108, TAU / 7200.0);
        let dir = TAU * rng.unit();
        let c = [rad * dir.cos(), rad * dir.sin()];
        let a = TAU * rng.unit();
        let (r0, r1) = (r - 1e-3 * rng.unit(), r - 1e-3 * rng.unit());
        let p0 = [c[0] + r0 * a.cos(), c[1] + r0 * a.sin()];
        let b = a + g * delta;
        let p1 = [c[0] + r1 * b.cos(), c[1] + r1 * b.sin()];
        (p0, p1)
    }

    /// Between its tips the trajectory's polar angle about the axis only grows (`p x p' > 0`
    /// along it: one crossing per ray, at the bins between the tips' bins) for centres up
    /// to r / 2 off the axis and pull-backs up to 1 mm apart at G = 8 and 16. Along the
    /// parabola `p x p' = p0 x p1 - kappa (1 - 2u) (p0 . w) + kappa u^2 |w|^2`, so
    /// `p0 x p1 > kappa |p0 . w|` suffices: it is checked too, with its margin.
    #[test]
    fn a_trajectorys_polar_angle_grows_between_its_tips() {
        let mut rng = XorShift(0x2545_f491_4f6c_dd1d);
        let r = 0.108;
        let delta = TAU / 7200.0;
        let mut least_margin = f64::INFINITY;
        for round in 0..20_000 {
            let g: f64 = [8.0, 16.0][round % 2];
            let kappa = 2.0 * (0.25 * g * delta).tan();
            let rad = 0.5 * r * rng.unit().sqrt();
            let (p0, p1) = random_tips(&mut rng, rad, g);
            let w = [p1[0] - p0[0], p1[1] - p0[1]];
            let cross = p0[0] * p1[1] - p0[1] * p1[0];
            let dot = p0[0] * w[0] + p0[1] * w[1];
            least_margin = least_margin.min(cross / (kappa * dot.abs()));
            let mut last = p0[1].atan2(p0[0]);
            for i in 1..=64 {
                let u = i as f64 / 64.0;
                let q = trajectory_at(p0, p1, kappa, u);
                let t = q[1].atan2(q[0]);
                let step = (t - last + 3.0 * std::f64::consts::PI) % TAU - std::f64::consts::PI;
                assert!(
                    step > 0.0,
                    "round {round}: the polar angle turns back at u = {u}"
                );
                last = t;
            }
        }
        assert!(
            least_margin > 10.0,
            "p0 x p1 / (kappa |p0 . w|) down to {least_margin}"
        );
    }

    /// The deposit where the ray meets the trajectory: at a tip on the ray (s = 0) the tip
    /// itself, counted on one of its two segments; near the tips (the ray within 1e-13 to
    /// 1e-3 of a bin from either tip) and between them, the point where `v x p(u)`
    /// vanishes (bisection) to round-off, u within [0, 1].
    #[test]
    fn a_deposit_lies_where_the_ray_meets_the_trajectory_even_at_its_tips() {
        let mut rng = XorShift(0x94d0_49bb_1331_11eb);
        let (delta, g) = (TAU / 7200.0, 8.0f64);
        let kappa = 2.0 * (0.25 * g * delta).tan();
        for round in 0..20_000 {
            let rad = 0.05 * rng.unit();
            let (p0, p1) = random_tips(&mut rng, rad, g);
            let (t0, t1) = (p0[1].atan2(p0[0]), p1[1].atan2(p1[0]));
            let span = (t1 - t0).rem_euclid(TAU);
            let near = [1e-13, 1e-9, 1e-6, 1e-3][round % 4] * span;
            let phi = match round % 5 {
                0 => t0 + near,
                1 => t1 - near,
                2 => t0 - near,
                3 => t1 + near,
                _ => t0 + span * rng.unit(),
            };
            let v = [phi.cos(), phi.sin()];
            let side = |u: f64| {
                let q = trajectory_at(p0, p1, kappa, u);
                v[0] * q[1] - v[1] * q[0]
            };
            let inside = round % 5 < 2 || round % 5 == 4;
            let got = ray_crossing(v, p0, p1, kappa);
            if side(0.0) > 0.0 || side(1.0) <= 0.0 {
                assert!(got.is_none(), "round {round}: a deposit outside the tips");
                assert!(!inside || near < 1e-12, "round {round}: the ray misses");
                continue;
            }
            let Some(t) = got else {
                panic!("round {round}: no deposit between the tips");
            };
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            loop {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if side(mid) > 0.0 { hi = mid } else { lo = mid }
            }
            let q = trajectory_at(p0, p1, kappa, lo);
            let want = q[0] * v[0] + q[1] * v[1];
            assert!(
                (t - want).abs() < 1e-16,
                "round {round}: {t} against {want} m"
            );
        }
        // A tip on the ray: its own distance, from the segment that ends there not.
        let p0 = [0.1, 0.0];
        let p1 = [0.1 * (g * delta).cos(), 0.1 * (g * delta).sin()];
        assert_eq!(ray_crossing([1.0, 0.0], p0, p1, kappa), Some(0.1));
        assert_eq!(ray_crossing([1.0, 0.0], [p1[0], -p1[1]], p0, kappa), None);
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
    fn a_reach_holds_the_bins_within_its_bounds() {
        for lo in [
            -3.5f64,
            -3.0,
            -2.999_999,
            -1e-9,
            0.0,
            0.25,
            0.999_999_9,
            1.0,
            1799.5,
        ] {
            for width in [0.0, 1e-7, 0.5, 0.999_999, 1.0, 1.5, 2.0, 77.3] {
                for lo in [lo, lo.next_down(), lo.next_up()] {
                    let hi = lo + width;
                    let r = Reach::of([lo, hi]);
                    let want = (lo.ceil() as i64, hi.floor() as i64);
                    assert_eq!((r.first, r.last), want, "{lo:e}..={hi:e}");
                }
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

    /// Unit vectors of `m` rays evenly spread round the circle.
    fn rays(m: usize) -> Vec<[f64; 2]> {
        (0..m)
            .map(|b| {
                let t = b as f64 * std::f64::consts::TAU / m as f64;
                [t.cos(), t.sin()]
            })
            .collect()
    }

    /// Points just beyond a ray, midway and just short of the next, searched for from
    /// bins up to three away on either side, across the wrap of bin 0 in both
    /// directions: the bin found is the point's, unwrapped next to the search's start,
    /// exactly when it lies within the walk's reach.
    #[test]
    fn bin_below_finds_a_points_bin_from_either_side_and_across_the_wrap() {
        let m = 1800usize;
        let rays = rays(m);
        let width = std::f64::consts::TAU / m as f64;
        let mut found = 0;
        for f in [0i64, 1, 2, 900, 1797, 1798, 1799] {
            for frac in [1e-9, 0.5, 1.0 - 1e-9] {
                let t = (f as f64 + frac) * width;
                let p = [0.1 * t.cos(), 0.1 * t.sin()];
                for start in [f - 1800, f, f + 1800] {
                    for off in -3i64..=3 {
                        let b = start + off;
                        let got = bin_below(p, b, wrap_bin(b, m as i64), &rays);
                        let reach = b - WALK_BINS as i64..=b + WALK_BINS as i64 - 1;
                        let want = reach.contains(&start).then_some(start);
                        assert_eq!(got, want, "bin {f} + {frac} from {b}");
                        found += got.is_some() as u32;
                    }
                }
            }
        }
        assert!(found > 100, "{found}");
        // A point on a ray is not beyond it (the side ray_crossing counts it on).
        for b in [0usize, 1, 1799] {
            let p = rays[b];
            assert!(!beyond(rays[b], p));
            assert_eq!(bin_below(p, b as i64, b, &rays), Some(b as i64 - 1));
        }
        // The axis lies beyond no ray.
        assert_eq!(bin_below([0.0, 0.0], 5, 5, &rays), None);
    }

    /// The bins at which a segment deposits, from its tips' bins as [`tip_at`] finds
    /// them (the walk, from the bin one past the previous tip's or from a poorer guess)
    /// and from the bounds of their polar angles (the walk disabled): the same bins,
    /// in the same order, for centres up to 5 cm off the axis (tips up to a hundred bins
    /// from their nominal ones: about half of them out of the walk's reach), tips pulled
    /// back, a bit that moved between the nodes (segments reaching two bins and more, or
    /// none, backwards too) and nodes across the wrap of the revolution.
    #[test]
    fn the_walk_deposits_a_segment_where_its_tips_bounds_do() {
        let p = Params::default();
        let (grid, _, h) = test_history(&p, 0);
        let (g, per_rev, m) = (h.g(), grid.per_rev, h.wall.m as i64);
        let bounds = Derived {
            walk: false,
            ..h.d.clone()
        };
        let rays = &h.wall.unit;
        let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
        let mut next = move || rng.unit();
        let (mut deposits, mut wide, mut walked) = (0, 0, 0);
        for round in 0..40_000 {
            let scale = [1e-4, 2e-3, 1e-2, 5e-2][round % 4];
            let mut centre = || [scale * (2.0 * next() - 1.0), scale * (2.0 * next() - 1.0)];
            let c0 = centre();
            let c1 = match round % 6 {
                0 | 2 | 4 => c0,
                5 => centre(),
                _ => {
                    let d = centre();
                    [c0[0] + 0.1 * d[0], c0[1] + 0.1 * d[1]]
                }
            };
            let pull = if round % 5 == 0 { 2e-3 * next() } else { 0.0 };
            let a0 = if round % 7 == 0 {
                per_rev - g
            } else {
                ((next() * (per_rev / g) as f64) as i64).min(per_rev / g - 1) * g
            };
            let a1 = wrap_node(a0 + g, per_rev);
            let (p0, r0) = tip_at(&h.d, rays, h.r, (c0, pull), a0, a0 >> h.d.shift);
            let off = [0, 0, 1, -1, 3][round % 5];
            let prev = a0 >> h.d.shift;
            let guess = (a1 >> h.d.shift) + (r0.last - prev) + off;
            let (p1, r1) = tip_at(&h.d, rays, h.r, (c1, pull), a1, guess);
            let (q0, s0) = tip_at(&bounds, rays, h.r, (c0, pull), a0, 0);
            let (q1, s1) = tip_at(&bounds, rays, h.r, (c1, pull), a1, 0);
            assert_eq!((p0, p1), (q0, q1));
            let found = |p, b| bin_below(p, b, wrap_bin(b, m), rays).is_some() as u32;
            walked += found(p0, a0 >> h.d.shift) + found(p1, guess);
            let filed = |(b_lo, b_hi): (i64, i64)| {
                (b_lo..=b_hi)
                    .map(|b| wrap_bin(b, m))
                    .filter_map(|b| {
                        ray_crossing(rays[b], p0, p1, h.wall.kappa).map(|t| (b, t.to_bits()))
                    })
                    .collect::<Vec<_>>()
            };
            let got = filed(bins_between(r0, r1, m));
            let want = filed(bins_between(s0, s1, m));
            assert_eq!(got, want, "round {round}: {p0:?} {p1:?} {r0:?} {r1:?}");
            deposits += got.len();
            wide += (got.len() > 1) as u32;
        }
        assert!(
            deposits > 40_000 && wide > 1_000 && walked > 20_000 && walked < 60_000,
            "{deposits} deposits, {wide} wide, {walked} walked"
        );
    }

    /// A whirling bit that turns back over its last nodes now and then and goes on: after
    /// every stretch each bin answers every blade's window as the wall rebuilt from the
    /// records does (the tips of the nodes come back derived afresh, their segments
    /// withdrawn and filed again).
    #[test]
    fn a_bit_that_comes_back_over_its_nodes_leaves_the_wall_a_rebuild_makes() {
        let p = Params::default();
        let s = p.regen_order;
        let (grid, layout, mut h) = test_history(&p, 0);
        let pull = vec![0.0, 1e-4, 0.0, 3e-4];
        // The centre whirls on in time, whichever way the bit turns: the tips of a node
        // the bit comes back over move.
        let centre = |i: u32| {
            let t = 1.3e-3 * i as f64;
            [0.006 * t.cos(), 0.004 * t.sin()]
        };
        let mut step = 0;
        let mut theta = 0.3 * grid.delta;
        let (mut checked, mut back) = (0, 0);
        for stretch in 0..12 {
            // Forward by a third of a revolution, then back by up to 47 nodes.
            for dir in [1.0, -1.0] {
                let steps = if dir > 0.0 {
                    2_700
                } else {
                    3 + 10 * (stretch % 6)
                };
                for _ in 0..steps {
                    let t1 = theta + dir * 0.9 * grid.delta;
                    h.commit(theta, t1, centre(step), centre(step + 1), &pull);
                    step += 1;
                    let lateral = |t: f64| grid.floor(t) >> h.d.shift;
                    back += (dir < 0.0 && lateral(t1) != lateral(theta)) as u32;
                    theta = t1;
                }
            }
            let mut fresh = h.clone();
            fresh.rebuild(&layout, s);
            let k = grid.floor(theta);
            for &(lag_min, lag_max) in &h.d.windows {
                // (the query's bounds: no window reaches below k_oldest)
                let lo = (k - lag_max).max(h.k_oldest());
                let hi = (k - lag_min - h.g()).min(h.ring.k_hi() - h.g());
                for b in 0..h.wall.m {
                    assert_eq!(
                        h.wall.max_in(b, lo, hi),
                        fresh.wall.max_in(b, lo, hi),
                        "stretch {stretch}, bin {b}, window {lo}..={hi}"
                    );
                    checked += 1;
                }
            }
        }
        // (lateral nodes crossed backwards: about 300 nodes back over G)
        assert!(
            checked >= 48 * h.wall.m && back * h.g() as u32 > 240,
            "{checked} checked, {back} nodes back"
        );
    }

    /// Commits that start where the last ended (the node of the start kept from it) and
    /// commits that start elsewhere (a jump, backwards too): the records and the wall are
    /// those of the same commits with the node of every start computed afresh.
    #[test]
    fn a_commit_starting_where_the_last_ended_reuses_its_node_and_only_then() {
        let p = Params::default();
        let (grid, layout, mut kept) = test_history(&p, 0);
        let mut fresh = kept.clone();
        let pull = vec![0.0; layout.n()];
        let mut theta = 0.1 * grid.delta;
        for i in 0..20_000u32 {
            let t = 1e-3 * i as f64;
            let (c0, c1) = ([0.003 * t.cos(), 0.002 * t.sin()], [0.003 * t.sin(), 0.0]);
            // Now and then a start off the last end, by up to a few nodes either way.
            let t0 = match i % 9 {
                4 => theta + 3.7 * grid.delta,
                7 => theta - 2.2 * grid.delta,
                _ => theta,
            };
            let t1 = t0 + if i % 13 == 0 { -1.3 } else { 0.8 } * grid.delta;
            kept.commit(t0, t1, c0, c1, &pull);
            fresh.d.floor_at = (f64::NAN.to_bits(), i64::MIN);
            fresh.commit(t0, t1, c0, c1, &pull);
            theta = t1;
        }
        assert_eq!(kept.ring.k_hi(), fresh.ring.k_hi());
        let bits = |h: &LateralHistory| {
            let c = h.centre.iter().flatten().chain(&h.pull);
            c.map(|v| v.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(bits(&kept), bits(&fresh));
        let k = grid.floor(theta);
        for b in 0..kept.wall.m {
            let (lo, hi) = (kept.k_oldest(), k - kept.lag_min - kept.g());
            assert_eq!(kept.wall.max_in(b, lo, hi), fresh.wall.max_in(b, lo, hi));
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
        let mut rng = XorShift(0x2545_f491_4f6c_dd1d);
        let mut next = move |n: u64| rng.below(n);
        for cap in [4usize, 16] {
            let m = 3;
            let rays = (0..m)
                .map(|b| {
                    let t = b as f64 * std::f64::consts::TAU / m as f64;
                    [t.cos(), t.sin()]
                })
                .collect();
            let mut wall = Wall::empty(m, cap, rays, -12, 0.0);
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

/// The memo of the walls the queries met ([`BinMemo`]) against queries without it.
#[cfg(test)]
mod memo_tests {
    use super::*;
    use crate::model::params::Params;
    use crate::model::test_rng::XorShift;

    impl LateralHistory {
        /// Forgets the memos through a shared reference (what a query without them sees).
        fn clear_memos(&self) {
            for blade in &self.memo.0 {
                for slot in blade {
                    slot.set(BinMemo::default());
                }
            }
        }
    }

    /// Two copies of one history, `kept` querying through its memos, `fresh` forgetting
    /// them before every query, stepped alike: the bit turns by `turn(i)` nodes at step i
    /// (negative: backward) while its centre goes round a small ellipse. At every step
    /// every blade's depth is compared bit for bit, and `kept`'s agrees with the oracle.
    /// Returns (queries, queries with a wall, steps back over a lateral node, memo entries
    /// that held for their blade's window before a query).
    fn replay(p: &Params, steps: i64, turn: impl Fn(i64) -> f64) -> (u64, u64, u64, u64) {
        let (grid, layout, mut kept) = test_history(p, 0);
        let mut fresh = kept.clone();
        let n = layout.n();
        let spacing = std::f64::consts::TAU / n as f64;
        let phis: Vec<f64> = (0..n)
            .map(|i| layout.position_in_spacings(i) * spacing)
            .collect();
        let centre = |t: f64| [0.004 * (1.7 * t).cos(), 0.003 * (1.7 * t).sin()];
        let pull: Vec<f64> = (0..n).map(|j| 1e-5 * j as f64).collect();
        let mut theta = 0.3 * grid.delta;
        let (mut queries, mut walls, mut back, mut held) = (0, 0, 0, 0);
        for i in 0..steps {
            let next = theta + turn(i) * grid.delta;
            kept.commit(theta, next, centre(theta), centre(next), &pull);
            fresh.commit(theta, next, centre(theta), centre(next), &pull);
            back += (next < theta && grid.floor(next) / 4 < grid.floor(theta) / 4) as u64;
            theta = next;
            // The memo entries that hold for their blade's window now (hits, where the
            // query needs their bin).
            let k_now = grid.floor(theta);
            for (j, blade) in kept.memo.0.iter().enumerate().take(n) {
                let (lag_min, lag_max) = kept.d.windows[j];
                let lo = (k_now - lag_max).max(kept.k_oldest());
                let hi = (k_now - lag_min - kept.g()).min(kept.ring.k_hi() - kept.g());
                held += blade
                    .iter()
                    .filter(|m| m.get().bin != usize::MAX && m.get().holds(m.get().bin, lo, hi))
                    .count() as u64;
            }
            let c = centre(theta);
            let dirs: Vec<[f64; 2]> = phis
                .iter()
                .map(|phi| [(theta + phi).cos(), (theta + phi).sin()])
                .collect();
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            kept.depths(c, theta, &dirs, &phis, &mut a);
            fresh.clear_memos();
            fresh.depths(c, theta, &dirs, &phis, &mut b);
            for j in 0..n {
                assert_eq!(
                    a[j].to_bits(),
                    b[j].to_bits(),
                    "step {i} blade {j}: {} vs {}",
                    a[j],
                    b[j]
                );
                if i % 97 == 0 {
                    let want = kept.depth_brute(c, theta, dirs[j], j);
                    assert!(
                        (a[j] - want).abs() <= 1e-12 || a[j] == want,
                        "step {i} blade {j}"
                    );
                }
                queries += 1;
                walls += (a[j] != f64::NEG_INFINITY) as u64;
            }
        }
        (queries, walls, back, held)
    }

    /// A full bin that drops a deposit (`Wall::dropped`, set by the general filing) makes
    /// the next lateral node's commit forget every memo, and only then.
    #[test]
    fn memos_are_forgotten_after_a_bin_drops_a_deposit() {
        let p = params(7200, 12);
        let (grid, layout, mut h) = test_history(&p, 0);
        let n = layout.n();
        let dirs: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let a = layout.position_in_spacings(i) * std::f64::consts::TAU / n as f64;
                [a.cos(), a.sin()]
            })
            .collect();
        let phis: Vec<f64> = dirs.iter().map(|d| d[1].atan2(d[0])).collect();
        let pull = vec![0.0; n];
        let mut theta = 0.3 * grid.delta;
        let kept = |h: &LateralHistory| {
            h.memo
                .0
                .iter()
                .flatten()
                .filter(|m| m.get().bin != usize::MAX)
                .count()
        };
        for round in 0..3 {
            // Two revolutions, then queries that fill the memos.
            for _ in 0..2 * 7200 {
                h.commit(theta, theta + grid.delta, [1e-3, 0.0], [1e-3, 0.0], &pull);
                theta += grid.delta;
            }
            let mut out = vec![0.0; n];
            h.depths([1e-3, 0.0], theta, &dirs, &phis, &mut out);
            assert!(kept(&h) >= n, "round {round}: {}", kept(&h));
            // A commit that crosses a lateral node keeps them, unless a bin dropped one.
            h.wall.dropped = round == 1;
            let next = grid.angle((grid.floor(theta) / h.g() + 1) * h.g()) + 0.3 * grid.delta;
            h.commit(theta, next, [1e-3, 0.0], [1e-3, 0.0], &pull);
            theta = next;
            assert_eq!(kept(&h) == 0, round == 1, "round {round}");
            assert!(!h.wall.dropped);
        }
    }

    /// The bit turns back by more than the windows' upper lag and forward again along
    /// another path, with no query on the way: the deposits within the windows the memos
    /// were found for are filed anew, and the memos (forgotten by the withdrawals) give
    /// what a fresh query does.
    #[test]
    fn memo_is_forgotten_when_the_bit_comes_back_over_its_windows() {
        let p = params(7200, 12);
        let (grid, layout, mut h) = test_history(&p, 0);
        let n = layout.n();
        let spacing = std::f64::consts::TAU / n as f64;
        let phis: Vec<f64> = (0..n)
            .map(|i| layout.position_in_spacings(i) * spacing)
            .collect();
        let centre = |t: f64, a: f64| [a * (1.7 * t).cos(), 0.75 * a * (1.7 * t).sin()];
        let pull = vec![0.0; n];
        let step = |h: &mut LateralHistory, t0: f64, t1: f64, a: f64| {
            h.commit(t0, t1, centre(t0, a), centre(t1, a), &pull);
        };
        let mut theta = 0.3 * grid.delta;
        for _ in 0..4 * grid.per_rev {
            step(&mut h, theta, theta + grid.delta, 0.004);
            theta += grid.delta;
        }
        let query = |h: &LateralHistory| {
            let dirs: Vec<[f64; 2]> = phis
                .iter()
                .map(|phi| [(theta + phi).cos(), (theta + phi).sin()])
                .collect();
            let mut d = vec![0.0; n];
            h.depths(centre(theta, 0.004), theta, &dirs, &phis, &mut d);
            d
        };
        let before = query(&h);
        let back = theta - 2000.0 * grid.delta;
        step(&mut h, theta, back, 0.004);
        step(&mut h, back, theta, 0.007);
        let kept = query(&h);
        let fresh = h.clone();
        fresh.clear_memos();
        let want = query(&fresh);
        for j in 0..n {
            assert_eq!(kept[j].to_bits(), want[j].to_bits(), "blade {j}");
        }
        assert!(
            (0..n).any(|j| want[j] != before[j]),
            "the path back changed no wall: {before:?}"
        );
    }

    /// Random filings in node order into small bins (the rings wrap around, the bins of 4
    /// slots overflow), the final node moving on, some bins' queues promoted: a memo made
    /// from any window, later and after further filings, gives every window within its
    /// ranges (above the expiry node) the largest deposit a plain list holds there; a bin's
    /// memos are forgotten when it overflows (the history forgets them all).
    #[test]
    fn a_bin_memo_holds_for_every_window_within_its_ranges() {
        let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
        let mut next = move |n: u64| rng.below(n);
        for cap in [4usize, 16] {
            let m = 2;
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
            let mut plain: Vec<Vec<(i64, f64)>> = vec![Vec::new(); m];
            let mut memos: Vec<BinMemo> = Vec::new();
            let (mut k, mut checked, mut walls) = (0i64, 0u64, 0u64);
            for round in 0..20_000 {
                if next(3) == 0 {
                    k += 4;
                }
                let old = k - 40;
                let b = next(m as u64) as usize;
                let tag = (k << BLADE_BITS) | next(4) as i64;
                if !plain[b].iter().any(|d| d.0 == tag) {
                    let rad = 0.1 + next(1000) as f64 * 1e-5;
                    wall.insert(b, tag, rad, old << BLADE_BITS);
                    if wall.dropped {
                        // (the history forgets every memo; those of bin b suffice)
                        wall.dropped = false;
                        memos.retain(|m| m.bin != b);
                    }
                    plain[b].retain(|d| d.0 >= old << BLADE_BITS);
                    if plain[b].len() == cap {
                        plain[b].remove(0);
                    }
                    plain[b].push((tag, rad));
                }
                // Never lowered: a bin's final deposits stay final.
                wall.fin_node = wall.fin_node.max(k - 4 * next(4) as i64 - 8);
                if round % 5 == 0 {
                    wall.promote(next(m as u64) as usize);
                }
                // A memo of a window below the newest complete node (k - 1).
                let lo = old + next(44) as i64;
                let hi = (lo + next(44) as i64 - 4).min(k - 1);
                let b = next(m as u64) as usize;
                if let Some(w) = wall.window_wall::<true>(b, lo, hi) {
                    let memo = BinMemo::of(b, w, lo, k - 1);
                    if memo.bin == b {
                        memos.push(memo);
                    }
                }
                if memos.len() > 12 {
                    memos.remove(next(12) as usize);
                }
                for memo in &memos {
                    let pick = |a: i64, z: i64, r: u64| a + (r % (z - a + 1).max(1) as u64) as i64;
                    let lo_min = memo.at - memo.lo_span as i64;
                    let hi_max = memo.at + memo.hi_span as i64;
                    let lo = pick(lo_min.max(old), memo.at, next(1 << 20));
                    let hi = pick(memo.at, hi_max, next(1 << 20));
                    if lo < old || !memo.holds(memo.bin, lo, hi) {
                        continue;
                    }
                    let (lo_tag, hi_tag) = (lo << BLADE_BITS, (hi << BLADE_BITS) | 15);
                    let want = plain[memo.bin]
                        .iter()
                        .filter(|d| (lo_tag..=hi_tag).contains(&d.0))
                        .fold(f64::NEG_INFINITY, |a, d| a.max(d.1));
                    assert_eq!(
                        memo.wall.to_bits(),
                        want.to_bits(),
                        "cap {cap} round {round} bin {} window {lo}..={hi}: {memo:?}",
                        memo.bin
                    );
                    checked += 1;
                    walls += (want != f64::NEG_INFINITY) as u64;
                }
            }
            assert!(
                checked > 5_000 && walls > 2_500,
                "cap {cap}: {checked} {walls}"
            );
        }
    }

    fn params(angular_nodes: u32, s: u32) -> Params {
        Params {
            angular_nodes,
            regen_order: s,
            ..Params::default()
        }
    }

    /// Slow turning (a quarter of a bin a step): most queries are answered from the memo
    /// while the bins are filed (by the blades' own passes) and the windows' ends pass
    /// deposits.
    #[test]
    fn memo_answers_as_a_fresh_query_while_bins_are_filed_and_windows_slide() {
        let (q, w, _, held) = replay(&params(7200, 12), 60_000, |_| 1.0);
        assert!(q == 240_000 && w > 100_000 && held > q, "{q} {w} {held}");
    }

    /// Fast turning (several bins a step, the 270 r/min case: the queries skip the memos)
    /// and s = 3.
    #[test]
    fn memo_answers_as_a_fresh_query_when_the_bit_turns_bins_a_step() {
        let (q, w, _, _) = replay(&params(7200, 3), 20_000, |i| 5.0 + (i % 7) as f64);
        assert!(q == 80_000 && w > 40_000, "{q} {w}");
    }

    /// Fast and slow turning in turn: the memos kept through a fast phase (not looked up,
    /// not updated, while the bins are filed) answer as a fresh query when the bit slows
    /// down again, and do answer (`held`).
    #[test]
    fn memo_kept_through_fast_turning_answers_as_a_fresh_query_after_it() {
        let turn = |i: i64| match i % 500 {
            0..150 => 4.0 + (i % 5) as f64,
            _ => 0.5 + (i % 3) as f64,
        };
        let (q, w, _, held) = replay(&params(7200, 12), 40_000, turn);
        assert!(q == 160_000 && w > 80_000 && held > q / 2, "{q} {w} {held}");
    }

    /// An odd number of bins (7204 nodes: 1801 bins): bin M - 1 and bin 0, the two ends
    /// of the wrap-around, share a memo slot.
    #[test]
    fn memo_answers_as_a_fresh_query_across_the_wrap_with_an_odd_bin_count() {
        let (q, w, _, _) = replay(&params(7204, 12), 40_000, |i| 1.5 + (i % 3) as f64);
        assert!(q == 160_000 && w > 80_000, "{q} {w}");
    }

    /// Backward rotation: the bit turns back over recorded nodes (their deposits are
    /// withdrawn and filed again) and forward again.
    #[test]
    fn memo_answers_as_a_fresh_query_when_the_bit_turns_back() {
        let turn = |i: i64| match i % 400 {
            0..300 => 3.0,
            300..350 => -4.5,
            _ => 1.0,
        };
        let (q, w, back, held) = replay(&params(7200, 12), 40_000, turn);
        assert!(
            q == 160_000 && w > 80_000 && back > 1_000 && held > q / 4,
            "{q} {w} {back} {held}"
        );
    }
}
