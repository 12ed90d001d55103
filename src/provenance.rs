//! How a table was made: the tool version, the command line, the model, the durations and
//! time steps, and every parameter that differs from the defaults. `dbtd simulate --out
//! run.csv` and `dbtd sweep --out map.csv` write it beside the table as `run.meta.json` /
//! `map.meta.json`; figures take their title and window from it, and a resumed sweep is
//! refused when it differs.

use crate::model::{M_PER_H, ModelKind, PARAMETERS, Params, RPM};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The record written beside a run or sweep table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Tool and version, e.g. "dbtd 0.1.0".
    pub tool: String,
    /// The command line, one argument per element.
    pub command: Vec<String>,
    /// "dbtd" or "rgd" (for a sweep: the model of the cases that do not sweep it).
    pub model: String,
    /// Top-drive speed, r/min (for a sweep: where not swept).
    pub rpm: f64,
    /// Hook speed, m/h.
    pub rop_m_per_h: f64,
    /// Weight on bit W0, N.
    pub wob_n: f64,
    /// Simulated time per run, s.
    pub duration_s: f64,
    /// Internal time step, s.
    pub dt_s: f64,
    /// Output sample interval, s.
    pub sample_s: f64,
    /// Start of the summary window, s.
    pub window_start_s: f64,
    /// Every parameter (SI name and value) that differs from the defaults, swept ones
    /// excepted.
    pub changed: BTreeMap<String, f64>,
    /// A sweep's columns and their values as printed in the table.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<(String, Vec<String>)>,
    /// A run that stopped early: why.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// A run that stopped early: the time of its last sample, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_at_s: Option<f64>,
}

/// Every parameter of `p` that differs from the defaults, by SI name (a blade angle by
/// its per-blade name `blade_angle_deg[i]`).
pub fn changed_parameters(p: &Params) -> BTreeMap<String, f64> {
    let d = Params::default();
    PARAMETERS
        .iter()
        .filter(|i| (i.get)(p).to_bits() != (i.get)(&d).to_bits())
        .map(|i| (i.name.to_string(), (i.get)(p)))
        .collect()
}

impl Provenance {
    /// The record of a run of `p` for `duration` s, sampled every `sample` s.
    pub fn new(p: &Params, duration: f64, sample: f64, window_start: f64) -> Provenance {
        Provenance {
            tool: format!("dbtd {}", env!("CARGO_PKG_VERSION")),
            command: std::env::args().collect(),
            model: match p.model {
                ModelKind::Dbtd => "dbtd".into(),
                ModelKind::Rgd => "rgd".into(),
            },
            rpm: p.omega0 / RPM,
            rop_m_per_h: p.v0 / M_PER_H,
            wob_n: p.w0,
            duration_s: duration,
            dt_s: p.dt,
            sample_s: sample,
            window_start_s: window_start,
            changed: changed_parameters(p),
            axes: Vec::new(),
            error: None,
            stopped_at_s: None,
        }
    }

    /// Where the record of `table` lives: `run.csv` -> `run.meta.json`.
    pub fn path_for(table: &Path) -> PathBuf {
        table.with_extension("meta.json")
    }

    /// Reads the record beside `table`, if there is one.
    pub fn read_for(table: &Path) -> Result<Option<Provenance>, String> {
        let path = Self::path_for(table);
        // (a missing or unreadable record is no record)
        match crate::input::read_text(&path, crate::input::MAX_SMALL_FILE) {
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .map_err(|e| format!("{} is not a dbtd record: {e}", path.display())),
            Err(_) => Ok(None),
        }
    }

    /// Writes the record beside `table`, if the table is a regular file: a device
    /// (`/dev/stdout`, `/dev/null`) or a pipe has no place beside it, and the record would
    /// land in `/dev`.
    pub fn write_for(&self, table: &Path) -> Result<(), String> {
        if !std::fs::metadata(table).is_ok_and(|m| m.is_file()) {
            return Ok(());
        }
        let path = Self::path_for(table);
        let json = serde_json::to_string_pretty(self).expect("record serializes");
        std::fs::write(&path, json + "\n")
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// The first setting in which a sweep `other` differs from this recorded one (the
    /// swept values may differ: a resume may extend them), in the command line's terms.
    pub fn sweep_difference(&self, other: &Provenance) -> Option<String> {
        let num = short;
        if self.duration_s != other.duration_s {
            return Some(format!(
                "--duration {} s (the table has {} s)",
                num(other.duration_s),
                num(self.duration_s)
            ));
        }
        if self.sample_s != other.sample_s {
            return Some(format!(
                "--sample {} s (the table has {} s)",
                num(other.sample_s),
                num(self.sample_s)
            ));
        }
        let names = |p: &Provenance| p.axes.iter().map(|a| a.0.clone()).collect::<Vec<_>>();
        if names(self) != names(other) {
            return Some(format!(
                "the swept columns {} (the table has {})",
                names(other).join(","),
                names(self).join(",")
            ));
        }
        let d = Params::default();
        let keys: std::collections::BTreeSet<&String> =
            self.changed.keys().chain(other.changed.keys()).collect();
        for k in keys {
            let default = Params::get(&d, k).unwrap_or(f64::NAN);
            let (a, b) = (self.changed.get(k).copied(), other.changed.get(k).copied());
            if a.map(f64::to_bits) != b.map(f64::to_bits) {
                let show = |v: Option<f64>| match v {
                    Some(v) => num(v),
                    None => format!("{} (default)", num(default)),
                };
                return Some(format!(
                    "{k} = {} (the table has {k} = {})",
                    show(b),
                    show(a)
                ));
            }
        }
        None
    }
}

/// Numbers as people read them (the same rule as the model's messages).
pub use crate::model::num::short;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_named() {
        let p = Params::default();
        let a = Provenance::new(&p, 30.0, 1e-3, 7.5);
        let mut b = a.clone();
        assert_eq!(a.sweep_difference(&b), None);
        b.duration_s = 2.0;
        assert!(a.sweep_difference(&b).unwrap().contains("--duration 2 s"));
        let mut q = p;
        q.regen_order = 6;
        let c = Provenance::new(&q, 30.0, 1e-3, 7.5);
        let d = a.sweep_difference(&c).unwrap();
        assert!(
            d.contains("regen_order = 6") && d.contains("12 (default)"),
            "{d}"
        );
    }
}
