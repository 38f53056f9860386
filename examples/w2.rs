//! W2 (paper §5): three designs for the same plant
//!
//! ```text
//! x1' = F1 = −x1 + x1² + x1 x2,   x2' = x3,   x3' = u
//! ```
//!
//! - W2a, relative degree 2 on Ψ_1 = x1 + x2 (`alpha: [f64; 2]`, the paper's rates 8, 12):
//!   Ψ_2 = L_fΨ_1 + 4Ψ_1, u = −(L_fΨ_2 + 6Ψ_2). Under the law Ψ' = AΨ with A = [[−4, 1], [0, −6]].
//! - W2b, relative degree 2 on Ψ_1 = x1(x1 + x2): L_gΨ_2 = x1, so the law is singular on the
//!   plane x1 = 0, which is invariant (x1' = x1(−1 + x1 + x2)): from a start with x1 = 0 the
//!   run ends at once in `ControlError::SingularManifoldGain`. The plane holds the equilibrium
//!   too, so the design is only local (the paper's "cl_local"): a run that converges ends in
//!   the same typed error once |x1| falls below `SINGULARITY_TOLERANCE` (1e-9), here at
//!   t ≈ 19 s from (0.3, −0.8, 1.5); Ψ follows e^{At}Ψ(0) until then.
//! - W2c = M2, the plain manifold Φ = x1 + (1 + α2/2)x2 + x3 (relative degree 1), here with
//!   α2 = 8 and α = 12 for comparison.
//!
//! The residual dynamics on Ψ = 0 (docs/method.md §7): for W2a x2 = −x1 and x1' = −x1; for W2b
//! (away from x1 = 0) x2 = −x1 as well; for W2c the two states left on Φ = 0 follow the same
//! x1' = F1 with x3 = −x1 − (1 + α2/2)x2.
//!
//! `cargo run --release --example w2` prints one table per design and writes
//! `target/plots/w2.svg` (log10|Ψ_k| per run against e^{At}Ψ(0)).

#[path = "common/mod.rs"]
pub mod common;

use common::{Panel, Run};
use pi_runtime::simulate::Simulation;
use pi_runtime::{Controller, ManifoldChain, Plant};

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use pi_control::paper::{W2a, W2b, M2};

/// W2a with the paper's rates α2 = 8, α = 12.
pub fn w2a() -> W2a {
    W2a::paper()
}

/// W2b with the same rates.
pub fn w2b() -> W2b {
    W2b { alpha: [8.0, 12.0] }
}

/// W2c = M2 with α2 = 8 in Φ and rate α = 12.
pub fn w2c() -> M2 {
    M2 { a2: 8.0, alpha: 12.0 }
}

/// A spread of starts; the last one lies on W2b's singular plane x1 = 0.
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![[0.5, 0.5, 0.5], [1.0, -1.0, 2.0], [-1.0, 0.5, -0.5], [0.3, -0.8, 1.5], [0.0, 0.3, -0.2]]
}

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// e^{At}Ψ(0) for A = [[−α_1/2, 1], [0, −α_2/2]] (α_1 ≠ α_2).
pub fn predicted(alpha: [f64; 2], psi0: [f64; 2], t: f64) -> [f64; 2] {
    let (a1, a2) = (alpha[0] / 2.0, alpha[1] / 2.0);
    [psi0[0] * (-a1 * t).exp() + psi0[1] * ((-a2 * t).exp() - (-a1 * t).exp()) / (a1 - a2), psi0[1] * (-a2 * t).exp()]
}

/// Largest |Ψ_k(x(t)) − (e^{At}Ψ(0))_k| over the recorded samples, relative to 1 + ‖Ψ(0)‖₁.
pub fn psi_deviation<S: ManifoldChain<3, 2>>(s: &S, alpha: [f64; 2], run: &Run<3>) -> f64 {
    let psi0 = s.manifolds(&run.x0);
    let scale = 1.0 + psi0[0].abs() + psi0[1].abs();
    run.trajectory
        .samples
        .iter()
        .map(|sample| {
            let (got, want) = (s.manifolds(&sample.x), predicted(alpha, psi0, sample.t));
            (got[0] - want[0]).abs().max((got[1] - want[1]).abs()) / scale
        })
        .fold(0.0, f64::max)
}

/// One design's runs from every start over `duration`, a sample every 10 steps.
pub fn runs<S: Plant<3> + Controller<3>>(name: &str, s: &S, duration: f64) -> Vec<Run<3>> {
    let sim = Simulation::new().dt(DT).duration(duration);
    initial_states()
        .into_iter()
        .map(|x0| common::run(format!("{name} {}", common::short(&x0)), &sim, s, s, x0, [0.0; 3], TOL, 10))
        .collect()
}

/// The table of one design: settling, final ‖x‖, the Ψ check (chains only) and how the run ended.
fn table(runs: &[Run<3>], deviation: &dyn Fn(&Run<3>) -> Option<f64>) -> String {
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|r| {
            vec![
                common::vec_str(&r.x0),
                r.settling_time.map_or("-".into(), |t| format!("{t:.2} s")),
                format!("{:.1e}", r.final_distance),
                deviation(r).map_or("-".into(), |d| format!("{d:.1e}")),
                format!("{:.3e}", r.peak_abs_u),
                r.error.as_ref().map_or("ok".into(), |e| format!("{} at t = {:.2}, |x| = {:.1e}", e.kind, e.t, pi_runtime::simulate::norm(&e.x))),
            ]
        })
        .collect();
    common::table(&["x0", "settled at", "|x(T)|", "max |Psi - e^(At)Psi0|", "peak |u|", "status"], &rows)
}

/// log10|Ψ_k(x(t))| per run of a chain, and the prediction for its first run.
fn psi_panel<S: ManifoldChain<3, 2>>(label: &str, s: &S, alpha: [f64; 2], runs: &[Run<3>], k: usize, t_max: f64) -> Panel {
    let log = |v: f64| v.abs().max(1e-300).log10();
    let mut series: Vec<(String, Vec<(f64, f64)>)> = runs
        .iter()
        .filter(|r| r.error.is_none())
        .map(|r| {
            let points = r.trajectory.samples.iter().filter(|p| p.t <= t_max).map(|p| (p.t, log(s.manifolds(&p.x)[k]))).collect();
            (r.label.clone(), points)
        })
        .collect();
    if let Some(first) = runs.first() {
        let psi0 = s.manifolds(&first.x0);
        let points = (0..=200).map(|i| t_max * i as f64 / 200.0).map(|t| (t, log(predicted(alpha, psi0, t)[k]))).collect();
        series.push((format!("predicted e^(At)Psi0, {}", first.label), points));
    }
    Panel { label: format!("{label}: log10 |Psi_{}|", k + 1), series, y_range: Some((-16.0, 2.0)) }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (a, b, c) = (w2a(), w2b(), w2c());
    let duration = 20.0;
    let (runs_a, runs_b, runs_c) = (runs("W2a", &a, duration), runs("W2b", &b, duration), runs("W2c", &c, duration));
    println!("W2, RK4 dt = {DT}, {duration} s; x* = 0\n");
    println!("W2a: Psi_1 = x1 + x2, rates (8, 12)");
    print!("{}", table(&runs_a, &|r| Some(psi_deviation(&a, a.alpha, r))));
    println!("\nW2b: Psi_1 = x1 (x1 + x2), rates (8, 12); L_gPsi_2 = x1, singular on x1 = 0 (invariant)");
    print!("{}", table(&runs_b, &|r| Some(psi_deviation(&b, b.alpha, r))));
    println!("\nW2c = M2: Phi = x1 + (1 + a2/2) x2 + x3, a2 = 8, rate 12");
    print!("{}", table(&runs_c, &|_| None));

    let t_max = 6.0;
    let panels = [
        psi_panel("W2a", &a, a.alpha, &runs_a, 0, t_max),
        psi_panel("W2a", &a, a.alpha, &runs_a, 1, t_max),
        psi_panel("W2b", &b, b.alpha, &runs_b, 0, t_max),
        psi_panel("W2b", &b, b.alpha, &runs_b, 1, t_max),
    ];
    let path = common::plot_path("w2");
    common::plot_panels(&path, "W2: Psi decay of the relative-degree-2 designs", &panels, 200)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
