//! Parameter sweeps: the cartesian product of value ranges, run in parallel, one CSV row
//! per case (its inputs, then every key of the run summary, then the error if it failed),
//! appended as each case finishes so that an interrupted sweep resumes where it stopped,
//! and sorted by the inputs when the sweep ends. The settings are recorded beside the
//! table ([`Provenance`]); a resume with other settings is refused.

use crate::model::{ALIASES, M_PER_H, Params};
use crate::provenance::Provenance;
use crate::run::{RunConfig, simulate};
use std::collections::HashSet;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Columns of the summary, in CSV order.
pub const SUMMARY_COLUMNS: &[&str] = &[
    "mean_rop_m_per_h",
    "mean_rpm",
    "steady_depth_mm",
    "mean_depth_mm",
    "stick_fraction",
    "ssi",
    "ssfi",
    "ssfi_printed",
    "lvii",
    "contact_events",
    "f_torsional_hz",
    "f_axial_hz",
    "f_lateral_hz",
    "whirl",
    "whirl_turns",
    "max_lateral_mm",
    "wall_seconds",
    "steps",
];

/// One swept quantity: a parameter name (or `model`, `rpm`, `rop`, `wob`) and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Column name.
    pub name: String,
    /// Values in the order given (for `model`: 0 = DBTD, 1 = RGD).
    pub values: Vec<f64>,
}

/// Parses `A:B:STEP` (B included when reached within a millionth of a step) or `a,b,c`.
pub fn parse_values(name: &str, text: &str) -> Result<Vec<f64>, String> {
    if name == "model" {
        return text
            .split(',')
            .map(|m| match m.trim() {
                "dbtd" => Ok(0.0),
                "rgd" => Ok(1.0),
                other => Err(format!("--model {other:?}: expected dbtd or rgd")),
            })
            .collect();
    }
    let num = |s: &str| -> Result<f64, String> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| format!("{name}: {s:?} is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{name}: {s} is not finite"))
        }
    };
    let parts: Vec<&str> = text.split(':').collect();
    match parts.len() {
        1 => text.split(',').map(num).collect(),
        3 => {
            let (a, b, step) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
            // Values as typed: rounded to the decimals of A and STEP (0:1:0.2 gives 0.6,
            // not 0.6000000000000001).
            let places = decimals(a).max(decimals(step));
            if step <= 0.0 || b < a {
                return Err(format!("{name}: range {text} needs A <= B and STEP > 0"));
            }
            let n = ((b - a) / step + 1e-6).floor() as usize;
            if n > 1_000_000 {
                return Err(format!("{name}: range {text} has too many values"));
            }
            Ok((0..=n)
                .map(|i| {
                    let v = a + i as f64 * step;
                    format!("{v:.places$}").parse().unwrap_or(v)
                })
                .collect())
        }
        _ => Err(format!(
            "{name}: {text:?} is neither A:B:STEP nor a list a,b,c"
        )),
    }
}

/// The fewest decimals (at most 15) that print `v` back exactly.
fn decimals(v: f64) -> usize {
    (0..=15)
        .find(|&d| format!("{v:.d$}").parse::<f64>() == Ok(v))
        .unwrap_or(15)
}

/// An axis in other units than the SI parameter's: `rop` (m/h) and `wob` (N), the axes of
/// `--rop` and `--wob`, and the [`ALIASES`] (`rpm`, `rop_m_per_h`, `wob_kn`, `wob_n`), as
/// (SI parameter, SI value per unit, unit).
pub fn unit_axis(name: &str) -> Option<(&'static str, f64, &'static str)> {
    match name {
        "rop" => Some(("v0", M_PER_H, "m/h")),
        "wob" => Some(("w0", 1.0, "N")),
        _ => ALIASES
            .iter()
            .find(|a| a.0 == name)
            .map(|&(_, param, scale, unit)| (param, scale, unit)),
    }
}

/// Applies one axis value to the parameters (an axis in other units scaled to SI).
fn apply(p: &mut Params, name: &str, value: f64) -> Result<(), String> {
    match unit_axis(name) {
        Some((param, scale, _)) => p.set(param, value * scale),
        None => p.set(name, value),
    }
    .map_err(|e| e.to_string())
}

/// Text of a value in the CSV (models by name, numbers in shortest round-trip form).
pub fn cell(name: &str, value: f64) -> String {
    if name == "model" {
        if value == 1.0 {
            "rgd".into()
        } else {
            "dbtd".into()
        }
    } else {
        format!("{value}")
    }
}

/// All cases: the cartesian product of the axes, first axis slowest.
pub fn cases(axes: &[Axis]) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new()];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                axis.values.iter().map(move |&v| {
                    let mut c = prefix.clone();
                    c.push(v);
                    c
                })
            })
            .collect();
    }
    out
}

/// What a sweep did.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Cases run now.
    pub ran: usize,
    /// Cases found in the CSV already and skipped.
    pub skipped: usize,
    /// Cases that failed (recorded with their error).
    pub failed: usize,
}

/// How each case of a sweep runs.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Simulated time per case, s.
    pub duration: f64,
    /// Output sample interval for the indices, s.
    pub sample: f64,
}

/// Runs every case of `axes` over `base` on `jobs` threads, appending rows to `csv_path`
/// as they finish, then sorting the table by its inputs, writing all rows as JSON to
/// `json_path` and `record` beside the CSV. An existing table is resumed if its record
/// (when it has one) shows the same settings; otherwise the sweep is refused with the
/// difference. `progress(done, total)` is called after each case.
#[allow(clippy::too_many_arguments)]
pub fn run_sweep(
    base: Params,
    axes: &[Axis],
    settings: Settings,
    jobs: usize,
    csv_path: &Path,
    json_path: &Path,
    record: &Provenance,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Outcome, String> {
    let names: Vec<&str> = axes.iter().map(|a| a.name.as_str()).collect();
    let header: Vec<String> = names
        .iter()
        .map(|s| s.to_string())
        .chain(SUMMARY_COLUMNS.iter().map(|s| s.to_string()))
        .chain(["error".into()])
        .collect();
    let header_line = header.join(",");
    // Resume: the cases already written (by their input cells).
    let mut done = HashSet::new();
    crate::input::check(csv_path, crate::input::MAX_TABLE)?;
    let existing = std::fs::read_to_string(csv_path).ok();
    if let Some(text) = &existing {
        let mut lines = text.lines();
        match lines.next() {
            Some(h) if h == header_line => {}
            Some(_) => {
                return Err(format!(
                    "{} exists with other columns; choose another --out",
                    csv_path.display()
                ));
            }
            None => {}
        }
        if !text.trim().is_empty() {
            if let Some(old) = Provenance::read_for(csv_path)? {
                if let Some(diff) = old.sweep_difference(record) {
                    return Err(format!(
                        "{} was made with other settings: this sweep has {diff}; choose another --out, or resume with the table's settings (see {})",
                        csv_path.display(),
                        Provenance::path_for(csv_path).display()
                    ));
                }
            }
        }
        for line in lines.filter(|l| !l.trim().is_empty()) {
            let key: Vec<&str> = line.split(',').take(names.len()).collect();
            done.insert(key.join(","));
        }
    }
    let all = cases(axes);
    let key_of = |c: &[f64]| {
        names
            .iter()
            .zip(c)
            .map(|(n, v)| cell(n, *v))
            .collect::<Vec<_>>()
            .join(",")
    };
    let todo: Vec<Vec<f64>> = all
        .iter()
        .filter(|c| !done.contains(&key_of(c)))
        .cloned()
        .collect();
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(csv_path)
        .map_err(|e| format!("cannot open {}: {e}", csv_path.display()))?;
    if existing.as_deref().is_none_or(|t| t.is_empty()) {
        writeln!(file, "{header_line}").map_err(|e| e.to_string())?;
    }
    record.write_for(csv_path)?;
    let file = Mutex::new(file);
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let failed = AtomicUsize::new(0);
    let write_error = Mutex::new(None::<String>);
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(todo.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = todo.get(i) else { break };
                    let (row, ok) = run_case(base, &names, case, settings);
                    if !ok {
                        failed.fetch_add(1, Ordering::Relaxed);
                    }
                    let mut f = file.lock().expect("csv lock");
                    if let Err(e) = writeln!(f, "{row}").and_then(|_| f.flush()) {
                        *write_error.lock().expect("error lock") = Some(e.to_string());
                    }
                    drop(f);
                    let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(n, todo.len());
                }
            });
        }
    });
    if let Some(e) = write_error.into_inner().expect("error lock") {
        return Err(format!("writing {}: {e}", csv_path.display()));
    }
    sort_table(csv_path, names.len())?;
    write_json(csv_path, json_path)?;
    Ok(Outcome {
        ran: todo.len(),
        skipped: all.len() - todo.len(),
        failed: failed.into_inner(),
    })
}

/// Sorts the rows of the CSV by their first `inputs` cells (models by name, numbers by
/// value, the first column slowest) and rewrites it in place (through a temporary file).
pub fn sort_table(csv_path: &Path, inputs: usize) -> Result<(), String> {
    let text = crate::input::read_text(csv_path, crate::input::MAX_TABLE)?;
    let mut lines = text.lines();
    let Some(header) = lines.next() else {
        return Ok(());
    };
    let key = |line: &str| -> Vec<(f64, String)> {
        line.split(',')
            .take(inputs)
            .map(|c| (c.parse::<f64>().unwrap_or(f64::NAN), c.to_string()))
            .collect()
    };
    let mut rows: Vec<&str> = lines.filter(|l| !l.trim().is_empty()).collect();
    rows.sort_by(|a, b| {
        key(a)
            .iter()
            .zip(key(b).iter())
            .map(|(x, y)| x.0.total_cmp(&y.0).then_with(|| x.1.cmp(&y.1)))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut out = String::with_capacity(text.len());
    out.push_str(header);
    out.push('\n');
    for r in rows {
        out.push_str(r);
        out.push('\n');
    }
    let tmp = csv_path.with_extension("csv.tmp");
    std::fs::write(&tmp, out).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, csv_path)
        .map_err(|e| format!("cannot replace {}: {e}", csv_path.display()))
}

/// Runs one case and formats its CSV row (the error column quoted, empty on success);
/// the flag says whether it succeeded.
fn run_case(base: Params, names: &[&str], case: &[f64], settings: Settings) -> (String, bool) {
    let inputs: Vec<String> = names.iter().zip(case).map(|(n, v)| cell(n, *v)).collect();
    let mut p = base;
    let result = names
        .iter()
        .zip(case)
        .try_for_each(|(n, v)| apply(&mut p, n, *v))
        .and_then(|_| p.validate().map_err(|e| e.to_string()))
        .and_then(|_| {
            let mut cfg = RunConfig::new(settings.duration);
            cfg.sample_interval = settings.sample;
            simulate(p, cfg, None, |_| {}).map_err(|e| e.to_string())
        });
    match result {
        Ok(run) => {
            let v = serde_json::to_value(&run.summary).expect("summary serializes");
            let cells: Vec<String> = SUMMARY_COLUMNS
                .iter()
                .map(|k| match &v[k] {
                    serde_json::Value::String(s) => s.clone(),
                    other => other.to_string(),
                })
                .collect();
            (format!("{},{},", inputs.join(","), cells.join(",")), true)
        }
        Err(e) => {
            let empty = vec![String::new(); SUMMARY_COLUMNS.len()];
            (
                format!(
                    "{},{},\"{}\"",
                    inputs.join(","),
                    empty.join(","),
                    e.replace('"', "'")
                ),
                false,
            )
        }
    }
}

/// Whether a column holds whole numbers: the counts of the summary and the integer and
/// switch parameters.
pub fn integer_column(name: &str) -> bool {
    matches!(name, "steps" | "contact_events")
        || Params::info(name).is_ok_and(|i| i.kind != crate::model::ParamKind::Real)
}

/// Writes the CSV's rows as a JSON array of objects (numbers as numbers, the columns of
/// [`integer_column`] as JSON integers).
fn write_json(csv_path: &Path, json_path: &Path) -> Result<(), String> {
    let text = crate::input::read_text(csv_path, crate::input::MAX_TABLE)?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<serde_json::Value> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let (cells, error) = match line.find(",\"") {
                Some(i) => (&line[..i], Some(line[i + 2..].trim_end_matches('"'))),
                None => (line, None),
            };
            let mut obj = serde_json::Map::new();
            for (h, c) in header.iter().zip(cells.split(',')) {
                if *h == "error" {
                    continue;
                }
                let v = match c.parse::<f64>() {
                    Ok(_) if integer_column(h) && c.parse::<i64>().is_ok() => {
                        serde_json::json!(c.parse::<i64>().ok())
                    }
                    Ok(x) if x.is_finite() => serde_json::json!(x),
                    _ if c.is_empty() => serde_json::Value::Null,
                    _ => serde_json::Value::String(c.to_string()),
                };
                obj.insert(h.to_string(), v);
            }
            obj.insert(
                "error".into(),
                error.map_or(serde_json::Value::Null, |e| {
                    serde_json::Value::String(e.into())
                }),
            );
            serde_json::Value::Object(obj)
        })
        .collect();
    let json = serde_json::to_string_pretty(&rows).expect("rows serialize");
    std::fs::write(json_path, json + "\n")
        .map_err(|e| format!("cannot write {}: {e}", json_path.display()))
}

impl Axis {
    /// The axis for `model`, a [`unit_axis`] or any parameter name, from its text.
    pub fn parse(name: &str, text: &str) -> Result<Axis, String> {
        if name != "model" && unit_axis(name).is_none() {
            Params::info(name).map_err(|e| e.to_string())?;
        }
        Ok(Axis {
            name: name.to_string(),
            values: parse_values(name, text)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_lists() {
        assert_eq!(
            parse_values("rpm", "30:60:10").unwrap(),
            vec![30.0, 40.0, 50.0, 60.0]
        );
        assert_eq!(parse_values("rpm", "0:0.3:0.1").unwrap().len(), 4);
        assert_eq!(parse_values("wob", "30e3,50e3").unwrap(), vec![30e3, 50e3]);
        assert_eq!(parse_values("model", "dbtd,rgd").unwrap(), vec![0.0, 1.0]);
        // Values as typed: the decimals of A and STEP, not the sum's round-off.
        let z = parse_values("zeta_p", "0:1:0.2").unwrap();
        assert_eq!(cell("zeta_p", z[3]), "0.6");
        assert_eq!(z, vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(
            cell("w0", parse_values("w0", "30e3:70e3:10e3").unwrap()[4]),
            "70000"
        );
        assert!(integer_column("regen_order") && integer_column("steps"));
        assert!(!integer_column("zeta_p") && !integer_column("rpm"));
        assert!(parse_values("rpm", "60:30:10").is_err());
        assert!(parse_values("rpm", "1:2:0").is_err());
        assert!(parse_values("rpm", "a,b").is_err());
        assert!(parse_values("model", "xyz").is_err());
        assert!(Axis::parse("no_such", "1").is_err());
        let c = cases(&[
            Axis::parse("rpm", "1,2").unwrap(),
            Axis::parse("model", "dbtd,rgd").unwrap(),
        ]);
        assert_eq!(
            c,
            vec![
                vec![1.0, 0.0],
                vec![1.0, 1.0],
                vec![2.0, 0.0],
                vec![2.0, 1.0]
            ]
        );
    }
}
