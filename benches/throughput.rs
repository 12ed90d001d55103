//! Throughput and scaling of the physics core (one core). Prints figures; run with
//! `cargo bench --bench throughput` (add `-- quick` for a shorter run).

use dbtd::model::{Model, ModelKind, Params, RPM};
use std::hint::black_box;
use std::time::Instant;

fn params(model: ModelKind, rpm: f64, s: u32) -> Params {
    Params {
        model,
        omega0: rpm * RPM,
        regen_order: s,
        ..Params::default()
    }
}

/// Wall seconds to simulate `seconds` from a fresh model (construction excluded).
fn time_run(p: Params, seconds: f64) -> (f64, Model) {
    let mut m = Model::new(p).unwrap();
    let steps = (seconds / p.dt).round() as u64;
    let t = Instant::now();
    for _ in 0..steps {
        m.step().unwrap();
    }
    (t.elapsed().as_secs_f64(), m)
}

fn peak_rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM")).map(|l| {
                l.split_whitespace()
                    .nth(1)
                    .unwrap_or("0")
                    .parse()
                    .unwrap_or(0)
            })
        })
        .unwrap_or(0)
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let sim = if quick { 5.0 } else { 20.0 };
    println!("== throughput: dt = 0.0002 s, s = 12, {sim} s simulated per case ==");
    println!(
        "{:<6} {:>6} {:>12} {:>14} {:>10}",
        "model", "r/min", "ns/step", "x real time", "target"
    );
    for model in [ModelKind::Dbtd, ModelKind::Rgd] {
        for rpm in [40.0, 120.0, 270.0] {
            let p = params(model, rpm, 12);
            let (wall, _) = time_run(p, sim);
            let steps = sim / p.dt;
            let target = if model == ModelKind::Dbtd {
                1000.0
            } else {
                5000.0
            };
            println!(
                "{:<6} {:>6} {:>12.1} {:>14.0} {:>10}",
                format!("{model:?}"),
                rpm,
                wall * 1e9 / steps,
                sim / wall,
                target
            );
        }
    }

    println!("\n== scaling with simulated time: DBTD, 120 r/min ==");
    println!(
        "{:>10} {:>10} {:>14} {:>16} {:>14}",
        "sim [s]", "wall [s]", "ns/step", "model [bytes]", "peak RSS [KiB]"
    );
    let lengths: &[f64] = if quick {
        &[10.0, 100.0]
    } else {
        &[10.0, 100.0, 1000.0]
    };
    for &len in lengths {
        let p = params(ModelKind::Dbtd, 120.0, 12);
        let (wall, m) = time_run(p, len);
        println!(
            "{:>10} {:>10.3} {:>14.1} {:>16} {:>14}",
            len,
            wall,
            wall * 1e9 / (len / p.dt),
            m.memory_bytes(),
            peak_rss_kib()
        );
    }

    println!(
        "\n== lateral depth query against regeneration order s (DBTD, 120 r/min, after 5 s) =="
    );
    println!(
        "{:>4} {:>16} {:>18} {:>16} {:>12}",
        "s", "indexed [ns]", "brute force [ns]", "window segs", "ns/step"
    );
    for s in [3u32, 12, 48] {
        let p = params(ModelKind::Dbtd, 120.0, s);
        let (wall, m) = time_run(p, 5.0);
        let kin = m.state().kin;
        let lat = m.bit_rock().lateral().unwrap();
        let e = [kin.theta.cos(), kin.theta.sin()];
        let reps = 20_000;
        let t = Instant::now();
        let mut acc = 0.0;
        for i in 0..reps {
            let th = kin.theta + (i % 64) as f64 * 1e-4;
            acc += lat.depth([kin.x, kin.y], black_box(th), e, kin.theta);
        }
        let fast = t.elapsed().as_secs_f64() * 1e9 / reps as f64;
        let reps_b = 200;
        let t = Instant::now();
        for i in 0..reps_b {
            let th = kin.theta + (i % 64) as f64 * 1e-4;
            acc += lat.depth_brute([kin.x, kin.y], black_box(th), e);
        }
        let slow = t.elapsed().as_secs_f64() * 1e9 / reps_b as f64;
        black_box(acc);
        println!(
            "{:>4} {:>16.1} {:>18.0} {:>16} {:>12.1}",
            s,
            fast,
            slow,
            lat.window_segments(),
            wall * 1e9 / (5.0 / p.dt)
        );
    }
}
