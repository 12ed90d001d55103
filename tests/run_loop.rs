//! The run loop's summary (window found before the loop, stretches before, in and after
//! it, per step only what the summary needs) equals, bitwise, the per-step definitions:
//! every point's time tested against the window, every window point's state and loads
//! accumulated, every sample instant's speeds kept, then the library's spectrum, cycle
//! and winding rules applied to those series.

use dbtd::model::indices::{Cycles, Winding, dominant_frequency};
use dbtd::model::{M_PER_H, Model, ModelKind, Params, RPM};
use dbtd::run::{MAX_EXTREME_BLOCKS, RunConfig, SPECTRUM_BLOCK, Summary, simulate};

/// The summary's fields from the loop, by the definitions.
#[derive(Default)]
struct Reference {
    first_stick: Option<f64>,
    first: Option<(f64, f64, f64, u64)>,
    last: Option<(f64, f64, f64, u64)>,
    fz: f64,
    tb: f64,
    load_steps: u64,
    points: u64,
    stuck: u64,
    stuck_lateral: u64,
    depth: f64,
    r2_max: f64,
    winding: Winding,
    max: Vec<f64>,
    min: Vec<f64>,
    means: Vec<f64>,
    vz: Vec<f64>,
    vx: Vec<f64>,
}

fn reference(p: Params, cfg: RunConfig) -> Reference {
    let mut m = Model::new(p).unwrap();
    let dt = p.dt;
    let every = ((cfg.sample_interval / dt).round() as u64).max(1);
    let total = (cfg.duration / dt).round() as u64;
    let (w_start, w_end) = (cfg.window_start, cfg.window_end.min(cfg.duration));
    let tol = 1e-6 * dt;
    let in_window = |t: f64| t + tol >= w_start && t <= w_end + tol;
    let window_points = ((w_end - w_start) / dt).round() as u64 + 1;
    let extreme_steps = window_points.div_ceil(MAX_EXTREME_BLOCKS).max(1);
    let spectrum_steps = ((SPECTRUM_BLOCK / dt).round() as u64).max(1);
    let mut r = Reference::default();
    let (mut block, mut mean) = ((f64::NEG_INFINITY, f64::INFINITY, 0), (0.0, 0));
    let mut was_in = false;
    for i in 0..=total {
        if i > 0 {
            m.step().unwrap();
        }
        let t = m.time();
        let k = m.state().kin;
        if r.first_stick.is_none() && k.omega == 0.0 {
            r.first_stick = Some(t);
        }
        let now_in = in_window(t);
        if now_in {
            let point = (t, k.z, k.theta, m.contact_events());
            r.first.get_or_insert(point);
            r.last = Some(point);
            if was_in {
                let l = m.applied_loads();
                r.fz += l.fz;
                r.tb += l.tb;
                r.load_steps += 1;
            }
            r.points += 1;
            r.stuck += (k.omega == 0.0) as u64;
            r.stuck_lateral += m.stuck_lateral() as u64;
            let d = m.contact().d_a[0];
            r.depth += if d > 0.0 { d } else { 0.0 };
            let r2 = k.x * k.x + k.y * k.y;
            if r2 > r.r2_max {
                r.r2_max = r2;
            }
            r.winding.push(k.x, k.y);
            block = (block.0.max(k.omega), block.1.min(k.omega), block.2 + 1);
            if block.2 == extreme_steps {
                r.max.push(block.0);
                r.min.push(block.1);
                block = (f64::NEG_INFINITY, f64::INFINITY, 0);
            }
            mean = (mean.0 + k.omega, mean.1 + 1);
            if mean.1 == spectrum_steps {
                r.means.push(mean.0 / mean.1 as f64);
                mean = (0.0, 0);
            }
            if i % every == 0 {
                r.vz.push(k.vz);
                r.vx.push(k.vx);
            }
        }
        was_in = now_in;
    }
    if block.2 > 0 {
        r.max.push(block.0);
        r.min.push(block.1);
    }
    r
}

fn check(p: Params, cfg: RunConfig) {
    let s: Summary = simulate(p, cfg, None, |_| {}).unwrap().summary;
    let r = reference(p, cfg);
    let dt = p.dt;
    let (t0, z0, th0, e0) = r.first.unwrap();
    let (t1, z1, th1, e1) = r.last.unwrap();
    let window = t1 - t0;
    let loads = r.load_steps.max(1) as f64;
    let points = r.points.max(1) as f64;
    let every = ((cfg.sample_interval / dt).round() as u64).max(1) as f64;
    let window_points =
        ((cfg.window_end.min(cfg.duration) - cfg.window_start) / dt).round() as u64 + 1;
    let extreme_steps = window_points.div_ceil(MAX_EXTREME_BLOCKS).max(1);
    let f_t = dominant_frequency(&r.means, (SPECTRUM_BLOCK / dt).round() * dt);
    let cycles = Cycles::from_extremes(&r.max, &r.min, extreme_steps as f64 * dt, f_t);
    let pairs = [
        ("window_start_s", s.window_start_s, t0),
        ("window_end_s", s.window_end_s, t1),
        (
            "first_stick_s",
            s.first_stick_s.unwrap_or(-1.0),
            r.first_stick.unwrap_or(-1.0),
        ),
        (
            "mean_rop_m_per_h",
            s.mean_rop_m_per_h,
            (z1 - z0) / window / M_PER_H,
        ),
        ("mean_rpm", s.mean_rpm, (th1 - th0) / window / RPM),
        ("mean_wob_kn", s.mean_wob_kn, r.fz / loads * 1e-3),
        ("mean_tob_knm", s.mean_tob_knm, r.tb / loads * 1e-3),
        ("mean_depth_mm", s.mean_depth_mm, r.depth / points * 1e3),
        ("stick_fraction", s.stick_fraction, r.stuck as f64 / points),
        (
            "lateral_stick_fraction",
            s.lateral_stick_fraction,
            r.stuck_lateral as f64 / points,
        ),
        ("max_lateral_mm", s.max_lateral_mm, r.r2_max.sqrt() * 1e3),
        ("whirl_turns", s.whirl_turns, r.winding.turns()),
        ("f_torsional_hz", s.f_torsional_hz, f_t),
        ("ssi", s.ssi, cycles.ssi(p.omega0)),
        ("ssfi", s.ssfi, cycles.ssfi()),
        (
            "f_axial_hz",
            s.f_axial_hz,
            dominant_frequency(&r.vz, every * dt),
        ),
        (
            "f_lateral_hz",
            s.f_lateral_hz,
            dominant_frequency(&r.vx, every * dt),
        ),
    ];
    for (name, got, want) in pairs {
        assert_eq!(got.to_bits(), want.to_bits(), "{name}: {got} != {want}");
    }
    assert_eq!(s.contact_events, e1 - e0);
    assert_eq!(s.whirl, r.winding.classify(p.omega0));
    assert!(
        s.ssi > 0.0 && s.f_axial_hz > 0.0,
        "a case without stick-slip checks little"
    );
}

fn params(model: ModelKind, rpm: f64) -> Params {
    Params {
        model,
        omega0: rpm * RPM,
        ..Params::default()
    }
}

#[test]
fn rgd_summaries_are_the_per_step_definitions() {
    // Blocks of one step (a 40 s window), then of two (a 60 s window).
    check(params(ModelKind::Rgd, 40.0), RunConfig::new(80.0));
    check(params(ModelKind::Rgd, 120.0), RunConfig::new(120.0));
    // A window off the sample grid, ending before the run does, and one from the start.
    check(
        params(ModelKind::Rgd, 40.0),
        RunConfig::new(60.0).with_window(20.00037, 51.3),
    );
    check(
        params(ModelKind::Rgd, 60.0),
        RunConfig::new(30.0).with_window(0.0, 30.0),
    );
}

#[test]
fn dbtd_summaries_are_the_per_step_definitions() {
    check(params(ModelKind::Dbtd, 120.0), RunConfig::new(12.0));
    check(
        params(ModelKind::Dbtd, 40.0),
        RunConfig::new(12.0).with_window(3.00011, 9.5),
    );
    let stick = Params {
        lateral_stick: true,
        ..params(ModelKind::Dbtd, 120.0)
    };
    check(stick, RunConfig::new(10.0).with_window(2.0, 10.0));
}
