//! Sine and cosine of the bit's rotation angle, once a step, by a table and a short series.
//!
//! The angle theta (rad) is split as `theta = j STEP + f`, `STEP = 2 pi / NODES`, j the
//! nearest node: j is theta / STEP rounded, and f is theta less j times STEP, the product
//! taken in three parts of STEP (Cody-Waite: the first two have so few bits that their
//! products with j are exact), so that f is accurate to about 1e-19 rad for any |theta|
//! below [`REDUCED_MAX`]. Then `sin theta = s_j + (s_j (cos f - 1) + c_j sin f)` and
//! `cos theta = c_j + (c_j (cos f - 1) - s_j sin f)`, with `(s_j, c_j)` the table's sine
//! and cosine of node j mod NODES (each within about an ulp of the exact value) and the
//! series of `sin f` and `cos f - 1` to the terms below which they cannot change a double
//! (|f| <= STEP / 2 = 6.1e-3 rad). The result lies within about an ulp of the exact value,
//! as libm's does, but not always on the same double. Beyond `REDUCED_MAX`, and for a
//! non-finite angle, libm's `sin_cos` answers.
//!
//! Why: libm's general reduction cost about 130 instructions a step, a twentieth of a DBTD
//! step; this costs about 40.

use super::nodes::nearest_small;
use std::sync::LazyLock;

/// Table nodes a revolution.
const NODES: usize = 512;

/// Largest |theta| (rad) reduced here: the node index j then stays below 2^33, so that
/// j times each of the first two parts of STEP (20 significant bits) is exact.
const REDUCED_MAX: f64 = 67_108_864.0; // 2^26

/// pi - std::f64::consts::PI (the next 53 bits of pi).
const PI_LO: f64 = 1.224_646_799_147_353_2e-16;

/// `x` with all but its first `keep` significant bits cleared (x normal).
const fn leading_bits(x: f64, keep: u32) -> f64 {
    f64::from_bits(x.to_bits() & !((1u64 << (53 - keep)) - 1))
}

/// pi in three parts: the first two of 20 significant bits, the third the rest, rounded.
const PI_1: f64 = leading_bits(std::f64::consts::PI, 20);
const PI_2: f64 = leading_bits(std::f64::consts::PI - PI_1, 20);
const PI_3: f64 = (std::f64::consts::PI - PI_1 - PI_2) + PI_LO;

/// STEP = 2 pi / NODES in the same three parts (a division by a power of two is exact).
const STEP_1: f64 = PI_1 / (NODES / 2) as f64;
const STEP_2: f64 = PI_2 / (NODES / 2) as f64;
const STEP_3: f64 = PI_3 / (NODES / 2) as f64;

/// NODES / (2 pi), 1/rad.
const INV_STEP: f64 = (NODES / 2) as f64 / std::f64::consts::PI;

/// `(sin, cos)` of node j's angle `j STEP`, j in 0..NODES.
static TABLE: LazyLock<[[f64; 2]; NODES]> = LazyLock::new(|| {
    let mut t = [[0.0; 2]; NODES];
    for (j, row) in t.iter_mut().enumerate() {
        let jf = j as f64;
        // The angle as the double `hi` and the rest `lo` (j STEP_1 is exact and within a
        // factor of two of hi, so their difference is exact too).
        let hi = jf * (std::f64::consts::PI / (NODES / 2) as f64);
        let lo = ((jf * STEP_1 - hi) + jf * STEP_2) + jf * STEP_3;
        let (s, c) = hi.sin_cos();
        *row = [s + c * lo, c - s * lo];
    }
    t
});

/// `(sin theta, cos theta)` for the rotation angle `theta` (rad): within about an ulp of
/// the exact values, as `f64::sin_cos`'s (see the module doc).
#[inline]
pub fn sin_cos(theta: f64) -> (f64, f64) {
    // (NaN goes to libm too)
    if theta.abs() >= REDUCED_MAX || theta.is_nan() {
        return far(theta);
    }
    let (jf, j) = nearest_small(theta * INV_STEP);
    let f = ((theta - jf * STEP_1) - jf * STEP_2) - jf * STEP_3;
    let [s, c] = TABLE[(j as usize) & (NODES - 1)];
    let f2 = f * f;
    let sin_f = f + f * f2 * (-1.0 / 6.0 + f2 * (1.0 / 120.0 - f2 * (1.0 / 5040.0)));
    let cos_f_1 = f2 * (-0.5 + f2 * (1.0 / 24.0 - f2 * (1.0 / 720.0)));
    (s + (s * cos_f_1 + c * sin_f), c + (c * cos_f_1 - s * sin_f))
}

/// [`sin_cos`] beyond [`REDUCED_MAX`] and for a non-finite angle: libm's.
#[cold]
#[inline(never)]
fn far(theta: f64) -> (f64, f64) {
    theta.sin_cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_rng::XorShift;

    /// The largest difference from libm's `sin_cos` over `angles`, in units of 2^-53.
    fn worst(angles: impl Iterator<Item = f64>) -> f64 {
        let mut worst = 0.0f64;
        for t in angles {
            let (s, c) = sin_cos(t);
            let (ls, lc) = t.sin_cos();
            worst = worst.max((s - ls).abs()).max((c - lc).abs());
        }
        worst / f64::EPSILON * 2.0
    }

    #[test]
    fn the_parts_of_pi_hold_pi_and_have_few_bits() {
        assert_eq!(PI_1.to_bits() & ((1 << 33) - 1), 0);
        assert_eq!(PI_2.to_bits() & ((1 << 33) - 1), 0);
        assert_eq!(PI_1 + PI_2 + PI_3, std::f64::consts::PI);
        assert!((PI_2 / PI_1) < 2f64.powi(-19) && PI_3 / PI_2 < 2f64.powi(-19));
        // The bits of PI the first two parts leave (exact) plus PI_LO, to PI_3's rounding.
        let rest = std::f64::consts::PI - PI_1 - PI_2;
        assert!(rest > 0.0 && rest < 1e-11);
        assert!(
            ((PI_3 - rest) - PI_LO).abs() < 1e-27,
            "{:e}",
            (PI_3 - rest) - PI_LO
        );
    }

    /// Every angle a run can reach, near zero, at the nodes and between them, forward and
    /// backward, up to 2^26 rad: within about an ulp of libm (who is within about an ulp of
    /// the exact value); with the third part of pi left out the error at 1e6 rad would be
    /// about 1e-13.
    #[test]
    fn sin_cos_agrees_with_libm_within_an_ulp() {
        let mut rng = XorShift(0x2545_f491_4f6c_dd1d);
        let mut n = 0;
        for scale in [1e-3, 1.0, 10.0, 1e3, 1e5, 1e7, REDUCED_MAX * 0.999] {
            let angles = (0..100_000).map(|_| (rng.unit() * 2.0 - 1.0) * scale);
            let w = worst(angles);
            assert!(w <= 2.0, "scale {scale}: {w} units of 2^-53");
            n += 1;
        }
        assert_eq!(n, 7);
        // At the nodes, halfway between them, and a double off either.
        let at = (-3000..3000).flat_map(|j| {
            let t = j as f64 * (std::f64::consts::TAU / NODES as f64);
            let h = t + std::f64::consts::PI / NODES as f64;
            [t, t.next_up(), t.next_down(), h, h.next_up(), h.next_down()]
        });
        assert!(worst(at) <= 2.0);
    }

    #[test]
    fn small_special_and_far_angles() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(1e-300);
        assert_eq!((s, c), (1e-300, 1.0));
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert!((s - 1.0).abs() <= f64::EPSILON && c.abs() < 1e-16);
        for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(t);
            assert!(s.is_nan() && c.is_nan(), "{t}");
        }
        for t in [REDUCED_MAX, -REDUCED_MAX, 1e12, -3.5e15] {
            assert_eq!(sin_cos(t), t.sin_cos(), "{t}");
        }
    }
}
