//! What `examples/exa2.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::simulate::Simulation;

use crate::gallery;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use crate::paper::Exa2;

/// The paper's figure gains.
pub fn system() -> Exa2 {
    Exa2::paper()
}

/// The corners of the cube (±1, ±1, ±1) and (2, −2, 1).
pub fn initial_states() -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for s in 0..8 {
        let sign = |b: usize| if s >> b & 1 == 1 { -1.0 } else { 1.0 };
        v.push([sign(0), sign(1), sign(2)]);
    }
    v.push([2.0, -2.0, 1.0]);
    v
}

/// Relative settling tolerance of the table: ‖x − x*‖ ≤ TOL·(1 + ‖x*‖).
pub const TOL: f64 = 1e-6;

/// All runs over `duration` (RK4, dt = 1e-3, u at every stage).
pub fn runs(duration: f64) -> Vec<gallery::Run<3>> {
    let sys = system();
    let sim = Simulation::new().dt(1e-3).duration(duration);
    gallery::run_each(&sim, &sys, initial_states(), sys.equilibrium(), TOL, 10)
}
