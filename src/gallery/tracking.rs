//! The tracking examples' runs (track_maglev, track_arm, slotine_tracking): a tracking run with its
//! summary and the closed-loop identity checked along it, the per-run table, and a figure with
//! reference and output, log10|e| and u.
#![allow(clippy::too_many_arguments)]

use std::prelude::rust_2021::*;

use pi_runtime::law::Tracking;
use pi_runtime::reference::Reference;
use pi_runtime::check::tracking_zeta_residual;
use pi_runtime::simulate::{InputUpdate, Sample, SimError, Simulation, Trajectory};
use pi_runtime::tracking::TrackingSummary;
use pi_runtime::{PiSystem, Plant, Tracker};

use pi_runtime::plot::{Axis, Curve, Figure, Panel as PlotPanel};

use crate::gallery;

/// A sample of a tracking run: time, state, input and the K reference values.
pub type TrackingSample<const N: usize, const K: usize> = Sample<N, f64, f64, [f64; K]>;

/// One tracking run: what was recorded, how well it tracked, and the identity check.
pub struct TrackRun<const N: usize, const K: usize> {
    /// Legend and table label.
    pub label: String,
    /// Initial state.
    pub x0: [f64; N],
    /// Every `record_every`-th sample (and the last).
    pub trajectory: Trajectory<N, f64, f64, [f64; K]>,
    /// The failure, if the run did not reach the end.
    pub error: Option<SimError<N>>,
    /// max |e|, RMS over t ≥ `after`, and the tube entry time, over every integration step.
    pub summary: TrackingSummary,
    /// Largest |u| applied (every evaluation).
    pub peak_abs_u: f64,
    /// Largest residual of the closed-loop identity over the checked samples (NaN: not checked).
    pub identity_residual: f64,
}

/// RK4 at step `dt` over `duration` with the given input update, and how often to check the
/// closed-loop identity: every `check_every` steps with u at every stage, never (0) under a hold,
/// where the loop is not the continuous one the identity is about.
pub fn simulation(dt: f64, duration: f64, input: InputUpdate, check_every: usize) -> (Simulation, usize) {
    let sim = Simulation::new().dt(dt).duration(duration);
    match input {
        InputUpdate::EveryStage => (sim, check_every),
        InputUpdate::ZeroOrderHold { period } => (sim.zero_order_hold(period), 0),
    }
}

/// Runs `sim` from `x0`, summarising every step (statistics over `t ≥ after`, tube `tube`),
/// recording every `record_every`-th sample and evaluating `identity` (a residual of the
/// closed-loop identity at a sample) on every `check_every`-th one (0: never).
pub fn run<const N: usize, const K: usize, P, T, R>(
    label: impl Into<String>,
    sim: &Simulation,
    plant: &P,
    tracker: &T,
    reference: &R,
    x0: [f64; N],
    (after, tube): (f64, f64),
    record_every: usize,
    (check_every, identity): (usize, &dyn Fn(&TrackingSample<N, K>) -> f64),
) -> TrackRun<N, K>
where
    P: Plant<N>,
    T: Tracker<N, K>,
    R: Reference<K>,
{
    let mut summary = TrackingSummary::new(after, tube);
    let mut residual = if check_every == 0 { f64::NAN } else { 0.0f64 };
    let mut k = 0usize;
    let law = Tracking::new(tracker, reference);
    let (trajectory, error, peak_abs_u) = gallery::record_thinned(sim, plant, &law, x0, record_every, |s| {
        summary.observe(s);
        if check_every > 0 && k % check_every == 0 {
            let r = identity(s);
            residual = if r.is_nan() { r } else { residual.max(r) };
        }
        k += 1;
    });
    TrackRun {
        label: label.into(),
        x0,
        trajectory,
        error,
        summary,
        peak_abs_u,
        identity_residual: residual,
    }
}

/// A Theorem 1 tracking run of `sys` (plant and tracker at once) under RK4 with step `dt` and the
/// given input update, checking ζ' = A(x)ζ (`zeta` is the generated `tracking_zeta`) every
/// `check_every` steps when u is evaluated at every stage.
pub fn theorem1_run<const N: usize, const K: usize, S, R>(
    label: String,
    sys: &S,
    zeta: impl Fn(&[f64; N], &[f64; K]) -> [f64; N],
    reference: &R,
    x0: [f64; N],
    (dt, duration, input): (f64, f64, InputUpdate),
    window: (f64, f64),
    (record_every, check_every): (usize, usize),
) -> TrackRun<N, K>
where
    S: PiSystem<N> + Tracker<N, K>,
    R: Reference<K>,
{
    let (sim, check_every) = simulation(dt, duration, input, check_every);
    let identity = |s: &TrackingSample<N, K>| {
        tracking_zeta_residual(sys, sys, &zeta, &sys.zeta_matrix(&s.x), &s.x, &s.r).unwrap_or(f64::NAN)
    };
    run(
        label,
        &sim,
        sys,
        sys,
        reference,
        x0,
        window,
        record_every,
        (check_every, &identity),
    )
}

/// The Theorem 1 runs of the gallery `cases` (label, gains, initial state, input update), over
/// `duration` with step `dt`: the system of each made by `system` from its gains, its ζ by
/// `zeta` (the generated `tracking_zeta`), the rest as in [`theorem1_run`].
pub fn theorem1_runs<const N: usize, const K: usize, const M: usize, S, R>(
    cases: Vec<(String, [f64; M], [f64; N], InputUpdate)>,
    system: impl Fn([f64; M]) -> S,
    zeta: impl Fn(&S, &[f64; N], &[f64; K]) -> [f64; N],
    reference: &R,
    (dt, duration): (f64, f64),
    window: (f64, f64),
    strides: (usize, usize),
) -> Vec<TrackRun<N, K>>
where
    S: PiSystem<N> + Tracker<N, K>,
    R: Reference<K>,
{
    cases
        .into_iter()
        .map(|(label, alpha, x0, input)| {
            let sys = system(alpha);
            let setup = (dt, duration, input);
            let sys_zeta = |x: &[f64; N], r: &[f64; K]| zeta(&sys, x, r);
            theorem1_run(label, &sys, sys_zeta, reference, x0, setup, window, strides)
        })
        .collect()
}

/// The per-run table: label, x0, max |e| and RMS over t ≥ after, tube entry, peak |u|, the
/// identity residual (`identity` names it), status.
pub fn table<const N: usize, const K: usize>(runs: &[TrackRun<N, K>], identity: &str) -> String {
    let Some(first) = runs.first() else {
        return String::new();
    };
    let (after, tube) = (first.summary.after(), first.summary.tube());
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                r.label.clone(),
                gallery::vec_str(&r.x0),
                format!("{:.3e}", r.summary.max_abs_error()),
                format!("{:.3e}", r.summary.rms_error()),
                r.summary
                    .tube_entry_time()
                    .map_or("not within".into(), |t| format!("{t:.3}")),
                format!("{:.4e}", r.peak_abs_u),
                if r.identity_residual.is_nan() {
                    "-".into()
                } else {
                    format!("{:.1e}", r.identity_residual)
                },
                match &r.error {
                    None => "ok".into(),
                    Some(e) => format!("FAILED: {e}"),
                },
            ]
        })
        .collect();
    let max_e = format!("max|e|, t>={after}");
    let rms = format!("rms e, t>={after}");
    let entry = format!("t: |e| <= {tube:.0e}");
    gallery::table(
        &["run", "x0", &max_e, &rms, &entry, "peak |u|", identity, "status"],
        &rows,
    )
}

/// `(t, f(sample))` for the recorded samples with `t ≤ t_max`.
pub fn series<const N: usize, const K: usize>(
    run: &TrackRun<N, K>,
    t_max: f64,
    f: impl Fn(&TrackingSample<N, K>) -> f64,
) -> Vec<(f64, f64)> {
    run.trajectory
        .samples
        .iter()
        .filter(|s| s.t <= t_max)
        .map(|s| (s.t, f(s)))
        .collect()
}

/// The standard tracking figure up to `t_max`: the reference r0 (from the first run, dashed) and
/// x1 of every run in `output`'s unit, |e| = |x1 − r0| on a log scale, then `extra` panels, then u
/// (in `u_range`, if given: an initial spike would flatten the rest). A run keeps its colour in
/// every panel (colours follow the labels), and the legend sits right of the panels.
pub fn plot<const N: usize, const K: usize>(
    path: &std::path::Path,
    title: &str,
    output: Axis,
    runs: &[TrackRun<N, K>],
    t_max: f64,
    extra: Vec<PlotPanel>,
    input: Axis,
    u_range: Option<(f64, f64)>,
) -> Result<(), Box<dyn std::error::Error>> {
    let error_axis = Axis::new("|e| = |x1 - r|", output.unit.clone());
    let mut tracked = PlotPanel::new(output).curve(Curve::new("reference r", series(&runs[0], t_max, |s| s.r[0])).dashed());
    for r in runs {
        tracked = tracked.curve(Curve::new(r.label.clone(), series(r, t_max, |s| s.x[0])));
    }
    // Exact zeros (a run started on the reference) are drawn on the panel's lower edge.
    let error = runs.iter().fold(PlotPanel::log(error_axis), |panel, r| {
        panel.curve(Curve::new(r.label.clone(), series(r, t_max, |s| s.error().abs())))
    });
    let mut figure = Figure::new(title).time_range(0.0, t_max).size(960, 190).panel(tracked).panel(error.floor(1e-16));
    for panel in extra {
        figure = figure.panel(panel);
    }
    let mut inputs = run_panel(input, runs, t_max, |s| s.u);
    if let Some((lo, hi)) = u_range {
        inputs = inputs.range(lo, hi);
    }
    figure.panel(inputs).write_svg(path)?;
    Ok(())
}

/// A panel with one curve `f` per run, against time up to `t_max`.
pub fn run_panel<const N: usize, const K: usize>(
    axis: Axis,
    runs: &[TrackRun<N, K>],
    t_max: f64,
    f: impl Fn(&TrackingSample<N, K>) -> f64,
) -> PlotPanel {
    runs.iter().fold(PlotPanel::new(axis), |panel, r| panel.curve(Curve::new(r.label.clone(), series(r, t_max, &f))))
}
