//! What `examples/maglev.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::simulate::Simulation;

use crate::gallery;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use crate::paper::MagLev;

/// The paper's parameters and gains.
pub fn system() -> MagLev {
    MagLev::paper()
}

/// Ball position, momentum, squared flux linkage (x3 > 0: λ = 2√x3).
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![
        [0.2, 0.0, 117.72],
        [-0.2, 0.5, 100.0],
        [0.1, -1.0, 150.0],
        [0.0, 0.0, 60.0],
        [0.3, 0.3, 130.0],
    ]
}

/// Relative settling tolerance: ‖x − x*‖ ≤ TOL·(1 + ‖x*‖).
pub const TOL: f64 = 1e-6;

/// The integration step of the paper-parameter runs.
pub const DT: f64 = 1e-4;

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<gallery::Run<3>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    gallery::run_each(&sim, &sys, initial_states(), sys.equilibrium(), TOL, 20)
}
