//! The manifold-mode examples' runs (m1, m3, m4, m5, m6, interlaced): a closed-loop run together
//! with the invariance check of its samples, the per-run tables, and a figure with a log-scale |Φ|
//! panel against the designed decay.
#![allow(clippy::too_many_arguments)]

use std::prelude::rust_2021::*;

use pi_runtime::invariance::{DecayMonitor, DecayReport, InvarianceError};
use pi_runtime::simulate::{norm, Simulation};
use pi_runtime::{Controller, ManifoldSystem, Plant};

use pi_runtime::plot::{Axis, Curve, Figure, Panel, PhasePortrait};
use pi_runtime::simulate::Sample;

use crate::gallery::{self, Run};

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
    let run = gallery::run(label, sim, plant, controller, x0, x_star, tol, 1);
    // Every step is recorded (`sample_every` 1), so the first interval is the integration step.
    let h = run.trajectory.samples.get(1).map_or(0.0, |s| s.t) - run.trajectory.samples[0].t;
    let decay = decay(&run, manifold, alpha, h);
    ManifoldRun { run, decay }
}

/// One [`run`] of the manifold design `sys` (plant and law at once, rate `alpha`) under `sim` from
/// each of `starts`, labelled by the start, settling to the origin with tolerance `tol`.
pub fn run_each<const N: usize, S>(sim: &Simulation, sys: &S, alpha: f64, starts: Vec<[f64; N]>, tol: f64) -> Vec<ManifoldRun<N>>
where
    S: Plant<N> + Controller<N> + ManifoldSystem<N>,
{
    starts.into_iter().map(|x0| run(gallery::short(&x0), sim, sys, sys, sys, alpha, x0, [0.0; N], tol)).collect()
}

/// The manifold examples' integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// The manifold examples' settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// [`run_each`] of `sys` (rate `alpha`) from `starts` over `duration`, at the step [`DT`] and
/// settling to the origin within [`TOL`].
pub fn runs<const N: usize, S>(sys: &S, alpha: f64, starts: Vec<[f64; N]>, duration: f64) -> Vec<ManifoldRun<N>>
where
    S: Plant<N> + Controller<N> + ManifoldSystem<N>,
{
    run_each(&Simulation::new().dt(DT).duration(duration), sys, alpha, starts, TOL)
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

/// The per-run tables, each at most [`MAX_TABLE_WIDTH`] columns wide (runs numbered in the
/// first): the runs; how Φ followed Φ₀e^{−αt/2} (Φ(x0), the largest pointwise relative residual
/// (floored), the largest departure relative to |Φ₀|, up to when the law was resolved, and the
/// final distance to the manifold); and the outcome (‖x(T) − x*‖, settling time, peak |u|,
/// status).
pub fn table<'a, const N: usize>(runs: impl IntoIterator<Item = &'a ManifoldRun<N>>) -> String {
    let runs: Vec<&ManifoldRun<N>> = runs.into_iter().collect();
    let number = |k: usize| (k + 1).to_string();
    let who =
        runs.iter().enumerate().map(|(k, m)| vec![number(k), m.run.label.clone(), gallery::vec_str(&m.run.x0)]);
    let who: Vec<Vec<String>> = who.collect();
    let decay: Vec<Vec<String>> = runs
        .iter()
        .enumerate()
        .map(|(k, m)| match &m.decay {
            Ok(d) => vec![
                number(k),
                format!("{:.4e}", d.phi0),
                format!("{:.2e}", d.max_relative_residual),
                format!("{:.2e}", d.max_residual_vs_phi0),
                format!("{:.2}", d.resolved_until),
                format!("{:.2e}", d.final_distance),
            ],
            Err(e) => {
                let mut row = vec![number(k), format!("check failed: {e}")];
                row.resize(6, String::new());
                row
            }
        })
        .collect();
    let outcome: Vec<Vec<String>> = runs
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let r = &m.run;
            vec![
                number(k),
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
    [
        gallery::table(&["#", "run", "x0"], &who),
        gallery::table(
            &["#", "Phi(x0)", "max rel. residual", "max |dPhi|/|Phi0|", "resolved to t", "dist(x(T), Phi=0)"],
            &decay,
        ),
        gallery::table(&["#", "|x(T)-x*|", "settled at", "peak |u|", "status"], &outcome),
    ]
    .join("\n")
}

/// Width the gallery's tables keep within (a terminal or a report page).
pub const MAX_TABLE_WIDTH: usize = 100;

/// Writes `target/plots/<name>.svg`: one panel per state (in model units) and one for u
/// against time up to `t_max`, and a log-scale panel of |Φ(x(t))| per run next to the
/// designed decay |Φ₀|e^{−αt/2} of the first run. Units: see [`plot_with_units`].
pub fn plot<const N: usize, M: ManifoldSystem<N>>(
    name: &str,
    title: &str,
    names: &[&str; N],
    runs: &[ManifoldRun<N>],
    manifold: &M,
    alpha: f64,
    t_max: f64,
) -> Result<std::path::PathBuf, Box<dyn std::error::Error>> {
    plot_with_units(name, title, &gallery::model_axes(names), gallery::input_axis(), runs, manifold, alpha, t_max)
}

/// [`plot`] with the states' and the input's units.
pub fn plot_with_units<const N: usize, M: ManifoldSystem<N>>(
    name: &str,
    title: &str,
    axes: &[Axis; N],
    input: Axis,
    runs: &[ManifoldRun<N>],
    manifold: &M,
    alpha: f64,
    t_max: f64,
) -> Result<std::path::PathBuf, Box<dyn std::error::Error>> {
    let path = gallery::plot_path(name);
    let fig = gallery::state_figure(title, axes, input, runs.iter().map(|m| &m.run), t_max).size(960, 170);
    fig.panel(phi_panel(runs, manifold, alpha, t_max)).write_svg(&path)?;
    Ok(path)
}

/// |Φ(x(t))| per run on a log scale, and the designed decay of the first run as a dashed
/// reference. Values below 1e-18 (rounding level) are drawn on the panel's lower edge.
pub fn phi_panel<const N: usize, M: ManifoldSystem<N>>(
    runs: &[ManifoldRun<N>],
    manifold: &M,
    alpha: f64,
    t_max: f64,
) -> Panel {
    let mut panel = Panel::log(Axis::new("|Phi(x)|", "model units"));
    for m in runs {
        panel = panel.curve(gallery::curve(&m.run, t_max, |s| manifold.manifold(&s.x)));
    }
    let mut hi = f64::NEG_INFINITY;
    for m in runs {
        for s in m.run.trajectory.samples.iter().filter(|s| s.t <= t_max) {
            hi = hi.max(manifold.manifold(&s.x).abs());
        }
    }
    if let Some(first) = runs.first() {
        let phi0 = manifold.manifold(&first.run.x0).abs();
        let pts = (0..=400).map(|k| t_max * k as f64 / 400.0).map(|t| (t, phi0 * (-0.5 * alpha * t).exp())).collect();
        let label = format!("designed e^(-{alpha}t/2) from {}", first.run.label);
        panel = panel.curve(Curve::new(label, pts).dashed().color(runs.len()));
    }
    let top = if hi.is_finite() && hi > 0.0 { 10f64.powf((hi.log10() + 0.25).ceil()) } else { 1.0 };
    panel.range(1e-18, top)
}

/// ‖x‖ of the last sample of a run.
pub fn final_norm<const N: usize>(run: &Run<N>) -> f64 {
    run.trajectory.last().map_or(f64::NAN, |s| norm(&s.x))
}

/// A phase portrait (`x[i]` against `x[j]`, one orbit per series, with a dot at each start)
/// above a column of time panels (`x[k]` against time for each k in `time`), written to
/// `target/plots/<name>.svg`.
pub fn plot_phase<const N: usize>(
    name: &str,
    title: &str,
    axes: &[Axis; N],
    (i, j): (usize, usize),
    time: &[usize],
    series: &[(String, &[Sample<N>])],
    t_max: f64,
) -> Result<std::path::PathBuf, Box<dyn std::error::Error>> {
    let path = gallery::plot_path(name);
    let within = |s: &[Sample<N>]| -> Vec<Sample<N>> { s.iter().filter(|s| s.t <= t_max).copied().collect() };
    let mut phase = PhasePortrait::new(axes[i].clone(), axes[j].clone());
    for (label, samples) in series {
        phase = phase.curve(Curve::phase(label.as_str(), &within(samples), |s| s.x[i], |s| s.x[j]));
    }
    let mut fig = Figure::new(title).time_range(0.0, t_max).phase_portrait(phase);
    for &k in time {
        let panel = series.iter().fold(Panel::new(axes[k].clone()), |p, (label, samples)| {
            p.curve(Curve::from_samples(label.as_str(), &within(samples), |s| s.x[k]))
        });
        fig = fig.panel(panel);
    }
    fig.write_svg(&path)?;
    Ok(path)
}
