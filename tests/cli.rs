//! The command-line tool: good runs write what they promise, bad input gets a clear
//! message and a non-zero exit, never a panic.

#[path = "shared/cli.rs"]
mod shared_cli;

use shared_cli::dbtd;
use std::process::Command;

#[test]
fn simulate_writes_csv_with_units_and_the_json_summary() {
    let dir = std::env::temp_dir().join(format!("dbtd-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, json) = (dir.join("run.csv"), dir.join("run.json"));
    let (ok, stdout, stderr) = dbtd(&[
        "simulate",
        "--duration",
        "4",
        "--rpm",
        "60",
        "--out",
        csv.to_str().unwrap(),
        "--summary",
        json.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("mean ROP"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("time [s],x [m]")
            && header.contains("omega [rad/s]")
            && header.contains("d_l4 [m]")
    );
    assert_eq!(text.lines().count(), 1 + 4001);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "mean_rop_m_per_h",
        "mean_rpm",
        "steady_depth_mm",
        "stick_fraction",
        "ssi",
        "ssfi",
        "lvii",
        "f_torsional_hz",
        "f_axial_hz",
        "f_lateral_hz",
        "whirl",
        "wall_seconds",
        "steps",
    ] {
        assert!(v.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(v["steps"], 20000);
    assert!((v["steady_depth_mm"].as_f64().unwrap() - 1.25).abs() < 1e-9);
    assert!((v["rpm_input"].as_f64().unwrap() - 60.0).abs() < 1e-9);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn parameter_files_and_set_are_applied_in_order() {
    let dir = std::env::temp_dir().join(format!("dbtd-cli-p-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("p.toml");
    std::fs::write(&toml, "model = \"rgd\"\nomega0 = 12.566370614359172\n").unwrap();
    let json = dir.join("s.json");
    let (ok, _, stderr) = dbtd(&[
        "simulate",
        "--params",
        toml.to_str().unwrap(),
        "--duration",
        "2",
        "--set",
        "v0=0.01",
        "-q",
        "--summary",
        json.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["model"], "rgd");
    assert!((v["rpm_input"].as_f64().unwrap() - 120.0).abs() < 1e-9);
    assert!((v["rop_input_m_per_h"].as_f64().unwrap() - 36.0).abs() < 1e-9);
    let jfile = dir.join("p.json");
    std::fs::write(&jfile, r#"{"n_blades": 3, "angular_nodes": 3600}"#).unwrap();
    let (ok, _, stderr) = dbtd(&[
        "simulate",
        "--params",
        jfile.to_str().unwrap(),
        "--duration",
        "1",
        "-q",
    ]);
    assert!(ok, "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_refused_with_a_message() {
    let dir = std::env::temp_dir().join(format!("dbtd-cli-b-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad_toml = dir.join("bad.toml");
    std::fs::write(&bad_toml, "m = \"heavy\"\n").unwrap();
    let unknown = dir.join("unknown.json");
    std::fs::write(&unknown, r#"{"mass": 3}"#).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["simulate".into(), "--rpm".into(), "abc".into()],
            "invalid value",
        ),
        (
            vec!["simulate".into(), "--set".into(), "foo=1".into()],
            "no parameter is named \"foo\"",
        ),
        (
            vec!["simulate".into(), "--set".into(), "m=-1".into()],
            "parameter m = -1 must be greater than zero",
        ),
        (
            vec!["simulate".into(), "--set".into(), "m".into()],
            "expected NAME=VALUE",
        ),
        (
            vec!["simulate".into(), "--set".into(), "m=x".into()],
            "is not a number",
        ),
        (
            vec![
                "simulate".into(),
                "--set".into(),
                "n_blades=20".into(),
                "--set".into(),
                "angular_nodes=7200".into(),
            ],
            "n_blades = 20",
        ),
        (
            vec!["simulate".into(), "--rpm".into(), "NaN".into()],
            "--rpm NaN is not a finite number",
        ),
        (
            vec!["simulate".into(), "--duration".into(), "-1".into()],
            "--duration",
        ),
        (
            vec!["simulate".into(), "--duration".into(), "0".into()],
            "--duration 0 must be a positive",
        ),
        (
            vec![
                "simulate".into(),
                "--params".into(),
                "/nonexistent/p.toml".into(),
            ],
            "cannot read",
        ),
        (
            vec![
                "simulate".into(),
                "--params".into(),
                bad_toml.to_string_lossy().into(),
            ],
            "bad parameter file",
        ),
        (
            vec![
                "simulate".into(),
                "--params".into(),
                unknown.to_string_lossy().into(),
            ],
            "no parameter is named \"mass\"",
        ),
        (
            vec![
                "simulate".into(),
                "--out".into(),
                "/nonexistent/dir/x.csv".into(),
                "--duration".into(),
                "1".into(),
            ],
            "cannot create",
        ),
        (
            vec!["simulate".into(), "--model".into(), "xyz".into()],
            "invalid value",
        ),
        (vec!["frobnicate".into()], "unrecognized subcommand"),
    ];
    for (args, expected) in cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, _, stderr) = dbtd(&refs);
        assert!(!ok, "{args:?} should fail");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_runaway_case_fails_cleanly() {
    let (ok, _, stderr) = dbtd(&["simulate", "--literal", "--duration", "60", "-q"]);
    assert!(!ok);
    assert!(stderr.contains("lateral motion is unbounded"), "{stderr}");
}

#[test]
fn params_lists_every_parameter() {
    let (ok, stdout, _) = dbtd(&["params"]);
    assert!(ok);
    for info in dbtd::model::PARAMETERS {
        assert!(stdout.contains(info.name), "{}", info.name);
    }
}

#[test]
fn sweep_runs_every_case_records_failures_and_resumes() {
    let dir = std::env::temp_dir().join(format!("dbtd-cli-s-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("map.csv");
    let args = [
        "sweep",
        "--rpm",
        "40:60:20",
        "--model",
        "dbtd,rgd",
        "--vary",
        "zeta_p=0,1",
        "--duration",
        "16",
        "--out",
        csv.to_str().unwrap(),
    ];
    let (ok, stdout, stderr) = dbtd(&args);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("8 cases run (2 failed)"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 9);
    assert!(
        lines[0].starts_with("model,rpm,zeta_p,mean_rop_m_per_h") && lines[0].ends_with(",error")
    );
    // The literal DBTD cases run away; their row carries the error, the others do not.
    let failed: Vec<&&str> = lines[1..]
        .iter()
        .filter(|l| l.contains("lateral motion is unbounded"))
        .collect();
    assert_eq!(failed.len(), 2);
    assert!(
        failed
            .iter()
            .all(|l| l.starts_with("dbtd,") && l.contains(",0,"))
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("map.json")).unwrap()).unwrap();
    assert_eq!(json.as_array().unwrap().len(), 8);
    // Resume: nothing is run again, and a longer map runs only the new cases.
    let (ok, stdout, _) = dbtd(&args);
    assert!(
        ok && stdout.contains("0 cases run") && stdout.contains("8 already"),
        "{stdout}"
    );
    let mut more = args.to_vec();
    more[2] = "40:80:20";
    let (ok, stdout, _) = dbtd(&more);
    assert!(
        ok && stdout.contains("4 cases run") && stdout.contains("8 already"),
        "{stdout}"
    );
    // Bad sweeps are refused.
    for (bad, msg) in [
        (
            vec!["sweep", "--rpm", "60:30:10", "--out", "x.csv"],
            "needs A <= B",
        ),
        (vec!["sweep", "--out", "x.csv"], "nothing to sweep"),
        (
            vec!["sweep", "--vary", "mass=1,2", "--out", "x.csv"],
            "no parameter",
        ),
    ] {
        let (ok, _, stderr) = dbtd(&bad);
        assert!(!ok && stderr.contains(msg), "{bad:?}: {stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn figures_are_drawn_from_runs_and_sweeps() {
    let dir = std::env::temp_dir().join(format!("dbtd-cli-f-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |n: &str| dir.join(n).to_string_lossy().into_owned();
    let (ok, _, stderr) = dbtd(&[
        "simulate",
        "--duration",
        "3",
        "-q",
        "--out",
        &p("run.csv"),
        "--plot",
        &p("run.png"),
    ]);
    assert!(ok, "{stderr}");
    let png = std::fs::read(p("run.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (ok, _, stderr) = dbtd(&["plot", &p("run.csv"), "--out", &p("run.svg")]);
    assert!(ok, "{stderr}");
    let svg = std::fs::read_to_string(p("run.svg")).unwrap();
    assert!(
        svg.contains("<svg")
            && svg.contains("speed [r/min]")
            && svg.contains("frequency [Hz]")
            && svg.contains("x [mm]")
    );
    let (ok, _, stderr) = dbtd(&[
        "sweep",
        "--rpm",
        "40,80",
        "--wob",
        "40e3,60e3",
        "--model",
        "rgd",
        "--duration",
        "3",
        "-q",
        "--out",
        &p("map.csv"),
    ]);
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = dbtd(&["plot", &p("map.csv"), "--out", &p("map.svg")]);
    assert!(ok, "{stderr}");
    let svg = std::fs::read_to_string(p("map.svg")).unwrap();
    assert!(svg.contains("weight on bit [kN]") && svg.contains("RGD: stuck fraction"));
    let (ok, _, stderr) = dbtd(&[
        "sweep",
        "--rpm",
        "40,80",
        "--model",
        "dbtd,rgd",
        "--duration",
        "3",
        "-q",
        "--out",
        &p("ix.csv"),
        "--plot",
        &p("ix.svg"),
    ]);
    assert!(ok, "{stderr}");
    let svg = std::fs::read_to_string(p("ix.svg")).unwrap();
    assert!(
        svg.contains("SSI, SSFI and LVII against rotary speed")
            && svg.contains("DBTD")
            && svg.contains("RGD")
    );
    for (args, msg) in [
        (
            vec!["plot".to_string(), p("run.csv"), "--out".into(), p("x.gif")],
            "figures are .png or .svg",
        ),
        (
            vec![
                "plot".to_string(),
                p("missing.csv"),
                "--out".into(),
                p("x.png"),
            ],
            "cannot read",
        ),
    ] {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, _, stderr) = dbtd(&refs);
        assert!(!ok && stderr.contains(msg), "{stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A fresh scratch directory for one test.
fn scratch(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dbtd-cli-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn errors_speak_the_units_typed_and_suggest_names() {
    for (args, expected) in [
        (
            vec!["simulate", "--rpm", "5000"],
            "--rpm 5000 r/min is outside 0..954 r/min",
        ),
        (
            vec!["simulate", "--rop", "-5"],
            "--rop -5 m/h must not be negative",
        ),
        (vec!["simulate", "--rpm", "-40"], "--rpm -40 r/min"),
        (
            vec!["simulate", "--wob", "-1"],
            "--wob -1 N must not be negative",
        ),
        (
            vec!["simulate", "--set", "omeag0=3"],
            "did you mean omega0? (`dbtd params` lists them all)",
        ),
        (
            vec!["simulate", "--set", "rpm=5000"],
            "rpm = 5000 r/min is outside",
        ),
        (
            vec!["sweep", "--rpm", "40,5000", "--out", "never.csv"],
            "--rpm 5000 r/min is outside",
        ),
        (
            vec!["sweep", "--vary", "regen=4,6", "--out", "never.csv"],
            "did you mean regen_order",
        ),
    ] {
        let (ok, _, stderr) = dbtd(&args);
        assert!(!ok && stderr.contains(expected), "{args:?}: {stderr}");
    }
    assert!(!std::path::Path::new("never.csv").exists());
}

#[test]
fn params_templates_round_trip_and_files_take_the_cli_names() {
    let dir = scratch("tpl");
    let (ok, toml, _) = dbtd(&["params", "--toml"]);
    assert!(ok);
    // Every parameter, the blade angles as their one list (a TOML key cannot be
    // `blade_angle_deg[i]` unquoted).
    for info in dbtd::model::PARAMETERS {
        let line = if info.name.starts_with("blade_angle_deg[") {
            "\nblade_angles_deg = []".to_string()
        } else {
            format!("\n{} = ", info.name)
        };
        assert!(toml.contains(&line), "{}", info.name);
    }
    std::fs::write(dir.join("p.toml"), &toml).unwrap();
    let (ok, json, _) = dbtd(&["params", "--json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(
        v["parameters"].as_array().unwrap().len(),
        dbtd::model::PARAMETERS.len()
    );
    assert_eq!(v["parameters"][0]["name"], "m");
    // The template is the defaults: the same summary as no file at all.
    let summary = |extra: &[&str]| {
        let mut args = vec!["simulate", "--duration", "2", "--summary", "-", "-q"];
        args.extend_from_slice(extra);
        let (ok, out, err) = dbtd(&args);
        assert!(ok, "{err}");
        let mut v: serde_json::Value = serde_json::from_str(&out).unwrap();
        v.as_object_mut().unwrap().remove("wall_seconds");
        v
    };
    let p = dir.join("p.toml");
    assert_eq!(summary(&[]), summary(&["--params", p.to_str().unwrap()]));
    let c = dir.join("c.toml");
    std::fs::write(
        &c,
        "rpm = 120\nrop_m_per_h = 10\nwob_kn = 60\nmodel = \"rgd\"\n",
    )
    .unwrap();
    let v = summary(&["--params", c.to_str().unwrap()]);
    assert!((v["rpm_input"].as_f64().unwrap() - 120.0).abs() < 1e-9);
    assert!((v["rop_input_m_per_h"].as_f64().unwrap() - 10.0).abs() < 1e-9);
    assert!((v["wob_input_n"].as_f64().unwrap() - 60e3).abs() < 1e-9);
    assert_eq!(v["model"], "rgd");
    std::fs::write(&c, "rpm = 120\nomega0 = 3\n").unwrap();
    let (ok, _, err) = dbtd(&["simulate", "--params", c.to_str().unwrap()]);
    assert!(!ok && err.contains("sets omega0 a second time"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn outputs_go_to_stdout_or_a_file_of_their_format() {
    let dir = scratch("out");
    let (ok, out, err) = dbtd(&[
        "simulate",
        "--duration",
        "1",
        "--set",
        "omega0=12.566",
        "--out",
        "-",
    ]);
    assert!(ok, "{err}");
    assert!(out.starts_with("time [s],x [m]") && out.lines().count() == 1002);
    // The readable summary goes to stderr when stdout carries data; headers are rounded
    // and the whirl is in words.
    assert!(err.contains("DBTD model, 120 r/min"), "{err}");
    assert!(
        err.contains("whirl                 none")
            || err.contains("whirl                 backward")
    );
    for (flag, name, msg) in [
        ("--out", "run.json", "this option writes csv"),
        ("--out", "run.parquet", "this option writes csv"),
        ("--summary", "s.csv", "this option writes json"),
    ] {
        let path = dir.join(name);
        let (ok, _, err) = dbtd(&["simulate", "--duration", "1", flag, path.to_str().unwrap()]);
        assert!(!ok && err.contains(msg), "{err}");
        assert!(!path.exists(), "{name} was written");
    }
    let (ok, _, err) = dbtd(&[
        "sweep",
        "--rpm",
        "40",
        "--out",
        dir.join("m.json").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("give a .csv file"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The summary file is written over what it held and cut to length, except where there is
/// no length to cut: a pipe or a device (regression: `--summary /dev/null` and a shell's
/// process substitution failed with "Invalid argument" when the length was cut).
#[test]
fn summaries_replace_longer_files_and_go_to_pipes_and_devices() {
    let dir = scratch("summary");
    let path = dir.join("s.json");
    std::fs::write(&path, vec![b'x'; 100_000]).unwrap();
    let (ok, _, err) = dbtd(&[
        "simulate",
        "--duration",
        "1",
        "--summary",
        path.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.len() < 100_000 && text.trim_end().ends_with('}'),
        "{text}"
    );
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["ssi"].is_number(), "{text}");
    if cfg!(unix) {
        let (ok, _, err) = dbtd(&["simulate", "--duration", "1", "--summary", "/dev/null"]);
        assert!(ok, "{err}");
        // The test's stdout is a pipe: the JSON alone goes there, as with `--summary -`,
        // with or without -q; the readable summary goes to stderr.
        for quiet in [true, false] {
            let mut args = vec!["simulate", "--duration", "1", "--summary", "/dev/stdout"];
            if quiet {
                args.push("-q");
            }
            let (ok, out, err) = dbtd(&args);
            assert!(ok, "{err}");
            let v: serde_json::Value = serde_json::from_str(&out).unwrap();
            assert!(v["ssi"].is_number(), "{out}");
            assert_eq!(err.contains("SSI"), !quiet, "{err}");
        }
        let (ok, _, err) = dbtd(&[
            "simulate",
            "--duration",
            "1",
            "--summary",
            "/dev/stdout",
            "--out",
            "-",
        ]);
        assert!(!ok && err.contains("cannot both write to stdout"), "{err}");
        // A table sent to a device has no record beside it (it was written into /dev).
        for dev in ["/dev/null", "/dev/stdout"] {
            let beside = format!("{dev}.meta.json");
            std::fs::remove_file(&beside).ok();
            let (ok, _, err) = dbtd(&["simulate", "-q", "--duration", "0.01", "--out", dev]);
            let written = std::path::Path::new(&beside).exists();
            std::fs::remove_file(&beside).ok();
            assert!(ok && !written, "{dev}: {err}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_failed_run_writes_its_summary_partial_csv_and_figure() {
    let dir = scratch("fail");
    let p = |n: &str| dir.join(n).to_string_lossy().into_owned();
    let (ok, _, err) = dbtd(&[
        "simulate",
        "--literal",
        "--duration",
        "16",
        "-q",
        "--out",
        &p("r.csv"),
        "--summary",
        &p("r.json"),
        "--plot",
        &p("r.svg"),
    ]);
    assert!(!ok);
    assert!(
        err.contains("lateral motion is unbounded") && err.contains("r.csv is partial"),
        "{err}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p("r.json")).unwrap()).unwrap();
    let stop = v["stopped_at_s"].as_f64().unwrap();
    assert!(v["error"].as_str().unwrap().contains("unbounded") && stop > 1.0 && stop < 12.0);
    assert_eq!(v["completed"], false);
    let svg = std::fs::read_to_string(p("r.svg")).unwrap();
    assert!(
        svg.contains("stopped at"),
        "the figure does not say the run stopped"
    );
    let rows = std::fs::read_to_string(p("r.csv")).unwrap().lines().count();
    assert!(rows > 1000 && rows < 12_000);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_plot_and_dbtd_plot_draw_the_same_figure() {
    let dir = scratch("same");
    let p = |n: &str| dir.join(n).to_string_lossy().into_owned();
    let (ok, _, err) = dbtd(&[
        "simulate",
        "--duration",
        "8",
        "--rpm",
        "120",
        "-q",
        "--out",
        &p("a.csv"),
        "--plot",
        &p("a.svg"),
    ]);
    assert!(ok, "{err}");
    let (ok, _, err) = dbtd(&["plot", &p("a.csv"), "--out", &p("b.svg")]);
    assert!(ok, "{err}");
    let (a, b) = (
        std::fs::read_to_string(p("a.svg")).unwrap(),
        std::fs::read_to_string(p("b.svg")).unwrap(),
    );
    assert!(a == b, "the two figures differ");
    assert!(a.contains("DBTD model, 120 r/min") && a.contains("summary window 4-8 s"));
    assert!(a.contains("top drive") && a.contains("whirl"));
    // RGD has no lateral motion: no lateral panels.
    let (ok, _, err) = dbtd(&[
        "simulate",
        "--model",
        "rgd",
        "--duration",
        "3",
        "-q",
        "--plot",
        &p("r.svg"),
    ]);
    assert!(ok, "{err}");
    let r = std::fs::read_to_string(p("r.svg")).unwrap();
    assert!(r.contains("RGD model") && !r.contains("x [mm]") && !r.contains("lateral"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweeps_record_their_settings_refuse_other_ones_and_sort_rows() {
    let dir = scratch("rec");
    let csv = dir.join("m.csv");
    let c = csv.to_str().unwrap();
    let base = [
        "sweep",
        "--vary",
        "zeta_p=0.4:0.8:0.2",
        "--rpm",
        "60,40",
        "--duration",
        "2",
        "-q",
        "--out",
        c,
        "--literal",
        "--dt",
        "0.0001",
        "--sample",
        "0.002",
    ];
    let (ok, _, err) = dbtd(&base);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let keys: Vec<String> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(2).collect::<Vec<_>>().join(","))
        .collect();
    assert_eq!(
        keys,
        ["40,0.4", "40,0.6", "40,0.8", "60,0.4", "60,0.6", "60,0.8"]
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("m.meta.json")).unwrap()).unwrap();
    assert_eq!(meta["duration_s"], 2.0);
    assert_eq!(meta["dt_s"], 0.0001);
    assert_eq!(meta["sample_s"], 0.002);
    assert_eq!(meta["changed"]["c_contact"], serde_json::Value::Null);
    assert!(meta["tool"].as_str().unwrap().starts_with("dbtd "));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("m.json")).unwrap()).unwrap();
    assert!(json[0]["steps"].is_u64() && json[0]["zeta_p"].is_f64() && json[0]["rpm"].is_f64());
    assert_eq!(json[0]["steps"], 20000);
    // A resume with other settings is refused, naming the difference.
    let mut other = base.to_vec();
    other[6] = "3";
    let (ok, _, err) = dbtd(&other);
    assert!(
        !ok && err.contains("--duration 3 s (the table has 2 s)"),
        "{err}"
    );
    let mut other = base.to_vec();
    other.extend(["--set", "regen_order=6"]);
    let (ok, _, err) = dbtd(&other);
    assert!(!ok && err.contains("regen_order = 6"), "{err}");
    let (ok, _, err) = dbtd(&base);
    assert!(ok, "{err}");
    // A figure needs something to draw against: refused before any case runs.
    let (ok, _, err) = dbtd(&[
        "sweep",
        "--model",
        "dbtd,rgd",
        "--out",
        dir.join("q.csv").to_str().unwrap(),
        "--plot",
        dir.join("q.png").to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("needs a swept quantity"), "{err}");
    assert!(!dir.join("q.csv").exists());
    // Any swept parameter can be the figure's axis.
    let (ok, _, err) = dbtd(&[
        "sweep",
        "--vary",
        "regen_order=4,8",
        "--duration",
        "2",
        "-q",
        "--out",
        dir.join("s.csv").to_str().unwrap(),
        "--plot",
        dir.join("s.svg").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(dir.join("s.svg")).unwrap();
    assert!(svg.contains("against regen_order") && svg.contains("2 s per case"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The `dbtd` lines of the README's `sh` blocks, in order.
fn readme_examples() -> Vec<String> {
    let readme = include_str!("../README.md");
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        if line.starts_with("```") {
            in_sh = !in_sh && line.trim() == "```sh";
            continue;
        }
        if in_sh && line.starts_with("dbtd ") {
            out.push(line.to_string());
        }
    }
    out
}

#[test]
fn the_readme_examples_run() {
    let examples = readme_examples();
    assert!(examples.len() >= 6, "the README lost its examples");
    assert!(examples.iter().any(|e| e.starts_with("dbtd plot ")));
    assert!(examples.iter().any(|e| e.contains("--plot")));
    let dir = scratch("readme");
    for example in &examples {
        let (command, redirect) = match example.split_once(" > ") {
            Some((c, file)) => (c, Some(file.trim())),
            None => (example.as_str(), None),
        };
        let mut args: Vec<String> = command
            .split_whitespace()
            .skip(1)
            .map(String::from)
            .collect();
        // A short duration: the README's examples, not its run times, are under test.
        if let Some(i) = args.iter().position(|a| a == "--duration") {
            args[i + 1] = "2".into();
        } else if matches!(args[0].as_str(), "simulate" | "sweep") {
            args.extend(["--duration".into(), "2".into()]);
        }
        let out = Command::new(env!("CARGO_BIN_EXE_dbtd"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .expect("run dbtd");
        assert!(
            out.status.success(),
            "README example `{example}` failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        if let Some(file) = redirect {
            std::fs::write(dir.join(file), &out.stdout).unwrap();
        }
    }
    for made in [
        "rgd70.json",
        "run.csv",
        "run.png",
        "run.svg",
        "whirl.csv",
        "speed.png",
        "map.png",
    ] {
        assert!(dir.join(made).exists(), "{made} was not written");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Found from outside (session 14): windows and runs too short to hold a step reported
/// means of 0 (a bit at 40 r/min with mean_rpm 0) as a settled summary; a window too short
/// to find a torsional frequency reported SSI 0, settled, without a word.
#[test]
fn windows_too_short_for_their_figures_are_refused_or_flagged() {
    let dir = scratch("short");
    let json = dir.join("s.json");
    let run = |args: &[&str]| {
        let mut all = vec!["simulate", "-q", "--summary", json.to_str().unwrap()];
        all.extend_from_slice(args);
        dbtd(&all)
    };
    for (args, want) in [
        (
            &["--duration", "5", "--window", "1e-300:2e-300"][..],
            "the summary window 1e-300..2e-300 s holds no internal step of dt = 0.0002 s",
        ),
        (
            &["--duration", "5", "--window", "4.99999:5"][..],
            "give a window at least dt long",
        ),
        (
            &["--duration", "0.0005"][..],
            "(the second half of the run) holds no internal step of dt = 0.0002 s, so nothing to average over: run for at least 4 dt",
        ),
        (
            &["--duration", "1e-300"][..],
            "a run of 1e-300 s takes no internal step of dt = 0.0002 s",
        ),
    ] {
        let (ok, _, stderr) = run(args);
        assert!(!ok, "{args:?} ran");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    // Four steps make a run, its second half a window (a step in it).
    let (ok, _, stderr) = run(&["--duration", "0.0008"]);
    assert!(ok, "{stderr}");
    // Under four 10 ms blocks no torsional frequency: the indices are flagged, not settled.
    let (ok, _, stderr) = run(&["--duration", "5", "--window", "4.99:5"]);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("too short to find a torsional frequency"),
        "{stderr}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["window_settled"], false);
    assert_eq!(v["warnings"].as_array().unwrap().len(), 1);
    assert!(v["mean_rpm"].as_f64().unwrap() > 10.0, "{v}");
    // One cycle is one cycle; the window's ends as people read them.
    let (ok, _, stderr) = run(&["--duration", "5", "--window", "4.9:5"]);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("window 4.9..5 s holds only 1 torsional cycle: too short"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Found from outside (session 14): `--sample 1e-300` answered with a 300-digit number, and
/// `--duration 1e300` with the limit of one C API call (2^27 steps) rather than a run's.
#[test]
fn messages_give_extreme_values_as_typed_and_the_runs_own_limit() {
    let (ok, _, stderr) = dbtd(&["simulate", "-q", "--duration", "5", "--sample", "1e-300"]);
    assert!(!ok);
    assert!(
        stderr.contains("--sample 1e-300 s must be at least the time step 0.0002 s"),
        "{stderr}"
    );
    let (ok, _, stderr) = dbtd(&["simulate", "-q", "--duration", "1e300"]);
    assert!(!ok);
    assert!(
        stderr.contains("a run of 1e300 s at dt = 0.0002 s takes 5e303 internal steps, more than the 1099511627776 (2^40) a run may take"),
        "{stderr}"
    );
    for (args, want) in [
        (
            &["simulate", "-q", "--set", "=1"][..],
            "--set \"=1\": expected NAME=VALUE",
        ),
        (
            &["sweep", "--vary", " =1,2", "--out", "x.csv"][..],
            "--vary \" =1,2\": expected NAME=VALUES",
        ),
    ] {
        let (ok, _, stderr) = dbtd(args);
        assert!(!ok && stderr.contains(want), "{args:?}: {stderr}");
    }
    for (args, longest) in [
        (&["simulate", "-q", "--duration", "-1e300"][..], 0),
        (
            &["simulate", "-q", "--set", "m=1e-300", "--duration", "1"][..],
            0,
        ),
        (
            &["simulate", "-q", "--window", "0:1e300", "--duration", "1"][..],
            0,
        ),
    ] {
        let (ok, _, stderr) = dbtd(args);
        assert!(!ok, "{args:?}");
        let digits = stderr
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(longest);
        assert!(digits <= 17, "{args:?}: {stderr}");
        assert!(!stderr.contains("0.000e0"), "{stderr}");
    }
}

/// Found from outside (session 14): `--vary wob_kn=...` was refused with "no parameter is
/// named wob_kn; did you mean wob_kn?": the sweep takes every name `--set` takes, in its
/// units.
#[test]
fn sweeps_vary_the_names_set_takes_in_their_units() {
    let dir = scratch("alias");
    let csv = dir.join("w.csv");
    let (ok, _, stderr) = dbtd(&[
        "sweep",
        "--vary",
        "wob_kn=40,60",
        "--vary",
        "rop_m_per_h=12",
        "--duration",
        "0.5",
        "-q",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..2], ["wob_kn", "rop_m_per_h"]);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row = text.lines().find(|l| l.starts_with("60,12,")).expect("row");
    let cells: Vec<&str> = row.split(',').collect();
    // The same case by --set, in the same units.
    let json = dir.join("s.json");
    let (ok, _, stderr) = dbtd(&[
        "simulate",
        "-q",
        "--duration",
        "0.5",
        "--set",
        "wob_kn=60",
        "--set",
        "rop_m_per_h=12",
        "--summary",
        json.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    // (the numbers as written: serde_json's parser may round a double's last digit)
    let text = std::fs::read_to_string(&json).unwrap();
    assert!(text.contains("\"wob_input_n\": 60000.0"), "{text}");
    for key in ["mean_rpm", "mean_rop_m_per_h", "ssi"] {
        let cell = cells[col(key)];
        assert!(
            text.contains(&format!("\"{key}\": {cell},")),
            "{key} = {cell}: {text}"
        );
    }
    // Values no case could run are refused in the units typed.
    let (ok, _, stderr) = dbtd(&[
        "sweep",
        "--vary",
        "wob_kn=-1",
        "--duration",
        "0.1",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("--vary wob_kn -1 kN must not be negative"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Found from outside (session 14): with the default steady start a slow top drive under the
/// default hook speed (5 r/min at 18 m/h) failed its first step with "the bit bounce grows
/// without bound"; the steady state it asks for is out of reach, and the message says so
/// and what to do. From rest the same case runs.
#[test]
fn a_steady_start_out_of_reach_is_refused_in_its_terms() {
    let (ok, _, stderr) = dbtd(&["simulate", "-q", "--rpm", "5", "--duration", "0.1"]);
    assert!(!ok);
    assert!(
        stderr.contains("(5 r/min) and v0 = 0.005 m/s (18 m/h) give a steady start (start = 0) that cuts 15 mm per blade")
            && stderr.contains("start from rest (start = 1)")
            && !stderr.contains("grows without bound"),
        "{stderr}"
    );
    for args in [
        &[
            "simulate",
            "-q",
            "--rpm",
            "5",
            "--set",
            "start=1",
            "--duration",
            "0.1",
        ][..],
        &[
            "simulate",
            "-q",
            "--rpm",
            "5",
            "--axial",
            "wob",
            "--duration",
            "0.1",
        ][..],
    ] {
        let (ok, _, stderr) = dbtd(args);
        assert!(ok, "{args:?}: {stderr}");
    }
}

/// Found from outside (session 14): `dbtd plot` drew a run CSV with NaN or 1e308 in the
/// centre's x (a trajectory of nothing, "whirl backward (NaN turns)"), took times that run
/// backwards, and read a word in a swept column as a missing value. The cells a figure
/// draws must be numbers it can draw; only the lateral depth may be empty (no contact),
/// and a sweep's summary cells may be empty (a failed case) or words (the whirl).
#[test]
fn plot_refuses_cells_it_cannot_draw() {
    let dir = scratch("cells");
    let csv = dir.join("run.csv");
    let (ok, _, stderr) = dbtd(&[
        "simulate",
        "-q",
        "--duration",
        "0.2",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let with = |f: &dyn Fn(usize, &str) -> String| -> String {
        let mut out = vec![lines[0].to_string()];
        out.extend(lines[1..].iter().enumerate().map(|(i, l)| f(i, l)));
        out.join("\n") + "\n"
    };
    // Column 2 is x [m]; the last one d_l4, the first d_l1 four from the end.
    let set_cell = |l: &str, col: usize, v: &str| {
        let mut c: Vec<String> = l.split(',').map(String::from).collect();
        c[col] = v.into();
        c.join(",")
    };
    let d_l1 = lines[0]
        .split(',')
        .position(|h| h.starts_with("d_l1"))
        .unwrap();
    for (name, body, want) in [
        (
            "nan",
            with(&|i, l| {
                if i == 3 {
                    set_cell(l, 1, "NaN")
                } else {
                    l.into()
                }
            }),
            "row 4, column x: \"NaN\" is not a number the figure can draw",
        ),
        (
            "huge",
            with(&|i, l| {
                if i == 3 {
                    set_cell(l, 1, "1e308")
                } else {
                    l.into()
                }
            }),
            "row 4, column x: \"1e308\"",
        ),
        (
            "empty",
            with(&|i, l| if i == 3 { set_cell(l, 1, "") } else { l.into() }),
            "row 4, column x: an empty cell",
        ),
        (
            "back",
            with(&|i, l| {
                if i == 3 {
                    set_cell(l, 0, "0")
                } else {
                    l.into()
                }
            }),
            "row 4: time 0 s does not follow the previous row's 0.002 s",
        ),
    ] {
        let path = dir.join(format!("{name}.csv"));
        std::fs::write(&path, body).unwrap();
        let png = dir.join(format!("{name}.png"));
        let (ok, _, stderr) = dbtd(&[
            "plot",
            "--out",
            png.to_str().unwrap(),
            path.to_str().unwrap(),
        ]);
        assert!(!ok, "{name} drawn");
        assert!(stderr.contains(want), "{name}: {stderr}");
        assert!(!png.exists(), "{name}");
    }
    // No contact: the lateral depth may be empty.
    let gaps = dir.join("gaps.csv");
    std::fs::write(&gaps, with(&|_, l| set_cell(l, d_l1, ""))).unwrap();
    let png = dir.join("gaps.png");
    let (ok, _, stderr) = dbtd(&[
        "plot",
        "--out",
        png.to_str().unwrap(),
        gaps.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    // A sweep: a failed case (empty summary) and the whirl's words are read, a word in a
    // swept column is refused.
    let sweep = dir.join("sweep.csv");
    let (ok, _, stderr) = dbtd(&[
        "sweep",
        "-q",
        "--rpm",
        "1e-3,60",
        "--duration",
        "0.3",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let png = dir.join("sweep.png");
    let (ok, _, stderr) = dbtd(&[
        "plot",
        "--out",
        png.to_str().unwrap(),
        sweep.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let table = std::fs::read_to_string(&sweep)
        .unwrap()
        .replace("\n60,", "\nabc,");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, table).unwrap();
    let (ok, _, stderr) = dbtd(&[
        "plot",
        "--out",
        png.to_str().unwrap(),
        bad.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        stderr.contains("row 2, column rpm: \"abc\" is not a number"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Found from outside (session 14): `dbtd sweep --out /dev/full` never returned (resuming,
/// it read the device's endless bytes), and `dbtd plot /dev/zero` or `--params /dev/zero`
/// read until memory ran out. The files the tool reads must be regular files of a bounded
/// size. And a figure that cannot be written said so as a Rust value
/// ("BackendError(DrawingError(ImageError(IoError(Os { ...").
#[test]
fn devices_are_refused_as_inputs_and_unwritable_figures_say_why() {
    for dev in ["/dev/zero", "/dev/full"] {
        if !std::path::Path::new(dev).exists() {
            continue;
        }
        for args in [
            &["plot", "--out", "never.png", dev][..],
            &["simulate", "-q", "--duration", "0.1", "--params", dev][..],
            &[
                "sweep",
                "-q",
                "--rpm",
                "40",
                "--duration",
                "0.1",
                "--out",
                dev,
            ][..],
        ] {
            let (ok, _, stderr) = dbtd(args);
            assert!(!ok, "{args:?}");
            assert!(
                stderr.contains(&format!("{dev} is not a regular file")),
                "{args:?}: {stderr}"
            );
        }
    }
    let dir = scratch("unwritable");
    let csv = dir.join("run.csv");
    let (ok, _, stderr) = dbtd(&[
        "simulate",
        "-q",
        "--duration",
        "0.1",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    for ext in ["png", "svg"] {
        let out = dir.join("missing").join(format!("f.{ext}"));
        let (ok, _, stderr) = dbtd(&[
            "plot",
            "--out",
            out.to_str().unwrap(),
            csv.to_str().unwrap(),
        ]);
        assert!(!ok);
        assert!(
            stderr.contains("cannot write") && stderr.contains("No such file or directory"),
            "{stderr}"
        );
        assert!(
            !stderr.contains("Os {") && !stderr.contains("Error("),
            "{stderr}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
