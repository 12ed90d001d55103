//! Parameter files (TOML or JSON, SI names or the command line's names and units) and the
//! listings of `dbtd params` (a table, a complete TOML template, JSON for tools).

use crate::names::{self, ALIASES, Origins};
use dbtd::model::{MAX_BLADES, PARAMETERS, ParamKind, Params};
use std::path::Path;

/// Reads a TOML or JSON parameter file over `p`, noting the origins of the values set by
/// the command line's names.
pub fn read_file(path: &Path, p: &mut Params, origins: &mut Origins) -> Result<(), String> {
    let text = dbtd::input::read_text(path, dbtd::input::MAX_SMALL_FILE)?;
    let bad = |e: String| format!("bad parameter file {}: {e}", path.display());
    let is_json =
        path.extension().is_some_and(|e| e == "json") || text.trim_start().starts_with('{');
    let value: serde_json::Value = if is_json {
        serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?
    } else {
        let t: toml::Table = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
        serde_json::to_value(t).map_err(|e| bad(e.to_string()))?
    };
    let serde_json::Value::Object(map) = value else {
        return Err(bad("expected a table of NAME = VALUE".into()));
    };
    let label = format!("in {}:", path.display());
    let mut seen: Vec<&str> = Vec::new();
    for (key, v) in &map {
        let param = ALIASES
            .iter()
            .find(|a| a.0 == key)
            .map_or(key.as_str(), |a| a.1);
        if let Some(first) = seen.iter().find(|s| **s == param) {
            return Err(bad(format!("{key} sets {first} a second time")));
        }
        if key == "blade_angles_deg" {
            p.blade_angles_deg = blade_angles(v).map_err(bad)?;
            seen.push("blade_angles_deg");
            continue;
        }
        let value = match (key.as_str(), v) {
            (_, serde_json::Value::Number(n)) => n.as_f64().unwrap_or(f64::NAN),
            (_, serde_json::Value::Bool(b)) => f64::from(u8::from(*b)),
            ("model", serde_json::Value::String(s)) => match s.as_str() {
                "dbtd" => 0.0,
                "rgd" => 1.0,
                _ => return Err(bad(format!("model = {s:?}: expected \"dbtd\" or \"rgd\""))),
            },
            ("start", serde_json::Value::String(s)) => match s.as_str() {
                "steady" => 0.0,
                "rest" => 1.0,
                _ => {
                    return Err(bad(format!(
                        "start = {s:?}: expected \"steady\" or \"rest\""
                    )));
                }
            },
            (_, other) => return Err(bad(format!("{key} = {other}: expected a number"))),
        };
        names::set(p, origins, key, value, &label).map_err(bad)?;
        if let Ok(info) = Params::info(param) {
            seen.push(info.name);
        }
    }
    Ok(())
}

/// Whether `name` is one blade's angle `blade_angle_deg[i]` (written as the one list
/// `blade_angles_deg` by the TOML template: a TOML key cannot hold brackets unquoted).
fn is_blade_angle(name: &str) -> bool {
    name.starts_with("blade_angle_deg[")
}

/// What `blade_angles_deg` holds, for the listings.
const BLADE_ANGLES_DESCRIPTION: &str = "blade angles from the first blade, one per blade, the first 0, \
     increasing, below 360 ([] = equally spaced)";

/// `blade_angles_deg = [0, 85, 180, 275]`: one angle per blade, degrees ([] for equal
/// spacing); the rules are the model's.
fn blade_angles(v: &serde_json::Value) -> Result<[f64; MAX_BLADES], String> {
    let serde_json::Value::Array(items) = v else {
        return Err(format!(
            "blade_angles_deg = {v}: expected a list of angles in degrees, e.g. [0, 85, 180, 275]"
        ));
    };
    if items.len() > MAX_BLADES {
        return Err(format!(
            "blade_angles_deg holds {} angles, more than the {MAX_BLADES} blades a bit may have",
            items.len()
        ));
    }
    let mut out = [0.0; MAX_BLADES];
    for (slot, item) in out.iter_mut().zip(items) {
        *slot = item
            .as_f64()
            .ok_or_else(|| format!("blade_angles_deg: {item} is not a number of degrees"))?;
    }
    Ok(out)
}

/// A parameter's value as TOML would have it (switches and enumerations by name).
fn toml_value(name: &str, v: f64, kind: ParamKind) -> String {
    match (name, kind) {
        ("model", _) => if v == 1.0 { "\"rgd\"" } else { "\"dbtd\"" }.into(),
        ("start", _) => if v == 1.0 { "\"rest\"" } else { "\"steady\"" }.into(),
        (_, ParamKind::Boolean) => (v != 0.0).to_string(),
        (_, ParamKind::Integer) => format!("{}", v as u64),
        _ => format!("{v:?}"),
    }
}

/// `dbtd params`: a table of every parameter.
pub fn print_table() {
    let p = Params::default();
    println!(
        "{:<16} {:>14}  {:<10} description",
        "name", "default", "unit"
    );
    for info in PARAMETERS {
        println!(
            "{:<16} {:>14}  {:<10} {}",
            info.name,
            (info.get)(&p),
            info.unit,
            info.description
        );
    }
    println!(
        "{:<16} {:>14}  {:<10} {BLADE_ANGLES_DESCRIPTION} (--blade-angles, a list in files; \
         the same as blade_angle_deg[1..={MAX_BLADES}])",
        "blade_angles_deg", "[]", "deg"
    );
    println!();
    println!("Also taken by --set and parameter files, in the command line's units:");
    for (alias, param, _, unit) in ALIASES {
        println!("{alias:<16} {:>14}  {unit:<10} sets {param}", "");
    }
}

/// `dbtd params --toml`: a complete parameter file of the defaults, one commented line
/// per parameter.
pub fn print_toml() {
    let p = Params::default();
    println!("# dbtd parameters: the defaults (the paper's Appendix B), SI units.");
    println!("# Use with `dbtd simulate --params FILE.toml`; delete what you do not change.");
    println!(
        "# The command line's names may replace the SI ones: rpm (r/min) for omega0,\n\
         # rop_m_per_h (m/h) for v0, wob_kn (kN) or wob_n (N) for w0."
    );
    for info in PARAMETERS.iter().filter(|i| !is_blade_angle(i.name)) {
        println!();
        println!("# {} [{}]", info.description, info.unit);
        println!(
            "{} = {}",
            info.name,
            toml_value(info.name, (info.get)(&p), info.kind)
        );
    }
    println!();
    println!("# {BLADE_ANGLES_DESCRIPTION} [deg], e.g. [0, 85, 180, 275]");
    println!("blade_angles_deg = []");
}

/// `dbtd params --json`: every parameter with its unit, kind, default and description,
/// and the command line's names.
pub fn print_json() {
    let p = Params::default();
    let params: Vec<serde_json::Value> = PARAMETERS
        .iter()
        .map(|info| {
            let v = (info.get)(&p);
            serde_json::json!({
                "name": info.name,
                "unit": info.unit,
                "kind": match info.kind {
                    ParamKind::Real => "real",
                    ParamKind::Integer => "integer",
                    ParamKind::Boolean => "boolean",
                },
                "default": if info.kind == ParamKind::Real {
                    serde_json::json!(v)
                } else {
                    serde_json::json!(v as u64)
                },
                "description": info.description,
            })
        })
        .collect();
    let aliases: Vec<serde_json::Value> = ALIASES
        .iter()
        .map(|(a, param, scale, unit)| {
            serde_json::json!({"name": a, "unit": unit, "sets": param, "si_per_unit": scale})
        })
        .collect();
    let lists = serde_json::json!([{
        "name": "blade_angles_deg",
        "unit": "deg",
        "kind": "list of real",
        "default": [],
        "description": BLADE_ANGLES_DESCRIPTION,
    }]);
    let doc = serde_json::json!({"parameters": params, "lists": lists, "aliases": aliases});
    println!(
        "{}",
        serde_json::to_string_pretty(&doc).expect("listing serializes")
    );
}
