//! Drill-off test with the imposed-WOB drive: mean ROP against the mean weight on bit at
//! 60 and 120 r/min, 20-100 kN, DBTD with the defaults. Prints a Markdown table and draws
//! `docs/figures/drill_off.png` (or the path given as the first argument).
//!
//! `cargo run --release --example drill_off [-- FIGURE.png [DURATION_S]]`

use dbtd::model::{AxialDrive, Params, RPM, steady_rop};
use dbtd::plot::Curve;
use dbtd::run::{RunConfig, simulate};
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "docs/figures/drill_off.png".into()),
    );
    let duration: f64 = match args.next() {
        Some(d) => d
            .parse()
            .map_err(|_| format!("duration {d:?} is not a number"))?,
        None => 60.0,
    };
    let weights: Vec<f64> = (2..=10).map(|k| k as f64 * 10e3).collect();
    let base = Params {
        axial_drive: AxialDrive::Wob,
        ..Params::default()
    };
    // The weight the cutting carries at the depth-of-cut limit d_ac: F_z(d_ac).
    let fz_limit = {
        let (p, d) = (&base, base.d_ac);
        p.n_blades as f64 * (p.zeta * p.eps * p.r * d + p.r * (p.kappa * d).min(p.l_am) * p.sigma)
    };
    println!("Drill-off, DBTD, imposed WOB, {duration} s, summary over the second half");
    println!(
        "F_z at the depth-of-cut limit d_ac: {:.1} kN",
        fz_limit * 1e-3
    );
    println!();
    println!(
        "| r/min | W0 kN | mean WOB kN | ROP m/h | steady ROP m/h | mm/rev | MSE MPa | stuck % | SSI | settled |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    // Every case, run on all cores; a case that fails (the lateral motion leaving the hole)
    // is reported and left out of the curve.
    let cases: Vec<(f64, f64)> = [60.0, 120.0]
        .iter()
        .flat_map(|&rpm| weights.iter().map(move |&w| (rpm, w)))
        .collect();
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<Result<dbtd::run::Summary, String>>>> =
        cases.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&(rpm, w0)) = cases.get(i) else {
                        break;
                    };
                    let p = Params {
                        omega0: rpm * RPM,
                        w0,
                        ..base
                    };
                    let r = simulate(p, RunConfig::new(duration), None, |_| {})
                        .map(|run| run.summary)
                        .map_err(|e| e.to_string());
                    *results[i].lock().expect("no poisoned case") = Some(r);
                }
            });
        }
    });
    let mut curves: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for rpm in [60.0, 120.0] {
        let (mut xs, mut ys, mut steady) = (Vec::new(), Vec::new(), Vec::new());
        for (i, &(r, w0)) in cases.iter().enumerate() {
            if r != rpm {
                continue;
            }
            let p = Params {
                omega0: rpm * RPM,
                w0,
                ..base
            };
            let v = steady_rop(&p) * 3600.0;
            steady.push(v);
            let result = results[i].lock().expect("no poisoned case").take();
            let s = match result.expect("every case ran") {
                Ok(s) => s,
                Err(e) => {
                    println!(
                        "| {rpm} | {:.0} | failed: {} | | {v:.2} | | | | | |",
                        w0 * 1e-3,
                        e.split(':').next().unwrap_or(&e)
                    );
                    continue;
                }
            };
            println!(
                "| {rpm} | {:.0} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} | {:.2} | {:.3} | {} |",
                w0 * 1e-3,
                s.mean_wob_kn,
                s.mean_rop_m_per_h,
                v,
                s.mean_doc_mm_per_rev.unwrap_or(f64::NAN),
                s.mse_mpa.unwrap_or(f64::NAN),
                100.0 * s.stick_fraction,
                s.ssi,
                s.window_settled
            );
            xs.push(s.mean_wob_kn);
            ys.push(s.mean_rop_m_per_h);
        }
        curves.push((format!("{rpm} r/min"), xs, ys));
        let wk: Vec<f64> = weights.iter().map(|w| w * 1e-3).collect();
        curves.push((format!("{rpm} r/min, steady (no vibration)"), wk, steady));
    }
    let top = curves
        .iter()
        .flat_map(|c| c.2.iter().copied())
        .fold(0.0, f64::max);
    let limit = ([fz_limit * 1e-3; 2], [0.0, top]);
    let mut refs: Vec<Curve> = curves
        .iter()
        .enumerate()
        .map(|(i, (n, x, y))| Curve {
            name: n.as_str(),
            x,
            y,
            color: i / 2,
            dashed: i % 2 == 1,
        })
        .collect();
    refs.push(Curve {
        name: "F_z at the depth-of-cut limit d_ac",
        x: &limit.0,
        y: &limit.1,
        color: 4,
        dashed: true,
    });
    dbtd::plot::plot_curves(
        &path,
        &format!(
            "Drill-off (imposed WOB, DBTD, {duration} s): the ROP stops rising at d_ac, F_z = {:.0} kN",
            fz_limit * 1e-3
        ),
        "mean weight on bit [kN]",
        "mean rate of penetration [m/h]",
        &refs,
    )?;
    println!();
    println!("figure: {}", path.display());
    Ok(())
}
