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

/// A timed stretch of simulation: wall seconds, internal steps taken, and the error that
/// stopped it early (a runaway the parameters lead to), if one did. The figures are per
/// step actually taken, so a run that stops still reports its cost, marked as such.
struct Timed {
    wall: f64,
    steps: u64,
    stopped: Option<String>,
}

impl Timed {
    /// Wall time per internal step, ns.
    fn ns(&self) -> f64 {
        self.wall * 1e9 / self.steps.max(1) as f64
    }

    /// Simulated seconds per wall second at internal step `dt`.
    fn real_time(&self, dt: f64) -> f64 {
        self.steps as f64 * dt / self.wall
    }

    /// A note for the table when the run stopped early.
    fn note(&self) -> String {
        self.stopped
            .as_ref()
            .map(|e| format!("  (stopped early: {e})"))
            .unwrap_or_default()
    }
}

/// Times `seconds` of simulation from a fresh model (construction excluded).
fn time_run(p: Params, seconds: f64) -> (Timed, Model) {
    let mut m = Model::new(p).unwrap();
    let timed = time_more(&mut m, seconds);
    (timed, m)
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

/// Times `seconds` more simulated time of an existing model.
fn time_more(m: &mut Model, seconds: f64) -> Timed {
    let total = (seconds / m.params().dt).round() as u64;
    let mut steps = 0;
    let mut stopped = None;
    let t = Instant::now();
    while steps < total {
        if let Err(e) = m.step() {
            stopped = Some(e.to_string());
            break;
        }
        steps += 1;
    }
    Timed {
        wall: t.elapsed().as_secs_f64(),
        steps,
        stopped,
    }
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
            let (run, _) = time_run(p, sim);
            let target = if model == ModelKind::Dbtd {
                1000.0
            } else {
                5000.0
            };
            if model == ModelKind::Dbtd && rpm == 120.0 {
                default_120 = run.ns();
            }
            let x = run.real_time(p.dt);
            println!(
                "{:<6} {:>6} {:>12.1} {:>14.0} {:>10} {:>6}{}",
                format!("{model:?}"),
                rpm,
                run.ns(),
                x,
                target,
                if x >= target { "yes" } else { "no" },
                run.note()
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
    let run = time_more(&mut m, sim);
    println!(
        "{:<44} {:>10.1} {:>14.2} {:>8}{}",
        "120 r/min, centred bit (every pass one circle)",
        run.ns(),
        run.ns() / default_120,
        "<= 1.5",
        run.note()
    );
    let p40 = params(ModelKind::Dbtd, 40.0, 12);
    let mut m = Model::new(p40).unwrap();
    m.advance(sim).unwrap();
    let run = time_more(&mut m, sim);
    println!(
        "{:<44} {:>10.1} {:>14.2} {:>8}{}",
        format!("40 r/min, stick-slip excursions after {sim} s"),
        run.ns(),
        run.ns() / default_120,
        "<= 1.5",
        run.note()
    );

    println!("\n== whole step against regeneration order s (DBTD, 120 r/min, {sim} s) ==");
    println!(
        "{:>4} {:>10} {:>12} {:>8}",
        "s", "ns/step", "/ fastest", "target"
    );
    let per_s: Vec<(u32, Timed)> = [3u32, 12, 48]
        .iter()
        .map(|&s| (s, time_run(params(ModelKind::Dbtd, 120.0, s), sim).0))
        .collect();
    let fastest = per_s.iter().map(|x| x.1.ns()).fold(f64::INFINITY, f64::min);
    for (s, run) in &per_s {
        println!(
            "{:>4} {:>10.1} {:>12.2} {:>8}{}",
            s,
            run.ns(),
            run.ns() / fastest,
            "<= 1.5",
            run.note()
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
        let (run, m) = time_run(p, len);
        println!(
            "{:>10} {:>10.3} {:>14.1} {:>16} {:>14}{}",
            len,
            run.wall,
            run.ns(),
            m.memory_bytes(),
            peak_rss_kib(),
            run.note()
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
        let (run, m) = time_run(p, 5.0);
        let kin = m.state().kin;
        let lat = m.bit_rock().lateral().unwrap();
        let e = [kin.theta.cos(), kin.theta.sin()];
        let reps = 20_000;
        let t = Instant::now();
        let mut acc = 0.0;
        for i in 0..reps {
            let th = kin.theta + (i % 64) as f64 * 1e-4;
            acc += lat.depth([kin.x, kin.y], black_box(th), e, kin.theta, 0);
        }
        let fast = t.elapsed().as_secs_f64() * 1e9 / reps as f64;
        let reps_b = 200;
        let t = Instant::now();
        for i in 0..reps_b {
            let th = kin.theta + (i % 64) as f64 * 1e-4;
            acc += lat.depth_brute([kin.x, kin.y], black_box(th), e, 0);
        }
        let slow = t.elapsed().as_secs_f64() * 1e9 / reps_b as f64;
        black_box(acc);
        println!(
            "{:>4} {:>16.1} {:>18.0} {:>16} {:>12.1}{}",
            s,
            fast,
            slow,
            lat.window_segments(),
            run.ns(),
            run.note()
        );
    }
}
