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

/// Wall seconds for `seconds` more simulated time of an existing model.
fn time_more(m: &mut Model, seconds: f64) -> f64 {
    let steps = (seconds / m.params().dt).round() as u64;
    let t = Instant::now();
    for _ in 0..steps {
        m.step().unwrap();
    }
    t.elapsed().as_secs_f64()
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let sim = if quick { 5.0 } else { 20.0 };
    println!("== throughput: dt = 0.0002 s, s = 12, {sim} s simulated per case ==");
    println!(
        "{:<6} {:>6} {:>12} {:>14} {:>10} {:>6}",
        "model", "r/min", "ns/step", "x real time", "target", "met"
    );
    let mut default_120 = f64::NAN;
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
            if model == ModelKind::Dbtd && rpm == 120.0 {
                default_120 = wall * 1e9 / steps;
            }
            println!(
                "{:<6} {:>6} {:>12.1} {:>14.0} {:>10} {:>6}",
                format!("{model:?}"),
                rpm,
                wall * 1e9 / steps,
                sim / wall,
                target,
                if sim / wall >= target { "yes" } else { "no" }
            );
        }
    }

    println!(
        "\n== state independence (DBTD, s = 12): slow states against the 120 r/min default =="
    );
    println!(
        "{:<44} {:>10} {:>14} {:>8}",
        "state", "ns/step", "/ 120 default", "target"
    );
    let centred = Params {
        x0: 0.0,
        y0: 0.0,
        ..params(ModelKind::Dbtd, 120.0, 12)
    };
    let mut m = Model::new(centred).unwrap();
    let wall = time_more(&mut m, sim);
    let ns = wall * 1e9 / (sim / centred.dt);
    println!(
        "{:<44} {:>10.1} {:>14.2} {:>8}",
        "120 r/min, centred bit (every pass one circle)",
        ns,
        ns / default_120,
        "<= 1.5"
    );
    let p40 = params(ModelKind::Dbtd, 40.0, 12);
    let mut m = Model::new(p40).unwrap();
    m.advance(sim).unwrap();
    let wall = time_more(&mut m, sim);
    let ns = wall * 1e9 / (sim / p40.dt);
    println!(
        "{:<44} {:>10.1} {:>14.2} {:>8}",
        format!("40 r/min, stick-slip excursions after {sim} s"),
        ns,
        ns / default_120,
        "<= 1.5"
    );

    println!("\n== whole step against regeneration order s (DBTD, 120 r/min, {sim} s) ==");
    println!(
        "{:>4} {:>10} {:>12} {:>8}",
        "s", "ns/step", "/ fastest", "target"
    );
    let per_s: Vec<(u32, f64)> = [3u32, 12, 48]
        .iter()
        .map(|&s| {
            let p = params(ModelKind::Dbtd, 120.0, s);
            let (wall, _) = time_run(p, sim);
            (s, wall * 1e9 / (sim / p.dt))
        })
        .collect();
    let fastest = per_s.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    for (s, ns) in &per_s {
        println!(
            "{:>4} {:>10.1} {:>12.2} {:>8}",
            s,
            ns,
            ns / fastest,
            "<= 1.5"
        );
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
