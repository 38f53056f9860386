//! The gallery (`examples/`) as a library: each example's systems, starts and runs
//! (`gallery::<example>`, which its `main` prints and plots and the tests check), and the code they
//! share: running a set of initial states, the per-run table, and the figures, drawn with
//! `pi_runtime::plot` (the runtime's `plot` feature): one panel per state and one for u against
//! time, with units on every axis. The design families add their own runs and tables in
//! [`manifold`], [`chain`] and [`tracking`].
//!
//! Porting a figure to `pi_runtime::plot`: name each state with its unit
//! (`Axis::new("x1: angle", "rad")`, or `model_axes(&["x1", ..])` when the model has none),
//! then `state_figure(title, &axes, input_axis, &runs, t_max).write_svg(plot_path(name))?`;
//! for anything else build a `Figure` of `Panel`s of `Curve`s directly.
#![allow(clippy::too_many_arguments, clippy::manual_is_multiple_of)]

pub mod adaptive;
pub mod adaptive_maglev;
pub mod adaptive_motor;
pub mod adaptive_slotine;
pub mod chain;
pub mod manifold;
pub mod tracking;

// One module per example (examples/NAME.rs): what it runs, which the tests check.
pub mod dc_motor;
pub mod derivation;
pub mod exa2;
pub mod forwarding;
pub mod interlaced;
pub mod m1;
pub mod m3;
pub mod m4;
pub mod m5;
pub mod m6;
pub mod maglev;
pub mod multi_input;
pub mod arm2;
pub mod attitude;
pub mod pmsm;
pub mod unicycle;
pub mod normal_form;
pub mod robustness;
pub mod slotine_tracking;
pub mod track_arm;
pub mod track_maglev;
pub mod w2;

use std::prelude::rust_2021::*;

use std::fmt::Write as _;
use std::path::PathBuf;

use pi_runtime::plot::{Axis, Curve, Figure};
use pi_runtime::simulate::{distance, norm, Sample, Settling, SimError, Simulation, Trajectory};
use pi_runtime::law::Law;
use pi_runtime::{Controller, Plant, Signal};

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
    let mut settle = Settling::relative(x_star, tol);
    let sim = sim.sample_every(1);
    let (trajectory, error, peak_abs_u) = record_thinned(&sim, plant, controller, x0, record_every, |s| settle.observe(s));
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

/// Runs `law` on `plant` from `x0` under `sim`, calling `each` on every sample and
/// keeping every `record_every`-th sample and the last one (for the plots and the tables).
/// Returns the samples, the failure if the run did not reach the end, and the largest |u| applied
/// (every evaluation when the run completed, the recorded samples otherwise).
pub(crate) fn record_thinned<const N: usize, U, P, L>(
    sim: &Simulation,
    plant: &P,
    law: &L,
    x0: [f64; N],
    record_every: usize,
    mut each: impl FnMut(&Sample<N, f64, U, L::Reference, L::State>),
) -> (Trajectory<N, f64, U, L::Reference, L::State>, Option<SimError<N>>, f64)
where
    U: Signal<f64> + PartialEq,
    L::Reference: PartialEq,
    L::State: PartialEq,
    P: Plant<N, f64, U> + ?Sized,
    L: Law<N, f64, U> + ?Sized,
{
    let mut trajectory = Trajectory::new();
    let (mut k, mut last) = (0usize, None);
    let result = sim.run(plant, law, x0, |s| {
        each(s);
        if k % record_every.max(1) == 0 {
            trajectory.push(*s);
        }
        last = Some(*s);
        k += 1;
    });
    if let Some(s) = last {
        if trajectory.last() != Some(&s) {
            trajectory.push(s);
        }
    }
    let (error, peak_abs_u) = match result {
        Ok(out) => (None, out.peak_abs_u),
        Err(e) => (Some(e), trajectory.peak_abs_u()),
    };
    (trajectory, error, peak_abs_u)
}

/// One [`run`] of `sys` (plant and law at once) under `sim` from each of `starts`, labelled by
/// the start, settling against `x_star` with relative tolerance `tol`.
pub fn run_each<const N: usize, S>(
    sim: &Simulation,
    sys: &S,
    starts: Vec<[f64; N]>,
    x_star: [f64; N],
    tol: f64,
    record_every: usize,
) -> Vec<Run<N>>
where
    S: Plant<N> + Controller<N>,
{
    starts.into_iter().map(|x0| run(short(&x0), sim, sys, sys, x0, x_star, tol, record_every)).collect()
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

/// Axes `x1 (model units)`, … for a model whose states carry no physical unit.
pub fn model_axes<const N: usize>(names: &[&str; N]) -> [Axis; N] {
    names.map(|n| Axis::new(n, "model units"))
}

/// E2's states with their units (maglev and robustness): g = 9.81 puts the model in SI units;
/// the flux is left in the model's own.
pub fn maglev_axes() -> [Axis; 3] {
    [
        Axis::new("x1: ball position", "m"),
        Axis::new("x2: ball momentum", "kg m/s"),
        Axis::new("x3: squared flux linkage", "model units"),
    ]
}

/// The input axis of a model without a physical unit for u.
pub fn input_axis() -> Axis {
    Axis::new("u: input", "model units")
}

/// `value(sample)` against time for the samples of `run` up to `t_max`.
pub fn curve<const N: usize>(run: &Run<N>, t_max: f64, value: impl Fn(&Sample<N>) -> f64) -> Curve {
    let within = run.trajectory.samples.iter().filter(|s| s.t <= t_max).copied();
    Curve::new(run.label.clone(), within.map(|s| (s.t, value(&s))).collect())
}

/// One panel per state and one for u against time up to `t_max`, one curve per run, the
/// legend right of the panels.
pub fn state_figure<'a, const N: usize>(
    title: &str,
    axes: &[Axis; N],
    input: Axis,
    runs: impl IntoIterator<Item = &'a Run<N>> + Clone,
    t_max: f64,
) -> Figure {
    let mut fig = Figure::new(title).time_range(0.0, t_max);
    let value = |i: usize| move |s: &Sample<N>| if i < N { s.x[i] } else { s.u };
    for (i, axis) in axes.iter().cloned().chain(std::iter::once(input)).enumerate() {
        let panel = pi_runtime::plot::Panel::new(axis);
        let panel = runs.clone().into_iter().fold(panel, |p, r| p.curve(curve(r, t_max, value(i))));
        fig = fig.panel(panel);
    }
    fig
}

/// One panel of [`plot_panels`] (kept for examples written before `pi_runtime::plot`; new code
/// builds a `pi_runtime::plot::Panel`, which carries the unit).
pub struct Panel {
    /// y-axis label; shown with "(model units)".
    pub label: String,
    /// `(legend, points)` per curve.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Fixed y range; curves are clipped at it. `None`: fit all points.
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

/// A column of panels against time (s), one curve per series in each panel, the legend right
/// of the panels. Kept for examples written before `pi_runtime::plot`.
pub fn plot_panels(
    path: &std::path::Path,
    title: &str,
    panels: &[Panel],
    height_per_panel: u32,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut fig = Figure::new(title).size(960, height_per_panel);
    for p in panels {
        let mut panel = pi_runtime::plot::Panel::new(Axis::new(p.label.as_str(), "model units"));
        for (label, points) in &p.series {
            panel = panel.curve(Curve::new(label.as_str(), points.clone()));
        }
        if let Some((lo, hi)) = p.y_range {
            panel = panel.range(lo, hi);
        }
        fig = fig.panel(panel);
    }
    fig.write_svg(path)?;
    Ok(())
}

/// States (in model units) and input against time up to `t_max`, one panel per state plus
/// one for u, one curve per run. Kept for examples written before `pi_runtime::plot`: new code
/// calls [`state_figure`] with the states' units.
pub fn plot_runs<const N: usize>(
    path: &std::path::Path,
    title: &str,
    names: &[&str; N],
    runs: &[Run<N>],
    t_max: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    state_figure(title, &model_axes(names), input_axis(), runs, t_max).write_svg(path)?;
    Ok(())
}
