//! The relative-degree-2 examples' runs (w2, normal_form): a closed-loop run with Ψ(t) compared
//! to the exact solution of the chain's closed loop Ψ' = AΨ, and its table.
#![allow(clippy::too_many_arguments)]

use std::prelude::rust_2021::*;

use pi_runtime::plot::{Axis, Curve, Panel};
use pi_runtime::simulate::{norm, SimErrorKind, Simulation};
use pi_runtime::{ControlError, Controller, Plant};

use crate::gallery::{self, Run};

/// Ψ(t) of Ψ' = AΨ with A = [[−a, 1], [0, −b]] (a = α_1/2, b = α_2/2): the exact closed loop of
/// a relative-degree-2 design.
pub fn predicted_chain(a: f64, b: f64, psi0: [f64; 2], t: f64) -> [f64; 2] {
    let coupling = if (a - b).abs() < 1e-12 {
        t * (-a * t).exp()
    } else {
        ((-b * t).exp() - (-a * t).exp()) / (a - b)
    };
    [psi0[0] * (-a * t).exp() + psi0[1] * coupling, psi0[1] * (-b * t).exp()]
}

/// One run and how Ψ followed its prediction.
pub struct ChainRun<const N: usize> {
    /// The run.
    pub run: Run<N>,
    /// Ψ(x0).
    pub psi0: [f64; 2],
    /// max_t max_k |Ψ_k(t) − predicted_k(t)| / max_k |Ψ_k(0)| (absolute where Ψ(x0) = 0).
    pub max_departure: f64,
}

/// Runs a relative-degree-2 design from `x0` (RK4 step `dt`, u at every stage) and compares Ψ(t)
/// (from `manifolds`) with [`predicted_chain`] for the given rates.
pub fn chain_run<const N: usize, S>(
    system: &S,
    manifolds: impl Fn(&[f64; N]) -> [f64; 2],
    rates: [f64; 2],
    x0: [f64; N],
    x_star: [f64; N],
    dt: f64,
    duration: f64,
    tol: f64,
) -> ChainRun<N>
where
    S: Plant<N> + Controller<N>,
{
    let sim = Simulation::new().dt(dt).duration(duration);
    let run = gallery::run(gallery::short(&x0), &sim, system, system, x0, x_star, tol, 1);
    let psi0 = manifolds(&x0);
    // Relative to the largest |Ψ_k(0)|; absolute for a start on the manifolds (Ψ(x0) = 0).
    let scale = match psi0[0].abs().max(psi0[1].abs()) {
        s if s > 0.0 => s,
        _ => 1.0,
    };
    let max_departure = run
        .trajectory
        .samples
        .iter()
        .map(|s| {
            let (psi, want) = (
                manifolds(&s.x),
                predicted_chain(rates[0] / 2.0, rates[1] / 2.0, psi0, s.t),
            );
            (psi[0] - want[0]).abs().max((psi[1] - want[1]).abs()) / scale
        })
        .fold(0.0, f64::max);
    ChainRun {
        run,
        psi0,
        max_departure,
    }
}

/// How a run ended, for the tables.
pub fn status<const N: usize>(run: &Run<N>) -> String {
    match &run.error {
        None => "ok".into(),
        Some(e) => match e.kind {
            SimErrorKind::Control(ControlError::SingularManifoldGain { value }) => {
                format!(
                    "typed error at t = {:.2}: |L_g Psi_R| = {:.4e} < 1e-9",
                    e.t,
                    value.abs()
                )
            }
            _ => format!("stopped at t = {:.2}: {e}", e.t),
        },
    }
}

/// The per-run table of a relative-degree-2 design.
pub fn chain_table<const N: usize>(runs: &[ChainRun<N>]) -> String {
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|c| {
            let last = c.run.trajectory.last();
            vec![
                gallery::vec_str(&c.run.x0),
                format!("({:.3e}, {:.3e})", c.psi0[0] + 0.0, c.psi0[1] + 0.0),
                format!("{:.1e}", c.max_departure),
                last.map_or("-".into(), |s| format!("{:.2e}", norm(&s.x))),
                last.map_or("-".into(), |s| format!("{:.2}", s.t)),
                status(&c.run),
            ]
        })
        .collect();
    gallery::table(
        &["x0", "Psi(x0)", "max |Psi-pred|/|Psi0|", "|x(T)|", "t end", "status"],
        &rows,
    )
}

/// |Ψ_1(x(t))| per run on a log scale (values below 1e-16 on the lower edge).
pub fn psi_panel<const N: usize>(
    title: &str,
    runs: &[ChainRun<N>],
    manifolds: impl Fn(&[f64; N]) -> [f64; 2],
    t_max: f64,
) -> Panel {
    let mut panel = Panel::log(Axis::new(format!("{title}: |Psi_1|"), "model units"));
    for c in runs {
        let pts = c
            .run
            .trajectory
            .samples
            .iter()
            .filter(|s| s.t <= t_max)
            .map(|s| (s.t, manifolds(&s.x)[0].abs()))
            .collect();
        panel = panel.curve(Curve::new(c.run.label.clone(), pts));
    }
    panel.floor(1e-16)
}
