//! `dbtd`: the command-line tool.
//!
//! `dbtd simulate` runs one case (by default the paper's baseline: DBTD, 40 r/min,
//! 18 m/h, 50 kN, 60 s), prints a readable summary, and can write the time series (CSV),
//! the summary (JSON) and a figure. `dbtd sweep` runs maps of cases, `dbtd plot` draws a
//! figure from a table, `dbtd params` lists every parameter with its unit and default.

#[path = "dbtd/names.rs"]
mod names;
#[path = "dbtd/params_io.rs"]
mod params_io;
#[path = "dbtd/recorder.rs"]
mod recorder;

use clap::{Parser, Subcommand, ValueEnum};
use dbtd::model::num::Num;
use dbtd::model::{AxialDrive, M_PER_H, MAX_BLADES, ModelKind, Params, RPM};
use dbtd::plot::{RunFigure, SweepFigure};
use dbtd::provenance::{Provenance, short};
use dbtd::run::{RunConfig, Summary, simulate_into};
use names::Origins;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "dbtd",
    version,
    about = "Drill-bit time-delay dynamics (DBTD and RGD models)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one case and summarise it.
    Simulate(SimulateArgs),
    /// Run a map of cases (ranges A:B:STEP or lists a,b,c) in parallel into a CSV.
    Sweep(SweepArgs),
    /// Draw a figure from a run CSV (time series, spectra, trajectory) or a sweep CSV
    /// (indices against the swept quantity, or a map over two swept quantities).
    Plot(PlotArgs),
    /// List every parameter with its unit, default and description.
    Params(ParamsArgs),
}

#[derive(clap::Args)]
struct ParamsArgs {
    /// Print a complete parameter file (TOML) of the defaults, for --params.
    #[arg(long, conflicts_with = "json")]
    toml: bool,
    /// Print the parameters as JSON (name, unit, kind, default, description).
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct PlotArgs {
    /// A CSV written by `dbtd simulate --out` or `dbtd sweep --out`.
    input: PathBuf,
    /// The figure, .png or .svg.
    #[arg(long, short, value_name = "FILE.png|FILE.svg")]
    out: PathBuf,
}

/// The options that `simulate` and `sweep` share: the model and its parameters.
#[derive(clap::Args)]
struct CaseArgs {
    /// Internal time step, s [default: 0.0002].
    #[arg(long)]
    dt: Option<f64>,
    /// Set any parameter by name (repeatable), e.g. --set regen_order=6; the command
    /// line's names rpm, rop_m_per_h, wob_kn and wob_n take its units.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Parameter file (TOML or JSON): SI names, or rpm, rop_m_per_h, wob_kn in those
    /// units (`dbtd params --toml` prints a complete one).
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// The literal equations of the paper: an elastic penalty collision (zeta_p = 0), no
    /// lateral contact damping (c_contact = 0) and no lateral stick (lateral_stick = 0).
    #[arg(long)]
    literal: bool,
    /// The lateral sticking state (lateral_stick): on, a blade at its lateral cutting
    /// limit meets a rigid wall, the bit centre stops at the collision and is held while
    /// the force on it stays within the wall's static friction range; off, the penalty
    /// collision of Eq. 9 [default: off].
    #[arg(long, value_enum, value_name = "on|off")]
    lateral_stick: Option<SwitchArg>,
    /// Axial drive: imposed hook speed (rop, the paper's Eq. 1) or imposed weight on bit
    /// (wob) [default: rop].
    #[arg(long, value_enum)]
    axial: Option<AxialArg>,
    /// Blade angles from the first blade, degrees, one per blade (e.g. 0,85,180,275 for
    /// four unequally spaced blades) [default: equal spacing].
    #[arg(long, value_name = "DEG,DEG,...")]
    blade_angles: Option<String>,
    /// Output sample interval for the CSV and the indices, s.
    #[arg(long, default_value_t = 1e-3)]
    sample: f64,
    /// Simulated time, s.
    #[arg(long, default_value_t = 60.0)]
    duration: f64,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct SweepArgs {
    /// Models to run: dbtd, rgd or dbtd,rgd.
    #[arg(long)]
    model: Option<String>,
    /// Top-drive speeds, r/min (A:B:STEP or a,b,c).
    #[arg(long)]
    rpm: Option<String>,
    /// Hook speeds, m/h.
    #[arg(long)]
    rop: Option<String>,
    /// Weights on bit W0, N (held on the bit with --axial wob).
    #[arg(long)]
    wob: Option<String>,
    /// Sweep any parameter: NAME=A:B:STEP or NAME=a,b,c (repeatable).
    #[arg(long = "vary", value_name = "NAME=VALUES")]
    vary: Vec<String>,
    #[command(flatten)]
    case: CaseArgs,
    /// Parallel cases [default: all cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Output CSV; the JSON and the record of the settings (.meta.json) go beside it. An
    /// existing CSV made with the same settings is resumed.
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
    /// Draw the sweep's figure (.png or .svg).
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    plot: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    Dbtd,
    Rgd,
}

/// `--lateral-stick`: the lateral sticking state on or off.
#[derive(Clone, Copy, ValueEnum)]
enum SwitchArg {
    /// On (lateral_stick = 1).
    On,
    /// Off (lateral_stick = 0).
    Off,
}

/// `--axial`: what the hook imposes.
#[derive(Clone, Copy, ValueEnum)]
enum AxialArg {
    /// Hook speed --rop imposed (the paper's Eq. 1); --wob is the static weight at t = 0.
    Rop,
    /// Weight on bit --wob held on the bit; the ROP follows from the rock, --rop unused.
    Wob,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct SimulateArgs {
    /// Model: the 4-DOF DBTD model or the axial-torsional RGD model.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Top-drive speed, r/min, 0 or more [default: 40].
    #[arg(long)]
    rpm: Option<f64>,
    /// Hook speed (imposed rate of penetration), m/h [default: 18]; not used with
    /// --axial wob.
    #[arg(long)]
    rop: Option<f64>,
    /// Weight on bit W0, N [default: 50000]: with --axial rop (the default) the static
    /// weight the string carries at t = 0, the rock's mean WOB following from the hook
    /// speed; with --axial wob the weight held on the bit, the ROP following from the rock.
    #[arg(long)]
    wob: Option<f64>,
    /// Summary window A:B, s [default: the second half of the run].
    #[arg(long, value_name = "A:B")]
    window: Option<String>,
    #[command(flatten)]
    case: CaseArgs,
    /// Write the time series (CSV, units in the header; - for stdout); the record of the
    /// settings goes beside it (.meta.json).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write the summary as JSON (- for stdout).
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
    /// Draw the run's figure (.png or .svg): time series, spectra, lateral trajectory.
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    plot: Option<PathBuf>,
    /// No progress bar and no printed summary.
    #[arg(long, short)]
    quiet: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate(args) => run_simulate(args),
        Command::Sweep(args) => run_sweep(args),
        Command::Plot(args) => run_plot(args),
        Command::Params(args) => {
            if args.toml {
                params_io::print_toml();
            } else if args.json {
                params_io::print_json();
            } else {
                params_io::print_table();
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("dbtd: error: {message}");
            ExitCode::from(2)
        }
    }
}

/// Applies each `--set NAME=VALUE` in order.
fn apply_sets(p: &mut Params, origins: &mut Origins, items: &[String]) -> Result<(), String> {
    for item in items {
        let (name, value) = item
            .split_once('=')
            .filter(|(name, _)| !name.trim().is_empty())
            .ok_or_else(|| format!("--set {item:?}: expected NAME=VALUE"))?;
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("--set {item:?}: {value:?} is not a number"))?;
        names::set(p, origins, name.trim(), value, "--set")?;
    }
    Ok(())
}

/// Applies the shared options in order: the file, the named options, `--literal`, each
/// `--set`; then validates, wording errors in the units the user typed.
fn build_params(
    case: &CaseArgs,
    model: Option<ModelArg>,
    named: &[(&str, Option<f64>)],
) -> Result<Params, String> {
    let mut p = Params::default();
    let mut origins = Origins::default();
    if let Some(path) = &case.params {
        params_io::read_file(path, &mut p, &mut origins)?;
    }
    if let Some(m) = model {
        p.model = match m {
            ModelArg::Dbtd => ModelKind::Dbtd,
            ModelArg::Rgd => ModelKind::Rgd,
        };
    }
    if let Some(a) = case.axial {
        p.axial_drive = match a {
            AxialArg::Rop => AxialDrive::Rop,
            AxialArg::Wob => AxialDrive::Wob,
        };
    }
    let units: [(&str, &'static str, f64, &'static str); 4] = [
        ("--rpm", "omega0", RPM, "r/min"),
        ("--rop", "v0", M_PER_H, "m/h"),
        ("--wob", "w0", 1.0, "N"),
        ("--dt", "dt", 1.0, "s"),
    ];
    let given = named
        .iter()
        .copied()
        .chain([("--dt", case.dt)])
        .filter_map(|(f, v)| v.map(|v| (f, v)));
    for (flag, v) in given {
        let &(_, name, scale, unit) = units.iter().find(|u| u.0 == flag).expect("known flag");
        if !v.is_finite() {
            return Err(format!("{flag} {v} is not a finite number"));
        }
        if flag == "--rpm" && v < 0.0 {
            return Err(format!(
                "--rpm {} r/min: the top drive turns forward only (0 r/min or more)",
                short(v)
            ));
        }
        origins.note(name, flag.to_string(), scale, unit);
        p.set(name, v * scale).map_err(|e| origins.explain(&e))?;
    }
    if let Some(a) = case.lateral_stick {
        p.lateral_stick = matches!(a, SwitchArg::On);
    }
    if let Some(list) = &case.blade_angles {
        p.blade_angles_deg = parse_blade_angles(list)?;
    }
    if case.literal {
        p.c_contact = 0.0;
        p.zeta_p = 0.0;
        p.lateral_stick = false;
    }
    apply_sets(&mut p, &mut origins, &case.set)?;
    p.validate().map_err(|e| origins.explain(&e))?;
    if !(case.duration.is_finite() && case.duration > 0.0) {
        return Err(format!(
            "--duration {} must be a positive number of seconds",
            Num(case.duration)
        ));
    }
    if !(case.sample.is_finite() && case.sample >= p.dt) {
        return Err(format!(
            "--sample {} s must be at least the time step {} s",
            Num(case.sample),
            Num(p.dt)
        ));
    }
    Ok(p)
}

/// `--blade-angles A,B,...`: one angle per blade, degrees (the rules are the model's).
fn parse_blade_angles(list: &str) -> Result<[f64; MAX_BLADES], String> {
    let mut out = [0.0; MAX_BLADES];
    let items: Vec<&str> = list.split(',').map(str::trim).collect();
    if items.len() > MAX_BLADES {
        return Err(format!(
            "--blade-angles {list:?}: {} angles, more than the {MAX_BLADES} blades a bit may have",
            items.len()
        ));
    }
    for (slot, item) in out.iter_mut().zip(&items) {
        *slot = item
            .parse()
            .map_err(|_| format!("--blade-angles {list:?}: {item:?} is not a number of degrees"))?;
    }
    Ok(out)
}

/// Checks an output path's extension against what the option writes.
fn check_extension(flag: &str, path: &Path, allowed: &[&str], hint: &str) -> Result<(), String> {
    if path == Path::new("-") {
        return Ok(());
    }
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if !allowed.iter().any(|a| a.eq_ignore_ascii_case(e)) => Err(format!(
            "{flag} {}: this option writes {}; {hint}",
            path.display(),
            allowed.join(" or ")
        )),
        _ => Ok(()),
    }
}

/// Checks a figure's file name before anything runs.
fn check_figure(flag: &str, path: &Path) -> Result<(), String> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("svg") => Ok(()),
        _ => Err(format!(
            "{flag} {}: figures are .png or .svg",
            path.display()
        )),
    }
}

fn model_name(p: &Params) -> &'static str {
    match p.model {
        ModelKind::Dbtd => "DBTD",
        ModelKind::Rgd => "RGD",
    }
}

/// Whether `path` names this process's stdout: `-`, or (Unix) a path to the very file
/// stdout is open on, such as `/dev/stdout`, `/dev/fd/1` or the file stdout is redirected
/// to.
fn is_stdout(path: &Path) -> bool {
    if path == Path::new("-") {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::fd::AsFd;
        use std::os::unix::fs::MetadataExt;
        let Ok(stdout) = std::io::stdout().as_fd().try_clone_to_owned() else {
            return false;
        };
        match (
            std::fs::metadata(path),
            std::fs::File::from(stdout).metadata(),
        ) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        false
    }
}

/// Writes `bytes` to the file `path` (created if need be), replacing what it held: over
/// the old content, then cut to the new length. Unlike truncating the file first, this
/// does not make ext4 write the old content back before the file is closed (its
/// replace-by-truncate safeguard, `auto_da_alloc`), about a millisecond when a run
/// rewrites the summary of the run before it. A pipe or a device (`/dev/stdout`,
/// `/dev/null`, a shell's process substitution) has no length to cut: it is only written.
fn write_over(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)?;
    f.write_all(bytes)?;
    if f.metadata()?.is_file() {
        f.set_len(bytes.len() as u64)?;
    }
    Ok(())
}

fn run_simulate(args: SimulateArgs) -> Result<(), String> {
    let params = build_params(
        &args.case,
        args.model,
        &[
            ("--rpm", args.rpm),
            ("--rop", args.rop),
            ("--wob", args.wob),
        ],
    )?;
    let csv_hint = "give a .csv file, or - for stdout (pandas reads it with read_csv and writes parquet or JSON)";
    if let Some(path) = &args.out {
        check_extension("--out", path, &["csv"], csv_hint)?;
    }
    if let Some(path) = &args.summary {
        check_extension(
            "--summary",
            path,
            &["json"],
            "give a .json file, or - for stdout",
        )?;
    }
    if let Some(path) = &args.plot {
        check_figure("--plot", path)?;
    }
    let dash = Path::new("-");
    let (out_to_stdout, summary_to_stdout) = (
        args.out.as_deref().is_some_and(is_stdout),
        args.summary.as_deref().is_some_and(is_stdout),
    );
    if out_to_stdout && summary_to_stdout {
        return Err("--out and --summary cannot both write to stdout".into());
    }
    // (the readable summary then goes to stderr, so as not to follow the CSV or JSON)
    let stdout_taken = out_to_stdout || summary_to_stdout;
    let duration = args.case.duration;
    let mut cfg = RunConfig::new(duration);
    cfg.sample_interval = args.case.sample;
    if let Some(w) = &args.window {
        let (a, b) = parse_window(w, duration)?;
        cfg = cfg.with_window(a, b);
    }
    let mut record = Provenance::new(&params, duration, cfg.sample_interval, cfg.window_start);
    let csv_file: Option<Box<dyn Write>> = match &args.out {
        Some(path) if path == dash => Some(Box::new(std::io::stdout().lock())),
        Some(path) => {
            Some(Box::new(std::fs::File::create(path).map_err(|e| {
                format!("cannot create {}: {e}", path.display())
            })?))
        }
        None => None,
    };
    let mut tee = recorder::Recorder::new(csv_file, args.plot.is_some());
    let bar = progress_bar(args.quiet, &params, duration);
    let started = std::time::Instant::now();
    let result = simulate_into(params, cfg, &mut tee, |f| {
        if let Some(b) = &bar {
            if started.elapsed().as_secs_f64() > 1.0 {
                b.set_position((f * 1000.0) as u64);
            }
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let (series, write_error) = tee.finish();
    if let Some(e) = write_error {
        return Err(format!("writing the time series: {e}"));
    }
    let failure = result.as_ref().err().map(|e| e.to_string());
    if let Some(e) = &failure {
        record.error = Some(e.clone());
        record.stopped_at_s = Some(series.last_time);
    }
    if let Some(path) = args.out.as_deref().filter(|p| *p != dash) {
        record.write_for(path)?;
    }
    let summary_json = match &result {
        Ok(run) => serde_json::to_value(&run.summary).expect("summary serializes"),
        Err(e) => serde_json::json!({
            "model": record.model,
            "rpm_input": record.rpm,
            "rop_input_m_per_h": record.rop_m_per_h,
            "wob_input_n": record.wob_n,
            "duration_s": duration,
            "completed": false,
            "stopped_at_s": series.last_time,
            "error": e.to_string(),
        }),
    };
    if let Some(path) = &args.summary {
        let text = serde_json::to_string_pretty(&summary_json).expect("summary serializes") + "\n";
        if path == dash {
            print!("{text}");
        } else {
            write_over(path, text.as_bytes())
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
    }
    if let Some(path) = &args.plot {
        let fig = RunFigure::from_record(Some(&record), &series.series, "");
        dbtd::plot::plot_run(&series.series, &fig, path)?;
    }
    match result {
        Ok(run) => {
            // Warnings about the window go to stderr, also with -q.
            for w in &run.summary.warnings {
                eprintln!("dbtd: warning: {w}");
            }
            if !args.quiet {
                let text = summary_text(&run.summary, &params);
                if stdout_taken {
                    eprint!("{text}");
                } else {
                    print!("{text}");
                }
            }
            Ok(())
        }
        Err(e) => {
            let mut m = format!(
                "{e}\n  the run stopped at t = {} s",
                short(series.last_time)
            );
            if let Some(path) = args.out.as_deref().filter(|p| *p != dash) {
                m.push_str(&format!(
                    "; {} is partial (0 to {} s of {} s)",
                    path.display(),
                    short(series.last_time),
                    short(duration)
                ));
            }
            if let Some(path) = args.summary.as_deref().filter(|p| *p != dash) {
                m.push_str(&format!("; {} records the error", path.display()));
            }
            if let Some(path) = &args.plot {
                m.push_str(&format!("; {} shows the run up to then", path.display()));
            }
            Err(m)
        }
    }
}

fn run_plot(args: PlotArgs) -> Result<(), String> {
    check_figure("--out", &args.out)?;
    // (read once: the first line says which table it is)
    let text = dbtd::input::read_text(&args.input, dbtd::input::MAX_TABLE)?;
    let first = text.lines().next().unwrap_or("");
    let record = Provenance::read_for(&args.input)?;
    if first.starts_with("time [s]") {
        let s = dbtd::plot::parse_run_csv(&text, &args.input)?;
        let name = args
            .input
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let fig = RunFigure::from_record(record.as_ref(), &s, &name);
        dbtd::plot::plot_run(&s, &fig, &args.out)
    } else {
        let t = dbtd::plot::parse_sweep_csv(&text, &args.input)?;
        let fig = SweepFigure::from_record(record.as_ref(), &t)?;
        dbtd::plot::plot_sweep(&t, &fig, &args.out)
    }
}

fn run_sweep(args: SweepArgs) -> Result<(), String> {
    use dbtd::sweep::Axis;
    let base = build_params(&args.case, None, &[])?;
    check_extension(
        "--out",
        &args.out,
        &["csv"],
        "give a .csv file (the JSON is written beside it)",
    )?;
    if args.out == Path::new("-") {
        return Err("--out -: a sweep writes its table to a file (it resumes from it)".into());
    }
    let mut axes = Vec::new();
    for (name, text) in [
        ("model", &args.model),
        ("rpm", &args.rpm),
        ("rop", &args.rop),
        ("wob", &args.wob),
    ] {
        if let Some(t) = text {
            let axis = Axis::parse(name, t)?;
            check_named_axis(&base, &axis, &format!("--{name}"))?;
            axes.push(axis);
        }
    }
    for item in &args.vary {
        let (name, values) = item
            .split_once('=')
            .filter(|(name, _)| !name.trim().is_empty())
            .ok_or_else(|| format!("--vary {item:?}: expected NAME=VALUES"))?;
        let name = name.trim();
        if dbtd::model::Params::info(name).is_err() && dbtd::sweep::unit_axis(name).is_none() {
            return Err(format!("--vary {item:?}: {}", names::unknown(name)));
        }
        let axis = Axis::parse(name, values)?;
        check_named_axis(&base, &axis, &format!("--vary {name}"))?;
        axes.push(axis);
    }
    if axes.is_empty() {
        return Err("nothing to sweep: give --rpm, --wob, --rop, --model or --vary".into());
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err("--jobs must be at least 1".into());
    }
    if let Some(path) = &args.plot {
        check_figure("--plot", path)?;
        dbtd::plot::sweep_layout(
            &axes
                .iter()
                .map(|a| (a.name.clone(), a.values.len()))
                .collect::<Vec<_>>(),
        )?;
    }
    let settings = dbtd::sweep::Settings {
        duration: args.case.duration,
        sample: args.case.sample,
    };
    let window = RunConfig::new(settings.duration).window_start;
    let mut record = Provenance::new(&base, settings.duration, settings.sample, window);
    record.axes = axes
        .iter()
        .map(|a| {
            (
                a.name.clone(),
                a.values
                    .iter()
                    .map(|v| dbtd::sweep::cell(&a.name, *v))
                    .collect(),
            )
        })
        .collect();
    let total: usize = axes.iter().map(|a| a.values.len()).product();
    let json = args.out.with_extension("json");
    let bar = (!args.quiet).then(|| {
        let b = indicatif::ProgressBar::with_draw_target(
            Some(total as u64),
            indicatif::ProgressDrawTarget::stderr(),
        );
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} sweep [{bar:40}] {pos}/{len} cases, eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        b
    });
    let started = std::time::Instant::now();
    let outcome = dbtd::sweep::run_sweep(
        base,
        &axes,
        settings,
        jobs,
        &args.out,
        &json,
        &record,
        &|done, todo| {
            if let Some(b) = &bar {
                b.set_length(todo as u64);
                b.set_position(done as u64);
            }
        },
    )?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(path) = &args.plot {
        let t = dbtd::plot::read_sweep_csv(&args.out)?;
        let fig = SweepFigure::from_record(Some(&record), &t)?;
        dbtd::plot::plot_sweep(&t, &fig, path)?;
    }
    if !args.quiet {
        println!(
            "dbtd sweep: {} cases run ({} failed), {} already in {}, {:.1} s on {} threads; JSON in {}",
            outcome.ran,
            outcome.failed,
            outcome.skipped,
            args.out.display(),
            started.elapsed().as_secs_f64(),
            jobs,
            json.display()
        );
    }
    Ok(())
}

/// Refuses a value of an axis in the command line's units (`--rpm`, `--rop`, `--wob`, or
/// `--vary` of an alias such as `wob_kn`; `flag` is what the user wrote) that no case could
/// run, in those units.
fn check_named_axis(base: &Params, axis: &dbtd::sweep::Axis, flag: &str) -> Result<(), String> {
    let Some((param, scale, unit)) = dbtd::sweep::unit_axis(&axis.name) else {
        return Ok(());
    };
    for &v in &axis.values {
        if param == "omega0" && v < 0.0 {
            return Err(format!(
                "{flag} {} r/min: the top drive turns forward only (0 r/min or more)",
                short(v)
            ));
        }
        let mut p = *base;
        let mut origins = Origins::default();
        origins.note(param, flag.to_string(), scale, unit);
        p.set(param, v * scale)
            .and_then(|_| p.validate())
            .map_err(|e| origins.explain(&e))?;
    }
    Ok(())
}

fn progress_bar(quiet: bool, p: &Params, duration: f64) -> Option<indicatif::ProgressBar> {
    // Runs expected to take under a second get no bar; the bar appears after a second.
    let expected = duration / p.dt
        * if p.model == ModelKind::Rgd {
            2e-7
        } else {
            1e-6
        };
    if quiet || expected < 0.5 {
        return None;
    }
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(1000),
        indicatif::ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} simulating [{bar:40}] {percent}% eta {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    Some(bar)
}

/// Parses `--window A:B` (s) for a run of `duration` seconds.
fn parse_window(text: &str, duration: f64) -> Result<(f64, f64), String> {
    let bad = || {
        format!(
            "--window {text:?}: expected A:B in seconds, 0 <= A < B <= {}",
            short(duration)
        )
    };
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite() && 0.0 <= a && a < b && b <= duration) {
        return Err(bad());
    }
    Ok((a, b))
}

/// The printed summary of a run, rounded for reading.
fn summary_text(s: &Summary, p: &Params) -> String {
    let mut out = String::new();
    let mut line = |l: String| {
        out.push_str(&l);
        out.push('\n');
    };
    line(format!(
        "dbtd simulate: {} model, {} r/min, {} m/h, {} kN, {} s",
        model_name(p),
        short(s.rpm_input),
        short(s.rop_input_m_per_h),
        short(s.wob_input_n / 1e3),
        short(s.duration_s)
    ));
    if p.zeta_p > 0.0 || p.c_contact > 0.0 || p.lateral_stick {
        line(format!(
            "  added assumptions: collision damping ratio zeta_p = {}, lateral contact damping c_contact = {} N.s/m, lateral stick {} (--literal: none)",
            short(p.zeta_p),
            short(p.c_contact),
            if p.lateral_stick { "on" } else { "off" }
        ));
    } else {
        line("  literal equations (elastic penalty collision, no contact damping)".into());
    }
    line(format!(
        "  summary window        {:.1} .. {:.1} s ({}{})",
        s.window_start_s,
        s.window_end_s,
        s.window_rule,
        if s.window_settled {
            ""
        } else {
            ", not settled"
        }
    ));
    if s.axial_drive == "wob" {
        line(format!(
            "  mean ROP              {:.3} m/h   (imposed WOB {} kN)",
            s.mean_rop_m_per_h,
            short(s.wob_input_n / 1e3)
        ));
    } else {
        line(format!(
            "  mean ROP              {:.3} m/h   (hook speed {} m/h)",
            s.mean_rop_m_per_h,
            short(s.rop_input_m_per_h)
        ));
    }
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    line(format!(
        "  mean WOB / TOB        {:.3} kN / {:.3} kN.m, MSE {} MPa, {} mm/rev",
        s.mean_wob_kn,
        s.mean_tob_knm,
        opt(s.mse_mpa),
        opt(s.mean_doc_mm_per_rev)
    ));
    line(format!("  mean bit speed        {:.3} r/min", s.mean_rpm));
    line(format!(
        "  depth of cut          {:.3} mm mean, {:.3} mm steady",
        s.mean_depth_mm, s.steady_depth_mm
    ));
    line(format!(
        "  stuck                 {:.1} % of the time",
        100.0 * s.stick_fraction
    ));
    if p.lateral_stick {
        line(format!(
            "  laterally stuck       {:.1} % of the time",
            100.0 * s.lateral_stick_fraction
        ));
    }
    line(format!(
        "  SSI / SSFI            {:.3} / {:.3}",
        s.ssi, s.ssfi
    ));
    line(format!(
        "  LVII                  {:.3}  ({} lateral contact events)",
        s.lvii, s.contact_events
    ));
    line(format!(
        "  dominant frequencies  torsional {:.3} Hz, axial {:.3} Hz, lateral {:.3} Hz",
        s.f_torsional_hz, s.f_axial_hz, s.f_lateral_hz
    ));
    line(format!(
        "  whirl                 {} ({:.3} turns/s, {:.1} turns), max offset {:.3} mm",
        dbtd::plot::whirl_words(s.whirl),
        s.whirl_rate_turns_per_s,
        s.whirl_turns,
        s.max_lateral_mm
    ));
    line(format!(
        "  {} steps in {:.2} s ({:.0} x real time)",
        s.steps,
        s.wall_seconds,
        s.duration_s / s.wall_seconds.max(1e-9)
    ));
    out
}
