//! Figures: a run's time series, spectra and lateral trajectory; a sweep's indices against
//! rotary speed (DBTD beside RGD) and its stick-slip map over speed and weight on bit.
//! PNG or SVG by the file's extension. Text needs a TrueType font: DejaVu Sans from the
//! system (Debian `fonts-dejavu-core`), or the file named by `DBTD_FONT`.

use crate::run::Series;
use plotters::coord::Shift;
use plotters::prelude::*;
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

/// Draws with the backend the extension asks for.
fn with_backend(
    path: &Path,
    size: (u32, u32),
    draw: impl Fn(DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
    draw_svg: impl Fn(DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    ensure_font()?;
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("png") => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            draw(root.clone())?;
            root.present()
                .map_err(|e| format!("cannot write {}: {e:?}", path.display()))
        }
        Some("svg") => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            draw_svg(root.clone())?;
            root.present()
                .map_err(|e| format!("cannot write {}: {e:?}", path.display()))
        }
        _ => Err(format!("{}: figures are .png or .svg", path.display())),
    }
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
    let pad = ((hi - lo) * 0.05).max(1e-9 * (1.0 + lo.abs()));
    (lo - pad, hi + pad)
}

/// A line chart of several named series sharing an x axis.
fn lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, &[f64], &[f64])],
) -> Result<(), String> {
    let xr = range(series.iter().flat_map(|s| s.1.iter().copied()));
    let yr = range(series.iter().flat_map(|s| s.2.iter().copied()));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(62)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let colors = [BLUE, RED, RGBColor(0, 140, 60), MAGENTA, BLACK];
    for (i, (name, xs, ys)) in series.iter().enumerate() {
        let color = colors[i % colors.len()];
        let points = xs
            .iter()
            .zip(ys.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| (*x, *y));
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(err)?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    if series.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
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

fn dashboard<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    s: &Series,
    title: &str,
) -> Result<(), String> {
    let (top, body) = root.split_vertically(36);
    top.titled(title, ("sans-serif", 24)).map_err(err)?;
    let panels = body.split_evenly((3, 2));
    let rop: Vec<f64> = s.vz.iter().map(|v| v * 3600.0).collect();
    let da: Vec<f64> = s.d_a.iter().map(|v| v * 1e3).collect();
    let dl: Vec<f64> = s.d_l.iter().map(|v| v * 1e3).collect();
    lines(
        &panels[0],
        "Bit speed",
        "time [s]",
        "speed [r/min]",
        &[("bit", &s.t, &s.rpm)],
    )?;
    lines(
        &panels[1],
        "Axial velocity",
        "time [s]",
        "velocity [m/h]",
        &[("bit", &s.t, &rop)],
    )?;
    lines(
        &panels[2],
        "Depths of cut, blade 1",
        "time [s]",
        "depth [mm]",
        &[("axial", &s.t, &da), ("lateral", &s.t, &dl)],
    )?;
    let dt = s.dt;
    let (f1, a1) = spectrum(&s.omega, dt, 3.0);
    let (f2, a2) = spectrum(&rop, dt, 3.0);
    let a2s: Vec<f64> = a2.iter().map(|a| a / 3600.0 * 100.0).collect();
    lines(
        &panels[3],
        "Spectra",
        "frequency [Hz]",
        "amplitude",
        &[
            ("angular speed [rad/s]", &f1, &a1),
            ("axial speed [cm/s]", &f2, &a2s),
        ],
    )?;
    let xs: Vec<f64> = s.x.iter().map(|v| v * 1e3).collect();
    let ys: Vec<f64> = s.y.iter().map(|v| v * 1e3).collect();
    trajectory(&panels[4], &xs, &ys)?;
    let (f3, a3) = spectrum(&s.x, dt, 3.0);
    let a3m: Vec<f64> = a3.iter().map(|a| a * 1e3).collect();
    lines(
        &panels[5],
        "Lateral spectrum",
        "frequency [Hz]",
        "x amplitude [mm]",
        &[("x", &f3, &a3m)],
    )
}

fn trajectory<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    xs: &[f64],
    ys: &[f64],
) -> Result<(), String> {
    let extent = xs
        .iter()
        .chain(ys)
        .map(|v| v.abs())
        .filter(|v| v.is_finite())
        .fold(1e-6, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(area)
        .caption("Bit centre (grey: origin of the hole)", ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(62)
        .build_cartesian_2d(-extent..extent, -extent..extent)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x [mm]")
        .y_desc("y [mm]")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            xs.iter().zip(ys).map(|(a, b)| (*a, *b)),
            BLUE.stroke_width(1),
        ))
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(Circle::new(
            (0.0, 0.0),
            4,
            BLACK.mix(0.4).filled(),
        )))
        .map_err(err)?;
    Ok(())
}

/// Draws a run's dashboard: bit speed, axial velocity, depths of cut, spectra, lateral
/// trajectory and its spectrum.
pub fn plot_run(s: &Series, title: &str, path: &Path) -> Result<(), String> {
    if s.t.is_empty() {
        return Err("the run has no samples to plot".into());
    }
    with_backend(
        path,
        (1400, 1200),
        |r| dashboard(r, s, title),
        |r| dashboard(r, s, title),
    )
}

/// Reads a run's CSV as written by `dbtd simulate --out`.
pub fn read_run_csv(path: &Path) -> Result<Series, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty CSV")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.split(' ').next() == Some(name))
            .ok_or_else(|| format!("{}: no column {name}", path.display()))
    };
    let (it, iom, ivx, irpm, ivz, ida, idl, ix, iy) = (
        col("time")?,
        col("omega")?,
        col("vx")?,
        col("rpm")?,
        col("vz")?,
        col("d_a1")?,
        col("d_l1")?,
        col("x")?,
        col("y")?,
    );
    let mut s = Series::default();
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let get = |i: usize| -> Result<f64, String> {
            let c = cells.get(i).copied().unwrap_or("");
            if c.is_empty() {
                Ok(f64::NAN)
            } else {
                c.parse().map_err(|_| {
                    format!("{}: line {}: {c:?} is not a number", path.display(), n + 2)
                })
            }
        };
        s.t.push(get(it)?);
        s.omega.push(get(iom)?);
        s.vx.push(get(ivx)?);
        s.rpm.push(get(irpm)?);
        s.vz.push(get(ivz)?);
        s.d_a.push(get(ida)?);
        s.d_l.push(get(idl)?);
        s.x.push(get(ix)?);
        s.y.push(get(iy)?);
    }
    let n = s.t.len();
    s.dt = if n > 1 {
        (s.t[n - 1] - s.t[0]) / (n - 1) as f64
    } else {
        1.0
    };
    Ok(s)
}

/// A sweep table: column name to values (numbers; models as 0 DBTD, 1 RGD; NaN if empty).
pub type Table = BTreeMap<String, Vec<f64>>;

/// Reads a sweep CSV as written by `dbtd sweep`.
pub fn read_sweep_csv(path: &Path) -> Result<Table, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or("empty CSV")?
        .split(',')
        .map(String::from)
        .collect();
    let mut t: Table = header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for line in lines.filter(|l| !l.is_empty()) {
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
                _ => c.parse().unwrap_or(f64::NAN),
            };
            t.get_mut(h).expect("column").push(v);
        }
    }
    if !t.contains_key("ssi") {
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

fn indices_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    t: &Table,
) -> Result<(), String> {
    let rpm = &t["rpm"];
    let models = t
        .get("model")
        .cloned()
        .unwrap_or_else(|| vec![0.0; rpm.len()]);
    let panels = root.split_evenly((1, 3));
    for (panel, (key, label)) in
        panels
            .iter()
            .zip([("ssi", "SSI"), ("ssfi", "SSFI"), ("lvii", "LVII")])
    {
        let mut series: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
        for m in distinct(&models) {
            let mut pts: Vec<(f64, f64)> = (0..rpm.len())
                .filter(|&i| models[i] == m && t[key][i].is_finite())
                .map(|i| (rpm[i], t[key][i]))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let name = if m == 1.0 { "RGD" } else { "DBTD" };
            series.push((
                name.into(),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            ));
        }
        let refs: Vec<(&str, &[f64], &[f64])> = series
            .iter()
            .map(|(n, x, y)| (n.as_str(), x.as_slice(), y.as_slice()))
            .collect();
        lines(
            panel,
            &format!("{label} against rotary speed"),
            "rotary speed [r/min]",
            label,
            &refs,
        )?;
    }
    Ok(())
}

fn map_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, t: &Table) -> Result<(), String> {
    let (rpm, wob) = (&t["rpm"], &t["wob"]);
    let models = t
        .get("model")
        .cloned()
        .unwrap_or_else(|| vec![0.0; rpm.len()]);
    let ms = distinct(&models);
    let panels = root.split_evenly((1, ms.len().max(1)));
    let (rs, ws) = (distinct(rpm), distinct(wob));
    let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 1.0 };
    let (dr, dw) = (step(&rs), step(&ws) / 1e3);
    for (panel, m) in panels.iter().zip(&ms) {
        let name = if *m == 1.0 { "RGD" } else { "DBTD" };
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!("{name}: stuck fraction (colour), SSI (label)"),
                ("sans-serif", 20),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(62)
            .build_cartesian_2d(
                rs[0] - dr / 2.0..rs[rs.len() - 1] + dr / 2.0,
                ws[0] / 1e3 - dw / 2.0..ws[ws.len() - 1] / 1e3 + dw / 2.0,
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("rotary speed [r/min]")
            .y_desc("weight on bit [kN]")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        for i in (0..rpm.len()).filter(|&i| models[i] == *m) {
            let (x, y) = (rpm[i], wob[i] / 1e3);
            let stuck = t["stick_fraction"][i];
            let color = if stuck.is_finite() {
                let v = (stuck / 0.3).clamp(0.0, 1.0);
                RGBColor(
                    (255.0 * v) as u8,
                    (60.0 + 120.0 * (1.0 - v)) as u8,
                    (255.0 * (1.0 - v)) as u8,
                )
            } else {
                RGBColor(160, 160, 160)
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - dr / 2.0, y - dw / 2.0), (x + dr / 2.0, y + dw / 2.0)],
                    color.filled(),
                )))
                .map_err(err)?;
            let label = if t["ssi"][i].is_finite() {
                format!("{:.2}", t["ssi"][i])
            } else {
                "fail".into()
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (x - dr / 3.0, y),
                    ("sans-serif", 12),
                )))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// Draws a sweep: a stick-slip map when it varies both speed and weight on bit, the
/// indices against speed when it varies the speed.
pub fn plot_sweep(t: &Table, path: &Path) -> Result<(), String> {
    let has = |k: &str| t.get(k).is_some_and(|v| distinct(v).len() > 1);
    if has("rpm") && has("wob") {
        with_backend(
            path,
            (
                700 * t.get("model").map_or(1, |v| distinct(v).len()) as u32,
                600,
            ),
            |r| map_figure(r, t),
            |r| map_figure(r, t),
        )
    } else if has("rpm") {
        with_backend(
            path,
            (1500, 480),
            |r| indices_figure(r, t),
            |r| indices_figure(r, t),
        )
    } else {
        Err("a sweep figure needs several rotary speeds (--rpm), optionally with several weights on bit (--wob)".into())
    }
}

/// A single line chart of named (x, y) curves, .png or .svg (used by
/// `examples/drill_off.rs` for the drill-off figure).
pub fn plot_curves(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[(&str, &[f64], &[f64])],
) -> Result<(), String> {
    with_backend(
        path,
        (900, 560),
        |r| lines(&r, title, x_label, y_label, curves),
        |r| lines(&r, title, x_label, y_label, curves),
    )
}
