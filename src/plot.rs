//! Figures: a run's time series, spectra and lateral trajectory; a sweep's indices against
//! the swept quantity (DBTD beside RGD) and its map over two swept quantities. PNG or SVG
//! by the file's extension. Text needs a TrueType font: DejaVu Sans from the system
//! (Debian `fonts-dejavu-core`), or the file named by `DBTD_FONT`.
//!
//! Figures are titled from the table's record ([`Provenance`]) and say their window; a
//! model without lateral motion (RGD) gets no lateral panels.

use crate::model::indices::Whirl;
use crate::model::num::Num;
use crate::model::{PARAMETERS, RPM};
use crate::provenance::{Provenance, short};
use crate::run::Series;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use rustfft::{FftPlanner, num_complex::Complex};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// Registers the font once per process.
fn ensure_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let candidates: Vec<String> =
            std::env::var("DBTD_FONT").into_iter().chain(FONT_PATHS.iter().map(|s| s.to_string())).collect();
        let path = candidates.iter().find(|p| Path::new(p).is_file()).ok_or_else(|| {
            format!("no TrueType font for the figure text: install fonts-dejavu-core or set DBTD_FONT (looked at {})", candidates.join(", "))
        })?;
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read font {path}: {e}"))?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| format!("{path} is not a usable font"))
    })
    .clone()
}

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing failed: {e:?}")
}

/// Draws with the backend the extension asks for. The file is made first, so that a path
/// that cannot be written says why in the system's words (the image encoder's error reads
/// as a Rust value), and removed if drawing fails.
fn with_backend(
    path: &Path,
    size: (u32, u32),
    draw: impl Fn(DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
    draw_svg: impl Fn(DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    ensure_font()?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let svg = match ext.as_deref() {
        Some("png") => false,
        Some("svg") => true,
        _ => return Err(format!("{}: figures are .png or .svg", path.display())),
    };
    let cannot_write = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", path.display());
    std::fs::File::create(path).map_err(|e| cannot_write(&e))?;
    let drawn = if svg {
        let root = SVGBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(err)
            .and_then(|_| draw_svg(root.clone()))
            .and_then(|_| root.present().map_err(|e| cannot_write(&e)))
    } else {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(err)
            .and_then(|_| draw(root.clone()))
            .and_then(|_| root.present().map_err(|e| cannot_write(&e)))
    };
    if drawn.is_err() {
        std::fs::remove_file(path).ok();
    }
    drawn
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    // A flat series still gets a readable range.
    let pad = ((hi - lo) * 0.05).max(1e-3 * lo.abs().max(hi.abs()).max(1.0));
    (lo - pad, hi + pad)
}

const COLORS: [RGBColor; 5] = [
    RGBColor(31, 90, 180),
    RGBColor(200, 40, 40),
    RGBColor(0, 140, 60),
    RGBColor(160, 50, 170),
    RGBColor(0, 0, 0),
];

/// One line of a chart: its legend name, points, colour, and whether to mark the points.
struct Line<'a> {
    name: &'a str,
    x: &'a [f64],
    y: &'a [f64],
    color: RGBColor,
    dashed: bool,
    markers: bool,
}

impl<'a> Line<'a> {
    fn new(name: &'a str, x: &'a [f64], y: &'a [f64], color: RGBColor) -> Line<'a> {
        Line {
            name,
            x,
            y,
            color,
            dashed: false,
            markers: false,
        }
    }
}

/// Splits the finite points of a series into runs, so that gaps (NaN) stay gaps.
fn runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (a, b) in x.iter().zip(y) {
        if a.is_finite() && b.is_finite() {
            out.last_mut().expect("one run").push((*a, *b));
        } else if !out.last().expect("one run").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// A line chart of several named series sharing an x axis, the legend in a corner it
/// leaves the lines visible in ([`legend_place`]).
fn lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Line],
    x_range: Option<(f64, f64)>,
) -> Result<(), String> {
    lines_at(area, title, (x_label, y_label), series, x_range, None)
}

/// The corners a legend may take, in order of preference (0 to 3).
fn legend_corner(i: usize) -> SeriesLabelPosition {
    match i {
        0 => SeriesLabelPosition::UpperRight,
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        _ => SeriesLabelPosition::LowerLeft,
    }
}

/// Where a legend box taking the fractions `box_frac` (of the plot's width and height)
/// covers no line of `series` drawn over `xr` x `yr`: the first corner of
/// [`legend_corner`] holding none of their points, or else the upper right with the top
/// of the y range raised so that the box lies above every point. Returns the corner and
/// the (possibly raised) y range.
fn legend_place(
    series: &[Line],
    xr: (f64, f64),
    yr: (f64, f64),
    box_frac: (f64, f64),
) -> (SeriesLabelPosition, (f64, f64)) {
    let (fx, fy) = (box_frac.0.clamp(0.0, 1.0), box_frac.1.clamp(0.0, 0.8));
    let (sx, sy) = (xr.1 - xr.0, yr.1 - yr.0);
    let mut counts = [0usize; 4];
    for s in series {
        for (x, y) in s.x.iter().zip(s.y) {
            let (u, v) = ((x - xr.0) / sx, (y - yr.0) / sy);
            if !(u.is_finite() && v.is_finite() && (0.0..=1.0).contains(&u)) {
                continue;
            }
            let (left, right) = (u <= fx, u >= 1.0 - fx);
            let (low, high) = (v <= fy, v >= 1.0 - fy);
            counts[0] += (high && right) as usize;
            counts[1] += (high && left) as usize;
            counts[2] += (low && right) as usize;
            counts[3] += (low && left) as usize;
        }
    }
    match counts.iter().position(|c| *c == 0) {
        Some(i) => (legend_corner(i), yr),
        // Raise the top so that the data end below the box (a little gap beneath it).
        None => (
            SeriesLabelPosition::UpperRight,
            (yr.0, yr.0 + sy / (1.0 - fy) * 1.03),
        ),
    }
}

/// [`lines`] with the legend at `legend` (`None`: where [`legend_place`] puts it).
fn lines_at<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    series: &[Line],
    x_range: Option<(f64, f64)>,
    legend: Option<SeriesLabelPosition>,
) -> Result<(), String> {
    let xr = x_range.unwrap_or_else(|| range(series.iter().flat_map(|s| s.x.iter().copied())));
    let yr = range(series.iter().flat_map(|s| {
        s.x.iter()
            .zip(s.y)
            .filter(|(x, _)| **x >= xr.0 && **x <= xr.1)
            .map(|(_, y)| *y)
    }));
    let (legend, yr) = match legend {
        Some(at) => (at, yr),
        None => {
            // The plot's size (the area less margins, label areas and caption) and the
            // legend's at its 14-point font.
            let (pw, ph) = area.dim_in_pixel();
            let (w, h) = (
                (pw as f64 - 16.0 - 66.0).max(1.0),
                (ph as f64 - 16.0 - 40.0 - 30.0).max(1.0),
            );
            let names: Vec<&str> = series
                .iter()
                .map(|s| s.name)
                .filter(|n| !n.is_empty())
                .collect();
            let (box_w, box_h) = legend_box(&names, names.len(), 14.0);
            legend_place(series, xr, yr, (box_w / w, box_h / h))
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 19))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(66)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| short(*v))
        .y_label_formatter(&|v| short(*v))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    for s in series {
        let color = s.color;
        let width = if s.dashed { 1 } else { 2 };
        let mut first = true;
        for run in runs(s.x, s.y) {
            let anno = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(
                        run.clone(),
                        8,
                        6,
                        color.stroke_width(width),
                    ))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(LineSeries::new(run.clone(), color.stroke_width(width)))
                    .map_err(err)?
            };
            // (a series without a name, such as the one model of a sweep, has no entry)
            if first && !s.name.is_empty() {
                // The symbol drawn as the series is: a dashed series gets two dashes.
                let gap = if s.dashed { (7, 11) } else { (18, 18) };
                anno.label(s.name).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (gap.0, 0)], color.stroke_width(width))
                        + PathElement::new(vec![(gap.1, 0), (18, 0)], color.stroke_width(width))
                });
                first = false;
            }
            if s.markers {
                chart
                    .draw_series(run.iter().map(|p| Circle::new(*p, 4, color.filled())))
                    .map_err(err)?;
            }
        }
    }
    if series.len() > 1 && series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(legend)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Amplitude spectrum of `v` sampled every `dt` s, up to `f_max` Hz: (f, amplitude).
pub fn spectrum(v: &[f64], dt: f64, f_max: f64) -> (Vec<f64>, Vec<f64>) {
    let n = v.len();
    if n < 4 {
        return (vec![], vec![]);
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = v.iter().map(|&x| Complex::new(x - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let df = 1.0 / (n as f64 * dt);
    let kmax = ((f_max / df) as usize).min(n / 2);
    (
        (1..=kmax).map(|k| k as f64 * df).collect(),
        (1..=kmax).map(|k| 2.0 * buf[k].norm() / n as f64).collect(),
    )
}

/// The frequency range that holds the spectrum: up to where 99.5 % of its power lies,
/// with a quarter more, at least 1 Hz.
pub fn spectrum_range(f: &[f64], a: &[f64]) -> f64 {
    let total: f64 = a.iter().map(|x| x * x).sum();
    if total.is_nan() || total <= 0.0 {
        return 3.0f64.min(f.last().copied().unwrap_or(3.0));
    }
    let mut acc = 0.0;
    for (fi, ai) in f.iter().zip(a) {
        acc += ai * ai;
        if acc >= 0.995 * total {
            return (fi * 1.25).max(1.0).min(f.last().copied().unwrap_or(1.0));
        }
    }
    f.last().copied().unwrap_or(1.0)
}

/// "backward", "forward" or "none": the whirl as people write it.
pub fn whirl_words(w: Whirl) -> &'static str {
    match w {
        Whirl::Forward => "forward",
        Whirl::Backward => "backward",
        Whirl::None => "none",
        Whirl::Mixed => "mixed",
    }
}

/// What a run's figure shows beside its samples: title, window and reference inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct RunFigure {
    /// First title line: the case.
    pub title: String,
    /// Second line: the window and, for a failed run, why it stopped.
    pub subtitle: String,
    /// Time window shown, s.
    pub window: (f64, f64),
    /// Top-drive speed, r/min (the reference line of the bit speed).
    pub rpm: Option<f64>,
    /// Hook speed, m/h (the reference line of the axial velocity).
    pub rop: Option<f64>,
    /// Whether the model has lateral motion (DBTD); RGD's figure has no lateral panels.
    pub lateral: bool,
}

impl RunFigure {
    /// The figure of `s` as its record describes it; without one, the window rule of
    /// `simulate` (after the first quarter, at most 10 s) and the file's `name`.
    pub fn from_record(record: Option<&Provenance>, s: &Series, name: &str) -> RunFigure {
        let end = s.t.last().copied().unwrap_or(0.0);
        let moves = s.x.iter().chain(&s.y).any(|v| v.is_finite() && *v != 0.0);
        let Some(r) = record else {
            let start = (0.25 * end).min(10.0);
            return RunFigure {
                title: name.to_string(),
                subtitle: format!(
                    "shown {}-{} s (the summary window of a {} s run)",
                    short(start),
                    short(end),
                    short(end)
                ),
                window: (start, end),
                rpm: None,
                rop: None,
                lateral: moves,
            };
        };
        let mut title = format!(
            "{} model, {} r/min, {} m/h, {} kN",
            r.model.to_uppercase(),
            short(r.rpm),
            short(r.rop_m_per_h),
            short(r.wob_n / 1e3)
        );
        let extra = fixed_changes(r, &["omega0", "v0", "w0", "model"]);
        if !extra.is_empty() {
            title.push_str(&format!(", {extra}"));
        }
        let (window, subtitle) = match (&r.error, r.stopped_at_s) {
            (Some(e), Some(t)) => (
                (0.0, t),
                format!(
                    "stopped at {} s of {} s: {}; shown 0-{} s",
                    short(t),
                    short(r.duration_s),
                    e.split(':').next().unwrap_or(e),
                    short(t)
                ),
            ),
            _ => (
                (r.window_start_s, r.duration_s),
                format!(
                    "summary window {}-{} s of a {} s run",
                    short(r.window_start_s),
                    short(r.duration_s),
                    short(r.duration_s)
                ),
            ),
        };
        RunFigure {
            title,
            subtitle,
            window,
            rpm: Some(r.rpm),
            rop: Some(r.rop_m_per_h),
            lateral: r.model == "dbtd",
        }
    }
}

/// The parameters a record changed from the defaults, but `skip`, as "name = value" (the
/// literal equations named as such).
fn fixed_changes(r: &Provenance, skip: &[&str]) -> String {
    let mut parts = Vec::new();
    let literal = r.changed.get("zeta_p") == Some(&0.0);
    if literal {
        parts.push("literal equations (zeta_p = 0)".to_string());
    }
    for (k, v) in &r.changed {
        if skip.contains(&k.as_str()) || (literal && k == "zeta_p") {
            continue;
        }
        let unit = PARAMETERS
            .iter()
            .find(|p| p.name == k)
            .map_or("", |p| p.unit);
        let unit = if unit == "1" { "" } else { unit };
        parts.push(format!(
            "{k} = {}{}{unit}",
            short(*v),
            if unit.is_empty() { "" } else { " " }
        ));
    }
    parts.join(", ")
}

/// The samples of `s` within `window`.
fn window_of(s: &Series, window: (f64, f64)) -> Series {
    let keep: Vec<usize> = (0..s.t.len())
        .filter(|&i| s.t[i] + 1e-9 >= window.0 && s.t[i] <= window.1 + 1e-9)
        .collect();
    let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    Series {
        dt: s.dt,
        t: pick(&s.t),
        omega: pick(&s.omega),
        vz: pick(&s.vz),
        x: pick(&s.x),
        y: pick(&s.y),
        vx: pick(&s.vx),
        d_a: pick(&s.d_a),
        d_l: pick(&s.d_l),
        rpm: pick(&s.rpm),
    }
}

fn dashboard<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    s: &Series,
    fig: &RunFigure,
) -> Result<(), String> {
    let (top, body) = root.split_vertically(64);
    let w = top.dim_in_pixel().0 as i32;
    top.draw(&Text::new(
        fig.title.clone(),
        (w / 2, 8),
        ("sans-serif", 24)
            .into_font()
            .into_text_style(&top)
            .pos(Pos::new(HPos::Center, VPos::Top)),
    ))
    .map_err(err)?;
    top.draw(&Text::new(
        fig.subtitle.clone(),
        (w / 2, 38),
        ("sans-serif", 16)
            .into_font()
            .into_text_style(&top)
            .pos(Pos::new(HPos::Center, VPos::Top)),
    ))
    .map_err(err)?;
    let rows = if fig.lateral { 4 } else { 3 };
    let panels = body.split_evenly((rows, 2));
    let dt = s.dt;
    let xr = Some(fig.window);
    let rop: Vec<f64> = s.vz.iter().map(|v| v * 3600.0).collect();
    let da: Vec<f64> = s.d_a.iter().map(|v| v * 1e3).collect();
    let t_ends = [fig.window.0, fig.window.1];
    // Bit speed with the top-drive speed, and its spectrum.
    let rpm_ref = fig.rpm.map(|r| [r, r]);
    let mut speed = vec![Line::new("bit", &s.t, &s.rpm, COLORS[0])];
    if let Some(r) = &rpm_ref {
        speed.push(Line {
            dashed: true,
            ..Line::new("top drive", &t_ends, r, BLACK)
        });
    }
    lines(
        &panels[0],
        "Bit speed",
        "time [s]",
        "speed [r/min]",
        &speed,
        xr,
    )?;
    let (f1, a1) = spectrum(&s.rpm, dt, 0.5 / dt);
    let f1max = spectrum_range(&f1, &a1);
    lines(
        &panels[1],
        "Spectrum of the bit speed",
        "frequency [Hz]",
        "amplitude [r/min]",
        &[Line::new("bit speed", &f1, &a1, COLORS[0])],
        Some((0.0, f1max)),
    )?;
    // Axial velocity with the hook speed, and its spectrum.
    let rop_ref = fig.rop.map(|r| [r, r]);
    let mut axial = vec![Line::new("bit", &s.t, &rop, COLORS[1])];
    if let Some(r) = &rop_ref {
        axial.push(Line {
            dashed: true,
            ..Line::new("hook", &t_ends, r, BLACK)
        });
    }
    lines(
        &panels[2],
        "Axial velocity",
        "time [s]",
        "velocity [m/h]",
        &axial,
        xr,
    )?;
    let (f2, a2) = spectrum(&rop, dt, 0.5 / dt);
    let f2max = spectrum_range(&f2, &a2);
    lines(
        &panels[3],
        "Spectrum of the axial velocity",
        "frequency [Hz]",
        "amplitude [m/h]",
        &[Line::new("axial velocity", &f2, &a2, COLORS[1])],
        Some((0.0, f2max)),
    )?;
    if !fig.lateral {
        let (depth, _) = panels[4].split_horizontally(panels[4].dim_in_pixel().0 * 2);
        return lines(
            &depth,
            "Axial depth of cut, blade 1",
            "time [s]",
            "depth [mm]",
            &[Line::new("axial", &s.t, &da, COLORS[2])],
            xr,
        );
    }
    // Lateral motion: position, spectrum, depths of cut (lateral only in contact), orbit.
    let xs: Vec<f64> = s.x.iter().map(|v| v * 1e3).collect();
    let ys: Vec<f64> = s.y.iter().map(|v| v * 1e3).collect();
    lines(
        &panels[4],
        "Bit centre",
        "time [s]",
        "position [mm]",
        &[
            Line::new("x", &s.t, &xs, COLORS[0]),
            Line::new("y", &s.t, &ys, COLORS[3]),
        ],
        xr,
    )?;
    let (f3, a3) = spectrum(&xs, dt, 0.5 / dt);
    let f3max = spectrum_range(&f3, &a3);
    lines(
        &panels[5],
        "Spectrum of the lateral position x",
        "frequency [Hz]",
        "amplitude [mm]",
        &[Line::new("x", &f3, &a3, COLORS[0])],
        Some((0.0, f3max)),
    )?;
    let dl: Vec<f64> = s
        .d_l
        .iter()
        .map(|v| if *v > 0.0 { v * 1e3 } else { f64::NAN })
        .collect();
    lines(
        &panels[6],
        "Depths of cut, blade 1",
        "time [s]",
        "depth [mm]",
        // (the axial line drawn last, over the dense lateral contacts of fast whirl)
        &[
            Line::new("lateral (drawn while in contact)", &s.t, &dl, COLORS[1]),
            Line::new("axial", &s.t, &da, COLORS[2]),
        ],
        xr,
    )?;
    let omega0 = fig.rpm.map_or(1.0, |r| r * RPM);
    orbit(&panels[7], &xs, &ys, omega0, None, None)
}

/// Largest distance of the bit centre from the hole axis over its samples, mm.
fn reach_of(xs: &[f64], ys: &[f64]) -> f64 {
    xs.iter()
        .zip(ys)
        .map(|(a, b)| a.hypot(*b))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
}

/// Rows of the orbit's legend.
const ORBIT_LEGEND_ROWS: usize = 4;

/// Width and height (pixels) of a legend box of `rows` rows at a `font`-point font, from
/// its longest label: an estimate on the generous side (a character about 0.54 of the
/// font size, the symbol and padding 3.5 font sizes; a row the font size and 6 pixels).
fn legend_box(labels: &[&str], rows: usize, font: f64) -> (f64, f64) {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    (
        (chars as f64 * 0.54 + 3.5) * font,
        rows as f64 * (font + 6.0) + font - 1.0,
    )
}

/// The orbit's legend box at its 13-point font ([`legend_box`]).
fn legend_size(labels: &[&str]) -> (f64, f64) {
    legend_box(labels, ORBIT_LEGEND_ROWS, 13.0)
}

/// Axis ranges (mm) of an orbit drawn at equal aspect in a plotting area of `w` x `h`
/// pixels: the disc of radius `extent` (mm) about the axis fits, and a free strip at the
/// left or at the top, whichever leaves the disc larger, holds the legend box (`legend`,
/// pixels) at the upper left without covering the orbit.
fn orbit_ranges(w: f64, h: f64, extent: f64, legend: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let (lw, lh) = (legend.0 + 10.0, legend.1 + 10.0);
    // Pixels a millimetre with the strip at the left, and at the top.
    let left = h.min(w - lw).max(1.0) / (2.0 * extent);
    let top = w.min(h - lh).max(1.0) / (2.0 * extent);
    if left >= top {
        let half_h = 0.5 * h / left;
        ((extent - w / left, extent), (-half_h, half_h))
    } else {
        let half_w = 0.5 * w / top;
        ((-half_w, half_w), (-extent, h / top - extent))
    }
}

/// The bit centre's orbit at equal aspect, with the circle of its largest offset (where
/// the gauge meets the hole wall), arrowheads in the direction of travel and the whirl.
/// `reach` (mm) fixes the axis scale (panels compared on one scale); `caption` replaces
/// the whirl read from the samples (a caller that has the run's summary, or a run that
/// stopped).
fn orbit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    xs: &[f64],
    ys: &[f64],
    omega0: f64,
    scale: Option<f64>,
    caption: Option<&str>,
) -> Result<(), String> {
    let reach = reach_of(xs, ys);
    let extent = scale.unwrap_or(reach).max(reach).max(1e-6) * 1.15;
    let caption = match caption {
        Some(c) => format!("Bit centre seen from above: {c}"),
        None => {
            let (whirl, turns) = crate::model::indices::whirl(
                &xs.iter().map(|v| v * 1e-3).collect::<Vec<_>>(),
                &ys.iter().map(|v| v * 1e-3).collect::<Vec<_>>(),
                omega0,
            );
            format!(
                "Bit centre seen from above: whirl {} ({:.1} turns)",
                whirl_words(whirl),
                turns.abs()
            )
        }
    };
    let (pw, ph) = area.dim_in_pixel();
    let (margin, xl, yl, cap) = (8.0, 40.0, 66.0, 30.0);
    let w = (pw as f64 - 2.0 * margin - yl).max(10.0);
    let h = (ph as f64 - 2.0 * margin - xl - cap).max(10.0);
    let offset_label = format!("largest offset {reach:.1} mm (gauge on the wall)");
    let sense = if omega0 >= 0.0 {
        "counter-clockwise"
    } else {
        "clockwise"
    };
    let sense_label = format!("bit turns {sense}");
    let (xr, yr) = orbit_ranges(w, h, extent, legend_size(&[&offset_label, &sense_label]));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 19))
        .margin(margin as u32)
        .x_label_area_size(xl as u32)
        .y_label_area_size(yl as u32)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x [mm]")
        .y_desc("y [mm]")
        .x_label_formatter(&|v| short(*v))
        .y_label_formatter(&|v| short(*v))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let circle: Vec<(f64, f64)> = (0..=240)
        .map(|i| {
            let a = i as f64 / 240.0 * std::f64::consts::TAU;
            (reach * a.cos(), reach * a.sin())
        })
        .collect();
    chart
        .draw_series(DashedLineSeries::new(circle, 6, 5, BLACK.stroke_width(1)))
        .map_err(err)?
        .label(offset_label)
        .legend(|(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (7, 0)], BLACK.stroke_width(1))
                + PathElement::new(vec![(11, 0), (18, 0)], BLACK.stroke_width(1))
        });
    chart
        .draw_series(LineSeries::new(
            xs.iter().zip(ys).map(|(a, b)| (*a, *b)),
            COLORS[0].stroke_width(1),
        ))
        .map_err(err)?
        .label("bit centre")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], COLORS[0].stroke_width(2)));
    // Arrowheads at eight points of the last half of the window.
    let n = xs.len();
    let size = extent * 0.06;
    let mut heads = Vec::new();
    for k in 0..8 {
        let i = n / 2 + k * n / 16;
        let j = (i + (n / 200).max(1)).min(n.saturating_sub(1));
        if j <= i || i >= n {
            continue;
        }
        let (dx, dy) = (xs[j] - xs[i], ys[j] - ys[i]);
        let len = dx.hypot(dy);
        if len.is_nan() || len <= 0.0 {
            continue;
        }
        let (ux, uy) = (dx / len, dy / len);
        let tip = (xs[j], ys[j]);
        let back = (tip.0 - ux * size, tip.1 - uy * size);
        heads.push(Polygon::new(
            vec![
                tip,
                (back.0 - uy * size * 0.5, back.1 + ux * size * 0.5),
                (back.0 + uy * size * 0.5, back.1 - ux * size * 0.5),
            ],
            COLORS[1].filled(),
        ));
    }
    chart
        .draw_series(heads)
        .map_err(err)?
        .label("direction of travel")
        .legend(|(x, y)| {
            Polygon::new(
                vec![(x + 15, y), (x + 5, y - 5), (x + 5, y + 5)],
                COLORS[1].filled(),
            )
        });
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .map_err(err)?
        .label(sense_label)
        .legend(move |(x, y)| {
            // A ring with an arrowhead at its top pointing the way the bit turns.
            let head = if omega0 >= 0.0 {
                vec![(5, -5), (11, -9), (11, -1)]
            } else {
                vec![(13, -5), (7, -9), (7, -1)]
            };
            EmptyElement::at((x, y))
                + Circle::new((9, 0), 5, BLACK.stroke_width(1))
                + Polygon::new(head, BLACK.filled())
        });
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// One orbit panel of [`plot_orbits`]: its title, the bit centre's samples (mm) and the
/// top-drive speed (rad/s, for the sense of rotation).
pub struct OrbitPanel {
    /// Panel title (the case).
    pub title: String,
    /// What the orbit shows, under the title (the run's whirl, or why it stopped); `None`:
    /// the whirl read from the samples.
    pub caption: Option<String>,
    /// Bit centre x, mm.
    pub x: Vec<f64>,
    /// Bit centre y, mm.
    pub y: Vec<f64>,
    /// Top-drive speed, rad/s.
    pub omega0: f64,
}

/// Draws orbits of the bit centre side by side, `cols` per row, each as a run's figure
/// draws its orbit (equal aspect, largest offset, direction of travel, whirl), under a
/// common title. The panels of a row share one axis scale, so that they compare.
pub fn plot_orbits(
    path: &Path,
    title: &str,
    panels: &[OrbitPanel],
    cols: usize,
) -> Result<(), String> {
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (620 * cols as u32, 560 * rows as u32 + 50);
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, Shift>,
        title: &str,
        panels: &[OrbitPanel],
        rows: usize,
        cols: usize,
    ) -> Result<(), String> {
        let body = root.titled(title, ("sans-serif", 24)).map_err(err)?;
        for (k, (area, p)) in body
            .split_evenly((rows, cols))
            .iter()
            .zip(panels)
            .enumerate()
        {
            let row = &panels[k - k % cols..(k - k % cols + cols).min(panels.len())];
            let scale = row.iter().map(|q| reach_of(&q.x, &q.y)).fold(0.0, f64::max);
            let inner = area.titled(&p.title, ("sans-serif", 20)).map_err(err)?;
            orbit(
                &inner,
                &p.x,
                &p.y,
                p.omega0,
                Some(scale),
                p.caption.as_deref(),
            )?;
        }
        Ok(())
    }
    with_backend(
        path,
        size,
        |r| draw(r, title, panels, rows, cols),
        |r| draw(r, title, panels, rows, cols),
    )
}

/// Draws a run's figure: bit speed, axial velocity and their spectra; for DBTD also the
/// lateral position and its spectrum, the depths of cut and the orbit.
pub fn plot_run(s: &Series, fig: &RunFigure, path: &Path) -> Result<(), String> {
    let shown = window_of(s, fig.window);
    if shown.t.len() < 2 {
        return Err(format!(
            "the run has no samples to plot in {}-{} s",
            short(fig.window.0),
            short(fig.window.1)
        ));
    }
    let height = if fig.lateral { 1560 } else { 1180 };
    with_backend(
        path,
        (1400, height),
        |r| dashboard(r, &shown, fig),
        |r| dashboard(r, &shown, fig),
    )
}

/// Largest magnitude of a value read from a CSV that the figures draw: scaled to their
/// units (up to 3600 times, m/s to m/h) it stays finite.
const DRAWABLE: f64 = 1e300;

/// The columns of a run CSV a figure reads (by the name before the unit), in the order
/// the reader keeps them.
const RUN_COLUMNS: [&str; 9] = ["time", "omega", "vx", "rpm", "vz", "d_a1", "d_l1", "x", "y"];

/// Reads the rows of a run CSV one at a time, keeping the columns a figure needs.
pub struct RunReader {
    keep: bool,
    columns: Option<[usize; RUN_COLUMNS.len()]>,
    series: Series,
    last_time: f64,
    rows: usize,
}

impl RunReader {
    /// A reader that keeps the figure's columns if `keep` (otherwise only the last time).
    pub fn new(keep: bool) -> RunReader {
        RunReader {
            keep,
            columns: None,
            series: Series::default(),
            last_time: 0.0,
            rows: 0,
        }
    }

    /// Reads one line: the header first, then rows.
    pub fn line(&mut self, line: &str) -> Result<(), String> {
        let Some(cols) = self.columns else {
            let header: Vec<&str> = line.split(',').collect();
            let col = |name: &str| {
                header
                    .iter()
                    .position(|h| h.split(' ').next() == Some(name))
                    .ok_or_else(|| format!("no column {name}"))
            };
            let mut columns = [0; RUN_COLUMNS.len()];
            for (c, name) in columns.iter_mut().zip(RUN_COLUMNS) {
                *c = col(name)?;
            }
            self.columns = Some(columns);
            return Ok(());
        };
        if line.trim().is_empty() {
            return Ok(());
        }
        self.rows += 1;
        let cells: Vec<&str> = line.split(',').collect();
        let row = self.rows;
        // Every cell a number the figure can draw in its units (mm, r/min, m/h: within
        // [`DRAWABLE`]); only the lateral depth may be empty or NaN (no contact). `k` is
        // the column's place in [`RUN_COLUMNS`].
        let get = |k: usize, gaps: bool| -> Result<f64, String> {
            let c = cells.get(cols[k]).copied().unwrap_or("");
            let v = if c.is_empty() {
                f64::NAN
            } else {
                c.parse()
                    .map_err(|_| format!("row {row}: {c:?} is not a number"))?
            };
            if (v.is_nan() && gaps) || v.abs() <= DRAWABLE {
                Ok(v)
            } else {
                let what = if c.is_empty() {
                    "an empty cell".to_string()
                } else {
                    format!("{c:?}")
                };
                Err(format!(
                    "row {row}, column {}: {what} is not a number the figure can draw (finite, \
                     within 1e300)",
                    RUN_COLUMNS[k]
                ))
            }
        };
        let t = get(0, false)?; // (finite: `get` refuses NaN here)
        if row > 1 && t <= self.last_time {
            return Err(format!(
                "row {row}: time {} s does not follow the previous row's {} s (a run's times \
                 increase)",
                Num(t),
                Num(self.last_time)
            ));
        }
        self.last_time = t;
        if self.keep {
            let s = &mut self.series;
            s.t.push(t);
            s.omega.push(get(1, false)?);
            s.vx.push(get(2, false)?);
            s.rpm.push(get(3, false)?);
            s.vz.push(get(4, false)?);
            s.d_a.push(get(5, false)?);
            s.d_l.push(get(6, true)?);
            s.x.push(get(7, false)?);
            s.y.push(get(8, false)?);
        }
        Ok(())
    }

    /// Time of the last row read, s.
    pub fn last_time(&self) -> f64 {
        self.last_time
    }

    /// The series read, with its sample interval.
    pub fn finish(mut self) -> Series {
        let n = self.series.t.len();
        self.series.dt = if n > 1 {
            (self.series.t[n - 1] - self.series.t[0]) / (n - 1) as f64
        } else {
            1.0
        };
        self.series
    }
}

/// A run's CSV as written by `dbtd simulate --out`, read from `path` (named in the
/// messages).
pub fn parse_run_csv(text: &str, path: &Path) -> Result<Series, String> {
    let mut r = RunReader::new(true);
    for line in text.lines() {
        r.line(line)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(r.finish())
}

/// A sweep table: its columns in order, and each column's values (numbers; models as
/// 0 DBTD, 1 RGD; NaN if empty).
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// Column names in the CSV's order.
    pub columns: Vec<String>,
    /// Values by column name.
    pub values: BTreeMap<String, Vec<f64>>,
}

impl Table {
    /// The values of column `k`.
    fn col(&self, k: &str) -> &[f64] {
        self.values.get(k).map_or(&[], |v| v.as_slice())
    }

    /// The swept columns: those before the summary.
    fn inputs(&self) -> Vec<&str> {
        self.columns
            .iter()
            .take_while(|c| c.as_str() != crate::sweep::SUMMARY_COLUMNS[0])
            .map(String::as_str)
            .collect()
    }
}

/// Reads a sweep CSV as written by `dbtd sweep`.
pub fn read_sweep_csv(path: &Path) -> Result<Table, String> {
    parse_sweep_csv(
        &crate::input::read_text(path, crate::input::MAX_TABLE)?,
        path,
    )
}

/// A sweep CSV already read from `path` (named in the messages).
pub fn parse_sweep_csv(text: &str, path: &Path) -> Result<Table, String> {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or("empty CSV")?
        .split(',')
        .map(String::from)
        .collect();
    let mut t = Table {
        columns: header.clone(),
        values: header.iter().map(|h| (h.clone(), Vec::new())).collect(),
    };
    // The swept columns, before the summary's, must be numbers (or models); a failed case
    // leaves its summary empty.
    let swept = header
        .iter()
        .position(|h| h == crate::sweep::SUMMARY_COLUMNS[0])
        .unwrap_or(header.len());
    for (row, line) in lines.filter(|l| !l.is_empty()).enumerate() {
        let cells = match line.find(",\"") {
            Some(i) => &line[..i],
            None => line,
        };
        let cells: Vec<&str> = cells.split(',').collect();
        for (i, h) in header.iter().enumerate() {
            let c = cells.get(i).copied().unwrap_or("");
            let v = match c {
                "dbtd" => 0.0,
                "rgd" => 1.0,
                // (a summary's words, such as the whirl, are not drawn)
                _ if i >= swept => c.parse().unwrap_or(f64::NAN),
                _ => match c.parse::<f64>() {
                    Ok(v) if v.abs() <= DRAWABLE => v,
                    _ => {
                        return Err(format!(
                            "{}: row {}, column {h}: {c:?} is not a number the figure can draw \
                             (finite, within 1e300)",
                            path.display(),
                            row + 1
                        ));
                    }
                },
            };
            t.values.get_mut(h).expect("column").push(v);
        }
    }
    if !t.values.contains_key("ssi") {
        return Err(format!(
            "{} is not a sweep table (no ssi column)",
            path.display()
        ));
    }
    Ok(t)
}

fn distinct(v: &[f64]) -> Vec<f64> {
    let mut d: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    d.sort_by(f64::total_cmp);
    d.dedup();
    d
}

/// Label and scale of a swept column for an axis: (label, displayed value per cell value).
fn axis_label(name: &str) -> (String, f64) {
    match name {
        "rpm" => ("rotary speed [r/min]".into(), 1.0),
        "rop" | "rop_m_per_h" => ("hook speed [m/h]".into(), 1.0),
        "wob" | "wob_n" => ("weight on bit [kN]".into(), 1e-3),
        "wob_kn" => ("weight on bit [kN]".into(), 1.0),
        other => {
            let unit = PARAMETERS
                .iter()
                .find(|p| p.name == other)
                .map_or("1", |p| p.unit);
            if unit == "1" {
                (other.to_string(), 1.0)
            } else {
                (format!("{other} [{unit}]"), 1.0)
            }
        }
    }
}

/// Which figure a sweep gets: the swept quantities with several values (one: the indices
/// against it; two: a map over both), given (name, number of values) per swept column.
pub fn sweep_layout(axes: &[(String, usize)]) -> Result<Vec<String>, String> {
    let varying: Vec<String> = axes
        .iter()
        .filter(|(n, k)| n != "model" && *k > 1)
        .map(|(n, _)| n.clone())
        .collect();
    match varying.len() {
        1 | 2 => Ok(varying),
        0 => Err("a sweep figure needs a swept quantity with several values (--rpm, --rop, --wob or --vary NAME=...); --model alone gives nothing to draw against".into()),
        _ => Err(format!(
            "a sweep figure shows one or two swept quantities; this sweep varies {}: drop --plot, or plot a table that varies at most two",
            varying.join(", ")
        )),
    }
}

/// What a sweep's figure shows: the title (what was held fixed) and the swept columns
/// it is drawn against.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepFigure {
    /// Title: what was held fixed.
    pub title: String,
    /// The one or two swept columns on the axes.
    pub axes: Vec<String>,
}

impl SweepFigure {
    /// The figure of table `t`, titled from its record if there is one.
    pub fn from_record(record: Option<&Provenance>, t: &Table) -> Result<SweepFigure, String> {
        let inputs = t.inputs();
        let counts: Vec<(String, usize)> = inputs
            .iter()
            .map(|n| (n.to_string(), distinct(t.col(n)).len()))
            .collect();
        let axes = sweep_layout(&counts)?;
        let models = distinct(t.col("model"));
        let mut fixed = Vec::new();
        if let Some(r) = record {
            if !inputs.contains(&"model") || models.len() == 1 {
                let m = if inputs.contains(&"model") {
                    if models.first() == Some(&1.0) {
                        "RGD"
                    } else {
                        "DBTD"
                    }
                } else {
                    &r.model.to_uppercase()
                };
                fixed.push(format!("{m} model"));
            }
            for (col, text) in [
                ("rpm", format!("{} r/min", short(r.rpm))),
                ("rop", format!("{} m/h", short(r.rop_m_per_h))),
                ("wob", format!("{} kN", short(r.wob_n / 1e3))),
            ] {
                if !inputs.contains(&col) {
                    fixed.push(text);
                }
            }
            let extra = fixed_changes(r, &["omega0", "v0", "w0", "model"]);
            if !extra.is_empty() {
                fixed.push(extra);
            }
            fixed.push(format!(
                "{} s per case, indices over {}-{} s",
                short(r.duration_s),
                short(r.window_start_s),
                short(r.duration_s)
            ));
        }
        let what = if axes.len() == 1 {
            format!(
                "SSI, SSFI and LVII against {}",
                axis_label(&axes[0]).0.split(" [").next().unwrap_or("")
            )
        } else {
            "Stuck fraction and SSI".to_string()
        };
        let title = if fixed.is_empty() {
            what
        } else {
            format!("{what}: {}", fixed.join(", "))
        };
        Ok(SweepFigure { title, axes })
    }
}

fn title_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (top, body) = root.split_vertically(40);
    let w = top.dim_in_pixel().0 as i32;
    top.draw(&Text::new(
        title.to_string(),
        (w / 2, 10),
        ("sans-serif", 20)
            .into_font()
            .into_text_style(&top)
            .pos(Pos::new(HPos::Center, VPos::Top)),
    ))
    .map_err(err)?;
    Ok(body)
}

fn indices_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    t: &Table,
    fig: &SweepFigure,
) -> Result<(), String> {
    let body = title_bar(&root, &fig.title)?;
    let xname = &fig.axes[0];
    let (xlabel, xscale) = axis_label(xname);
    let xv: Vec<f64> = t.col(xname).iter().map(|v| v * xscale).collect();
    let n = xv.len();
    let models = if t.values.contains_key("model") {
        t.col("model").to_vec()
    } else {
        vec![f64::NAN; n]
    };
    let panels = body.split_evenly((1, 3));
    let xr = range(xv.iter().copied());
    for (panel, (key, label)) in
        panels
            .iter()
            .zip([("ssi", "SSI"), ("ssfi", "SSFI"), ("lvii", "LVII")])
    {
        let mut series: Vec<(String, Vec<f64>, Vec<f64>, RGBColor)> = Vec::new();
        let groups: Vec<f64> = if models.iter().all(|m| m.is_nan()) {
            vec![f64::NAN]
        } else {
            distinct(&models)
        };
        for m in groups {
            // RGD has no lateral motion: no LVII.
            if key == "lvii" && m == 1.0 {
                continue;
            }
            let same = |i: usize| (m.is_nan() && models[i].is_nan()) || models[i] == m;
            let mut pts: Vec<(f64, f64)> = (0..n)
                .filter(|&i| same(i) && t.col(key)[i].is_finite())
                .map(|i| (xv[i], t.col(key)[i]))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (name, color) = if m == 1.0 {
                ("RGD", COLORS[1])
            } else if m == 0.0 {
                ("DBTD", COLORS[0])
            } else {
                ("", COLORS[0])
            };
            series.push((
                name.into(),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
                color,
            ));
        }
        let failed: Vec<f64> = (0..n)
            .filter(|&i| !t.col("ssi")[i].is_finite())
            .map(|i| xv[i])
            .collect();
        let ymin = series
            .iter()
            .flat_map(|s| s.2.iter().copied())
            .fold(f64::INFINITY, f64::min);
        let fy = vec![if ymin.is_finite() { ymin } else { 0.0 }; failed.len()];
        let fail_name = format!("failed case ({})", failed.len());
        let mut ls: Vec<Line> = series
            .iter()
            .map(|(nm, x, y, c)| Line {
                markers: true,
                ..Line::new(nm.as_str(), x, y, *c)
            })
            .collect();
        if !failed.is_empty() {
            ls.push(Line {
                markers: true,
                dashed: true,
                ..Line::new(&fail_name, &failed, &fy, RGBColor(150, 150, 150))
            });
        }
        lines(panel, label, &xlabel, label, &ls, Some(xr))?;
    }
    Ok(())
}

/// The colour of a stuck fraction v in 0..vmax: blue (none) to red (vmax).
fn heat(v: f64, vmax: f64) -> RGBColor {
    let u = (v / vmax).clamp(0.0, 1.0);
    RGBColor(
        (40.0 + 215.0 * u) as u8,
        (90.0 + 110.0 * (1.0 - (2.0 * u - 1.0).abs())) as u8,
        (230.0 * (1.0 - u) + 25.0) as u8,
    )
}

fn map_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    t: &Table,
    fig: &SweepFigure,
) -> Result<(), String> {
    let body = title_bar(&root, &fig.title)?;
    let (xn, yn) = (&fig.axes[0], &fig.axes[1]);
    let (xlabel, xs) = axis_label(xn);
    let (ylabel, ys) = axis_label(yn);
    let (xv, yv) = (t.col(xn), t.col(yn));
    let n = xv.len();
    let models = if t.values.contains_key("model") {
        t.col("model").to_vec()
    } else {
        vec![0.0; n]
    };
    let ms = distinct(&models);
    let (rs, ws) = (distinct(xv), distinct(yv));
    let stuck = t.col("stick_fraction");
    let vmax = stuck
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(0.01);
    let (maps, bar) = body.split_horizontally(body.dim_in_pixel().0 - 110);
    let panels = maps.split_evenly((1, ms.len().max(1)));
    let any_failed = (0..n).any(|i| !stuck[i].is_finite());
    let (nx, ny) = (rs.len() as i32, ws.len() as i32);
    for (panel, m) in panels.iter().zip(&ms) {
        let name = if *m == 1.0 { "RGD" } else { "DBTD" };
        let mut chart = ChartBuilder::on(panel)
            .caption(
                if any_failed {
                    format!("{name}: stuck fraction (colour), SSI (label); grey: the case failed")
                } else {
                    format!("{name}: stuck fraction (colour), SSI (label)")
                },
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(44)
            .y_label_area_size(66)
            .build_cartesian_2d((0..nx - 1).into_segmented(), (0..ny - 1).into_segmented())
            .map_err(err)?;
        let tick = |vals: &[f64], scale: f64, v: &SegmentValue<i32>| match v {
            SegmentValue::CenterOf(i) if *i >= 0 && (*i as usize) < vals.len() => {
                short(vals[*i as usize] * scale)
            }
            _ => String::new(),
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(rs.len())
            .y_labels(ws.len())
            .x_label_formatter(&|v| tick(&rs, xs, v))
            .y_label_formatter(&|v| tick(&ws, ys, v))
            .x_desc(xlabel.as_str())
            .y_desc(ylabel.as_str())
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let pos = |vals: &[f64], v: f64| vals.iter().position(|x| *x == v).unwrap_or(0) as i32;
        for i in (0..n).filter(|&i| models[i] == *m) {
            let (x, y) = (pos(&rs, xv[i]), pos(&ws, yv[i]));
            let color = if stuck[i].is_finite() {
                heat(stuck[i], vmax)
            } else {
                RGBColor(170, 170, 170)
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [
                        (SegmentValue::Exact(x), SegmentValue::Exact(y)),
                        (SegmentValue::Exact(x + 1), SegmentValue::Exact(y + 1)),
                    ],
                    color.filled(),
                )))
                .map_err(err)?;
            let ssi = t.col("ssi")[i];
            let label = if ssi.is_finite() {
                format!("{ssi:.2}")
            } else {
                "failed".into()
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (SegmentValue::CenterOf(x), SegmentValue::CenterOf(y)),
                    ("sans-serif", 14)
                        .into_font()
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Center, VPos::Center)),
                )))
                .map_err(err)?;
        }
    }
    // The colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .caption("stuck", ("sans-serif", 15))
        .margin_top(40)
        .margin_bottom(54)
        .margin_right(8)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, 0.0..vmax)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&|v| format!("{} %", short(v * 100.0)))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    let steps = 60;
    cb.draw_series((0..steps).map(|k| {
        let (a, b) = (
            vmax * k as f64 / steps as f64,
            vmax * (k + 1) as f64 / steps as f64,
        );
        Rectangle::new([(0.0, a), (1.0, b)], heat(0.5 * (a + b), vmax).filled())
    }))
    .map_err(err)?;
    Ok(())
}

/// Draws a sweep: the indices against the swept quantity, or a map over two.
pub fn plot_sweep(t: &Table, fig: &SweepFigure, path: &Path) -> Result<(), String> {
    if fig.axes.len() == 2 {
        let models = t
            .values
            .get("model")
            .map_or(1, |v| distinct(v).len().max(1));
        with_backend(
            path,
            (700 * models as u32 + 110, 640),
            |r| map_figure(r, t, fig),
            |r| map_figure(r, t, fig),
        )
    } else {
        with_backend(
            path,
            (1600, 520),
            |r| indices_figure(r, t, fig),
            |r| indices_figure(r, t, fig),
        )
    }
}

/// One curve of [`plot_curves`]: its legend name, points, colour (an index into the
/// palette) and whether it is dashed (a reference) rather than marked at its points.
pub struct Curve<'a> {
    pub name: &'a str,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub color: usize,
    pub dashed: bool,
}

/// A single line chart of named (x, y) curves, .png or .svg (used by
/// `examples/drill_off.rs` for the drill-off figure).
pub fn plot_curves(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
) -> Result<(), String> {
    let series: Vec<Line> = curves
        .iter()
        .map(|c| Line {
            markers: !c.dashed,
            dashed: c.dashed,
            ..Line::new(c.name, c.x, c.y, COLORS[c.color % COLORS.len()])
        })
        .collect();
    with_backend(
        path,
        (900, 560),
        |r| {
            lines_at(
                &r,
                title,
                (x_label, y_label),
                &series,
                None,
                Some(SeriesLabelPosition::LowerRight),
            )
        },
        |r| {
            lines_at(
                &r,
                title,
                (x_label, y_label),
                &series,
                None,
                Some(SeriesLabelPosition::LowerRight),
            )
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The legend goes to the first free corner; with none free, above every point.
    #[test]
    fn a_legend_takes_a_free_corner_or_room_above_the_lines() {
        let x: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        // A line along the top: the lower right is the first free corner.
        let top = vec![1.0; x.len()];
        let s = [Line::new("a", &x, &top, BLACK)];
        let (at, yr) = legend_place(&s, (0.0, 1.0), (0.0, 1.0), (0.3, 0.2));
        assert!(matches!(at, SeriesLabelPosition::LowerRight), "{at:?}");
        assert_eq!(yr, (0.0, 1.0));
        // A rising line from corner to corner: the upper left.
        let s = [Line::new("a", &x, &x, BLACK)];
        let (at, _) = legend_place(&s, (0.0, 1.0), (0.0, 1.0), (0.3, 0.2));
        assert!(matches!(at, SeriesLabelPosition::UpperLeft), "{at:?}");
        // Lines along the top and the bottom: the top is raised clear of the box.
        let bottom = vec![0.0; x.len()];
        let s = [
            Line::new("a", &x, &top, BLACK),
            Line::new("b", &x, &bottom, BLACK),
        ];
        let (at, yr) = legend_place(&s, (0.0, 1.0), (0.0, 1.0), (0.3, 0.2));
        assert!(matches!(at, SeriesLabelPosition::UpperRight), "{at:?}");
        assert!((1.0 - yr.0) / (yr.1 - yr.0) < 1.0 - 0.2, "{yr:?}");
        // NaN gaps are no points.
        let gaps = vec![f64::NAN; x.len()];
        let s = [Line::new("a", &x, &gaps, BLACK)];
        let (at, _) = legend_place(&s, (0.0, 1.0), (0.0, 1.0), (0.3, 0.2));
        assert!(matches!(at, SeriesLabelPosition::UpperRight), "{at:?}");
    }

    /// In wide, tall and nearly square areas the orbit's axes keep equal aspect, hold the
    /// disc, and leave the legend a strip of its size beside or above the disc.
    #[test]
    fn the_orbit_legend_gets_a_strip_of_its_own() {
        let legend = legend_size(&["largest offset 12.3 mm (gauge on the wall)"]);
        for (w, h) in [
            (620.0, 320.0),
            (320.0, 620.0),
            (500.0, 480.0),
            (300.0, 300.0),
        ] {
            for extent in [0.01, 9.4, 250.0] {
                let ((x0, x1), (y0, y1)) = orbit_ranges(w, h, extent, legend);
                let (px, py) = (w / (x1 - x0), h / (y1 - y0));
                assert!((px / py - 1.0).abs() < 1e-12, "{w} {h} {extent}: aspect");
                assert!(x0 <= -extent && x1 >= extent && y0 <= -extent && y1 >= extent);
                let strip_left = (-extent - x0) * px;
                let strip_top = (y1 - extent) * py;
                assert!(
                    strip_left >= legend.0 || strip_top >= legend.1,
                    "{w} x {h}, extent {extent}: strips {strip_left} and {strip_top} px"
                );
            }
        }
    }
}
