//! What `examples/normal_form.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::check::{certify, CertifyOptions, ChainCertificate};

use crate::gallery::chain::{chain_run, ChainRun};

pub use crate::paper::NormalForm;

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// The instance with rates (4, 6).
pub fn system() -> NormalForm {
    NormalForm::paper()
}

/// A spread of starts (z, x1, x2).
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![[0.5, 0.0, 0.0], [-1.0, 1.0, -1.0], [1.5, -1.0, 2.0], [-0.5, -2.0, 1.0]]
}

/// The residual dynamics' eigenvalue at z = 0: d/dz [−z/(1 + z + 2z²)] at 0.
pub const RESIDUAL_EIGENVALUE: f64 = -1.0;

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<ChainRun<3>> {
    let sys = system();
    initial_states()
        .into_iter()
        .map(|x0| chain_run(&sys, |x| sys.manifolds(x), sys.alpha, x0, [0.0; 3], DT, duration, TOL))
        .collect()
}

/// The certificate over the box (−1, −1, −1)..(1, 1, 1).
pub fn certificate() -> ChainCertificate<3, 2> {
    certify(&system(), &CertifyOptions::new([-1.0; 3], [1.0; 3]))
}
