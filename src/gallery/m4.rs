//! What `examples/m4.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use crate::gallery;

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use crate::paper::M4;
/// The step and tolerance every manifold example runs with.
pub use crate::gallery::manifold::{DT, TOL};

/// The paper's gains: α1 = 2, α2 = 10, α = 20.
pub fn system() -> M4 {
    M4 { a1: 2.0, a2: 10.0, alpha: 20.0 }
}

/// The paper's two starts.
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![[0.5, 0.5, 0.5], [9.0, 9.0, 9.0]]
}

/// Both runs over `duration`.
pub fn runs(duration: f64) -> Vec<gallery::manifold::ManifoldRun<3>> {
    let sys = system();
    gallery::manifold::runs(&sys, sys.alpha, initial_states(), duration)
}
