//! The C and C++ rigs of `tests/c/` and `tests/cpp/`: compiled here with gcc/g++ against
//! the committed header and the built `libdbtd.so`, run under ASan/UBSan (and one short
//! run under valgrind), their results compared with the Rust core. Also checks which
//! symbols the shared library exports, and drives its FMI 2.0 functions from C.
//!
//! Needs gcc, g++, valgrind and nm (scripts/test-all.sh installs them) and the cdylib,
//! which `cargo build --release` (or this test's own build of the library) leaves in the
//! target directory.

use dbtd::model::{Model, Params};
use dbtd::run::{RunConfig, simulate};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::SystemTime;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `<target>/<profile>`, found from this test executable in `<target>/<profile>/deps/`.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent()
        .and_then(Path::parent)
        .expect("executable lies in <target>/<profile>/deps")
        .to_path_buf()
}

/// The directory holding the newest `libdbtd.so`: `<target>/<profile>/` after `cargo
/// build`, or `deps/` where `cargo test` alone leaves the freshly built library.
fn lib_dir() -> PathBuf {
    let dir = profile_dir();
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let candidates = [dir.clone(), dir.join("deps")];
    candidates
        .iter()
        .filter_map(|d| modified(&d.join("libdbtd.so")).map(|t| (t, d.clone())))
        .max_by_key(|(t, _): &(SystemTime, PathBuf)| *t)
        .map(|(_, d)| d)
        .unwrap_or_else(|| {
            panic!(
                "libdbtd.so not found in {} or its deps/: run cargo build --release",
                dir.display()
            )
        })
}

fn tool(name: &str) -> String {
    let found = Command::new(name)
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        found,
        "`{name}` is needed by the C API tests (scripts/test-all.sh installs it)"
    );
    name.to_string()
}

/// A fresh scratch directory for one test's binaries, removed when dropped (also when the
/// test fails).
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("dbtd-capi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    Scratch(dir)
}

#[derive(Clone, Copy, PartialEq)]
enum Build {
    /// -fsanitize=address,undefined
    Sanitized,
    /// No sanitizer (for valgrind).
    Plain,
}

/// Compiles one rig (C99 or C++17 by extension) with every warning an error, linked
/// against libdbtd.so with an rpath to it.
fn compile(dir: &Path, source: &str, build: Build) -> PathBuf {
    let src = root().join(source);
    let cpp = source.ends_with(".cpp");
    let out = dir.join(Path::new(source).file_stem().unwrap());
    let lib = lib_dir();
    let mut cmd = Command::new(tool(if cpp { "g++" } else { "gcc" }));
    cmd.arg(if cpp { "-std=c++17" } else { "-std=c99" })
        .args([
            "-Wall",
            "-Wextra",
            "-Wpedantic",
            "-Werror",
            "-g",
            "-O1",
            "-pthread",
        ])
        .arg("-I")
        .arg(root().join("include"))
        .arg("-I")
        .arg(root().join("tests/c"));
    if build == Build::Sanitized {
        cmd.args([
            "-fsanitize=address,undefined",
            "-fno-sanitize-recover=all",
            "-fno-omit-frame-pointer",
        ]);
    }
    // DT_RPATH rather than DT_RUNPATH, so that the LD_LIBRARY_PATH cargo sets for tests
    // (which may list a stale copy of the library first) cannot override it.
    cmd.arg(&src)
        .arg("-o")
        .arg(&out)
        .arg("-L")
        .arg(&lib)
        .arg("-ldbtd");
    cmd.arg(format!("-Wl,--disable-new-dtags,-rpath,{}", lib.display()));
    cmd.arg("-lm");
    let o = cmd.output().expect("run the compiler");
    assert!(
        o.status.success(),
        "compiling {source} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn run(exe: &Path, args: &[&str]) -> Output {
    let o = Command::new(exe)
        .args(args)
        .env_remove("LD_LIBRARY_PATH")
        .env(
            "ASAN_OPTIONS",
            "detect_leaks=1:abort_on_error=0:halt_on_error=1",
        )
        .env("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
        .output()
        .expect("run the rig");
    assert!(
        o.status.success(),
        "{} {args:?} failed ({}):\n--- stdout\n{}\n--- stderr\n{}",
        exe.display(),
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The `key=value` lines a rig printed.
fn values(o: &Output) -> HashMap<String, String> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| {
            l.split_once('=')
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        })
        .collect()
}

fn num(v: &HashMap<String, String>, key: &str) -> f64 {
    v.get(key)
        .unwrap_or_else(|| panic!("rig printed no {key}"))
        .parse()
        .unwrap_or_else(|_| panic!("{key} is a number"))
}

fn params_with(overrides: &[(&str, f64)]) -> Params {
    let mut p = Params::default();
    for (name, value) in overrides {
        p.set(name, *value).unwrap();
    }
    p
}

/// Runs a baseline rig for each case and compares its summary with the core's run of the
/// same parameters and duration.
fn compare_with_core(exe: &Path) {
    let cases: [(f64, &[(&str, f64)]); 3] = [
        // The baseline: the default parameters (40 r/min, 18 m/h, 50 kN, DBTD with lateral
        // cutting) for 30 s.
        (30.0, &[]),
        // The same with lateral cutting off.
        (30.0, &[("lateral_cutting", 0.0)]),
        // The literal equations (the elastic collision zeta_p = 0), short of their runaway
        // at about 8.7 s.
        (5.0, &[("zeta_p", 0.0)]),
    ];
    for (duration, overrides) in cases {
        let mut args = vec![format!("{duration}")];
        args.extend(overrides.iter().map(|(n, v)| format!("{n}={v}")));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let got = values(&run(exe, &args));
        let p = params_with(overrides);
        let core = simulate(p, RunConfig::new(duration), None, |_| {})
            .expect("core run")
            .summary;
        let pairs = [
            ("mean_rop_m_per_h", core.mean_rop_m_per_h),
            ("mean_rpm", core.mean_rpm),
            ("stick_fraction", core.stick_fraction),
            ("f_torsional_hz", core.f_torsional_hz),
            ("ssi", core.ssi),
            ("ssfi", core.ssfi),
            ("lvii", core.lvii),
            ("contact_events", core.contact_events as f64),
            ("window_start", core.window_start_s),
            ("duration", core.duration_s),
        ];
        for (key, want) in pairs {
            let have = num(&got, key);
            let tol = 1e-9 * want.abs().max(1e-9);
            assert!(
                (have - want).abs() <= tol,
                "{} {args:?}: {key} = {have}, core {want}",
                exe.display()
            );
        }
        if duration >= 30.0 {
            let rop = core.mean_rop_m_per_h;
            assert!(
                (rop - 18.0).abs() / 18.0 < 0.04,
                "mean ROP {rop} m/h over the second half"
            );
        }
        if overrides.is_empty() {
            assert!(core.stick_fraction > 0.0, "the baseline sticks at 40 r/min");
        } else {
            // Each case is a different model from the baseline over the same time.
            let baseline = simulate(Params::default(), RunConfig::new(duration), None, |_| {})
                .expect("core run")
                .summary;
            assert!(
                (baseline.max_lateral_mm - core.max_lateral_mm).abs()
                    > 1e-3 * baseline.max_lateral_mm,
                "{args:?} repeats the baseline: max lateral {} mm in both",
                core.max_lateral_mm
            );
        }
    }
}

#[test]
fn c_baseline_matches_the_core() {
    let dir = scratch("baseline");
    compare_with_core(&compile(&dir, "tests/c/baseline.c", Build::Sanitized));
}

#[test]
fn cpp_rig_matches_the_core() {
    let dir = scratch("cpp");
    compare_with_core(&compile(&dir, "tests/cpp/rig.cpp", Build::Sanitized));
}

fn run_checks(source: &str, args: &[&str]) -> HashMap<String, String> {
    let dir = scratch(Path::new(source).file_stem().unwrap().to_str().unwrap());
    let exe = compile(&dir, source, Build::Sanitized);
    let o = run(&exe, args);
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(out.contains("checks passed"), "{source}: {out}");
    values(&o)
}

#[test]
fn c_error_paths() {
    run_checks("tests/c/errors.c", &[]);
}

#[test]
fn c_program_built_against_the_1_0_params_layout_works() {
    run_checks("tests/c/abi_1_0.c", &[]);
}

#[test]
fn c_program_built_against_the_1_2_params_layout_keeps_its_results() {
    run_checks("tests/c/abi_1_2.c", &[]);
}

#[test]
fn c_program_built_against_the_1_3_params_layout_keeps_equal_blades() {
    run_checks("tests/c/abi_1_3.c", &[]);
}

#[test]
fn c_program_built_against_the_1_4_params_layout_keeps_the_penalty_wall() {
    run_checks("tests/c/abi_1_4.c", &[]);
}

#[test]
fn c_program_built_against_the_1_5_outputs_layout_keeps_working() {
    run_checks("tests/c/abi_1_5.c", &[]);
}

#[test]
fn c_save_restore_is_bitwise() {
    run_checks("tests/c/state.c", &[]);
}

#[test]
fn c_threads_and_a_thousand_instances() {
    run_checks("tests/c/threads.c", &[]);
}

#[test]
fn c_indices_over_recorded_series() {
    run_checks("tests/c/indices.c", &[]);
}

#[test]
fn c_rig_owning_the_string_follows_the_model_bitwise() {
    for args in [
        &["10000"][..],
        &["10000", "start=1"][..],
        &["5000", "model=1", "start=1"][..],
    ] {
        let v = run_checks("tests/c/bitrock_rig.c", args);
        assert_eq!(num(&v, "max_relative_difference"), 0.0, "{args:?}");
        assert_eq!(num(&v, "first_bitwise_difference"), -1.0, "{args:?}");
        if args.contains(&"start=1") {
            assert!(
                num(&v, "stuck_steps") > 0.0,
                "a start from rest sticks first: {args:?}"
            );
        }
    }
}

#[test]
fn valgrind_finds_no_leak_and_no_invalid_access() {
    let valgrind = tool("valgrind");
    let dir = scratch("valgrind");
    for (source, args) in [
        ("tests/c/errors.c", &[][..]),
        ("tests/c/baseline.c", &["0.3"][..]),
    ] {
        let exe = compile(&dir, source, Build::Plain);
        let o = Command::new(&valgrind)
            .env_remove("LD_LIBRARY_PATH")
            .args([
                "--error-exitcode=1",
                "--leak-check=full",
                "--errors-for-leak-kinds=definite,indirect",
                "-q",
            ])
            .arg(&exe)
            .args(args)
            .output()
            .expect("run valgrind");
        assert!(
            o.status.success(),
            "valgrind {source} failed:\n{}\n{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// Symbols every GNU-linked shared object may define besides its own (linker-provided
/// section markers). The Rust toolchain adds none to a cdylib's dynamic table today.
const TOOLCHAIN_SYMBOLS: &[&str] = &["_init", "_fini", "_edata", "_end", "__bss_start"];

fn exported_symbols() -> Vec<String> {
    let lib = lib_dir().join("libdbtd.so");
    let o = Command::new(tool("nm"))
        .args(["-D", "--defined-only"])
        .arg(&lib)
        .output()
        .expect("run nm");
    assert!(
        o.status.success(),
        "nm failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| {
            l.split_whitespace()
                .nth(2)
                .map(|s| s.split('@').next().unwrap().to_string())
        })
        .collect()
}

#[test]
fn the_library_exports_only_dbtd_and_fmi2_symbols() {
    let symbols = exported_symbols();
    let stray: Vec<&String> = symbols
        .iter()
        .filter(|s| {
            !(s.starts_with("dbtd_")
                || s.starts_with("fmi2")
                || TOOLCHAIN_SYMBOLS.contains(&s.as_str()))
        })
        .collect();
    assert!(
        stray.is_empty(),
        "libdbtd.so exports symbols outside dbtd_* and fmi2*: {stray:?}"
    );
    // Every function the header declares is exported, and every exported dbtd_ symbol is
    // declared.
    let header = std::fs::read_to_string(root().join("include/dbtd.h")).unwrap();
    let declared: Vec<String> = header
        .lines()
        .filter_map(|l| {
            let before = &l[..l.find('(')?];
            let name = before.rsplit([' ', '*']).next()?;
            name.starts_with("dbtd_").then(|| name.to_string())
        })
        .collect();
    assert!(
        declared.len() > 30,
        "parsed {} declarations",
        declared.len()
    );
    for f in &declared {
        assert!(symbols.contains(f), "{f} is declared but not exported");
    }
    for s in symbols.iter().filter(|s| s.starts_with("dbtd_")) {
        assert!(
            declared.contains(s),
            "{s} is exported but not declared in include/dbtd.h"
        );
    }
}

/// Attribute `name="..."` of an XML start tag's text.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    Some(&tag[i..i + tag[i..].find('"')?])
}

#[test]
fn c_program_drives_the_fmi2_functions_of_the_library() {
    assert!(
        exported_symbols().iter().any(|s| s == "fmi2Instantiate"),
        "libdbtd.so does not export fmi2Instantiate"
    );
    // DBTD_FMI_DESCRIPTION may name another description (e.g. a freshly generated one).
    let description = std::env::var_os("DBTD_FMI_DESCRIPTION")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("modelDescription.xml"));
    let xml = std::fs::read_to_string(&description).unwrap_or_else(|e| {
        panic!(
            "cannot read {} ({e}): regenerate it with cargo run --release -p fmu -- --write-description",
            description.display()
        )
    });
    let head = &xml[xml
        .find("<fmiModelDescription")
        .expect("fmiModelDescription")..];
    let guid = attr(head, "guid").expect("guid attribute").to_string();
    let cs = &xml[xml.find("<CoSimulation").expect("CoSimulation element")..];
    let can_state = attr(cs, "canGetAndSetFMUstate") == Some("true");
    let mut outputs = Vec::new();
    for chunk in xml.split("<ScalarVariable").skip(1) {
        let end = chunk.find("</ScalarVariable>").unwrap_or(chunk.len());
        let var = &chunk[..end];
        if attr(var, "causality") == Some("output") && var.contains("<Real") {
            let name = attr(var, "name").unwrap().to_string();
            let vr: u32 = attr(var, "valueReference").unwrap().parse().unwrap();
            outputs.push((name, vr));
        }
    }
    assert!(
        !outputs.is_empty(),
        "modelDescription.xml lists no Real outputs"
    );

    let dir = scratch("fmi2");
    let exe = compile(&dir, "tests/c/fmi2_rig.c", Build::Sanitized);
    let (h, steps) = (0.01, 100);
    let mut args = vec![
        guid,
        format!("{h}"),
        format!("{steps}"),
        format!("{}", can_state as u8),
    ];
    args.extend(outputs.iter().map(|(n, vr)| format!("{n}={vr}")));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let probe = Command::new(&exe)
        .args(&args)
        .env_remove("LD_LIBRARY_PATH")
        .output()
        .expect("run fmi2_rig");
    let stderr = String::from_utf8_lossy(&probe.stderr);
    assert!(
        probe.status.success() || !stderr.contains("fmuGUID"),
        "the GUID of modelDescription.xml ({}) is not the library's: the file is stale, regenerate \
         it with the fmu packager (cargo run --release -p fmu -- --write-description):\n{stderr}",
        args[0]
    );
    let o = run(&exe, &args);
    let got = values(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("fmi2_rig: passed"));
    if can_state {
        assert_eq!(got.get("state_replay").map(String::as_str), Some("bitwise"));
    }
    // The FMU at its default start values is the core model with default parameters.
    let mut m = Model::new(Params::default()).unwrap();
    for i in 1..=steps {
        m.advance_to(i as f64 * h).unwrap();
    }
    let k = m.outputs().kin;
    for (name, want) in [
        ("x", k.x),
        ("y", k.y),
        ("z", k.z),
        ("theta", k.theta),
        ("vz", k.vz),
        ("omega", k.omega),
    ] {
        if let Some(v) = got.get(name) {
            let have: f64 = v.parse().unwrap();
            assert!(
                (have - want).abs() <= 1e-9 * want.abs().max(1e-9),
                "FMU output {name} = {have}, core {want}"
            );
        }
    }
}
