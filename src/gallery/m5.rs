//! What `examples/m5.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::simulate::Simulation;

use crate::gallery;

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use crate::paper::Slotine;

/// The nominal plant θ = (−0.3, −0.8, −0.25, −0.75) with the paper's α1 = 10, α2 = 0.1, α = 20.
pub fn nominal() -> Slotine {
    Slotine::paper()
}

/// The same gains with other parameter values (for the controller of the robustness study).
pub fn with_theta(theta: [f64; 4]) -> Slotine {
    let [theta_a, theta_b, theta_c, theta_d] = theta;
    Slotine { theta_a, theta_b, theta_c, theta_d, ..Slotine::paper() }
}

/// The paper's initial state.
pub const X0: [f64; 3] = [0.5, -0.5, -0.2];
/// The step and tolerance every manifold example runs with.
pub use crate::gallery::manifold::{DT, TOL};

/// The controllers of the study: (label, θ used by the controller).
pub const CONTROLLERS: [(&str, [f64; 4]); 3] = [
    ("nominal theta", [-0.3, -0.8, -0.25, -0.75]),
    ("controller theta = 0", [0.0; 4]),
    ("controller theta = (-2,-3,-4,-6)", [-2.0, -3.0, -4.0, -6.0]),
];

/// The three runs over `duration`: the nominal plant from X0 under each controller; Φ (the
/// same for all, it is parameter-free) is checked against the designed decay.
pub fn runs(duration: f64) -> Vec<gallery::manifold::ManifoldRun<3>> {
    let plant = nominal();
    let sim = Simulation::new().dt(DT).duration(duration);
    CONTROLLERS
        .iter()
        .map(|(label, theta)| {
            let controller = with_theta(*theta);
            gallery::manifold::run(*label, &sim, &plant, &controller, &plant, plant.alpha, X0, [0.0; 3], TOL)
        })
        .collect()
}

/// The mismatch Δ(x) = L_fΦ(plant) − L_fΦ(controller) at x: Φ' = −(α/2)Φ + Δ(x).
pub fn mismatch(controller_theta: [f64; 4], x: &[f64; 3]) -> f64 {
    let (p, c) = (nominal(), with_theta(controller_theta));
    // u = −(L_fΦ + (α/2)Φ)/L_gΦ with L_gΦ = 1, so L_fΦ(s) = −u_s(x) − (α/2)Φ(x).
    let lf = |s: &Slotine| -s.control(x) - 0.5 * s.alpha * s.manifold(x);
    lf(&p) - lf(&c)
}
