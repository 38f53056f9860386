//! What `examples/m3.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use crate::gallery;

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use crate::paper::M3;
/// The step and tolerance every manifold example runs with.
pub use crate::gallery::manifold::{DT, TOL};

/// α = 4 (Φ decays as e^{−2t}).
pub fn system() -> M3 {
    M3 { alpha: 4.0 }
}

/// A spread of starts, small and large.
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![[0.5, 0.5, 0.5], [1.0, -1.0, 2.0], [-2.0, 1.0, -1.0], [3.0, 2.0, -4.0], [-1.0, -3.0, 3.0]]
}

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<gallery::manifold::ManifoldRun<3>> {
    let sys = system();
    gallery::manifold::runs(&sys, sys.alpha, initial_states(), duration)
}
