//! docs/c-api.md documents every function of include/dbtd.h with its exact signature and
//! every field of every struct, so that the reference cannot fall behind the header.

use std::collections::BTreeSet;

fn squash(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The header without its comments and preprocessor lines.
fn code(h: &str) -> String {
    let mut out = String::new();
    let mut rest = h;
    while let Some(i) = rest.find("/*") {
        out.push_str(&rest[..i]);
        let end = rest[i..].find("*/").expect("comment closes");
        rest = &rest[i + end + 2..];
    }
    out.push_str(rest);
    out.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The function declarations of the header, as one-line signatures the docs write
/// (`struct ` and `enum ` dropped, whitespace collapsed).
fn header_signatures(h: &str) -> Vec<String> {
    let text = squash(&code(h));
    let mut out = Vec::new();
    for stmt in text.split(';') {
        let stmt = stmt.trim();
        // A declaration follows the type definitions and `extern "C" {` before it.
        let stmt = stmt[stmt.rfind(['{', '}']).map_or(0, |i| i + 1)..].trim();
        let Some(open) = stmt.find("dbtd_") else {
            continue;
        };
        if stmt.starts_with("typedef") || !stmt.ends_with(')') || !stmt[open..].contains('(') {
            continue;
        }
        let sig = stmt
            .replace("enum dbtd_status", "dbtd_status")
            .replace("struct ", "");
        out.push(sig);
    }
    out
}

/// `(struct, field declaration)` for every field of every struct of the header.
fn header_fields(h: &str) -> BTreeSet<(String, String)> {
    let mut out = BTreeSet::new();
    let h = code(h);
    let mut rest = h.as_str();
    while let Some(i) = rest.find("typedef struct dbtd_") {
        let after = &rest[i + "typedef struct ".len()..];
        let name: String = after
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let Some(body_start) = after.find('{') else {
            rest = after;
            continue;
        };
        let semi = after.find(';').unwrap_or(after.len());
        if semi < body_start {
            rest = after; // an opaque handle
            continue;
        }
        let end = after.find(&format!("}} {name};")).expect("struct closes");
        let body = &after[body_start + 1..end];
        for stmt in body.split(';') {
            let decl = squash(stmt);
            if !decl.is_empty() {
                out.insert((name.clone(), decl));
            }
        }
        rest = &after[end..];
    }
    out
}

#[test]
fn every_header_function_is_in_the_reference_with_its_signature() {
    let h = include_str!("../include/dbtd.h");
    let doc = squash(include_str!("../docs/c-api.md"));
    let sigs = header_signatures(h);
    assert!(sigs.len() >= 39, "only {} declarations found", sigs.len());
    for sig in &sigs {
        assert!(
            doc.contains(&format!("`{sig}`")),
            "docs/c-api.md lacks the signature `{sig}`"
        );
    }
}

#[test]
fn every_struct_field_is_in_the_reference() {
    let h = include_str!("../include/dbtd.h");
    let doc = squash(include_str!("../docs/c-api.md"));
    let fields = header_fields(h);
    assert!(fields.len() > 60, "only {} fields found", fields.len());
    for (name, decl) in &fields {
        let section = doc
            .find(&format!("**`{name}`**"))
            .unwrap_or_else(|| panic!("docs/c-api.md has no entry for struct {name}"));
        let next = doc[section + 4..]
            .find("**`")
            .map_or(doc.len(), |i| section + 4 + i);
        assert!(
            doc[section..next].contains(&format!("`{decl}`")),
            "docs/c-api.md: struct {name} lacks the field `{decl}`"
        );
    }
}
