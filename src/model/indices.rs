//! Vibration indices over a window of recorded, uniformly sampled output (Eqs. 17-19).
//!
//! - Dominant frequency: the largest peak of the amplitude spectrum of the signal with its
//!   mean removed (the DC bin excluded), refined by a parabola through the peak bin and
//!   its neighbours.
//! - SSI (Eq. 17): the window is cut into n = floor(T f) consecutive cycles of length 1/f
//!   from its start; SSI is the mean over cycles of (max - min) of the angular speed,
//!   divided by 2 omega0.
//! - SSFI (Eq. 18): printed, it equals sqrt(n) times the coefficient of variation of the
//!   cycle maxima, which grows with the window length; we report the coefficient of
//!   variation itself, std(a_i) / mean(a_i) with the population standard deviation, and
//!   give the printed form as [`Cycles::ssfi_printed`].
//! - LVII (Eq. 19): n_c / (T f), with n_c the lateral contact events in the window (a
//!   blade's lateral depth rising above the contact threshold from below it).

use rustfft::{FftPlanner, num_complex::Complex};
use serde::Serialize;

/// Fewest samples a series needs for a dominant frequency (shorter ones give 0).
pub const MIN_SPECTRUM_SAMPLES: usize = 4;

/// Dominant frequency of `signal` sampled every `dt` seconds, Hz (0 if it is constant or
/// shorter than [`MIN_SPECTRUM_SAMPLES`]).
pub fn dominant_frequency(signal: &[f64], dt: f64) -> f64 {
    dominant_frequency_with(&mut FftPlanner::new(), signal, dt)
}

/// [`dominant_frequency`] with a planner shared between calls (its plans are reused).
pub fn dominant_frequency_with(planner: &mut FftPlanner<f64>, signal: &[f64], dt: f64) -> f64 {
    dominant_frequency_in(planner, &mut Vec::new(), &mut Vec::new(), signal, dt)
}

/// Transforms of several series in a row: one planner (plans and twiddles made once a
/// length) and one buffer and scratch space, reused (their pages are touched once).
pub struct Transforms {
    planner: FftPlanner<f64>,
    buf: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl Default for Transforms {
    fn default() -> Transforms {
        Transforms::new()
    }
}

impl Transforms {
    /// No plan and no buffer yet.
    pub fn new() -> Transforms {
        Transforms {
            planner: FftPlanner::new(),
            buf: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// [`dominant_frequency`] of `signal` sampled every `dt` s, Hz, bitwise.
    pub fn dominant_frequency(&mut self, signal: &[f64], dt: f64) -> f64 {
        dominant_frequency_in(
            &mut self.planner,
            &mut self.buf,
            &mut self.scratch,
            signal,
            dt,
        )
    }

    /// The forward transform of the values of `signal`, made in the buffer.
    pub(crate) fn transform(&mut self, signal: impl Iterator<Item = f64>) -> &[Complex<f64>] {
        fresh(&mut self.buf, signal.size_hint().0);
        self.buf.extend(signal.map(|v| Complex::new(v, 0.0)));
        transform(&mut self.planner, &mut self.buf, &mut self.scratch);
        &self.buf
    }
}

/// [`dominant_frequency`] transforming in `buf` with the scratch space `scratch` (both
/// grown as needed): the transform `Fft::process` makes, with its scratch given.
fn dominant_frequency_in(
    planner: &mut FftPlanner<f64>,
    buf: &mut Vec<Complex<f64>>,
    scratch: &mut Vec<Complex<f64>>,
    signal: &[f64],
    dt: f64,
) -> f64 {
    let n = signal.len();
    if n < MIN_SPECTRUM_SAMPLES || dt.is_nan() || dt <= 0.0 {
        return 0.0;
    }
    let Some(mean) = signal_mean(signal) else {
        return 0.0;
    };
    fresh(buf, n);
    buf.extend(signal.iter().map(|&v| Complex::new(v - mean, 0.0)));
    transform(planner, buf, scratch);
    peak_of_bins(&buf[..=n / 2], n, mean, dt)
}

/// Empties `buf` with room for `n` values (a shorter one is freed and made anew, not
/// grown: its old values are not copied, nor held beside the new ones).
fn fresh(buf: &mut Vec<Complex<f64>>, n: usize) {
    buf.clear();
    if buf.capacity() < n {
        *buf = Vec::new();
        buf.reserve_exact(n);
    }
}

/// The forward transform of `buf` in place, with `scratch` grown to the plan's need.
fn transform(
    planner: &mut FftPlanner<f64>,
    buf: &mut [Complex<f64>],
    scratch: &mut Vec<Complex<f64>>,
) {
    let fft = planner.plan_fft_forward(buf.len());
    let need = fft.get_inplace_scratch_len();
    if scratch.len() < need {
        // Freed, then made anew, zeroed (as `Fft::process` makes it), rather than grown.
        *scratch = Vec::new();
        *scratch = vec![Complex::new(0.0, 0.0); need];
    }
    fft.process_with_scratch(buf, &mut scratch[..need]);
}

/// Squared norms below which [`peak_of_bins`] takes every bin's norm: their relative
/// rounding could otherwise exceed its margin.
const PEAK_TINY: f64 = 1e-200;

/// Relative margin below the largest squared norm within which [`peak_of_bins`] takes a
/// bin's norm: far wider than the rounding of a squared norm (a few units in the last
/// place) and of `hypot` (under one).
const PEAK_MARGIN: f64 = 1e-9;

/// [`peak_frequency`] of the amplitude spectrum of the transform `bins` (0..=n/2), bitwise,
/// taking the norm (`hypot`) only of the bins whose squared norm lies within
/// [`PEAK_MARGIN`] of the largest: any other bin's norm is smaller than the peak's. A
/// spectrum with a non-finite or tiny largest squared norm takes every bin's norm.
pub(crate) fn peak_of_bins(bins: &[Complex<f64>], n: usize, mean: f64, dt: f64) -> f64 {
    let (mut top, mut finite) = (0.0f64, true);
    for c in &bins[1..] {
        let q = c.norm_sqr();
        finite &= q <= f64::MAX;
        top = top.max(q);
    }
    if !finite || top < PEAK_TINY {
        let mag: Vec<f64> = bins.iter().map(|c| c.norm()).collect();
        return peak_frequency(&mag, n, mean, dt);
    }
    let floor = top * (1.0 - PEAK_MARGIN);
    // The last of the largest norms, as `Iterator::max_by` takes it.
    let (mut k, mut peak) = (0, f64::NEG_INFINITY);
    for (i, c) in bins.iter().enumerate().skip(1) {
        if c.norm_sqr() >= floor {
            let m = c.norm();
            if m >= peak {
                (k, peak) = (i, m);
            }
        }
    }
    refine_peak(k, peak, |i| bins[i].norm(), n, mean, dt)
}

/// The mean of `signal`, or none if it only carries round-off about it (its standard
/// deviation at most 1e-9 of its size): such a signal has no dominant frequency.
pub(crate) fn signal_mean(signal: &[f64]) -> Option<f64> {
    signal_mean_of(signal.iter().copied(), signal.len())
}

/// [`signal_mean`] of the `n` samples of `signal` (in the same order, bitwise the same).
pub(crate) fn signal_mean_of(signal: impl Iterator<Item = f64> + Clone, n: usize) -> Option<f64> {
    let n = n as f64;
    let mean = signal.clone().sum::<f64>() / n;
    let var = signal.map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    if var.sqrt() <= 1e-9 * (mean.abs() + 1e-6) {
        None
    } else {
        Some(mean)
    }
}

/// The dominant-frequency rule on the amplitude spectrum `mag` (bins 0..=n/2 of an
/// n-point transform of a signal of mean `mean` sampled every `dt` s), Hz: the largest bin
/// but the DC one (0 if it is negligible), moved by the vertex of the parabola through it
/// and its neighbours (at most half a bin).
pub(crate) fn peak_frequency(mag: &[f64], n: usize, mean: f64, dt: f64) -> f64 {
    let (k, &peak) = mag
        .iter()
        .enumerate()
        .skip(1)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .expect("at least two bins");
    refine_peak(k, peak, |i| mag[i], n, mean, dt)
}

/// The end of [`peak_frequency`] from its largest bin `k` (amplitude `peak`) and the
/// amplitude `mag(i)` of any bin: 0 if the peak is negligible, else the bin's frequency
/// moved by the parabola's vertex.
#[inline]
fn refine_peak(
    k: usize,
    peak: f64,
    mag: impl Fn(usize) -> f64,
    n: usize,
    mean: f64,
    dt: f64,
) -> f64 {
    let half = n / 2;
    if peak.is_nan() || peak <= 1e-12 * n as f64 * (1.0 + mean.abs()) {
        return 0.0;
    }
    let mut shift = 0.0;
    if k > 1 && k < half {
        let (a, b, c) = (mag(k - 1), mag(k), mag(k + 1));
        let den = a - 2.0 * b + c;
        if den < 0.0 {
            shift = (0.5 * (a - c) / den).clamp(-0.5, 0.5);
        }
    }
    (k as f64 + shift) / (n as f64 * dt)
}

/// `v.iter().fold(-inf, f64::max)`, bitwise, by eight running maxima (compared with `>`,
/// which skips NaN as `f64::max` does). Any order finds the same largest value, and a
/// nonzero value has one bit pattern; for a zero (of either sign, which `f64::max` picks
/// by order) the fold itself is taken.
fn largest(v: &[f64]) -> f64 {
    running_extreme(v, f64::NEG_INFINITY, |x, m| x > m, f64::max)
}

/// `v.iter().fold(inf, f64::min)`, bitwise, as [`largest`].
fn smallest(v: &[f64]) -> f64 {
    running_extreme(v, f64::INFINITY, |x, m| x < m, f64::min)
}

/// The extreme of `v` from `init` by eight running extremes, x replacing m where
/// `beyond(x, m)`; a zero extreme is taken by the fold of `pick` ([`largest`]).
#[inline(always)]
fn running_extreme(
    v: &[f64],
    init: f64,
    beyond: impl Fn(f64, f64) -> bool,
    pick: impl Fn(f64, f64) -> f64,
) -> f64 {
    let mut acc = [init; 8];
    let chunks = v.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, &x) in acc.iter_mut().zip(c) {
            *a = if beyond(x, *a) { x } else { *a };
        }
    }
    let mut m = init;
    for &x in acc.iter().chain(rest) {
        if beyond(x, m) {
            m = x;
        }
    }
    if m == 0.0 {
        v.iter().copied().fold(init, pick)
    } else {
        m
    }
}

/// Per-cycle extremes of the angular speed over a window.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Cycles {
    /// Number of complete cycles n = floor(T f).
    pub n: usize,
    /// Maximum angular speed in each cycle, rad/s.
    pub max: Vec<f64>,
    /// Minimum angular speed in each cycle, rad/s.
    pub min: Vec<f64>,
}

impl Cycles {
    /// Cuts `omega` (sampled every `dt` s) into floor(T f) cycles of length 1/f, at most
    /// one per sample (so that the memory is bounded by the signal's, whatever f is).
    pub fn new(omega: &[f64], dt: f64, f: f64) -> Cycles {
        Cycles::from_extremes(omega, omega, dt, f)
    }

    /// The same from the largest (`max`) and smallest (`min`) angular speed of each of
    /// consecutive blocks of `dt` seconds (running extremes over every internal step):
    /// cycle boundaries fall on block boundaries. With one sample per block this is
    /// [`Cycles::new`].
    pub fn from_extremes(max: &[f64], min: &[f64], dt: f64, f: f64) -> Cycles {
        let len = max.len().min(min.len());
        let t = len as f64 * dt;
        if !(f.is_finite() && f > 0.0 && dt.is_finite() && dt > 0.0) || len == 0 {
            return Cycles::default();
        }
        let n = ((t * f).floor() as usize).min(len);
        let per = 1.0 / (f * dt);
        let mut c = Cycles {
            n,
            max: Vec::with_capacity(n),
            min: Vec::with_capacity(n),
        };
        for i in 0..n {
            // Clamped into the signal, so that every cycle holds at least one sample
            // whatever rounding the cycle length suffered.
            let a = ((i as f64 * per).round() as usize).min(len - 1);
            let b = (((i + 1) as f64 * per).round() as usize).min(len);
            let range = a..b.max(a + 1).min(len);
            c.max.push(largest(&max[range.clone()]));
            c.min.push(smallest(&min[range]));
        }
        c
    }

    /// SSI of the cycles in `range` alone (Eq. 17 over part of the window).
    pub fn ssi_of(&self, range: std::ops::Range<usize>, omega0: f64) -> f64 {
        let range = range.start.min(self.n)..range.end.min(self.n);
        if range.is_empty() || omega0 == 0.0 {
            return 0.0;
        }
        let k = range.len() as f64;
        let sum: f64 = range.map(|i| self.max[i] - self.min[i]).sum();
        sum / (2.0 * k * omega0)
    }

    /// Stick-slip index (Eq. 17) for the top-drive speed `omega0` (rad/s).
    pub fn ssi(&self, omega0: f64) -> f64 {
        if self.n == 0 || omega0 == 0.0 {
            return 0.0;
        }
        let sum: f64 = self.max.iter().zip(&self.min).map(|(a, b)| a - b).sum();
        sum / (2.0 * self.n as f64 * omega0)
    }

    /// Stick-slip fluctuation index: coefficient of variation of the cycle maxima.
    pub fn ssfi(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let n = self.n as f64;
        let mean = self.max.iter().sum::<f64>() / n;
        if mean == 0.0 {
            return 0.0;
        }
        let var = self
            .max
            .iter()
            .map(|a| (a - mean) * (a - mean))
            .sum::<f64>()
            / n;
        var.sqrt() / mean.abs()
    }

    /// SSFI as printed in Eq. 18 (sqrt(n) times [`Cycles::ssfi`]).
    pub fn ssfi_printed(&self) -> f64 {
        (self.n as f64).sqrt() * self.ssfi()
    }
}

/// Lateral vibration intensity index (Eq. 19): contact events per torsional cycle.
pub fn lvii(contact_events: u64, window: f64, f_torsional: f64) -> f64 {
    if window.is_nan() || f_torsional.is_nan() || window <= 0.0 || f_torsional <= 0.0 {
        return 0.0;
    }
    contact_events as f64 / (window * f_torsional)
}

/// Direction of the bit centre's whirl relative to the rotation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whirl {
    /// The centre winds about the hole axis in the direction of rotation.
    Forward,
    /// The centre winds against the rotation.
    Backward,
    /// Less than one turn of winding, either sense, in the window.
    None,
    /// Winding in both senses, neither dominating (see [`WHIRL_DOMINANCE`]).
    Mixed,
}

/// Dead band of the whirl classification: one sense dominates when the net winding is at
/// least this fraction of the gross winding (forward plus backward turns), that is when it
/// carries at least three quarters of the motion; otherwise the whirl is mixed.
pub const WHIRL_DOMINANCE: f64 = 0.5;

/// Winding of the bit centre about the hole axis, accumulated point by point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Winding {
    /// Net angle wound, rad (positive counter-clockwise).
    pub net: f64,
    /// Gross angle wound, either sense, rad.
    pub gross: f64,
    /// The last point off the axis, m.
    prev: Option<[f64; 2]>,
}

/// Bound on |tan| of the angle between consecutive points below which [`Winding::push`]
/// takes the angle from the arctangent's series (to t^9: the first term left out, t^11 /
/// 11, is below 1e-18 of the angle) instead of `atan2`.
const WINDING_SERIES_MAX: f64 = 0.02;

impl Winding {
    /// Adds the centre position (x, y), m; a point on the axis is skipped. The angle
    /// turned from the last point, in (-pi, pi], is that between the two position vectors:
    /// `atan2(p x q, p . q)`, by its series for the small angles of consecutive steps.
    #[inline]
    pub fn push(&mut self, x: f64, y: f64) {
        if x == 0.0 && y == 0.0 {
            return;
        }
        if let Some([px, py]) = self.prev {
            let cross = px * y - py * x;
            let dot = px * x + py * y;
            let d = if dot > 0.0 && cross.abs() <= WINDING_SERIES_MAX * dot {
                let t = cross / dot;
                let t2 = t * t;
                t * (1.0
                    - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 * (1.0 / 7.0 - t2 * (1.0 / 9.0)))))
            } else {
                cross.atan2(dot)
            };
            self.net += d;
            self.gross += d.abs();
        }
        self.prev = Some([x, y]);
    }

    /// Net turns, positive counter-clockwise.
    pub fn turns(&self) -> f64 {
        self.net / std::f64::consts::TAU
    }

    /// The whirl for a bit turning with sign `rotation`: none below one gross turn, mixed
    /// when the net winding is less than [`WHIRL_DOMINANCE`] of the gross winding.
    pub fn classify(&self, rotation: f64) -> Whirl {
        let gross = self.gross / std::f64::consts::TAU;
        if gross < 1.0 || rotation == 0.0 {
            Whirl::None
        } else if self.net.abs() < WHIRL_DOMINANCE * self.gross {
            Whirl::Mixed
        } else if self.net * rotation > 0.0 {
            Whirl::Forward
        } else {
            Whirl::Backward
        }
    }
}

/// Net winding of the centre trajectory (x, y) about the hole axis, in turns (positive
/// counter-clockwise), and the whirl it means for a bit turning with sign `rotation`
/// ([`Winding::classify`]).
pub fn whirl(x: &[f64], y: &[f64], rotation: f64) -> (Whirl, f64) {
    let mut w = Winding::default();
    for (&a, &b) in x.iter().zip(y) {
        w.push(a, b);
    }
    (w.classify(rotation), w.turns())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_of_a_sine_is_found_between_bins() {
        let dt = 0.01;
        let s: Vec<f64> = (0..6000)
            .map(|i| 3.0 + (std::f64::consts::TAU * 0.299 * i as f64 * dt).sin())
            .collect();
        let f = dominant_frequency(&s, dt);
        assert!((f - 0.299).abs() < 0.003, "{f}");
        assert_eq!(dominant_frequency(&[1.0; 100], dt), 0.0);
    }

    #[test]
    fn ssi_of_full_stick_slip_and_steady_rotation() {
        // Speed swings between 0 and 2 omega0 each cycle: SSI = 1.
        let (dt, f, w0) = (0.001, 0.5, 4.0);
        let s: Vec<f64> = (0..20000)
            .map(|i| w0 * (1.0 - (std::f64::consts::TAU * f * i as f64 * dt).cos()))
            .collect();
        let c = Cycles::new(&s, dt, f);
        assert_eq!(c.n, 10);
        assert!((c.ssi(w0) - 1.0).abs() < 1e-3, "{}", c.ssi(w0));
        assert!(c.ssfi() < 1e-6);
        assert!(Cycles::new(&vec![w0; 20000], dt, f).ssi(w0) == 0.0);
    }

    #[test]
    fn cycles_are_bounded_by_the_samples() {
        let s = vec![1.0; 256];
        let c = Cycles::new(&s, 1e-3, 4e9);
        assert!(c.n <= 256 && c.max.len() <= 256, "{}", c.n);
        assert_eq!(Cycles::new(&s, f64::NAN, 1.0).n, 0);
    }

    #[test]
    fn ssfi_is_the_coefficient_of_variation_of_the_maxima() {
        let c = Cycles {
            n: 4,
            max: vec![1.0, 3.0, 1.0, 3.0],
            min: vec![0.0; 4],
        };
        assert!((c.ssfi() - 0.5).abs() < 1e-12);
        assert!((c.ssfi_printed() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn whirl_direction_from_winding() {
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.02).collect();
        let x: Vec<f64> = t.iter().map(|t| t.cos()).collect();
        let y: Vec<f64> = t.iter().map(|t| -t.sin()).collect();
        let (w, turns) = whirl(&x, &y, 1.0);
        assert_eq!(w, Whirl::Backward);
        assert!((turns + 20.0 / std::f64::consts::TAU).abs() < 0.01);
        assert_eq!(whirl(&x, &y, -1.0).0, Whirl::Forward);
        assert_eq!(whirl(&x[..100], &y[..100], 1.0).0, Whirl::None);
        assert!((lvii(30, 10.0, 0.3) - 10.0).abs() < 1e-12);
    }

    /// The winding by the angle between consecutive points (the series for small angles,
    /// atan2 beyond) equals the sum of the differences of the points' polar angles,
    /// wrapped into (-pi, pi], on a path with steps of every size in both senses, across
    /// the negative x axis and close to the axis, with points on the axis skipped.
    #[test]
    fn winding_by_consecutive_angles_is_the_sum_of_polar_angle_steps() {
        let mut rng = crate::model::test_rng::XorShift(0x2545_f491_4f6c_dd1d);
        let mut unit = move || rng.unit();
        let (mut a, mut w) = (0.0f64, Winding::default());
        let (mut net, mut gross, mut prev) = (0.0f64, 0.0f64, None::<f64>);
        let mut first = None;
        for i in 0..200_000 {
            // Mostly small steps (series), now and then large ones (atan2), either sense.
            let step = match i % 50 {
                0 => 3.0 * (unit() - 0.5),
                _ => 0.04 * (unit() - 0.45),
            };
            a += step;
            let r = if i % 1000 < 5 {
                0.0
            } else {
                1e-6 + 3e-3 * unit()
            };
            let (x, y) = (r * a.cos(), r * a.sin());
            w.push(x, y);
            if x == 0.0 && y == 0.0 {
                continue;
            }
            first.get_or_insert(a);
            let ang = y.atan2(x);
            if let Some(p) = prev {
                let mut d = ang - p;
                if d > std::f64::consts::PI {
                    d -= std::f64::consts::TAU;
                } else if d < -std::f64::consts::PI {
                    d += std::f64::consts::TAU;
                }
                net += d;
                gross += d.abs();
            }
            prev = Some(ang);
        }
        assert!(gross > 1_000.0, "{gross}");
        assert!((w.net - net).abs() < 1e-9 && (w.gross - gross).abs() < 1e-9 * gross);
        // (no step reaches pi: the net winding is the whole angle turned)
        let turned = a - first.unwrap();
        assert!((w.net - turned).abs() < 1e-9, "{} {turned}", w.net);
    }

    #[test]
    fn whirl_in_both_senses_is_mixed() {
        // Three turns forward, then two back: net one turn of five, below the dead band.
        let a: Vec<f64> = (0..=3000)
            .map(|i| i as f64 * 0.01)
            .chain((1..=2000).map(|i| 30.0 - i as f64 * 0.01))
            .map(|k| k * std::f64::consts::TAU / 10.0)
            .collect();
        let x: Vec<f64> = a.iter().map(|a| a.cos()).collect();
        let y: Vec<f64> = a.iter().map(|a| a.sin()).collect();
        let (w, turns) = whirl(&x, &y, 1.0);
        assert_eq!(w, Whirl::Mixed);
        assert!((turns - 1.0).abs() < 1e-9, "{turns}");
        // Three forward, 0.9 back: net 2.1 of 3.9, beyond the dead band: forward.
        let n = 3000 + 900 + 1;
        let (w, turns) = whirl(&x[..n], &y[..n], 1.0);
        assert_eq!(w, Whirl::Forward);
        assert!((turns - 2.1).abs() < 1e-9, "{turns}");
    }

    /// The old definition: every bin's norm, then the peak rule on them.
    fn peak_by_every_norm(bins: &[Complex<f64>], n: usize, mean: f64, dt: f64) -> f64 {
        let mag: Vec<f64> = bins.iter().map(|c| c.norm()).collect();
        peak_frequency(&mag, n, mean, dt)
    }

    /// Taking the norms only near the largest squared norm gives the peak of every norm,
    /// bitwise: on random spectra, on spectra whose largest bins tie or differ by one unit
    /// in the last place (in either order, at the ends and in the middle), with huge,
    /// tiny, zero, infinite and NaN bins, and on transforms of random signals.
    #[test]
    fn peak_from_the_largest_squared_norms_is_the_peak_of_every_norm() {
        let mut rng = crate::model::test_rng::XorShift(0x9e37_79b9_7f4a_7c15);
        let mut checked = 0;
        let mut check = |bins: &[Complex<f64>], n: usize, mean: f64| {
            let (a, b) = (
                peak_of_bins(bins, n, mean, 1e-3),
                peak_by_every_norm(bins, n, mean, 1e-3),
            );
            assert_eq!(a.to_bits(), b.to_bits(), "{a} {b} n {n}");
            checked += 1;
        };
        for trial in 0..3000 {
            let n = 4 + rng.below(300) as usize;
            let half = n / 2;
            let scale = [1e-3, 1.0, 1e6, 1e150, 1e-150][trial % 5];
            let mut bins: Vec<Complex<f64>> = (0..=half)
                .map(|_| Complex::new(scale * (rng.unit() - 0.5), scale * (rng.unit() - 0.5)))
                .collect();
            check(&bins, n, 0.5);
            // Ties and near ties of the largest bin with others (also its neighbours).
            let top = (1..=half)
                .max_by(|&i, &j| bins[i].norm().total_cmp(&bins[j].norm()))
                .unwrap();
            let other = 1 + rng.below(half as u64) as usize;
            let c = bins[top];
            bins[other] = match trial % 4 {
                0 => c,
                1 => Complex::new(c.im, c.re),
                2 => Complex::new(f64::from_bits(c.re.to_bits() + 1), c.im),
                _ => Complex::new(c.re, f64::from_bits(c.im.to_bits().saturating_sub(1))),
            };
            check(&bins, n, 0.5);
            if top > 1 {
                bins[top - 1] = Complex::new(-c.re, c.im);
                check(&bins, n, 0.5);
            }
        }
        // Degenerate spectra: all zero, one bin, non-finite bins, tiny ones.
        let zero = vec![Complex::new(0.0, 0.0); 9];
        check(&zero, 16, 0.0);
        for v in [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-170,
            1e-320,
            1e200,
            0.0,
        ] {
            let mut b: Vec<Complex<f64>> = (0..9).map(|i| Complex::new(i as f64, 1.0)).collect();
            b[4] = Complex::new(v, 0.0);
            check(&b, 17, 2.0);
            b[4] = Complex::new(1.0, v);
            check(&b, 17, 2.0);
        }
        // Transforms of random signals (the summaries' path).
        let mut planner = FftPlanner::new();
        for trial in 0..200 {
            let n = 4 + rng.below(3000) as usize;
            let f = 0.01 + 0.4 * rng.unit();
            let s: Vec<f64> = (0..n)
                .map(|i| (f * i as f64).sin() * (1.0 + trial as f64) + 0.3 * rng.unit())
                .collect();
            let mean = s.iter().sum::<f64>() / n as f64;
            let mut buf: Vec<Complex<f64>> =
                s.iter().map(|&v| Complex::new(v - mean, 0.0)).collect();
            planner.plan_fft_forward(n).process(&mut buf);
            check(&buf[..=n / 2], n, mean);
            assert_eq!(
                dominant_frequency_with(&mut planner, &s, 1e-3).to_bits(),
                peak_by_every_norm(&buf[..=n / 2], n, mean, 1e-3).to_bits()
            );
        }
        assert!(checked > 9000, "{checked}");
    }

    /// One workspace for transforms of lengths in any order (longer and shorter, the same
    /// one again) finds what a fresh planner and buffers find, bitwise.
    #[test]
    fn transforms_in_a_row_are_each_one_alone_bitwise() {
        let mut rng = crate::model::test_rng::XorShift(0xbb67_ae85_84ca_a73b);
        let mut work = Transforms::new();
        for n in [5001, 50_001, 1000, 4, 3, 2381, 50_001, 65_536, 777] {
            let f = 0.01 + 0.2 * rng.unit();
            let s: Vec<f64> = (0..n)
                .map(|i| 2.0 + (f * i as f64).sin() + 0.1 * rng.unit())
                .collect();
            let alone = dominant_frequency(&s, 1e-3);
            assert!(n < 4 || alone > 0.0);
            assert_eq!(work.dominant_frequency(&s, 1e-3).to_bits(), alone.to_bits());
        }
    }

    /// The eight-way extremes are the folds of `f64::max` and `f64::min`, bitwise: random
    /// slices of every length to 40 from values with repeats, zeros of both signs, NaN and
    /// infinities among them.
    #[test]
    fn largest_and_smallest_are_the_folds_bitwise() {
        let mut rng = crate::model::test_rng::XorShift(0x6a09_e667_f3bc_c908);
        let pool = [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1.5,
            -1.5,
            2.0,
            1e-300,
        ];
        let mut checked = 0;
        for len in 0..=40 {
            for _ in 0..300 {
                let v: Vec<f64> = (0..len)
                    .map(|_| match rng.below(4) {
                        0 => pool[rng.below(pool.len() as u64) as usize],
                        _ => rng.unit() * 4.0 - 2.0,
                    })
                    .collect();
                let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let min = v.iter().copied().fold(f64::INFINITY, f64::min);
                assert_eq!(largest(&v).to_bits(), max.to_bits(), "{v:?}");
                assert_eq!(smallest(&v).to_bits(), min.to_bits(), "{v:?}");
                checked += 1;
            }
        }
        assert_eq!(checked, 41 * 300);
    }

    #[test]
    fn cycles_from_block_extremes_match_the_series() {
        let dt = 0.001;
        let s: Vec<f64> = (0..20000)
            .map(|i| 2.0 + (std::f64::consts::TAU * 0.5 * i as f64 * dt).sin())
            .collect();
        let a = Cycles::new(&s, dt, 0.5);
        let b = Cycles::from_extremes(&s, &s, dt, 0.5);
        assert_eq!((a.n, &a.max, &a.min), (b.n, &b.max, &b.min));
        assert!((a.ssi_of(0..a.n, 2.0) - a.ssi(2.0)).abs() < 1e-15);
    }
}
