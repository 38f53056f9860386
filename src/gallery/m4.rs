//! What `examples/m4.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::simulate::Simulation;

use crate::gallery;

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use crate::paper::M4;


/// The paper's gains: α1 = 2, α2 = 10, α = 20.
pub fn system() -> M4 {
    M4 { a1: 2.0, a2: 10.0, alpha: 20.0 }
}

/// The paper's two starts.
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![[0.5, 0.5, 0.5], [9.0, 9.0, 9.0]]
}

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// Both runs over `duration`.
pub fn runs(duration: f64) -> Vec<gallery::manifold::ManifoldRun<3>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    gallery::manifold::run_each(&sim, &sys, sys.alpha, initial_states(), TOL)
}
