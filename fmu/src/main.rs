//! Packager: builds DBTD.fmu and BitRock.fmu from the dbtd shared library, then runs the
//! paper's baseline case through DBTD.fmu as an importer would.
//!
//! ```text
//! cargo run --release -p fmu [-- --no-run] [--out DIR] [--duration S] [--no-build]
//! cargo run --release -p fmu -- --all-platforms        # linux64 (glibc 2.17), win64, aarch64-linux
//! cargo run --release -p fmu -- --install PREFIX       # the C API: lib, include, lib/pkgconfig
//! cargo run --release -p fmu -- --write-description   # regenerates the root modelDescription.xml
//! cargo run --release -p fmu -- --native-summary F.json --duration 5 [--set lateral_cutting=0]
//! ```
//! The native shared object is `$CARGO_TARGET_DIR/lean/release/libdbtd.so` (or
//! `target/lean/release/`), built first with `cargo build --release --lib -p dbtd
//! --no-default-features` (the library without the command-line tool's crates) unless
//! `--no-build`. It has a target directory of its own: a cdylib's build in `target/release`
//! has one fingerprint whatever its features, so the lean build there and the workspace's
//! (with the tool's features) would each make the other rebuild the library and everything
//! that depends on it. With
//! `--all-platforms` every binary comes from a `--target` build (`target/TRIPLE/release/`,
//! linux64 from `target/glibc-2.17/`; see [`platforms`]) and `DIR/dist/` receives one C API
//! archive per platform.

mod doc;
mod importer;
mod install;
mod platforms;

use dbtd::fmi2::variables::{Causality, FMU_KINDS, FmuKind};
use dbtd::fmi2::{guid, model_description};
use dbtd::model::{M_PER_H, Params, RPM};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

struct Args {
    out: PathBuf,
    run: bool,
    build: bool,
    duration: f64,
    write_description: bool,
    native_summary: Option<PathBuf>,
    set: Vec<(String, f64)>,
    all_platforms: bool,
    install: Option<PathBuf>,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu/ has a parent")
        .to_path_buf()
}

fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) if !d.is_empty() => {
            let d = PathBuf::from(d);
            if d.is_absolute() {
                d
            } else {
                std::env::current_dir().expect("cwd").join(d)
            }
        }
        _ => workspace_root().join("target"),
    }
}

/// Target directory of the native lean library (see the module doc).
fn lean_dir() -> PathBuf {
    target_dir().join("lean")
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        out: workspace_root().join("target").join("fmu"),
        run: true,
        build: true,
        duration: 60.0,
        write_description: false,
        native_summary: None,
        set: Vec::new(),
        all_platforms: false,
        install: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--no-run" => a.run = false,
            "--no-build" => a.build = false,
            "--write-description" => a.write_description = true,
            "--all-platforms" => a.all_platforms = true,
            "--install" => {
                a.install = Some(PathBuf::from(
                    it.next().ok_or("--install needs a prefix directory")?,
                ))
            }
            "--native-summary" => {
                a.native_summary = Some(PathBuf::from(
                    it.next().ok_or("--native-summary needs a file")?,
                ))
            }
            "--set" => {
                let kv = it.next().ok_or("--set needs name=value")?;
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| format!("--set {kv}: expected name=value"))?;
                let v: f64 = v.parse().map_err(|_| format!("--set {kv}: not a number"))?;
                a.set.push((k.to_string(), v));
            }
            "--out" => a.out = PathBuf::from(it.next().ok_or("--out needs a directory")?),
            "--duration" => {
                let v = it.next().ok_or("--duration needs seconds")?;
                a.duration = v
                    .parse()
                    .map_err(|_| format!("--duration {v}: not a number"))?;
                if !(a.duration.is_finite() && a.duration > 0.0) {
                    return Err(format!("--duration {v} must be positive"));
                }
            }
            "-h" | "--help" => {
                println!(
                    "usage: fmu [--no-run] [--no-build] [--all-platforms] [--out DIR] [--duration S]\n\
                     \x20      fmu --install PREFIX | --write-description\n\
                     \x20      fmu --native-summary FILE [--duration S] [--set NAME=VALUE]...\n\
                     builds DBTD.fmu and BitRock.fmu (default DIR: target/fmu), then runs the baseline case \
                     through DBTD.fmu; --all-platforms adds win64 and aarch64-linux binaries, links linux64 \
                     against glibc 2.17 and writes the C API archives to DIR/dist"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other:?} (try --help)")),
        }
    }
    Ok(a)
}

fn build_library() -> Result<(), String> {
    let status = platforms::lean_library_build(&workspace_root())
        .env("CARGO_TARGET_DIR", lean_dir())
        .status()
        .map_err(|e| format!("running cargo build: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo build --release --lib failed ({status})"))
    }
}

/// One binary of an archive: its `binaries/` folder, extension and bytes.
struct Binary {
    fmi_dir: &'static str,
    ext: &'static str,
    bytes: Vec<u8>,
}

/// Writes one archive.
fn package(kind: FmuKind, binaries: &[Binary], out: &Path) -> Result<PathBuf, String> {
    use zip::write::SimpleFileOptions;
    let path = out.join(format!("{}.fmu", kind.model_identifier()));
    let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut z = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut owned: Vec<(String, Vec<u8>)> = vec![(
        "modelDescription.xml".into(),
        model_description(kind).into_bytes(),
    )];
    for b in binaries {
        owned.push((
            format!(
                "binaries/{}/{}.{}",
                b.fmi_dir,
                kind.model_identifier(),
                b.ext
            ),
            b.bytes.clone(),
        ));
    }
    owned.extend([
        (
            "documentation/index.html".into(),
            doc::index_html(kind).into_bytes(),
        ),
        (
            "documentation/licenses/LICENSE.txt".into(),
            doc::license_text().into_bytes(),
        ),
    ]);
    for (name, bytes) in &owned {
        let o = if name.starts_with("binaries/") {
            opts.unix_permissions(0o755)
        } else {
            opts.unix_permissions(0o644)
        };
        z.start_file(name.as_str(), o)
            .map_err(|e| format!("{name}: {e}"))?;
        z.write_all(bytes).map_err(|e| format!("{name}: {e}"))?;
    }
    z.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// Extracts `fmu` into `dir` (as an importer would) and returns the shared object's path.
fn extract(fmu: &Path, dir: &Path, kind: FmuKind) -> Result<PathBuf, String> {
    let file = std::fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut z = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let _ = std::fs::remove_dir_all(dir);
    z.extract(dir)
        .map_err(|e| format!("extracting {}: {e}", fmu.display()))?;
    let so = dir
        .join("binaries/linux64")
        .join(format!("{}.so", kind.model_identifier()));
    if !so.is_file() {
        return Err(format!("{} has no {}", fmu.display(), so.display()));
    }
    let xml =
        std::fs::read_to_string(dir.join("modelDescription.xml")).map_err(|e| e.to_string())?;
    if !xml.contains(&format!("guid=\"{}\"", guid(kind))) {
        return Err("extracted modelDescription.xml does not carry the library's GUID".into());
    }
    Ok(so)
}

fn vr(kind: FmuKind, name: &str) -> u32 {
    kind.variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

/// Runs the baseline case through the extracted DBTD binary and prints a summary.
fn run_baseline(so: &Path, duration: f64) -> Result<(), String> {
    let k = FmuKind::Dbtd;
    let h = 1e-3;
    let omega0 = 40.0 * RPM;
    let v0 = 18.0 * M_PER_H;
    let w0 = 50e3;
    println!(
        "baseline through DBTD.fmu: {:.5} rad/s ({} r/min), {} m/s ({} m/h), W0 {} kN, {duration} s, {} ms steps",
        omega0,
        omega0 / RPM,
        v0,
        v0 / M_PER_H,
        w0 / 1e3,
        h * 1e3
    );
    let started = Instant::now();
    let slave = importer::Slave::start(
        so,
        guid(k),
        &[
            (vr(k, "omega0"), omega0),
            (vr(k, "v0"), v0),
            (vr(k, "w0"), w0),
        ],
    )?;
    let vrs = [vr(k, "z"), vr(k, "theta")];
    let stuck_vr = vr(k, "stuck");
    let n = (duration / h).round() as u64;
    // The summary window of dbtd::run::simulate (the second half of the run).
    let window_start = dbtd::run::RunConfig::new(duration).window_start;
    let mut at_window = None;
    let (mut stuck, mut samples) = (0u64, 0u64);
    let mut zt = [0.0; 2];
    let mut t_end = 0.0;
    let mut stopped = None;
    for i in 0..=n {
        let t = i as f64 * h;
        if i > 0
            && let Err(e) = slave.step((i - 1) as f64 * h, h)
        {
            stopped = Some(e);
            break;
        }
        t_end = t;
        if t + 1e-9 >= window_start {
            slave.get(&vrs, &mut zt)?;
            if at_window.is_none() {
                at_window = Some((t, zt));
            }
            stuck += slave.get_bool(stuck_vr)? as u64;
            samples += 1;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    if let Some(e) = &stopped {
        println!(
            "  WARNING: the run stopped at t = {t_end} s ({e}); the summary covers the steps done"
        );
    }
    let (t0, start) = at_window.ok_or("the run stopped before the summary window")?;
    let window = t_end - t0;
    let rop = (zt[0] - start[0]) / window / M_PER_H;
    let rpm = (zt[1] - start[1]) / window / RPM;
    let stick = stuck as f64 / samples.max(1) as f64;
    println!("  window {t0} s to {t_end} s");
    println!("  mean ROP        {rop:.3} m/h");
    println!("  mean bit speed  {rpm:.3} r/min");
    println!("  stick fraction  {stick:.4}");
    println!(
        "  wall time       {wall:.2} s ({:.1}x real time)",
        t_end / wall
    );

    // The same case on the core directly, for comparison.
    let started = Instant::now();
    let p = Params {
        omega0,
        v0,
        w0,
        ..Params::default()
    };
    let run = match dbtd::run::simulate(p, dbtd::run::RunConfig::new(duration), None, |_| {}) {
        Ok(r) => r,
        Err(e) => {
            println!("core run (dbtd::run::simulate) failed too: {e}");
            return Ok(());
        }
    };
    let s = &run.summary;
    println!(
        "core run (dbtd::run::simulate): ROP {:.3} m/h, {:.3} r/min, stick fraction {:.4}, wall {:.2} s",
        s.mean_rop_m_per_h,
        s.mean_rpm,
        s.stick_fraction,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn main() -> ExitCode {
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu: {e}");
            ExitCode::FAILURE
        }
    }
}

fn real_main() -> Result<(), String> {
    let args = parse_args()?;
    if args.write_description {
        let path = workspace_root().join("modelDescription.xml");
        std::fs::write(&path, model_description(FmuKind::Dbtd))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
        return Ok(());
    }
    if let Some(path) = &args.native_summary {
        // The core run without FMI, for the tests' comparison (same keys as `dbtd simulate --summary`).
        let mut p = Params::default();
        for (k, v) in &args.set {
            p.set(k, *v).map_err(|e| e.to_string())?;
        }
        let run = dbtd::run::simulate(p, dbtd::run::RunConfig::new(args.duration), None, |_| {})
            .map_err(|e| e.to_string())?;
        let json = serde_json::to_string_pretty(&run.summary).map_err(|e| e.to_string())?;
        std::fs::write(path, json).map_err(|e| format!("{}: {e}", path.display()))?;
        return Ok(());
    }
    if args.build {
        build_library()?;
    }
    let so_path = lean_dir().join("release").join("libdbtd.so");
    let read_lib = |path: &Path| {
        std::fs::read(path).map_err(|e| {
            format!(
                "{}: {e} (run the packager without --no-build to build it)",
                path.display()
            )
        })
    };
    if let Some(prefix) = &args.install {
        return install::install(&workspace_root(), &so_path, prefix);
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let binaries = if args.all_platforms {
        let dist = args.out.join("dist");
        std::fs::create_dir_all(&dist).map_err(|e| format!("{}: {e}", dist.display()))?;
        let mut binaries = Vec::new();
        for p in &platforms::PLATFORMS {
            let lib = if args.build {
                platforms::build(&workspace_root(), &target_dir(), p)?
            } else {
                p.lib_dir(&target_dir()).join(p.cargo_file)
            };
            binaries.push(Binary {
                fmi_dir: p.fmi_dir,
                ext: p.ext,
                bytes: read_lib(&lib)?,
            });
            let archive = install::release_archive(&workspace_root(), p, &lib, &dist)?;
            println!("built {}", archive.display());
        }
        binaries
    } else {
        vec![Binary {
            fmi_dir: "linux64",
            ext: "so",
            bytes: read_lib(&so_path)?,
        }]
    };
    for kind in FMU_KINDS {
        let path = package(kind, &binaries, &args.out)?;
        let vars = kind.variables();
        let count = |c| vars.iter().filter(|v| v.causality == c).count();
        println!(
            "built {} ({} inputs, {} parameters, {} outputs, GUID {})",
            path.display(),
            count(Causality::Input),
            count(Causality::Parameter),
            count(Causality::Output),
            guid(kind)
        );
    }
    if args.run {
        let dir = args.out.join(".extracted").join("DBTD");
        let so = extract(&args.out.join("DBTD.fmu"), &dir, FmuKind::Dbtd)?;
        run_baseline(&so, args.duration)?;
    }
    Ok(())
}
