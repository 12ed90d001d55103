//! The committed root modelDescription.xml (DBTD's) and the generated descriptions agree
//! with the variable tables: value references, causality, variability, initial, start
//! values, units and the ModelStructure, read back from the XML text itself.

use dbtd::fmi2::description::format_start;
use dbtd::fmi2::variables::{Causality, FmuKind, Initial};
use dbtd::fmi2::{guid, model_description};
use std::collections::HashMap;

/// Attributes of every `<tag ...>` element in `xml`, in order.
fn elements(xml: &str, tag: &str) -> Vec<HashMap<String, String>> {
    let open = format!("<{tag} ");
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(i) = rest.find(&open) {
        let after = &rest[i + open.len()..];
        let end = after.find('>').expect("element closes");
        let mut attrs = HashMap::new();
        let mut s = after[..end].trim_end_matches('/');
        while let Some(eq) = s.find("=\"") {
            let name = s[..eq].trim().to_string();
            let v = &s[eq + 2..];
            let close = v.find('"').expect("attribute closes");
            attrs.insert(name, v[..close].to_string());
            s = &v[close + 1..];
        }
        out.push(attrs);
        rest = &after[end..];
    }
    out
}

/// The type element (Real/Integer/Boolean) following each ScalarVariable.
fn type_elements(xml: &str) -> Vec<(String, HashMap<String, String>)> {
    xml.split("<ScalarVariable ")
        .skip(1)
        .map(|block| {
            let body =
                &block[block.find('>').unwrap() + 1..block.find("</ScalarVariable>").unwrap()];
            let ty = body
                .trim()
                .trim_start_matches('<')
                .split([' ', '/'])
                .next()
                .unwrap()
                .to_string();
            let attrs = elements(body, &ty).pop().unwrap_or_default();
            (ty, attrs)
        })
        .collect()
}

fn check(kind: FmuKind, xml: &str) {
    let vars = kind.variables();
    let svs = elements(xml, "ScalarVariable");
    let types = type_elements(xml);
    assert_eq!(svs.len(), vars.len(), "{kind:?}: variable count");
    assert!(xml.contains(&format!("guid=\"{}\"", guid(kind))));
    assert!(xml.contains(&format!("modelIdentifier=\"{}\"", kind.model_identifier())));
    for ((sv, (ty, ta)), v) in svs.iter().zip(&types).zip(vars) {
        let ctx = format!("{kind:?} {}", v.name);
        assert_eq!(sv["name"], v.name, "{ctx}");
        assert_eq!(sv["valueReference"], v.vr.to_string(), "{ctx}");
        assert_eq!(sv["causality"], v.causality.as_str(), "{ctx}");
        assert_eq!(sv["variability"], v.variability.as_str(), "{ctx}");
        assert_eq!(
            sv.get("initial").map(String::as_str),
            v.initial.map(|i| i.as_str()),
            "{ctx}"
        );
        assert_eq!(ty, v.ty.element(), "{ctx}");
        assert_eq!(
            ta.get("start").cloned(),
            v.start.map(|s| format_start(v.ty, s)),
            "{ctx}"
        );
        assert_eq!(ta.get("unit").map(String::as_str), v.unit, "{ctx}");
        if let (Some(s), Some(text)) = (v.start, ta.get("start")) {
            if v.ty == dbtd::fmi2::variables::ScalarType::Real {
                assert_eq!(
                    text.parse::<f64>().unwrap().to_bits(),
                    s.to_bits(),
                    "{ctx}: start round trip"
                );
            }
        }
        // Units are declared.
        if let Some(u) = v.unit {
            assert!(
                xml.contains(&format!("<Unit name=\"{u}\">")),
                "{ctx}: unit {u} not defined"
            );
        }
        match v.causality {
            Causality::Input => assert!(v.start.is_some() && v.initial.is_none(), "{ctx}"),
            Causality::Parameter => assert_eq!(v.initial, Some(Initial::Exact), "{ctx}"),
            Causality::Output => assert!(v.start.is_none(), "{ctx}"),
        }
    }
    // ModelStructure: every output once, in order, with its feedthrough.
    let structure = &xml[xml.find("<ModelStructure>").unwrap()..];
    let outputs_xml = &structure[..structure.find("</Outputs>").unwrap()];
    let unknowns = elements(outputs_xml, "Unknown");
    let outputs: Vec<(usize, _)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .collect();
    assert_eq!(unknowns.len(), outputs.len());
    for (u, (i, v)) in unknowns.iter().zip(&outputs) {
        assert_eq!(u["index"], (i + 1).to_string());
        let deps: Vec<usize> = u["dependencies"]
            .split_whitespace()
            .map(|d| d.parse().unwrap())
            .collect();
        let names: Vec<&str> = deps.iter().map(|&d| vars[d - 1].name.as_str()).collect();
        assert!(
            deps.iter()
                .all(|&d| vars[d - 1].causality == Causality::Input),
            "{}",
            v.name
        );
        assert_eq!(names.len(), v.feedthrough.len(), "{}", v.name);
    }
    let initial = elements(
        &structure[structure.find("<InitialUnknowns>").unwrap()..],
        "Unknown",
    );
    let calculated: Vec<String> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.initial == Some(Initial::Calculated))
        .map(|(i, _)| (i + 1).to_string())
        .collect();
    assert_eq!(
        initial
            .iter()
            .map(|u| u["index"].clone())
            .collect::<Vec<_>>(),
        calculated
    );
}

#[test]
fn committed_root_description_is_dbtds_and_matches_the_table() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml");
    let committed = std::fs::read_to_string(root).expect("modelDescription.xml at the root");
    assert_eq!(
        committed,
        model_description(FmuKind::Dbtd),
        "the root modelDescription.xml is stale: run `cargo run --release -p fmu -- --write-description`"
    );
    check(FmuKind::Dbtd, &committed);
}

#[test]
fn generated_bitrock_description_matches_the_table() {
    check(FmuKind::BitRock, &model_description(FmuKind::BitRock));
}

#[test]
fn every_parameter_of_the_core_is_in_dbtd() {
    for p in dbtd::model::PARAMETERS {
        let found = FmuKind::Dbtd
            .variables()
            .iter()
            .any(|v| v.name == p.name && v.causality == Causality::Parameter);
        assert_eq!(
            found,
            !["omega0", "v0", "w0"].contains(&p.name),
            "{}",
            p.name
        );
    }
    assert_ne!(guid(FmuKind::Dbtd), guid(FmuKind::BitRock));
}

#[test]
fn parameter_bounds_are_the_ones_validate_checks() {
    use dbtd::fmi2::variables::{Binding, ScalarType};
    use dbtd::model::{PARAMETERS, Params};
    let xml = model_description(FmuKind::Dbtd);
    let types = type_elements(&xml);
    let vars = FmuKind::Dbtd.variables();
    let mut checked = 0;
    for ((_, attrs), v) in types.iter().zip(vars) {
        let Binding::Param(i) = v.binding else {
            continue;
        };
        let info = &PARAMETERS[i];
        let (min, max) = info.bound.limits();
        let (min, max) = if v.ty == ScalarType::Boolean {
            (None, None)
        } else {
            (min, max)
        };
        let read = |k: &str| attrs.get(k).map(|s| s.parse::<f64>().unwrap());
        assert_eq!(read("min"), min, "{}: min", v.name);
        assert_eq!(read("max"), max, "{}: max", v.name);
        // The written limits are where validate() draws its line: just beyond each one is
        // refused; the limit itself passes the bound, except 0 for "greater than zero".
        for (limit, outward) in [(min, -1.0), (max, 1.0)] {
            let Some(limit) = limit else { continue };
            let beyond = if v.ty == ScalarType::Real {
                limit + outward * limit.abs().max(1e-3) * 1e-6
            } else {
                limit + outward
            };
            let mut p = Params {
                n_blades: 1, // every node count is a multiple of one blade
                ..Params::default()
            };
            let refused = p.set(info.name, beyond).and_then(|_| p.validate());
            assert!(refused.is_err(), "{} = {beyond} accepted", v.name);
            let strict = limit == 0.0
                && matches!(
                    info.bound,
                    dbtd::model::Bound::Positive | dbtd::model::Bound::PositiveWithin(..)
                );
            assert_eq!(
                info.bound.check(info.name, limit).is_err(),
                strict,
                "{} = {limit}",
                v.name
            );
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} limits checked");
}

#[test]
fn dimensionless_reals_declare_unit_one_and_every_real_has_a_unit() {
    use dbtd::fmi2::variables::ScalarType;
    for kind in FMU_KINDS_ALL {
        let xml = model_description(kind);
        assert!(xml.contains("<Unit name=\"1\">"), "{kind:?}");
        for v in kind.variables() {
            if v.ty == ScalarType::Real {
                assert!(v.unit.is_some(), "{kind:?} {} has no unit", v.name);
            } else {
                assert!(v.unit.is_none(), "{kind:?} {}: FMI 2 gives no unit", v.name);
            }
        }
        let zeta = kind.variables().iter().find(|v| v.name == "zeta").unwrap();
        assert_eq!(zeta.unit, Some("1"));
    }
}

#[test]
fn every_variable_has_its_own_description() {
    for kind in FMU_KINDS_ALL {
        let mut seen = HashMap::new();
        for v in kind.variables() {
            if let Some(other) = seen.insert(v.description.clone(), v.name.clone()) {
                panic!(
                    "{kind:?}: {} and {other} share the description {:?}",
                    v.name, v.description
                );
            }
        }
    }
}

#[test]
fn header_attributes_and_units_importers_know() {
    for kind in FMU_KINDS_ALL {
        let xml = model_description(kind);
        let root = &elements(&xml, "fmiModelDescription")[0];
        assert_eq!(root["variableNamingConvention"], "structured");
        assert_eq!(root["license"], "MIT OR Apache-2.0");
        assert!(!root["author"].is_empty() && root["copyright"].contains("Copyright"));
        // A build time would change the GUID between identical builds.
        assert!(!root.contains_key("generationDateAndTime"));
        for old in [
            "unit=\"rpm\"",
            "Unit=\"rpm\"",
            "<Unit name=\"rpm\">",
            "name=\"rpm\" factor",
        ] {
            assert!(
                !xml.contains(old),
                "{kind:?}: rpm is not a unit name ({old})"
            );
        }
        assert!(xml.contains("<Unit name=\"rev/min\">") || kind == FmuKind::BitRock);
        assert!(xml.contains("<DisplayUnit name=\"rev/min\""));
        // Structured names: arrays as name[index], indices from 1.
        for v in kind.variables() {
            let ok = v
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
                || (v.name.ends_with(']')
                    && v.name[..v.name.find('[').unwrap()]
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && v.name[v.name.find('[').unwrap() + 1..v.name.len() - 1]
                        .parse::<u32>()
                        .is_ok_and(|i| i >= 1));
            assert!(ok, "{kind:?}: {} is not a structured name", v.name);
        }
    }
}

const FMU_KINDS_ALL: [FmuKind; 2] = [FmuKind::Dbtd, FmuKind::BitRock];
