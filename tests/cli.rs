//! The command-line tool: good runs write what they promise, bad input gets a clear
//! message and a non-zero exit, never a panic.

use std::process::Command;

fn dbtd(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_dbtd"))
        .args(args)
        .output()
        .expect("run dbtd");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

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
            "unknown field",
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
        "12",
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
        svg.contains("SSI against rotary speed") && svg.contains("DBTD") && svg.contains("RGD")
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
