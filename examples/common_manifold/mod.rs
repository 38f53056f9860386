//! Shared code of the manifold-mode gallery examples (m1, m3, m4, m5, m6): a closed-loop run
//! together with the invariance check of its samples, the per-run table, and a figure with a
//! log|Φ| panel against the designed decay. Builds on `examples/common` (the including example
//! declares it next to this module).
#![allow(dead_code, clippy::too_many_arguments)]

use pi_runtime::invariance::{DecayMonitor, DecayReport, InvarianceError};
use pi_runtime::simulate::{norm, Simulation};
use pi_runtime::{Controller, ManifoldSystem, Plant};

use super::common::{self, Panel, Run};

/// One closed-loop run and what the Φ-decay check found along it.
pub struct ManifoldRun<const N: usize> {
    /// The run (samples at every integration step).
    pub run: Run<N>,
    /// The invariance check over the recorded samples.
    pub decay: Result<DecayReport, InvarianceError>,
}

/// Runs `sim` from `x0` (plant and controller may differ, for robustness studies), recording
/// every integration step, and checks Φ (taken from `manifold`) against Φ₀e^{−αt/2} with
/// α = `alpha`.
pub fn run<const N: usize, P, C, M>(
    label: impl Into<String>,
    sim: &Simulation,
    plant: &P,
    controller: &C,
    manifold: &M,
    alpha: f64,
    x0: [f64; N],
    x_star: [f64; N],
    tol: f64,
) -> ManifoldRun<N>
where
    P: Plant<N>,
    C: Controller<N>,
    M: ManifoldSystem<N>,
{
    let run = common::run(label, sim, plant, controller, x0, x_star, tol, 1);
    let decay = decay(&run, manifold, alpha, sim.get_dt());
    ManifoldRun { run, decay }
}

/// The Φ-decay check over the recorded samples of `run`.
pub fn decay<const N: usize, M: ManifoldSystem<N>>(
    run: &Run<N>,
    manifold: &M,
    alpha: f64,
    h: f64,
) -> Result<DecayReport, InvarianceError> {
    let mut monitor = DecayMonitor::new(alpha, h)?;
    for s in &run.trajectory.samples {
        monitor.observe(manifold, s)?;
    }
    Ok(monitor.report())
}

/// The per-run table: x0, Φ(x0), largest relative residual of Φ = Φ₀e^{−αt/2} (pointwise,
/// floored) and largest departure relative to |Φ₀|, up to when the law was resolved, final distance to the manifold, ‖x(T) − x*‖, peak |u|, status.
pub fn table<'a, const N: usize>(runs: impl IntoIterator<Item = &'a ManifoldRun<N>>) -> String {
    let rows: Vec<Vec<String>> = runs
        .into_iter()
        .map(|m| {
            let r = &m.run;
            let (phi0, res, vs0, until, dist) = match &m.decay {
                Ok(d) => (
                    format!("{:.4e}", d.phi0),
                    format!("{:.2e}", d.max_relative_residual),
                    format!("{:.2e}", d.max_residual_vs_phi0),
                    format!("{:.2}", d.resolved_until),
                    format!("{:.2e}", d.final_distance),
                ),
                Err(e) => (format!("check failed: {e}"), String::new(), String::new(), String::new(), String::new()),
            };
            vec![
                r.label.clone(),
                common::vec_str(&r.x0),
                phi0,
                res,
                vs0,
                until,
                dist,
                format!("{:.2e}", r.final_distance),
                r.settling_time.map_or("-".into(), |t| format!("{t:.3}")),
                format!("{:.3e}", r.peak_abs_u),
                match &r.error {
                    None => "ok".into(),
                    Some(e) => format!("FAILED: {e}"),
                },
            ]
        })
        .collect();
    common::table(
        &[
            "run",
            "x0",
            "Phi(x0)",
            "max rel. residual",
            "max |dPhi|/|Phi0|",
            "resolved to t",
            "dist(x(T), Phi=0)",
            "|x(T)-x*|",
            "settled at",
            "peak |u|",
            "status",
        ],
        &rows,
    )
}

/// Writes `target/plots/<name>.svg`: one panel per state and one for u against time up to
/// `t_max`, and a last panel with log10|Φ(x(t))| per run next to the designed decay
/// log10|Φ₀| − αt/(2 ln 10) of the first run.
pub fn plot<const N: usize, M: ManifoldSystem<N>>(
    name: &str,
    title: &str,
    names: &[&str; N],
    runs: &[ManifoldRun<N>],
    manifold: &M,
    alpha: f64,
    t_max: f64,
) -> Result<std::path::PathBuf, Box<dyn std::error::Error>> {
    let path = common::plot_path(name);
    let mut panels: Vec<Panel> = Vec::new();
    let within = |r: &Run<N>| -> Vec<pi_runtime::simulate::Sample<N>> {
        r.trajectory.samples.iter().filter(|s| s.t <= t_max).copied().collect()
    };
    for (i, n) in names.iter().enumerate() {
        let series = runs
            .iter()
            .map(|m| (m.run.label.clone(), within(&m.run).iter().map(|s| (s.t, s.x[i])).collect()))
            .collect();
        panels.push((n.to_string(), series).into());
    }
    let series = runs
        .iter()
        .map(|m| (m.run.label.clone(), within(&m.run).iter().map(|s| (s.t, s.u)).collect()))
        .collect();
    panels.push(("u".to_string(), series).into());
    panels.push(phi_panel(runs, manifold, alpha, t_max));
    common::plot_panels(&path, title, &panels, 170)?;
    Ok(path)
}

/// log10|Φ(x(t))| per run, and the designed decay of the first run as a reference curve.
/// Values below 1e-18 are clamped to the frame (rounding level).
pub fn phi_panel<const N: usize, M: ManifoldSystem<N>>(
    runs: &[ManifoldRun<N>],
    manifold: &M,
    alpha: f64,
    t_max: f64,
) -> Panel {
    let log = |v: f64| v.abs().max(1e-300).log10();
    let mut series: Vec<(String, Vec<(f64, f64)>)> = runs
        .iter()
        .map(|m| {
            (
                m.run.label.clone(),
                m.run
                    .trajectory
                    .samples
                    .iter()
                    .filter(|s| s.t <= t_max)
                    .map(|s| (s.t, log(manifold.manifold(&s.x))))
                    .collect(),
            )
        })
        .collect();
    if let Some(first) = runs.first() {
        let phi0 = manifold.manifold(&first.run.x0);
        let pts = (0..=200)
            .map(|k| {
                let t = t_max * k as f64 / 200.0;
                (t, log(phi0) - alpha * t / (2.0 * std::f64::consts::LN_10))
            })
            .collect();
        series.push((format!("designed: Phi0 e^(-{alpha} t/2), {}", first.run.label), pts));
    }
    let hi = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.1))
        .filter(|v| v.is_finite())
        .fold(-18.0f64, f64::max);
    Panel {
        label: "log10 |Phi|".into(),
        series,
        y_range: Some((-18.0, hi + 0.5)),
    }
}

/// ‖x‖ of the last sample of a run.
pub fn final_norm<const N: usize>(run: &Run<N>) -> f64 {
    run.trajectory.last().map_or(f64::NAN, |s| norm(&s.x))
}

/// A phase portrait (`x[i]` against `x[j]`, one curve per series, with a marker at each start)
/// above a column of time panels (`x[k]` against t for each k in `time`), written to
/// `target/plots/<name>.svg`. Text is SVG `<text>` (no font files), as in `examples/common`.
pub fn plot_phase<const N: usize>(
    name: &str,
    title: &str,
    names: &[&str; N],
    (i, j): (usize, usize),
    time: &[usize],
    series: &[(String, &[pi_runtime::simulate::Sample<N>])],
    t_max: f64,
) -> Result<std::path::PathBuf, Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    let path = common::plot_path(name);
    let root = SVGBackend::new(&path, (900, 560 + 180 * time.len() as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let (top, bottom) = root.split_vertically(520);
    let span = |f: &dyn Fn(&pi_runtime::simulate::Sample<N>) -> f64| -> (f64, f64) {
        let (lo, hi) = series
            .iter()
            .flat_map(|(_, s)| s.iter().filter(|s| s.t <= t_max).map(f))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let pad = 0.05 * (hi - lo).max(1e-9);
        (lo - pad, hi + pad)
    };
    let thin = |s: &[pi_runtime::simulate::Sample<N>]| -> Vec<pi_runtime::simulate::Sample<N>> {
        let s: Vec<_> = s.iter().filter(|s| s.t <= t_max).copied().collect();
        let step = s.len().div_ceil(4000).max(1);
        s.into_iter().step_by(step).collect()
    };
    let (x0, x1) = span(&|s| s.x[i]);
    let (y0, y1) = span(&|s| s.x[j]);
    let mut chart = ChartBuilder::on(&top)
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(names[i])
        .y_desc(names[j])
        .label_style(("sans-serif", 13))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (k, (label, samples)) in series.iter().enumerate() {
        let c = common::color(k);
        let pts: Vec<(f64, f64)> = thin(samples).iter().map(|s| (s.x[i], s.x[j])).collect();
        if let Some(&p) = pts.first() {
            chart.draw_series(std::iter::once(Circle::new(p, 4, c.filled())))?;
        }
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(1)))?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    let areas = bottom.split_evenly((time.len().max(1), 1));
    for (&k, area) in time.iter().zip(areas.iter()) {
        let (v0, v1) = span(&|s| s.x[k]);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_max, v0..v1)?;
        chart
            .configure_mesh()
            .x_desc("t")
            .y_desc(names[k])
            .label_style(("sans-serif", 13))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for (n, (_, samples)) in series.iter().enumerate() {
            let pts: Vec<(f64, f64)> = thin(samples).iter().map(|s| (s.t, s.x[k])).collect();
            chart.draw_series(LineSeries::new(pts, common::color(n).stroke_width(1)))?;
        }
    }
    root.present()?;
    drop(root);
    Ok(common::plot_path(name))
}
