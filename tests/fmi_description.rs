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
