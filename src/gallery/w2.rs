//! What `examples/w2.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::simulate::Simulation;

use crate::gallery;
use crate::gallery::chain::{chain_run, ChainRun};

pub use crate::paper::{W2a, W2b, M2};

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// W2a with the paper's figure rates (α2, α) = (8, 12).
pub fn w2a() -> W2a {
    W2a::paper()
}

/// W2b with the same rates.
pub fn w2b() -> W2b {
    W2b { alpha: [8.0, 12.0] }
}

/// W2c = M2 with α2 = 20, α = 10.
pub fn w2c() -> M2 {
    M2 { a2: 20.0, alpha: 10.0 }
}

/// Starts used for all three designs; the last one lies on W2b's singular plane x1 = 0.
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![[0.5, 0.5, 0.5], [-1.0, 1.0, -1.0], [1.0, -2.0, 2.0], [0.0, 1.0, 1.0]]
}

/// All runs of the three designs.
pub struct Runs {
    /// W2a runs.
    pub a: Vec<ChainRun<3>>,
    /// W2b runs.
    pub b: Vec<ChainRun<3>>,
    /// W2c runs, with their Φ(t)e^{αt/2}/Φ(0) − 1 departure.
    pub c: Vec<(gallery::Run<3>, f64)>,
}

/// Runs every design from every start over `duration`.
pub fn runs(duration: f64) -> Runs {
    let (sa, sb, sc) = (w2a(), w2b(), w2c());
    let a = initial_states()
        .into_iter()
        .map(|x0| chain_run(&sa, |x| sa.manifolds(x), sa.alpha, x0, [0.0; 3], DT, duration, TOL))
        .collect();
    let b = initial_states()
        .into_iter()
        .map(|x0| chain_run(&sb, |x| sb.manifolds(x), sb.alpha, x0, [0.0; 3], DT, duration, TOL))
        .collect();
    let sim = Simulation::new().dt(DT).duration(duration);
    let c = initial_states()
        .into_iter()
        .map(|x0| {
            let run = gallery::run(gallery::short(&x0), &sim, &sc, &sc, x0, [0.0; 3], TOL, 1);
            let phi0 = sc.manifold(&x0);
            let dep = run
                .trajectory
                .samples
                .iter()
                .map(|s| {
                    (sc.manifold(&s.x) - phi0 * (-0.5 * sc.alpha * s.t).exp()).abs()
                        / if phi0 != 0.0 { phi0.abs() } else { 1.0 }
                })
                .fold(0.0, f64::max);
            (run, dep)
        })
        .collect();
    Runs { a, b, c }
}
