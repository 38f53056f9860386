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

/// The per-run table: x0, Φ(x0), largest relative residual of Φ = Φ₀e^{−αt/2} (and up to
/// when it was resolved), final distance to the manifold, ‖x(T) − x*‖, peak |u|, status.
pub fn table<const N: usize>(runs: &[ManifoldRun<N>]) -> String {
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|m| {
            let r = &m.run;
            let (phi0, res, until, dist) = match &m.decay {
                Ok(d) => (
                    format!("{:.4e}", d.phi0),
                    format!("{:.2e}", d.max_relative_residual),
                    format!("{:.2}", d.resolved_until),
                    format!("{:.2e}", d.final_distance),
                ),
                Err(e) => (format!("check failed: {e}"), String::new(), String::new(), String::new()),
            };
            vec![
                r.label.clone(),
                common::vec_str(&r.x0),
                phi0,
                res,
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
