//! What `examples/m3.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::simulate::Simulation;

use crate::gallery;

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use crate::paper::M3;


/// α = 4 (Φ decays as e^{−2t}).
pub fn system() -> M3 {
    M3 { alpha: 4.0 }
}

/// A spread of starts, small and large.
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![[0.5, 0.5, 0.5], [1.0, -1.0, 2.0], [-2.0, 1.0, -1.0], [3.0, 2.0, -4.0], [-1.0, -3.0, 3.0]]
}

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Relative settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<gallery::manifold::ManifoldRun<3>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    gallery::manifold::run_each(&sim, &sys, sys.alpha, initial_states(), TOL)
}
