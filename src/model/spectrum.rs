//! Dominant frequency of a series streamed one sample at a time, in memory that does not
//! grow with the series' length.
//!
//! Up to `cap` samples ([`SPECTRUM_CAP`] by default) the estimator keeps them all and
//! applies [`indices::dominant_frequency`] to the whole series: bitwise the result of that
//! function. Beyond, it averages the periodograms of cap-sample segments (Bartlett's form
//! of Welch's method: rectangular window, each segment's own mean removed, consecutive
//! segments without overlap, the last one ending at the series' end and so overlapping the
//! one before it by `cap - n mod cap` samples when `n` is not a multiple of `cap`). The
//! dominant-frequency rule of a single segment (largest bin but DC, parabola through it
//! and its neighbours) is applied to the square root of the mean periodogram, an
//! amplitude spectrum. The resolution is then one bin of a segment, 1 / (cap dt) Hz,
//! whatever the length; a segment that only carries round-off adds nothing.

use super::indices::{self, Transforms};
use std::cell::RefCell;
use std::rc::Rc;

/// Samples held per series by default: 2^16 (65.5 s at 1 kHz; 655 s of 10 ms blocks).
pub const SPECTRUM_CAP: usize = 1 << 16;

/// Streams samples in, gives the dominant frequency at the end.
pub struct StreamingSpectrum {
    /// Sample interval, s.
    dt: f64,
    /// Most samples held (the segment length).
    cap: usize,
    /// The first `cap` samples, then a ring of the latest `cap`.
    ring: Vec<f64>,
    /// Where the next sample goes once the ring is full.
    pos: usize,
    /// Samples pushed.
    count: u64,
    /// Sum of the samples pushed.
    sum: f64,
    /// Every sample pushed so far is `count` times this one, bitwise (a constant series
    /// so far, e.g. RGD's lateral speed): none is stored until another one comes, then
    /// they are stored as if pushed one by one.
    constant: Option<f64>,
    /// A constant series is held as such (else every sample is stored as it comes).
    hold_constant: bool,
    /// Sum of the periodograms of the completed segments, bins 0..=cap/2 (empty before the
    /// first).
    power: Vec<f64>,
    /// Segments in `power`, and of them those that carried signal.
    segments: u64,
    signal_segments: u64,
    /// The transforms (planner, buffer, scratch space), possibly shared with other
    /// estimators ([`StreamingSpectrum::sharing`]).
    work: Rc<RefCell<Transforms>>,
}

impl StreamingSpectrum {
    /// An estimator for samples every `dt` s, with room for `expected` of them up to
    /// [`SPECTRUM_CAP`].
    pub fn new(dt: f64, expected: u64) -> StreamingSpectrum {
        StreamingSpectrum::with_cap(dt, SPECTRUM_CAP, expected)
    }

    /// The same holding at most `cap` samples (at least 4).
    pub fn with_cap(dt: f64, cap: usize, expected: u64) -> StreamingSpectrum {
        let cap = cap.max(4);
        StreamingSpectrum {
            dt,
            cap,
            ring: Vec::with_capacity(expected.min(cap as u64) as usize),
            pos: 0,
            count: 0,
            sum: 0.0,
            constant: None,
            hold_constant: true,
            power: Vec::new(),
            segments: 0,
            signal_segments: 0,
            work: Rc::default(),
        }
    }

    /// The same transforming with `work`, which other estimators may share: one planner
    /// (a plan and its twiddles made once a length) and one buffer and scratch space for
    /// them all, whose pages are touched once.
    pub fn sharing(mut self, work: &Rc<RefCell<Transforms>>) -> StreamingSpectrum {
        self.work = Rc::clone(work);
        self
    }

    /// Adds the next sample.
    #[inline(always)]
    pub fn push(&mut self, v: f64) {
        if self.count == 0 && self.hold_constant {
            self.constant = Some(v);
        } else if let Some(c) = self.constant {
            if c.to_bits() != v.to_bits() {
                self.store_constant();
                self.store(v);
            }
        } else {
            self.store(v);
        }
        self.count += 1;
        self.sum += v;
    }

    /// Stores the constant series held so far, as if its samples came one by one.
    #[cold]
    fn store_constant(&mut self) {
        if let Some(c) = self.constant.take() {
            for _ in 0..self.count {
                self.store(c);
            }
        }
    }

    /// Stores the next sample in the ring.
    #[inline(always)]
    fn store(&mut self, v: f64) {
        if self.ring.len() < self.cap {
            self.ring.push(v);
        } else {
            if self.pos == 0 {
                // The ring holds one whole segment, in order, that is not yet counted.
                self.add_segment();
            }
            self.ring[self.pos] = v;
        }
        self.pos += 1;
        if self.pos == self.cap {
            self.pos = 0;
        }
    }

    /// Samples pushed so far.
    pub fn len(&self) -> u64 {
        self.count
    }

    /// Nothing pushed yet.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Bytes held for the samples and the summed periodogram (allocated capacity; the
    /// transforms' plans and buffers, which estimators may share, are not counted).
    pub fn memory_bytes(&self) -> usize {
        (self.ring.capacity() + self.power.capacity()) * std::mem::size_of::<f64>()
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> u64 {
        self.count
    }

    /// The dominant frequency of the series, Hz (0 if it is constant, only round-off or
    /// shorter than [`indices::MIN_SPECTRUM_SAMPLES`]); a series that fits the cap is transformed as a whole
    /// ([`Transforms::dominant_frequency`]).
    pub fn dominant_frequency(mut self) -> f64 {
        if let Some(c) = self.constant {
            // A constant series that fits the cap: what the whole-series rule finds of
            // it, without storing it, unless it carries more than round-off.
            let n = self.count as usize;
            if self.count <= self.cap as u64
                && (n < indices::MIN_SPECTRUM_SAMPLES
                    || self.dt.is_nan()
                    || self.dt <= 0.0
                    || indices::signal_mean_of(std::iter::repeat_n(c, n), n).is_none())
            {
                return 0.0;
            }
            self.store_constant();
        }
        if self.count <= self.cap as u64 {
            return self
                .work
                .borrow_mut()
                .dominant_frequency(&self.ring, self.dt);
        }
        if self.dt.is_nan() || self.dt <= 0.0 {
            return 0.0;
        }
        // The last segment: the latest cap samples, oldest first.
        self.add_segment();
        if self.signal_segments == 0 {
            return 0.0;
        }
        let segments = self.segments as f64;
        let mag: Vec<f64> = self.power.iter().map(|p| (p / segments).sqrt()).collect();
        let mean = self.sum / self.count as f64;
        indices::peak_frequency(&mag, self.cap, mean, self.dt)
    }

    /// Adds the periodogram of the ring's samples taken from `pos` on (oldest first).
    #[inline(never)]
    fn add_segment(&mut self) {
        self.segments += 1;
        let (newer, older) = self.ring.split_at(self.pos);
        let seg = older.iter().chain(newer).copied();
        let Some(mean) = indices::signal_mean_of(seg.clone(), self.cap) else {
            return;
        };
        let mut work = self.work.borrow_mut();
        let bins = work.transform(seg.map(|v| v - mean));
        if self.power.is_empty() {
            self.power = vec![0.0; self.cap / 2 + 1];
        }
        for (p, c) in self.power.iter_mut().zip(bins) {
            *p += c.norm_sqr();
        }
        self.signal_segments += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(n: usize, f: f64, dt: f64) -> impl Iterator<Item = f64> {
        (0..n).map(move |i| 3.0 + (std::f64::consts::TAU * f * i as f64 * dt).sin())
    }

    fn streamed(cap: usize, dt: f64, samples: impl Iterator<Item = f64>) -> f64 {
        let mut s = StreamingSpectrum::with_cap(dt, cap, 0);
        samples.for_each(|v| s.push(v));
        s.dominant_frequency()
    }

    #[test]
    fn a_series_that_fits_is_the_whole_series_rule_bitwise() {
        let dt = 1e-3;
        for n in [5, 1000, 1023, 1024] {
            let v: Vec<f64> = sine(n, 37.3, dt)
                .enumerate()
                .map(|(i, s)| s + 0.3 * (i as f64 * 0.7).cos())
                .collect();
            let whole = indices::dominant_frequency(&v, dt);
            assert!(whole > 0.0);
            assert_eq!(
                streamed(1024, dt, v.iter().copied()).to_bits(),
                whole.to_bits()
            );
        }
    }

    /// Estimators sharing one workspace, their samples interleaved, their segments
    /// completing in turn, find what each finds alone, bitwise.
    #[test]
    fn estimators_sharing_transforms_are_each_one_alone_bitwise() {
        let (dt, caps, n) = (1e-3, [1024, 1000, 4096], 5000);
        let series = |k: usize| {
            sine(n, 37.3 + 11.0 * k as f64, dt).map(move |v| v + 0.01 * (k as f64 + v).cos())
        };
        let work = Rc::new(RefCell::new(Transforms::new()));
        let mut shared: Vec<StreamingSpectrum> = caps
            .iter()
            .map(|&cap| StreamingSpectrum::with_cap(dt, cap, n as u64).sharing(&work))
            .collect();
        let mut samples: Vec<_> = (0..caps.len()).map(series).collect();
        for _ in 0..n {
            for (s, it) in shared.iter_mut().zip(samples.iter_mut()) {
                s.push(it.next().unwrap());
            }
        }
        for (k, s) in shared.into_iter().enumerate() {
            let alone = streamed(caps[k], dt, series(k));
            assert!(alone > 0.0);
            assert_eq!(
                s.dominant_frequency().to_bits(),
                alone.to_bits(),
                "cap {}",
                caps[k]
            );
        }
    }

    #[test]
    fn a_sine_over_several_segments_is_found_within_one_bin() {
        let (dt, cap) = (1e-3, 1024);
        let bin = 1.0 / (cap as f64 * dt);
        for f in [7.0, 37.3, 123.45, 401.9] {
            for n in [4 * cap, 5 * cap + 377] {
                let got = streamed(cap, dt, sine(n, f, dt));
                assert!((got - f).abs() <= bin, "f {f} n {n}: got {got}, bin {bin}");
            }
        }
    }

    /// Holding a constant series unstored gives what storing every sample gives, bitwise:
    /// constant series (zero, minus zero, others, NaN) of lengths below, at and beyond
    /// the cap, then tails that differ from the first sample (by one unit in the last
    /// place, by sign of zero, by a sine) and do or do not pass the cap.
    #[test]
    fn a_constant_series_held_unstored_is_the_stored_one_bitwise() {
        let (cap, dt) = (64, 1e-3);
        let run = |hold: bool, series: &[f64]| {
            let mut s = StreamingSpectrum::with_cap(dt, cap, series.len() as u64);
            s.hold_constant = hold;
            series.iter().for_each(|&v| s.push(v));
            let count = s.len();
            (count, s.dominant_frequency())
        };
        let mut cases = 0;
        for c in [0.0, -0.0, 2.5, 1e-300, f64::NAN] {
            for lead in [0, 1, 3, 4, 5, 63, 64, 65, 128, 199] {
                let tails: [Vec<f64>; 5] = [
                    vec![],
                    vec![f64::from_bits(c.to_bits() ^ 1)],
                    vec![-c, c, -c],
                    sine(10, 37.3, dt).collect(),
                    sine(150, 37.3, dt).map(|v| v * 1e-3 + c).collect(),
                ];
                for tail in &tails {
                    let series: Vec<f64> = std::iter::repeat_n(c, lead)
                        .chain(tail.iter().copied())
                        .collect();
                    let (a, b) = (run(true, &series), run(false, &series));
                    assert_eq!(a.0, b.0);
                    assert_eq!(
                        a.1.to_bits(),
                        b.1.to_bits(),
                        "c {c} lead {lead} tail {}",
                        tail.len()
                    );
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 250);
        // A constant series is found as none, and its samples are not stored.
        let mut s = StreamingSpectrum::with_cap(dt, cap, 1000);
        (0..1000).for_each(|_| s.push(0.0));
        assert!(s.ring.is_empty());
    }

    #[test]
    fn memory_does_not_grow_beyond_the_cap() {
        let cap = 256;
        let mut s = StreamingSpectrum::with_cap(1e-3, cap, 1 << 20);
        sine(10 * cap, 50.0, 1e-3).for_each(|v| s.push(v));
        let held = s.memory_bytes();
        assert!(held <= (cap + cap / 2 + 1) * 8, "{held}");
        sine(100 * cap, 50.0, 1e-3).for_each(|v| s.push(v));
        assert_eq!(s.memory_bytes(), held);
    }

    #[test]
    fn constant_and_round_off_series_have_no_frequency() {
        assert_eq!(streamed(64, 1e-3, std::iter::repeat_n(2.5, 1000)), 0.0);
        let wobble = (0..1000).map(|i| 2.5 + 1e-13 * (i % 2) as f64);
        assert_eq!(streamed(64, 1e-3, wobble), 0.0);
        assert_eq!(streamed(64, 0.0, sine(1000, 50.0, 1e-3)), 0.0);
    }
}
