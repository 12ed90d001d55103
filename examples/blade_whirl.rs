//! Whirl of a four-bladed bit with equal and unequal blade spacing at 120 and 270 r/min:
//! the bit centre's orbit over the summary window (the second half of the run) for blades
//! at 0/90/180/270 and at 0/85/180/275 degrees (a run whose lateral motion runs away is
//! shown over its last ten seconds before it stopped). Prints a Markdown table and draws
//! `docs/figures/blade_whirl.png` (or the path given as the first argument).
//!
//! `cargo run --release --example blade_whirl [-- FIGURE.png [DURATION_S]]`

use dbtd::model::{MAX_BLADES, Params, RPM};
use dbtd::plot::{OrbitPanel, whirl_words};
use dbtd::run::{RunConfig, simulate};
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "docs/figures/blade_whirl.png".into()),
    );
    let duration: f64 = match args.next() {
        Some(d) => d
            .parse()
            .map_err(|_| format!("duration {d:?} is not a number"))?,
        None => 60.0,
    };
    let layouts: [(&str, [f64; 4]); 2] = [
        ("equal 0/90/180/270", [0.0, 90.0, 180.0, 270.0]),
        ("unequal 0/85/180/275", [0.0, 85.0, 180.0, 275.0]),
    ];
    let cases: Vec<(f64, usize)> = [120.0, 270.0]
        .iter()
        .flat_map(|&rpm| (0..layouts.len()).map(move |l| (rpm, l)))
        .collect();
    // Every case on its own thread (four cases), its samples kept as CSV for a run that
    // stops early.
    type Outcome = (Result<dbtd::run::Run, String>, Vec<u8>);
    let results: Vec<Outcome> = std::thread::scope(|scope| {
        let handles: Vec<_> = cases
            .iter()
            .map(|&(rpm, l)| {
                scope.spawn(move || {
                    let mut p = Params {
                        omega0: rpm * RPM,
                        ..Params::default()
                    };
                    p.blade_angles_deg = [0.0; MAX_BLADES];
                    p.blade_angles_deg[..4].copy_from_slice(&layouts[l].1);
                    let mut csv = Vec::new();
                    let r = simulate(p, RunConfig::new(duration), Some(&mut csv), |_| {})
                        .map_err(|e| e.to_string());
                    (r, csv)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("no case panics"))
            .collect()
    });
    println!("Whirl, DBTD, {duration} s, summary over the second half");
    println!();
    println!(
        "| r/min | blades | whirl | turns/s | f_lateral Hz | largest offset mm | LVII | stuck % |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut panels = Vec::new();
    for (&(rpm, l), (r, csv)) in cases.iter().zip(&results) {
        let run = match r {
            Ok(run) => run,
            Err(e) => {
                let stop = last_time(csv)?;
                let (_, x, y) = samples_between(csv, stop - 10.0, stop)?;
                let why = e.split(':').next().unwrap_or(e);
                println!(
                    "| {rpm} | {} | runs away, stopped at {stop:.1} s: {why} | | | | | |",
                    layouts[l].0
                );
                panels.push(OrbitPanel {
                    title: format!("{rpm} r/min, blades {}", layouts[l].0),
                    caption: Some(format!("runs away, stopped at {stop:.1} s (its last 10 s)")),
                    x,
                    y,
                    omega0: rpm * RPM,
                });
                continue;
            }
        };
        let s = &run.summary;
        let (_, x, y) = samples_between(csv, s.window_start_s, s.window_end_s)?;
        println!(
            "| {rpm} | {} | {} | {:.3} | {:.2} | {:.2} | {:.2} | {:.1} |",
            layouts[l].0,
            whirl_words(s.whirl),
            s.whirl_rate_turns_per_s,
            s.f_lateral_hz,
            s.max_lateral_mm,
            s.lvii,
            100.0 * s.stick_fraction
        );
        panels.push(OrbitPanel {
            title: format!("{rpm} r/min, blades {}", layouts[l].0),
            caption: Some(format!(
                "whirl {}, {:+.2} turns/s",
                whirl_words(s.whirl),
                s.whirl_rate_turns_per_s
            )),
            x,
            y,
            omega0: rpm * RPM,
        });
    }
    dbtd::plot::plot_orbits(
        &path,
        &format!(
            "Bit-centre orbits, DBTD, equal and unequal blade spacing ({}-{duration} s)",
            duration / 2.0
        ),
        &panels,
        2,
    )
}

/// Samples of a run: times (s), bit centre x and y (mm).
type Track = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The rows of a run's CSV as time (s), x and y (m).
fn rows(csv: &[u8]) -> Result<Vec<[f64; 3]>, String> {
    let text = std::str::from_utf8(csv).map_err(|e| e.to_string())?;
    Ok(text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let mut f = l.split(',').map(|v| v.parse::<f64>().ok());
            Some([f.next()??, f.next()??, f.next()??])
        })
        .collect())
}

/// Time of the last sample of a run's CSV, s.
fn last_time(csv: &[u8]) -> Result<f64, String> {
    Ok(rows(csv)?.last().map_or(0.0, |r| r[0]))
}

/// The samples of a run's CSV from `t0` to `t1` (s), x and y in mm.
fn samples_between(csv: &[u8], t0: f64, t1: f64) -> Result<Track, String> {
    let rows = rows(csv)?;
    let kept: Vec<&[f64; 3]> = rows.iter().filter(|r| r[0] >= t0 && r[0] <= t1).collect();
    Ok((
        kept.iter().map(|r| r[0]).collect(),
        kept.iter().map(|r| r[1] * 1e3).collect(),
        kept.iter().map(|r| r[2] * 1e3).collect(),
    ))
}
