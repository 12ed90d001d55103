//! Drill-off test with the imposed-WOB drive: mean ROP against the mean weight on bit at
//! 60 and 120 r/min, 20-100 kN, DBTD with the defaults. Prints a Markdown table and draws
//! `docs/figures/drill_off.png` (or the path given as the first argument).
//!
//! `cargo run --release --example drill_off [-- FIGURE.png [DURATION_S]]`

use dbtd::model::{AxialDrive, Params, RPM, steady_rop};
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
    let mut curves: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for rpm in [60.0, 120.0] {
        let (mut xs, mut ys, mut steady) = (Vec::new(), Vec::new(), Vec::new());
        for &w0 in &weights {
            let p = Params {
                omega0: rpm * RPM,
                w0,
                ..base
            };
            let s = simulate(p, RunConfig::new(duration), None, |_| {})
                .map_err(|e| format!("{rpm} r/min, {w0} N: {e}"))?
                .summary;
            let v = steady_rop(&p) * 3600.0;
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
            steady.push(v);
        }
        curves.push((format!("{rpm} r/min"), xs.clone(), ys));
        let wk: Vec<f64> = weights.iter().map(|w| w * 1e-3).collect();
        curves.push((format!("{rpm} r/min, steady (no vibration)"), wk, steady));
    }
    let refs: Vec<(&str, &[f64], &[f64])> = curves
        .iter()
        .map(|(n, x, y)| (n.as_str(), x.as_slice(), y.as_slice()))
        .collect();
    dbtd::plot::plot_curves(
        &path,
        &format!(
            "Drill-off (imposed WOB, DBTD): the ROP stops rising at d_ac, F_z = {:.0} kN",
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
