//! The summary measures the settled regime: a deterministic start perturbation, a default
//! window after the transient, and indices that do not depend on the output sampling.

use dbtd::model::{Model, ModelKind, Params, RPM};
use dbtd::run::{RunConfig, Summary, simulate};

fn rgd(rpm: f64) -> Params {
    Params {
        model: ModelKind::Rgd,
        omega0: rpm * RPM,
        ..Params::default()
    }
}

fn summary(p: Params, cfg: RunConfig) -> Summary {
    simulate(p, cfg, None, |_| {}).expect("run").summary
}

/// Peak-to-peak bit speed over the first `seconds`, rad/s.
fn early_swing(p: Params, seconds: f64) -> f64 {
    let mut m = Model::new(p).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    while m.time() < seconds {
        m.step().unwrap();
        let w = m.state().kin.omega;
        lo = lo.min(w);
        hi = hi.max(w);
    }
    hi - lo
}

#[test]
fn perturbed_start_is_bitwise_reproducible_and_outweighs_round_off() {
    for p in [rgd(40.0), Params::default()] {
        let a = simulate(p, RunConfig::new(6.0), None, |_| {}).unwrap();
        let b = simulate(p, RunConfig::new(6.0), None, |_| {}).unwrap();
        assert_eq!(a.model.state(), b.model.state(), "{:?}", p.model);
        assert_eq!(a.summary.ssi.to_bits(), b.summary.ssi.to_bits());
        assert_eq!(
            a.summary.first_stick_s.map(f64::to_bits),
            b.summary.first_stick_s.map(f64::to_bits)
        );
    }
    // Without the kick the RGD model starts exactly at equilibrium and only round-off
    // perturbs it; with the default kick the swing in the first 2 s is the kick's.
    let none = early_swing(
        Params {
            omega_kick: 0.0,
            ..rgd(40.0)
        },
        2.0,
    );
    let kicked = early_swing(rgd(40.0), 2.0);
    assert!(none < 1e-6, "unperturbed swing {none} rad/s");
    assert!(
        kicked > 0.5 * Params::default().omega_kick,
        "kicked swing {kicked} rad/s"
    );
}

#[test]
fn default_window_excludes_a_growing_oscillation() {
    // RGD at 40 r/min: the stick-slip grows for about 45 s before the bit first sticks.
    let p = rgd(40.0);
    let s = summary(p, RunConfig::new(100.0));
    let onset = s.first_stick_s.expect("the bit sticks");
    assert!(onset > 30.0, "a late onset: first stick at {onset} s");
    assert!(s.window_start_s > onset, "window {} s", s.window_start_s);
    assert_eq!(s.window_end_s, 100.0);
    assert_eq!(s.window_rule, "second half of the run");
    assert!(
        s.window_settled && s.warnings.is_empty(),
        "{:?}",
        s.warnings
    );
    let settled = summary(p, RunConfig::new(100.0).with_window(65.0, 100.0));
    assert_eq!(settled.window_rule, "given");
    assert!(
        (s.ssi - settled.ssi).abs() < 0.03 * settled.ssi,
        "default window SSI {} against {} over 65-100 s",
        s.ssi,
        settled.ssi
    );
    assert!((s.stick_fraction - settled.stick_fraction).abs() < 0.1 * settled.stick_fraction);
    // A window that takes in the growth (the old first-quarter rule) reads far less.
    let early = summary(p, RunConfig::new(100.0).with_window(10.0, 100.0));
    assert!(
        early.ssi < 0.9 * settled.ssi,
        "{} vs {}",
        early.ssi,
        settled.ssi
    );
    // A run too short to settle says so.
    let short = summary(p, RunConfig::new(60.0));
    assert!(!short.window_settled);
    assert!(
        short.warnings[0].contains("not settled"),
        "{:?}",
        short.warnings
    );
}

#[test]
fn given_window_is_refused_outside_the_run() {
    for (a, b) in [(5.0, 5.0), (-1.0, 4.0), (3.0, f64::NAN)] {
        let r = simulate(
            rgd(40.0),
            RunConfig::new(10.0).with_window(a, b),
            None,
            |_| {},
        );
        let e = r.err().expect("refused").to_string();
        assert!(e.contains("summary window"), "{e}");
    }
}

#[test]
fn indices_do_not_depend_on_the_sampling() {
    // Both runs stick in their window: RGD over 50-100 s, DBTD over 15-30 s.
    for (p, duration) in [(rgd(40.0), 100.0), (Params::default(), 30.0)] {
        let fine = summary(p, RunConfig::new(duration));
        let mut cfg = RunConfig::new(duration);
        cfg.sample_interval = 0.1;
        let coarse = summary(p, cfg);
        assert!(fine.stick_fraction > 0.0, "{:?} sticks", p.model);
        let pairs = [
            ("stick_fraction", fine.stick_fraction, coarse.stick_fraction),
            ("ssi", fine.ssi, coarse.ssi),
            ("ssfi", fine.ssfi, coarse.ssfi),
            ("lvii", fine.lvii, coarse.lvii),
            ("f_torsional_hz", fine.f_torsional_hz, coarse.f_torsional_hz),
            ("mean_depth_mm", fine.mean_depth_mm, coarse.mean_depth_mm),
            ("mean_wob_kn", fine.mean_wob_kn, coarse.mean_wob_kn),
            ("whirl_turns", fine.whirl_turns, coarse.whirl_turns),
            ("max_lateral_mm", fine.max_lateral_mm, coarse.max_lateral_mm),
        ];
        for (name, a, b) in pairs {
            assert_eq!(a.to_bits(), b.to_bits(), "{:?} {name}: {a} vs {b}", p.model);
        }
        assert_eq!(fine.contact_events, coarse.contact_events);
        assert_eq!(fine.whirl, coarse.whirl);
    }
}

#[test]
fn whirl_is_a_rate_over_the_window() {
    let s = summary(Params::default(), RunConfig::new(20.0));
    let window = s.window_end_s - s.window_start_s;
    assert!((s.whirl_rate_turns_per_s * window - s.whirl_turns).abs() < 1e-9);
}
