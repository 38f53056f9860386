//! Shared code of the gallery examples: running a set of initial states, the per-run table,
//! and SVG figures (plotters' SVG backend; text is emitted as SVG `<text>` and laid out with
//! plotters' built-in size estimate, so no system font is read).
#![allow(dead_code, clippy::too_many_arguments, clippy::manual_is_multiple_of)]

use std::fmt::Write as _;
use std::path::PathBuf;

use pi_runtime::simulate::{distance, norm, Settling, SimError, Simulation, Trajectory};
use pi_runtime::{Controller, Plant};
use plotters::prelude::*;

/// One closed-loop run: its label, what was recorded, and how it ended.
pub struct Run<const N: usize> {
    /// Legend and table label.
    pub label: String,
    /// Initial state.
    pub x0: [f64; N],
    /// Samples (up to the failure, if any).
    pub trajectory: Trajectory<N>,
    /// The failure, if the run did not reach the end.
    pub error: Option<SimError<N>>,
    /// Time from which ‖x − x*‖ ≤ tol·(1 + ‖x*‖) holds to the end, if it does.
    pub settling_time: Option<f64>,
    /// ‖x(T) − x*‖ at the last sample.
    pub final_distance: f64,
    /// Largest |u| applied (every evaluation, not only the recorded samples).
    pub peak_abs_u: f64,
}

/// Runs `sim` from `x0`, recording every `record_every`-th sample, and measures settling
/// against `x_star` with relative tolerance `tol` on every integration step.
pub fn run<const N: usize, P, C>(
    label: impl Into<String>,
    sim: &Simulation,
    plant: &P,
    controller: &C,
    x0: [f64; N],
    x_star: [f64; N],
    tol: f64,
    record_every: usize,
) -> Run<N>
where
    P: Plant<N>,
    C: Controller<N>,
{
    let sim = sim.sample_every(1);
    let mut settle = Settling::relative(x_star, tol);
    let mut trajectory = Trajectory::new();
    let mut k = 0usize;
    let mut last = None;
    let result = sim.run(plant, controller, x0, |s| {
        settle.observe(s);
        if k % record_every.max(1) == 0 {
            trajectory.push(*s);
        }
        last = Some(*s);
        k += 1;
    });
    // keep the final sample for the plots and the table
    if let Some(s) = last {
        if trajectory.last() != Some(&s) {
            trajectory.push(s);
        }
    }
    let (error, peak_abs_u) = match result {
        Ok(out) => (None, out.peak_abs_u),
        Err(e) => (Some(e), trajectory.peak_abs_u()),
    };
    let final_distance = trajectory.last().map_or(f64::NAN, |s| distance(&s.x, &x_star));
    Run {
        label: label.into(),
        x0,
        trajectory,
        settling_time: if error.is_none() { settle.settling_time() } else { None },
        error,
        final_distance,
        peak_abs_u,
    }
}

/// `(a, b, c)` with 4 significant digits.
pub fn vec_str<const N: usize>(x: &[f64; N]) -> String {
    let mut s = String::from("(");
    for (i, v) in x.iter().enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        let _ = write!(s, "{:.4}", v + 0.0); // + 0.0: no "-0.0000"
    }
    s.push(')');
    s
}

/// `(1, -0.5, 30)`: the shortest exact form of each component, for legends.
pub fn short<const N: usize>(x: &[f64; N]) -> String {
    let parts: Vec<String> = x.iter().map(|v| format!("{}", v + 0.0)).collect();
    format!("({})", parts.join(", "))
}

/// A fixed-width text table.
pub fn table(headers: &[&str], rows: &[Vec<String>]) -> String {
    let mut width: Vec<usize> = headers.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (i, c) in r.iter().enumerate() {
            width[i] = width[i].max(c.chars().count());
        }
    }
    let mut out = String::new();
    let line = |out: &mut String, cells: Vec<&str>| {
        for (i, c) in cells.iter().enumerate() {
            let pad = width[i] - c.chars().count();
            let _ = write!(out, "{}{}  ", " ".repeat(pad), c);
        }
        out.push('\n');
    };
    line(&mut out, headers.to_vec());
    let total: usize = width.iter().sum::<usize>() + 2 * width.len();
    out.push_str(&"-".repeat(total));
    out.push('\n');
    for r in rows {
        line(&mut out, r.iter().map(|s| s.as_str()).collect());
    }
    out
}

/// The standard per-run table: initial state, settling time, final distance, peak |u|, status.
pub fn runs_table<const N: usize>(runs: &[Run<N>], x_star: &[f64; N], tol: f64) -> String {
    let radius = tol * (1.0 + norm(x_star));
    let label_is_x0 = runs.iter().all(|r| r.label == short(&r.x0));
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                if label_is_x0 { "".into() } else { r.label.clone() },
                vec_str(&r.x0),
                r.settling_time.map_or("not within".into(), |t| format!("{t:.3}")),
                format!("{:.2e}", r.final_distance),
                format!("{:.4e}", r.peak_abs_u),
                match &r.error {
                    None => "ok".into(),
                    Some(e) => format!("FAILED: {e}"),
                },
            ]
        })
        .collect();
    let settle = format!("t: |x-x*| <= {radius:.2e}");
    let rows: Vec<Vec<String>> = if label_is_x0 {
        rows.into_iter().map(|r| r[1..].to_vec()).collect()
    } else {
        rows
    };
    if label_is_x0 {
        table(&["x0", &settle, "|x(T)-x*|", "peak |u|", "status"], &rows)
    } else {
        table(&["run", "x0", &settle, "|x(T)-x*|", "peak |u|", "status"], &rows)
    }
}

/// `<workspace>/target/plots/<name>.svg` (the directory is created).
pub fn plot_path(name: &str) -> PathBuf {
    // The gallery's manifest is examples/Cargo.toml, the tests' the root one: the workspace root
    // is the nearest directory with the lock file.
    let manifest_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest_dir.ancestors().find(|d| d.join("Cargo.lock").is_file()).unwrap_or(manifest_dir);
    let dir = root.join("target").join("plots");
    std::fs::create_dir_all(&dir).expect("create target/plots");
    dir.join(format!("{name}.svg"))
}

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// Color of curve `i`.
pub fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// At most `max` evenly spaced points of a series (plus the last one).
fn decimate(points: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max {
        return points;
    }
    let step = points.len().div_ceil(max);
    let last = *points.last().unwrap();
    let mut out: Vec<(f64, f64)> = points.into_iter().step_by(step).collect();
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * (1.0 + lo.abs())
    };
    (lo - pad, hi + pad)
}

/// One panel of [`plot_panels`].
pub struct Panel {
    /// y-axis label.
    pub label: String,
    /// `(legend, points)` per curve.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Fixed y range; points outside are clamped to its edge (so a diverging curve is seen
    /// leaving the frame instead of squashing the others). `None`: fit all points.
    pub y_range: Option<(f64, f64)>,
}

impl From<(String, Vec<(String, Vec<(f64, f64)>)>)> for Panel {
    fn from((label, series): (String, Vec<(String, Vec<(f64, f64)>)>)) -> Self {
        Panel {
            label,
            series,
            y_range: None,
        }
    }
}

/// A column of panels against time, one curve per series in each panel.
/// The legend is drawn in the first panel only.
pub fn plot_panels(
    path: &std::path::Path,
    title: &str,
    panels: &[Panel],
    height_per_panel: u32,
) -> Result<(), Box<dyn std::error::Error>> {
    let width = 900u32;
    let height = 60 + height_per_panel * panels.len() as u32;
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let areas = root.split_evenly((panels.len(), 1));
    for (p, (panel, area)) in panels.iter().zip(areas.iter()).enumerate() {
        let (ylabel, series) = (&panel.label, &panel.series);
        let (t0, t1) = range(series.iter().flat_map(|(_, pts)| pts.iter().map(|p| p.0)));
        let (y0, y1) = panel
            .y_range
            .unwrap_or_else(|| range(series.iter().flat_map(|(_, pts)| pts.iter().map(|p| p.1))));
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(if p + 1 == panels.len() { 36 } else { 22 })
            .y_label_area_size(70)
            .build_cartesian_2d(t0.max(0.0)..t1, y0..y1)?;
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(ylabel.as_str())
            .label_style(("sans-serif", 13))
            .light_line_style(WHITE.mix(0.0));
        if p + 1 == panels.len() {
            mesh.x_desc("t");
        }
        mesh.draw()?;
        for (i, (legend, pts)) in series.iter().enumerate() {
            let c = color(i);
            let pts = decimate(
                pts.iter()
                    .copied()
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .map(|(a, b)| (a, b.clamp(y0, y1)))
                    .collect(),
                1500,
            );
            let s = chart.draw_series(LineSeries::new(pts, c.stroke_width(2)))?;
            if p == 0 {
                s.label(legend.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
            }
        }
        if p == 0 && series.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font(("sans-serif", 12))
                .position(SeriesLabelPosition::UpperRight)
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

/// States and input against time up to `t_max`, one panel per state plus one for u, one
/// curve per run.
pub fn plot_runs<const N: usize>(
    path: &std::path::Path,
    title: &str,
    names: &[&str; N],
    runs: &[Run<N>],
    t_max: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut panels: Vec<Panel> = Vec::new();
    let curve = |r: &Run<N>, f: &dyn Fn(&pi_runtime::simulate::Sample<N>) -> f64| -> (String, Vec<(f64, f64)>) {
        (
            r.label.clone(),
            r.trajectory
                .samples
                .iter()
                .filter(|s| s.t <= t_max)
                .map(|s| (s.t, f(s)))
                .collect(),
        )
    };
    for (i, name) in names.iter().enumerate() {
        let series = runs.iter().map(|r| curve(r, &|s| s.x[i])).collect();
        panels.push((name.to_string(), series).into());
    }
    let series = runs.iter().map(|r| curve(r, &|s| s.u)).collect();
    panels.push(("u".to_string(), series).into());
    plot_panels(path, title, &panels, 200)
}
