//! What `examples/m1.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use crate::gallery;

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use crate::paper::M1;
/// The step and tolerance every manifold example runs with.
pub use crate::gallery::manifold::{DT, TOL};

/// θ_a = 1, α = 6 (Φ decays as e^{−3t}).
pub fn system() -> M1 {
    M1 { theta_a: 1.0, alpha: 6.0 }
}

/// A spread of starts, including x2 > 0 where the open loop x1' = −x1 + θ_a x1³x2 escapes.
pub fn initial_states() -> Vec<[f64; 2]> {
    vec![[1.0, 1.0], [-1.5, 2.0], [2.0, -3.0], [0.5, -0.5], [-2.0, 4.0]]
}

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<gallery::manifold::ManifoldRun<2>> {
    let sys = system();
    gallery::manifold::runs(&sys, sys.alpha, initial_states(), duration)
}
