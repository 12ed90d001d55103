//! The lateral depths of cut (Eqs. 12-16) of recorded runs against an oracle with its own,
//! plainly written geometry: the blade-tip trajectories rebuilt from the recorded motion,
//! every trajectory curve of the window sampled on the bins' rays and every wall curve
//! scanned (each met by bisection). Nothing of `src/model/lateral.rs` is shared but the
//! public query.
//!
//! The rule, as docs/model.md states it: every G-th rotation-angle node is a lateral node
//! (G = 16 when `angular_nodes` is a multiple of 16 of at least 128). At every lateral node k the bit
//! crosses, blade j's tip is recorded at `C_k + (r - e_kj) (cos, sin)(k delta + 2 pi j / N)`,
//! C_k the bit centre at the crossing (linear in angle within the step), e_kj the blade's
//! penetration beyond d_lc during that step. Between the tips of nodes k and k + G blade j's
//! trajectory is the parabola through them that bulges away from the bit centre by the
//! sagitta of the tip's circle (when the two pull-backs are equal and the centre fixed; in
//! general by that fraction of their chord). Blade i's window holds the segments (k, k + G)
//! of every blade with `k_now - lag_max <= k` and `k + G <= k_now - lag_min`,
//! `k_now = floor(theta / delta)`, `lag_min` = half a blade spacing, `lag_max` = s blade
//! spacings plus a half. The hole's polar angle is cut into `M = angular_nodes / G` bins,
//! bin b's ray at polar angle `b G delta`; the wall at bin b is the largest distance
//! from the axis at which a window segment's curve crosses that ray. Between the points of two
//! consecutive bins the wall is the parabola through them that bulges away from the axis by
//! the sagitta of a circle through them (when the two walls are equal; in general by that
//! fraction of the chord): no sag for a round hole. The depth of a blade whose ray leaves the
//! centre c along e is `r - rho`, rho the farthest point where the ray meets the wall;
//! minus infinity where it meets none. Before the start every centre sat on the hole axis.
//! With blade angles (blade j at the node nearest its angle, `2 pi j / N` replaced by that
//! node's angle) the window is blade i's own: `lag_min` half its leading gap (to the next
//! blade ahead), `lag_max` the sum of the s leading gaps from blade i on plus half the next
//! one.

use dbtd::model::{Kinematics, MAX_BLADES, Model, Params, RPM};
use std::f64::consts::TAU;

/// Blade tips at every node from `first` on, rebuilt from the motion.
struct Trajectories {
    r: f64,
    n: usize,
    delta: f64,
    /// Angle of each blade from the first, rad.
    angles: Vec<f64>,
    /// Each blade's window (lag_min, lag_max), nodes.
    windows: Vec<(i64, i64)>,
    first: i64,
    /// Tips of the blades at node `first + i`.
    tips: Vec<[[f64; 2]; MAX_BLADES]>,
    /// Rotation-angle nodes per lateral node.
    stride: i64,
    /// Unit vectors of the bins' rays.
    rays: Vec<[f64; 2]>,
}

impl Trajectories {
    fn new(m: &Model) -> Trajectories {
        let p = m.params();
        let per_rev = p.angular_nodes as i64;
        let per_blade = per_rev / p.n_blades as i64;
        let delta = TAU / per_rev as f64;
        let stride = [16, 8, 4, 2, 1]
            .into_iter()
            .find(|g| per_rev % g == 0 && (*g < 16 || per_rev / g >= 8))
            .unwrap();
        let n = p.n_blades as usize;
        let given = p.blade_angles_deg[1..n].iter().any(|&a| a != 0.0);
        let nodes: Vec<i64> = (0..n)
            .map(|j| {
                if given {
                    (p.blade_angles_deg[j] * per_rev as f64 / 360.0).round() as i64
                } else {
                    j as i64 * per_blade
                }
            })
            .collect();
        let angles = (0..n)
            .map(|j| {
                if given {
                    nodes[j] as f64 * delta
                } else {
                    TAU * j as f64 / n as f64
                }
            })
            .collect();
        let gap = |j: usize| {
            let j = j % n;
            if j + 1 < n {
                nodes[j + 1] - nodes[j]
            } else {
                per_rev - nodes[j]
            }
        };
        let s = p.regen_order as usize;
        let windows: Vec<(i64, i64)> = (0..n)
            .map(|i| {
                let passes: i64 = (i..i + s).map(gap).sum();
                ((gap(i) / 2).max(1), passes + gap(i + s) / 2)
            })
            .collect();
        let widest = windows.iter().map(|w| w.1).max().unwrap();
        let k0 = (m.state().kin.theta / delta).floor() as i64;
        let mut t = Trajectories {
            r: p.r,
            n,
            delta,
            angles,
            windows,
            first: k0 - widest - 8,
            tips: Vec::new(),
            stride,
            rays: (0..per_rev / stride)
                .map(|b| {
                    let a = (b * stride) as f64 * delta;
                    [a.cos(), a.sin()]
                })
                .collect(),
        };
        for k in t.first..=k0 {
            t.put(k, [0.0, 0.0], &[0.0; MAX_BLADES]);
        }
        t
    }

    fn put(&mut self, k: i64, centre: [f64; 2], pull: &[f64; MAX_BLADES]) {
        let mut tips = [[0.0; 2]; MAX_BLADES];
        for (j, tip) in tips.iter_mut().enumerate().take(self.n) {
            let angle = k as f64 * self.delta + self.angles[j];
            let reach = self.r - pull[j];
            *tip = [
                centre[0] + reach * angle.cos(),
                centre[1] + reach * angle.sin(),
            ];
        }
        let i = (k - self.first) as usize;
        if i == self.tips.len() {
            self.tips.push(tips);
        } else {
            // A node crossed again (only after a backward rotation): the last crossing wins.
            self.tips[i] = tips;
        }
    }

    /// The bit went from `a` to `b` in one step with the penetrations `pull`.
    fn record(&mut self, a: &Kinematics, b: &Kinematics, pull: &[f64; MAX_BLADES]) {
        let ka = (a.theta / self.delta).floor() as i64;
        let kb = (b.theta / self.delta).floor() as i64;
        assert!(kb >= ka, "these runs turn forwards only");
        for k in ka + 1..=kb {
            let s = ((k as f64 * self.delta - a.theta) / (b.theta - a.theta)).clamp(0.0, 1.0);
            let c = [a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)];
            self.put(k, c, pull);
        }
    }

    fn tip(&self, k: i64, j: usize) -> [f64; 2] {
        self.tips[(k - self.first) as usize][j]
    }

    /// Lateral depth of blade `blade`'s ray from `c` along `e` with the bit at angle `theta`.
    fn depth(&self, c: [f64; 2], theta: f64, e: [f64; 2], blade: usize) -> f64 {
        let k_now = (theta / self.delta).floor() as i64;
        let (lag_min, lag_max) = self.windows[blade];
        let g = self.stride;
        let m = self.rays.len();
        let width = g as f64 * self.delta;
        // A circle's sagitta over its chord between two bins, R (1 - cos h) / (2 R sin h),
        // h half a bin, is the parabola's bulge at its middle over a quarter of its chord:
        // for the wall between two bins' rays about the axis and for a trajectory between
        // two tips G nodes apart about the bit centre alike.
        let h = 0.5 * width;
        let bulge = 4.0 * (1.0 - h.cos()) / (2.0 * h.sin());
        // The wall at each bin: the farthest crossing of a window segment's curve with its
        // ray (from the axis).
        let mut wall = vec![f64::NEG_INFINITY; m];
        for k in k_now - lag_max..=k_now - lag_min - g {
            if k.rem_euclid(g) != 0 {
                continue;
            }
            for j in 0..self.n {
                let (p, q) = (self.tip(k, j), self.tip(k + g, j));
                let bin = |t: [f64; 2]| t[1].atan2(t[0]).rem_euclid(TAU) / width;
                let (a, mut b) = (bin(p), bin(q));
                if b < a - m as f64 / 2.0 {
                    b += m as f64;
                } else if b > a + m as f64 / 2.0 {
                    b -= m as f64;
                }
                let (lo, hi) = (a.min(b).floor() as i64 - 1, a.max(b).ceil() as i64 + 1);
                for i in lo..=hi {
                    let i = i.rem_euclid(m as i64) as usize;
                    if let Some(t) = curve_crossing([0.0, 0.0], self.rays[i], p, q, bulge) {
                        wall[i] = wall[i].max(t);
                    }
                }
            }
        }
        let mut farthest = f64::NEG_INFINITY;
        for i in 0..m {
            let i1 = (i + 1) % m;
            if wall[i] == f64::NEG_INFINITY || wall[i1] == f64::NEG_INFINITY {
                continue;
            }
            let (v, w) = (self.rays[i], self.rays[i1]);
            let p = [wall[i] * v[0], wall[i] * v[1]];
            let q = [wall[i1] * w[0], wall[i1] * w[1]];
            if let Some(rho) = curve_crossing(c, e, p, q, bulge) {
                farthest = farthest.max(rho);
            }
        }
        self.r - farthest
    }
}

/// The farthest point where `c + rho e` (rho > 0) meets the curve from `p` to `q` that lies
/// `kappa u (1 - u) |q - p|` beyond their chord at its point `p + u (q - p)`, u in [0, 1],
/// on the side of the chord turned a quarter turn clockwise (away from the axis, or from
/// the bit centre, for q counter-clockwise of p). The side of the ray the curve's point lies on is a quadratic in u:
/// [0, 1] is cut where it turns (found from its values at 0, 1/2 and 1), and each piece
/// whose ends lie on opposite sides is bisected until u no longer changes.
fn curve_crossing(c: [f64; 2], e: [f64; 2], p: [f64; 2], q: [f64; 2], kappa: f64) -> Option<f64> {
    let w = [q[0] - p[0], q[1] - p[1]];
    // Quarter turn clockwise: away from the axis for q counter-clockwise of p.
    let out = [w[1], -w[0]];
    let point = |u: f64| {
        let b = kappa * u * (1.0 - u);
        [
            p[0] + u * w[0] + b * out[0] - c[0],
            p[1] + u * w[1] + b * out[1] - c[1],
        ]
    };
    let side = |u: f64| {
        let x = point(u);
        e[0] * x[1] - e[1] * x[0]
    };
    let along = |u: f64| {
        let x = point(u);
        x[0] * e[0] + x[1] * e[1]
    };
    // side(u) = a u^2 + b u + side(0); it turns at -b / (2 a).
    let a = 2.0 * (side(0.0) - 2.0 * side(0.5) + side(1.0));
    let b = side(1.0) - side(0.0) - a;
    let turn = -b / (2.0 * a);
    let cuts = if turn > 0.0 && turn < 1.0 {
        vec![0.0, turn, 1.0]
    } else {
        vec![0.0, 1.0]
    };
    let mut farthest: Option<f64> = None;
    for piece in cuts.windows(2) {
        let (mut lo, mut hi) = (piece[0], piece[1]);
        let (s_lo, s_hi) = (side(lo), side(hi));
        let u = if s_lo == 0.0 {
            lo
        } else if s_hi == 0.0 {
            hi
        } else if (s_lo > 0.0) == (s_hi > 0.0) {
            continue;
        } else {
            loop {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break mid;
                }
                if (side(mid) > 0.0) == (s_lo > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        };
        let rho = along(u);
        if rho > 0.0 {
            farthest = Some(farthest.map_or(rho, |f| f.max(rho)));
        }
    }
    farthest
}

fn agree(have: f64, want: f64) -> bool {
    have == want || (have - want).abs() <= 1e-9
}

#[test]
fn lateral_depths_match_an_independent_oracle() {
    let unequal = [0.0, 85.0, 180.0, 275.0];
    for (rpm, s, angles) in [
        (40.0, 12, None),
        (120.0, 3, None),
        (270.0, 48, None),
        (120.0, 3, Some(unequal)),
        (270.0, 12, Some(unequal)),
    ] {
        let mut p = Params {
            regen_order: s,
            omega0: rpm * RPM,
            ..Params::default()
        };
        if let Some(a) = angles {
            p.blade_angles_deg[..4].copy_from_slice(&a);
        }
        let mut m = Model::new(p).unwrap();
        let n = p.n_blades as usize;
        let mut oracle = Trajectories::new(&m);
        let (mut compared, mut touching, mut walls) = (0, 0, 0);
        let steps = (3.0 / p.dt).round() as u64;
        for i in 1..=steps {
            let before = m.state().kin;
            let pull = m.contact().pull;
            m.step().unwrap();
            let kin = m.state().kin;
            oracle.record(&before, &kin, &pull);
            if i % 50 != 0 {
                continue;
            }
            let d_l = m.outputs().d_l;
            let history = m.bit_rock().lateral().expect("lateral cutting is on");
            for (b, &depth) in d_l.iter().enumerate().take(n) {
                let phi = kin.theta + oracle.angles[b];
                let e = [phi.cos(), phi.sin()];
                // The blade at the bit's own centre, as the model evaluates it.
                let want = oracle.depth([kin.x, kin.y], kin.theta, e, b);
                assert!(
                    agree(depth, want),
                    "{rpm} r/min s={s} t={}: blade {b} depth {depth} m, oracle {want} m",
                    m.time()
                );
                // The same ray from the hole axis (a centred bit) through the public query.
                let centred = history.depth([0.0, 0.0], kin.theta, e, phi, b);
                let want_centred = oracle.depth([0.0, 0.0], kin.theta, e, b);
                assert!(
                    agree(centred, want_centred),
                    "{rpm} r/min s={s} t={}: centred ray {b}: {centred} m, oracle {want_centred} m",
                    m.time()
                );
                compared += 2;
                touching += (want > 0.0) as u32;
                walls += want_centred.is_finite() as u32;
            }
        }
        eprintln!(
            "{rpm} r/min s={s} angles {angles:?}: {compared} depths compared, {touching} in contact"
        );
        assert!(
            compared > 1000 && touching > 10 && walls > 100,
            "{rpm} r/min: {compared} comparisons, {touching} in contact, {walls} walls"
        );
    }
}
