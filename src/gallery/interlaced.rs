//! What `examples/interlaced.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::check::{certify, CertifyOptions, ChainCertificate};
use pi_runtime::simulate::Simulation;

use crate::gallery;

pub use crate::paper::Interlaced;

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-4;

/// α = 4 (Φ decays as e^{−2t}).
pub fn system() -> Interlaced {
    Interlaced { alpha: 4.0 }
}

/// W = x1 + x2 − x2²/2 − x2³/3, the slow coordinate.
pub fn w(x: &[f64; 3]) -> f64 {
    x[0] + x[1] - x[1] * x[1] / 2.0 - x[1].powi(3) / 3.0
}

/// Starts with small and large |W|.
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![
        [0.5, 0.5, 0.5],
        [-1.0, 1.0, -1.0],
        [2.0, 0.0, 0.0],
        [5.0, 0.0, 0.0],
        [-5.0, 1.0, 2.0],
    ]
}

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<gallery::manifold::ManifoldRun<3>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    gallery::manifold::run_each(&sim, &sys, sys.alpha, initial_states(), TOL)
}

/// The certificate over (−1, −1, −1)..(1, 1, 1).
pub fn certificate() -> ChainCertificate<3, 1> {
    certify(
        &system(),
        &CertifyOptions::new([-1.0; 3], [1.0; 3]).equilibrium_guess([0.0; 3]),
    )
}
