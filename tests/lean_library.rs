//! The library that C and FMI users link, built without the command-line tool's feature
//! (`cargo build --release --lib --no-default-features`, as the `fmu` packager builds it),
//! depends on none of the tool's crates; with the default features the tool's crates are
//! there, which shows that the check reads the real dependency tree.

use std::collections::BTreeSet;
use std::process::Command;

/// The crates in dbtd's normal dependency tree, with extra `cargo tree` arguments.
fn crates(extra: &[&str]) -> BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "tree",
            "--offline",
            "-p",
            "dbtd",
            "-e",
            "normal",
            "--prefix",
            "none",
        ])
        .args(["--format", "{p}"])
        .args(extra)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_string)
        .collect()
}

const TOOL_ONLY: [&str; 5] = ["clap", "indicatif", "plotters", "toml", "serde_json"];

#[test]
fn the_linked_library_builds_none_of_the_tools_crates() {
    let lean = crates(&["--no-default-features"]);
    for name in TOOL_ONLY {
        assert!(
            !lean.contains(name),
            "{name} is in the library's tree: {lean:?}"
        );
    }
    for name in ["nalgebra", "libc"] {
        assert!(!lean.contains(name), "{name} is declared again: {lean:?}");
    }
    assert!(
        lean.contains("rustfft") && lean.contains("postcard"),
        "{lean:?}"
    );
    let full = crates(&[]);
    for name in TOOL_ONLY {
        assert!(
            full.contains(name),
            "the tool's {name} is missing: {full:?}"
        );
    }
}
