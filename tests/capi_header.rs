//! The committed C header `include/dbtd.h` is exactly what the pinned cbindgen makes of
//! `src/capi/` with `cbindgen.toml`. Set `DBTD_BLESS_HEADER=1` to rewrite it instead.

use std::path::Path;

fn generate() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config =
        cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("src/capi/mod.rs"))
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("header is UTF-8")
}

#[test]
fn committed_header_matches_the_generated_one() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/dbtd.h");
    let generated = generate();
    if std::env::var_os("DBTD_BLESS_HEADER").is_some() {
        // CI must verify the header, never rewrite it.
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "DBTD_BLESS_HEADER is set under CI=true"
        );
        std::fs::write(&path, &generated).expect("write include/dbtd.h");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        let first = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(committed.lines().count().min(generated.lines().count()));
        panic!(
            "include/dbtd.h differs from what cbindgen generates from src/capi/ (first at line {}):\n  \
             committed: {:?}\n  generated: {:?}\nRegenerate with DBTD_BLESS_HEADER=1 cargo test --test capi_header",
            first + 1,
            committed.lines().nth(first),
            generated.lines().nth(first)
        );
    }
}

#[test]
fn header_declares_the_versions_of_the_library() {
    let h = generate();
    for (name, value) in [
        ("DBTD_VERSION_MAJOR", dbtd::capi::DBTD_VERSION_MAJOR),
        ("DBTD_VERSION_MINOR", dbtd::capi::DBTD_VERSION_MINOR),
        ("DBTD_VERSION_PATCH", dbtd::capi::DBTD_VERSION_PATCH),
        ("DBTD_VERSION", dbtd::capi::DBTD_VERSION),
    ] {
        assert!(
            h.contains(&format!("#define {name} {value}")),
            "{name} missing from the header"
        );
    }
    // Every exported function is declared, and no FMI symbol leaks into the header.
    assert!(h.contains("dbtd_status dbtd_model_create("));
    assert!(
        !h.contains("fmi2"),
        "the dbtd header must not declare FMI functions"
    );
}
