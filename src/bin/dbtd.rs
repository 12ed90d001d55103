//! `dbtd`: the command-line tool.
//!
//! `dbtd simulate` runs one case (by default the paper's baseline: DBTD, 40 r/min,
//! 18 m/h, 50 kN, 60 s), prints a readable summary, and can write the time series (CSV)
//! and the summary (JSON). `dbtd params` lists every parameter with its unit and default.

use clap::{Parser, Subcommand, ValueEnum};
use dbtd::model::{AxialDrive, M_PER_H, ModelKind, PARAMETERS, Params, RPM};
use dbtd::run::{RunConfig, Summary, simulate};
use std::io::{BufWriter, Write};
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
    /// (indices against speed, or a stick-slip map over speed and weight on bit).
    Plot(PlotArgs),
    /// List every parameter with its unit, default and description.
    Params,
}

#[derive(clap::Args)]
struct PlotArgs {
    /// A CSV written by `dbtd simulate --out` or `dbtd sweep --out`.
    input: PathBuf,
    /// The figure, .png or .svg.
    #[arg(long, short, value_name = "FILE.png|FILE.svg")]
    out: PathBuf,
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
    /// Weights on bit, N.
    #[arg(long)]
    wob: Option<String>,
    /// Sweep any parameter: NAME=A:B:STEP or NAME=a,b,c (repeatable).
    #[arg(long = "vary", value_name = "NAME=VALUES")]
    vary: Vec<String>,
    /// Fix any parameter for every case (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Parameter file (TOML or JSON) for every case.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Simulated time per case, s.
    #[arg(long, default_value_t = 60.0)]
    duration: f64,
    /// Parallel cases [default: all cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Output CSV; the JSON goes beside it. An existing CSV is resumed.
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
    /// Top-drive speed, r/min [default: 40].
    #[arg(long)]
    rpm: Option<f64>,
    /// Hook speed (nominal rate of penetration), m/h [default: 18]; not used with
    /// --axial wob.
    #[arg(long)]
    rop: Option<f64>,
    /// Weight on bit W0, N [default: 50000]: with --axial rop the static weight the
    /// string carries at t = 0 (the rock's mean WOB follows from the hook speed); with
    /// --axial wob the weight held on the bit.
    #[arg(long)]
    wob: Option<f64>,
    /// Axial drive: imposed hook speed (rop, the paper's Eq. 1) or imposed weight on bit
    /// (wob) [default: rop].
    #[arg(long, value_enum)]
    axial: Option<AxialArg>,
    /// Simulated time, s.
    #[arg(long, default_value_t = 60.0)]
    duration: f64,
    /// Summary window A:B, s [default: the second half of the run].
    #[arg(long, value_name = "A:B")]
    window: Option<String>,
    /// Internal time step, s [default: 0.0002].
    #[arg(long)]
    dt: Option<f64>,
    /// Set any parameter by name (repeatable), e.g. --set regen_order=6.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Parameter file (TOML or JSON) of parameter names and values.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// The literal equations of the paper: an elastic penalty collision (zeta_p = 0) and no
    /// lateral contact damping (c_contact = 0).
    #[arg(long)]
    literal: bool,
    /// Write the time series (CSV, units in the header).
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Output sample interval for the CSV and the indices, s.
    #[arg(long, default_value_t = 1e-3)]
    sample: f64,
    /// Write the summary as JSON.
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
        Command::Params => {
            print_params();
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

fn print_params() {
    let p = Params::default();
    println!(
        "{:<16} {:>14}  {:<10} description",
        "name", "default", "unit"
    );
    for info in PARAMETERS {
        println!(
            "{:<16} {:>14}  {:<10} {}",
            info.name,
            (info.get)(&p),
            info.unit,
            info.description
        );
    }
}

/// Reads a TOML or JSON parameter file over the defaults.
fn read_params_file(path: &Path) -> Result<Params, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let is_json =
        path.extension().is_some_and(|e| e == "json") || text.trim_start().starts_with('{');
    let parsed: Result<Params, String> = if is_json {
        serde_json::from_str(&text).map_err(|e| e.to_string())
    } else {
        toml::from_str(&text).map_err(|e| e.to_string())
    };
    parsed.map_err(|e| format!("bad parameter file {}: {e}", path.display()))
}

/// Applies each `--set NAME=VALUE` in order.
fn apply_sets(p: &mut Params, items: &[String]) -> Result<(), String> {
    for item in items {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("--set {item:?}: expected NAME=VALUE"))?;
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("--set {item:?}: {value:?} is not a number"))?;
        p.set(name.trim(), value).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The parameters of a `simulate` invocation: defaults, then the file, then the named
/// options, then each --set, then validation.
fn build_params(args: &SimulateArgs) -> Result<Params, String> {
    let mut p = match &args.params {
        Some(path) => read_params_file(path)?,
        None => Params::default(),
    };
    if let Some(m) = args.model {
        p.model = match m {
            ModelArg::Dbtd => ModelKind::Dbtd,
            ModelArg::Rgd => ModelKind::Rgd,
        };
    }
    if let Some(a) = args.axial {
        p.axial_drive = match a {
            AxialArg::Rop => AxialDrive::Rop,
            AxialArg::Wob => AxialDrive::Wob,
        };
    }
    let named = [
        ("--rpm", args.rpm, RPM, "omega0"),
        ("--rop", args.rop, M_PER_H, "v0"),
        ("--wob", args.wob, 1.0, "w0"),
        ("--dt", args.dt, 1.0, "dt"),
    ];
    for (flag, value, scale, name) in named {
        if let Some(v) = value {
            if !v.is_finite() {
                return Err(format!("{flag} {v} is not a finite number"));
            }
            p.set(name, v * scale).map_err(|e| e.to_string())?;
        }
    }
    if args.literal {
        p.c_contact = 0.0;
        p.zeta_p = 0.0;
    }
    apply_sets(&mut p, &args.set)?;
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

fn run_simulate(args: SimulateArgs) -> Result<(), String> {
    let params = build_params(&args)?;
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(format!(
            "--duration {} must be a positive number of seconds",
            args.duration
        ));
    }
    if !(args.sample.is_finite() && args.sample >= params.dt) {
        return Err(format!(
            "--sample {} must be at least the time step {}",
            args.sample, params.dt
        ));
    }
    let mut cfg = RunConfig::new(args.duration);
    cfg.sample_interval = args.sample;
    if let Some(w) = &args.window {
        let (a, b) = parse_window(w, args.duration)?;
        cfg = cfg.with_window(a, b);
    }
    let mut csv = match &args.out {
        Some(path) => Some(BufWriter::new(
            std::fs::File::create(path)
                .map_err(|e| format!("cannot create {}: {e}", path.display()))?,
        )),
        None => None,
    };
    let bar = progress_bar(args.quiet, &params, args.duration);
    let started = std::time::Instant::now();
    let run = simulate(
        params,
        cfg,
        csv.as_mut().map(|w| w as &mut dyn Write),
        |f| {
            if let Some(b) = &bar {
                if started.elapsed().as_secs_f64() > 1.0 {
                    b.set_position((f * 1000.0) as u64);
                }
            }
        },
    )
    .map_err(|e| e.to_string())?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(mut w) = csv {
        w.flush()
            .map_err(|e| format!("writing the time series: {e}"))?;
    }
    if let Some(path) = &args.summary {
        let json = serde_json::to_string_pretty(&run.summary).expect("summary serializes");
        std::fs::write(path, json + "\n")
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    if let Some(path) = &args.plot {
        let title = format!(
            "{} at {} r/min, {} m/h, {} kN",
            run.summary.model.to_uppercase(),
            run.summary.rpm_input,
            run.summary.rop_input_m_per_h,
            run.summary.wob_input_n / 1e3
        );
        dbtd::plot::plot_run(&run.series, &title, path)?;
    }
    // Warnings about the window go to stderr, also with -q.
    for w in &run.summary.warnings {
        eprintln!("dbtd: warning: {w}");
    }
    if !args.quiet {
        print_summary(&run.summary, &params);
    }
    Ok(())
}

fn run_plot(args: PlotArgs) -> Result<(), String> {
    let head = std::fs::read_to_string(&args.input)
        .map_err(|e| format!("cannot read {}: {e}", args.input.display()))?;
    let first = head.lines().next().unwrap_or("");
    if first.starts_with("time [s]") {
        let s = dbtd::plot::read_run_csv(&args.input)?;
        let name = args
            .input
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        dbtd::plot::plot_run(&s, &name, &args.out)
    } else {
        let t = dbtd::plot::read_sweep_csv(&args.input)?;
        dbtd::plot::plot_sweep(&t, &args.out)
    }
}

fn run_sweep(args: SweepArgs) -> Result<(), String> {
    use dbtd::sweep::Axis;
    let mut base = match &args.params {
        Some(path) => read_params_file(path)?,
        None => Params::default(),
    };
    apply_sets(&mut base, &args.set)?;
    let mut axes = Vec::new();
    for (name, text) in [
        ("model", &args.model),
        ("rpm", &args.rpm),
        ("rop", &args.rop),
        ("wob", &args.wob),
    ] {
        if let Some(t) = text {
            axes.push(Axis::parse(name, t)?);
        }
    }
    for item in &args.vary {
        let (name, values) = item
            .split_once('=')
            .ok_or_else(|| format!("--vary {item:?}: expected NAME=VALUES"))?;
        axes.push(Axis::parse(name.trim(), values)?);
    }
    if axes.is_empty() {
        return Err("nothing to sweep: give --rpm, --wob, --rop, --model or --vary".into());
    }
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(format!(
            "--duration {} must be a positive number of seconds",
            args.duration
        ));
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err("--jobs must be at least 1".into());
    }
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
        args.duration,
        jobs,
        &args.out,
        &json,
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
        dbtd::plot::plot_sweep(&dbtd::plot::read_sweep_csv(&args.out)?, path)?;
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
    let bad = || format!("--window {text:?}: expected A:B in seconds, 0 <= A < B <= {duration}");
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

fn print_summary(s: &Summary, p: &Params) {
    println!(
        "dbtd simulate: {} model, {} r/min, {} m/h, {} kN, {} s",
        s.model.to_uppercase(),
        s.rpm_input,
        s.rop_input_m_per_h,
        s.wob_input_n / 1e3,
        s.duration_s
    );
    if p.zeta_p > 0.0 || p.c_contact > 0.0 {
        println!(
            "  added assumptions: collision damping ratio zeta_p = {}, lateral contact damping c_contact = {} N.s/m (--literal: both 0)",
            p.zeta_p, p.c_contact
        );
    } else {
        println!("  literal equations (elastic penalty collision, no contact damping)");
    }
    println!(
        "  summary window        {:.1} .. {:.1} s ({}{})",
        s.window_start_s,
        s.window_end_s,
        s.window_rule,
        if s.window_settled {
            ""
        } else {
            ", not settled"
        }
    );
    if s.axial_drive == "wob" {
        println!(
            "  mean ROP              {:.3} m/h   (imposed WOB {} kN)",
            s.mean_rop_m_per_h,
            s.wob_input_n / 1e3
        );
    } else {
        println!(
            "  mean ROP              {:.3} m/h   (hook speed {} m/h)",
            s.mean_rop_m_per_h, s.rop_input_m_per_h
        );
    }
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    println!(
        "  mean WOB / TOB        {:.3} kN / {:.3} kN.m, MSE {} MPa, {} mm/rev",
        s.mean_wob_kn,
        s.mean_tob_knm,
        opt(s.mse_mpa),
        opt(s.mean_doc_mm_per_rev)
    );
    println!("  mean bit speed        {:.3} r/min", s.mean_rpm);
    println!(
        "  depth of cut          {:.3} mm mean, {:.3} mm steady",
        s.mean_depth_mm, s.steady_depth_mm
    );
    println!(
        "  stuck                 {:.1} % of the time",
        100.0 * s.stick_fraction
    );
    println!("  SSI / SSFI            {:.3} / {:.3}", s.ssi, s.ssfi);
    println!(
        "  LVII                  {:.3}  ({} lateral contact events)",
        s.lvii, s.contact_events
    );
    println!(
        "  dominant frequencies  torsional {:.3} Hz, axial {:.3} Hz, lateral {:.3} Hz",
        s.f_torsional_hz, s.f_axial_hz, s.f_lateral_hz
    );
    println!(
        "  whirl                 {:?} ({:.3} turns/s, {:.1} turns), max offset {:.3} mm",
        s.whirl, s.whirl_rate_turns_per_s, s.whirl_turns, s.max_lateral_mm
    );
    println!(
        "  {} steps in {:.2} s ({:.0} x real time)",
        s.steps,
        s.wall_seconds,
        s.duration_s / s.wall_seconds.max(1e-9)
    );
}
