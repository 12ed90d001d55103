//! Parameter names as the command line takes them: the SI names of the parameter table,
//! the command line's own names in its units (`rpm`, `rop_m_per_h`, `wob_kn`, `wob_n`),
//! the nearest names for a typo, and errors told in the units the user typed.

pub use dbtd::model::ALIASES;
use dbtd::model::{PARAMETERS, ParamError, Params};
use dbtd::provenance::short;

/// Where a parameter's value came from, to word an error in the same terms: the label the
/// user wrote (`--rpm`, `rpm in p.toml`, `--set v0`), the SI value per unit and the unit.
#[derive(Clone, Debug)]
pub struct Origin {
    /// SI parameter name.
    pub param: &'static str,
    /// What the user wrote.
    pub label: String,
    /// SI value per user unit.
    pub scale: f64,
    /// The user's unit.
    pub unit: &'static str,
}

/// The origins of the values set so far (the last one of a parameter wins).
#[derive(Clone, Debug, Default)]
pub struct Origins(Vec<Origin>);

impl Origins {
    /// Records that `param` was set by `label` in `unit` (`scale` SI per unit).
    pub fn note(&mut self, param: &'static str, label: String, scale: f64, unit: &'static str) {
        self.0.retain(|o| o.param != param);
        self.0.push(Origin {
            param,
            label,
            scale,
            unit,
        });
    }

    /// Forgets where `param` came from (set in SI units, reported as the model does).
    pub fn forget(&mut self, param: &str) {
        self.0.retain(|o| o.param != param);
    }

    /// The error `e` in the terms of whatever set the parameter.
    pub fn explain(&self, e: &ParamError) -> String {
        let (name, value) = match e {
            ParamError::NotFinite { name, value }
            | ParamError::NotPositive { name, value }
            | ParamError::Negative { name, value }
            | ParamError::OutOfRange { name, value, .. }
            | ParamError::NotInteger { name, value } => (*name, *value),
            _ => return e.to_string(),
        };
        let Some(o) = self.0.iter().find(|o| o.param == name) else {
            return e.to_string();
        };
        let v = |x: f64| short(x / o.scale);
        let what = format!("{} {} {}", o.label, v(value), o.unit);
        match e {
            ParamError::NotFinite { .. } => format!("{what} is not a finite number"),
            ParamError::NotPositive { .. } => format!("{what} must be greater than zero"),
            ParamError::Negative { .. } => format!("{what} must not be negative"),
            ParamError::OutOfRange { min, max, .. } => {
                let (mut lo, hi) = (min / o.scale, max / o.scale);
                if name == "omega0" {
                    // The command line drives the top drive forward only.
                    lo = lo.max(0.0);
                }
                let round = |x: f64| {
                    if x.abs() > 10.0 {
                        short(x.trunc())
                    } else {
                        short(x)
                    }
                };
                format!(
                    "{what} is outside {}..{} {} (the model's limit on {name})",
                    round(lo),
                    round(hi),
                    o.unit
                )
            }
            _ => format!("{what} must be a whole number"),
        }
    }
}

/// Edit distance between two names (insertions, deletions, substitutions).
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Every name the command line takes for a parameter.
pub fn all_names() -> impl Iterator<Item = &'static str> {
    PARAMETERS
        .iter()
        .map(|p| p.name)
        .chain(ALIASES.iter().map(|a| a.0))
}

/// "no parameter is named "x"; did you mean y, z? (`dbtd params` lists them all)".
pub fn unknown(name: &str) -> String {
    let lower = name.to_ascii_lowercase();
    // Names that start with what was typed first, then the closest by edit distance.
    let mut near: Vec<(bool, usize, &str)> = all_names()
        .map(|n| (!n.starts_with(&lower), distance(&lower, n), n))
        .filter(|(other, d, n)| !*other || *d <= (n.len() / 3).max(2))
        .collect();
    near.sort();
    near.dedup();
    let hint = if near.is_empty() {
        String::new()
    } else {
        let names: Vec<&str> = near.iter().take(3).map(|x| x.2).collect();
        format!("; did you mean {}?", names.join(", "))
    };
    format!("no parameter is named {name:?}{hint} (`dbtd params` lists them all)")
}

/// Sets `name` (an SI name or an alias) to `value` in the name's units, noting its origin
/// under `label` (e.g. `--set`, `in p.toml`).
pub fn set(
    p: &mut Params,
    origins: &mut Origins,
    name: &str,
    value: f64,
    label: &str,
) -> Result<(), String> {
    if let Some(&(alias, param, scale, unit)) = ALIASES.iter().find(|a| a.0 == name) {
        if !value.is_finite() {
            return Err(format!("{label} {alias} = {value} is not a finite number"));
        }
        let info = Params::info(param).map_err(|e| e.to_string())?;
        origins.note(info.name, format!("{label} {alias} ="), scale, unit);
        return p.set(param, value * scale).map_err(|e| origins.explain(&e));
    }
    let info = Params::info(name).map_err(|_| unknown(name))?;
    origins.forget(info.name);
    p.set(info.name, value).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use dbtd::model::RPM;

    #[test]
    fn nearest_names() {
        assert!(unknown("omeag0").contains("did you mean omega0"));
        assert!(unknown("regen").contains("regen_order"));
        assert!(unknown("wob").contains("wob_kn"));
        assert!(!unknown("qqqqqqqqqq").contains("did you mean"));
    }

    #[test]
    fn errors_in_the_users_units() {
        let mut o = Origins::default();
        o.note("omega0", "--rpm".into(), RPM, "r/min");
        let e = ParamError::OutOfRange {
            name: "omega0",
            value: 5000.0 * RPM,
            min: -100.0,
            max: 100.0,
        };
        assert_eq!(
            o.explain(&e),
            "--rpm 5000 r/min is outside 0..954 r/min (the model's limit on omega0)"
        );
    }
}
