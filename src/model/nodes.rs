//! The angular grid shared by every history: rotation-angle nodes and their crossings.
//!
//! The bit's unwrapped rotation angle theta is divided into nodes theta_k = k * delta with
//! `delta = 2 pi / angular_nodes`. Blade j sits `j * nodes_per_blade` nodes ahead of blade 0,
//! so all blades share one grid exactly and every history stays N-periodic when the
//! motion is. Histories are written when theta crosses a node, never per time step, so a
//! stuck bit or a stopped top drive adds nothing to them.

use serde::{Deserialize, Serialize};

/// floor(x) as an integer without a libm call (x well within the i64 range; beyond it,
/// the range's end, and 0 for NaN).
#[inline]
pub fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// The integer nearest to x (ties to even), for |x| < 2^51, as a float and as an integer,
/// without the range checks of a float-to-integer conversion: adding 1.5 * 2^52 rounds x
/// to an integer, which the sum's low bits then hold.
#[inline(always)]
pub(crate) fn nearest_small(x: f64) -> (f64, i64) {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let sum = x + SHIFT;
    (sum - SHIFT, sum.to_bits() as i64 - SHIFT.to_bits() as i64)
}

/// Largest node index (in magnitude) a saved history may hold: far beyond any run
/// (2^50 nodes of 7200 per revolution is 1.6e11 revolutions) and far from overflowing i64
/// arithmetic on node indices.
pub const MAX_NODE: i64 = 1 << 50;

/// The rotation-angle grid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AngleGrid {
    /// Node spacing, rad.
    pub delta: f64,
    /// Nodes per revolution.
    pub per_rev: i64,
    /// Nodes per blade spacing (2 pi / N).
    pub per_blade: i64,
}

impl AngleGrid {
    /// Grid of `per_rev` nodes per revolution for `n_blades` blades (`per_rev % n == 0`).
    pub fn new(per_rev: u32, n_blades: u32) -> Self {
        AngleGrid {
            delta: std::f64::consts::TAU / per_rev as f64,
            per_rev: per_rev as i64,
            per_blade: (per_rev / n_blades) as i64,
        }
    }

    /// Index of the last node at or below the angle `theta` (rad).
    #[inline]
    pub fn floor(&self, theta: f64) -> i64 {
        floor_i64(theta / self.delta)
    }

    /// Angle of node `k`, rad.
    #[inline]
    pub fn angle(&self, k: i64) -> f64 {
        k as f64 * self.delta
    }

    /// The nodes crossed when theta moves from `from` to `to` (either direction), in the
    /// order of crossing, each with the fraction in [0, 1] of the move at which it is
    /// reached.
    #[inline]
    pub fn crossings(&self, from: f64, to: f64) -> impl Iterator<Item = (i64, f64)> + use<> {
        self.crossings_between(from, to, self.floor(from), self.floor(to))
    }

    /// [`Self::crossings`] with the nodes `a = floor(from)` and `b = floor(to)` already known.
    #[inline]
    pub fn crossings_between(
        &self,
        from: f64,
        to: f64,
        a: i64,
        b: i64,
    ) -> impl Iterator<Item = (i64, f64)> + use<> {
        let (lo, hi, forward) = if b > a {
            (a + 1, b, true)
        } else {
            (b + 1, a, false)
        };
        let count = if a == b || from == to { 0 } else { hi - lo + 1 };
        let (span, delta) = (to - from, self.delta);
        (0..count).map(move |i| {
            let k = if forward { lo + i } else { hi - i };
            (k, ((k as f64 * delta - from) / span).clamp(0.0, 1.0))
        })
    }

    /// Checks a restored grid against the one the parameters make.
    pub(crate) fn check(&self, per_rev: u32, n_blades: u32) -> Result<(), String> {
        let want = AngleGrid::new(per_rev, n_blades);
        if self.per_rev != want.per_rev
            || self.per_blade != want.per_blade
            || self.delta.to_bits() != want.delta.to_bits()
        {
            return Err(format!(
                "angle grid ({} nodes per revolution, {} per blade) does not match \
                 angular_nodes = {per_rev} and n_blades = {n_blades}",
                self.per_rev, self.per_blade
            ));
        }
        Ok(())
    }
}

/// The node indices a ring of `cap` slots holds, the `cap` most recent up to `k_hi`, and
/// where each lives: node k in slot k mod cap, found from the newest node's slot without a
/// division. Shared by [`NodeRing`] and the lateral history's per-node arrays. Serialized
/// as its two fields `cap`, `k_hi`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct RingSpan {
    cap: i64,
    /// Highest node index written so far.
    k_hi: i64,
    /// Slot of node `k_hi` (derived), from which every held node's slot follows without a
    /// division; [`UNKNOWN_SLOT`] after deserialization until [`Self::rebuild`] or the next
    /// advance.
    #[serde(skip, default = "unknown_slot")]
    hi_slot: usize,
}

/// [`RingSpan`]'s mark of a slot not yet derived (the slot is then computed by division).
const UNKNOWN_SLOT: usize = usize::MAX;

fn unknown_slot() -> usize {
    UNKNOWN_SLOT
}

impl RingSpan {
    /// `cap` slots (at least 2) ending at node `k_hi`.
    pub fn new(cap: usize, k_hi: i64) -> Self {
        let cap = cap.max(2) as i64;
        RingSpan {
            cap,
            k_hi,
            hi_slot: k_hi.rem_euclid(cap) as usize,
        }
    }

    /// Number of slots.
    #[inline]
    pub fn cap(&self) -> i64 {
        self.cap
    }

    /// Highest node index written so far.
    #[inline]
    pub fn k_hi(&self) -> i64 {
        self.k_hi
    }

    /// Lowest node index still held.
    #[inline]
    pub fn k_lo(&self) -> i64 {
        self.k_hi - self.cap + 1
    }

    /// Whether node `k` is held.
    #[inline]
    pub fn holds(&self, k: i64) -> bool {
        k <= self.k_hi && k > self.k_hi - self.cap
    }

    /// Slot of the held node `k` (any node while the slot of `k_hi` is not derived).
    #[inline]
    pub fn slot(&self, k: i64) -> usize {
        let back = self.k_hi.wrapping_sub(k) as u64;
        if self.hi_slot == UNKNOWN_SLOT || back >= self.cap as u64 {
            return k.rem_euclid(self.cap) as usize;
        }
        let back = back as usize;
        if back <= self.hi_slot {
            self.hi_slot - back
        } else {
            self.hi_slot + self.cap as usize - back
        }
    }

    /// Derives the slot of the newest node again (after deserialization).
    pub fn rebuild(&mut self) {
        self.hi_slot = self.k_hi.rem_euclid(self.cap.max(1)) as usize;
    }

    /// Makes `k` (above `k_hi`) the newest node and returns its slot.
    #[inline]
    pub fn advance(&mut self, k: i64) -> usize {
        debug_assert!(k > self.k_hi);
        let ahead = k.wrapping_sub(self.k_hi) as u64;
        self.hi_slot = if self.hi_slot != UNKNOWN_SLOT && ahead < self.cap as u64 {
            let s = self.hi_slot + ahead as usize;
            if s >= self.cap as usize {
                s - self.cap as usize
            } else {
                s
            }
        } else {
            k.rem_euclid(self.cap) as usize
        };
        self.k_hi = k;
        self.hi_slot
    }

    /// Makes `k` (above `k_hi`) the newest node, now in `slot` (its slot, found by the
    /// caller from the newest node's).
    #[inline]
    fn set_newest(&mut self, k: i64, slot: usize) {
        debug_assert!(k > self.k_hi && slot == k.rem_euclid(self.cap) as usize);
        (self.k_hi, self.hi_slot) = (k, slot);
    }

    /// Checks a restored span: `cap` slots and a newest node within [`MAX_NODE`].
    pub(crate) fn check(&self, cap: usize) -> Result<(), String> {
        if self.cap != cap as i64 {
            return Err(format!(
                "node ring holds {} slots (expected {cap})",
                self.cap
            ));
        }
        if self.k_hi.abs() > MAX_NODE {
            return Err(format!("node index {} is out of range", self.k_hi));
        }
        Ok(())
    }
}

/// A ring of per-node records that keeps the `cap` most recent node indices.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NodeRing<T> {
    span: RingSpan,
    slots: Vec<T>,
}

impl<T: Clone> NodeRing<T> {
    /// A ring of `cap` nodes ending at node `k_hi`, every node set to `init(k)`.
    pub fn new(cap: usize, k_hi: i64, init: impl Fn(i64) -> T) -> Self {
        let span = RingSpan::new(cap, k_hi);
        let mut slots = vec![init(k_hi); span.cap() as usize];
        for k in span.k_lo()..=k_hi {
            slots[span.slot(k)] = init(k);
        }
        NodeRing { span, slots }
    }

    /// Slot of the held node `k`.
    #[inline]
    fn slot(&self, k: i64) -> usize {
        self.span.slot(k)
    }

    /// Derives the slot of the newest node again (after deserialization).
    pub fn rebuild(&mut self) {
        self.span.rebuild();
    }

    /// Highest node index written so far.
    pub fn k_hi(&self) -> i64 {
        self.span.k_hi()
    }

    /// Lowest node index still held.
    pub fn k_lo(&self) -> i64 {
        self.span.k_lo()
    }

    /// Number of nodes held.
    pub fn capacity(&self) -> usize {
        self.span.cap() as usize
    }

    /// Whether node `k` is held.
    #[inline]
    pub fn holds(&self, k: i64) -> bool {
        self.span.holds(k)
    }

    /// The record of node `k`; `k` must be held.
    #[inline]
    pub fn get(&self, k: i64) -> &T {
        debug_assert!(self.holds(k));
        &self.slots[self.slot(k)]
    }

    /// The records of nodes `k` and `k + 1` (both held), with one ring-index division.
    #[inline]
    pub fn pair(&self, k: i64) -> (&T, &T) {
        debug_assert!(self.holds(k) && self.holds(k + 1));
        let s = self.slot(k);
        let s1 = if s + 1 == self.slots.len() { 0 } else { s + 1 };
        (&self.slots[s], &self.slots[s1])
    }

    /// The records of nodes `k`, `k + 1` and `k + 2`, if all three are held and the slot
    /// of the newest node is derived.
    #[inline(always)]
    pub fn three(&self, k: i64) -> Option<[T; 3]>
    where
        T: Copy,
    {
        let span = &self.span;
        // Nodes back from the newest: k + 2 held and k too.
        let back = span.k_hi.wrapping_sub(k) as u64;
        if span.hi_slot == UNKNOWN_SLOT || back < 2 || back >= span.cap as u64 {
            return None;
        }
        let (back, cap) = (back as usize, self.slots.len());
        let s0 = if back <= span.hi_slot {
            span.hi_slot - back
        } else {
            span.hi_slot + cap - back
        };
        let s1 = if s0 + 1 == cap { 0 } else { s0 + 1 };
        let s2 = if s1 + 1 == cap { 0 } else { s1 + 1 };
        Some([self.slots[s0], self.slots[s1], self.slots[s2]])
    }

    /// Writes node `k`. Writing above `k_hi` advances the ring (nodes skipped on the way
    /// are filled by the caller beforehand: crossings come one node at a time).
    #[inline]
    pub fn put(&mut self, k: i64, value: T) {
        let s = if k > self.span.k_hi() {
            self.span.advance(k)
        } else if self.holds(k) {
            self.slot(k)
        } else {
            return;
        };
        self.slots[s] = value;
    }

    /// Writes the nodes from `k_hi + 1` to `upto` in that order, node k taking `value(k)`:
    /// what [`Self::put`] of each in turn does, with the slots stepped one by one.
    #[inline(always)]
    pub fn extend_to(&mut self, upto: i64, mut value: impl FnMut(i64) -> T) {
        let first = self.span.k_hi() + 1;
        if upto < first {
            return;
        }
        let mut s = self.span.advance(first);
        let slots = &mut self.slots[..];
        slots[s] = value(first);
        let cap = slots.len();
        let mut k = first;
        while k < upto {
            k += 1;
            s = if s + 1 == cap { 0 } else { s + 1 };
            slots[s] = value(k);
        }
        if upto > first {
            self.span.set_newest(upto, s);
        }
    }

    /// Checks a restored ring: `cap` nodes held, a newest node within [`MAX_NODE`], and
    /// every record accepted by `ok`.
    pub(crate) fn check(&self, cap: usize, ok: impl Fn(&T) -> bool) -> Result<(), String> {
        if self.slots.len() != cap {
            return Err(format!(
                "node ring holds {} slots of {} (expected {cap})",
                self.slots.len(),
                self.span.cap()
            ));
        }
        self.span.check(cap)?;
        if let Some(i) = self.slots.iter().position(|v| !ok(v)) {
            return Err(format!("node ring slot {i} holds an invalid value"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::RingSpan;

    /// The division-free slot of every held node is k mod cap, after steps of one node,
    /// jumps shorter and longer than the ring, negative nodes, and a restore (the derived
    /// slot unknown until `rebuild`).
    #[test]
    fn ring_span_slots_are_k_mod_cap() {
        let cap = 7usize;
        let mut r = RingSpan::new(cap, -3);
        let check = |r: &RingSpan| {
            for k in r.k_lo()..=r.k_hi() {
                assert_eq!(r.slot(k), k.rem_euclid(cap as i64) as usize, "k = {k}");
            }
            assert!(!r.holds(r.k_lo() - 1) && !r.holds(r.k_hi() + 1));
        };
        check(&r);
        for step in [1, 1, 1, 5, 1, 6, 7, 8, 30, 1, 1, 2] {
            let k = r.k_hi() + step;
            assert_eq!(r.advance(k), k.rem_euclid(cap as i64) as usize);
            check(&r);
        }
        let mut restored: RingSpan =
            postcard::from_bytes(&postcard::to_stdvec(&r).unwrap()).unwrap();
        check(&restored);
        restored.rebuild();
        check(&restored);
        // Serialized as its two fields, as the rings of earlier formats were.
        assert_eq!(
            postcard::to_stdvec(&r).unwrap(),
            postcard::to_stdvec(&(cap as i64, r.k_hi())).unwrap()
        );
    }
}
