//! IL, Sepulchre's interlaced system, on the paper's manifold (relative degree 1):
//!
//! ```text
//! x1' = x2 + x2·x3,   x2' = x3 + x2²,   x3' = x1·x2·x3 + u
//! Φ = x3 + x2 + x2² + (1 − x2²)·W,   W = x1 + x2 − x2²/2 − x2³/3
//! ```
//!
//! The derived law (the paper's printed one has a typo in its α term; `tests/designs.rs` checks
//! the corrected closed form) makes Φ(t) = Φ(0)e^{−αt/2} exactly. What happens on Φ = 0 is the
//! designer's choice, and there W only creeps to 0: its decay is nonlinear and slow when |W| is
//! large, adding about W(x0)²/2 time units to the settling time of a small start, which is what
//! the last table shows. The linearisation at the origin is stable (the certificate prints its
//! residual eigenvalues), but it says nothing about that slow nonlinear phase.
//!
//! `cargo run --release --example interlaced` prints the tables and writes
//! `target/plots/interlaced.svg`.

#[path = "common/mod.rs"]
pub mod common;
#[path = "common_manifold/mod.rs"]
pub mod common_manifold;

use pi_runtime::check::{certify, CertifyOptions, ChainCertificate};
use pi_runtime::simulate::Simulation;

pub use pi_control::paper::Interlaced;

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
pub fn runs(duration: f64) -> Vec<common_manifold::ManifoldRun<3>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    initial_states()
        .into_iter()
        .map(|x0| common_manifold::run(common::short(&x0), &sim, &sys, &sys, &sys, sys.alpha, x0, [0.0; 3], TOL))
        .collect()
}

/// The certificate over (−1, −1, −1)..(1, 1, 1).
pub fn certificate() -> ChainCertificate<3, 1> {
    certify(
        &system(),
        &CertifyOptions::new([-1.0; 3], [1.0; 3]).equilibrium_guess([0.0; 3]),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let duration = 60.0;
    let runs = runs(duration);
    println!("IL: Phi = x3 + x2 + x2^2 + (1 - x2^2) W, W = x1 + x2 - x2^2/2 - x2^3/3, alpha = {}; RK4 dt = {DT}, {duration} s\n", sys.alpha);
    print!("{}", common_manifold::table(&runs));
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|m| {
            let w0 = w(&m.run.x0);
            vec![
                common::vec_str(&m.run.x0),
                format!("{w0:.3}"),
                format!("{:.1}", w0 * w0 / 2.0),
                m.run.settling_time.map_or("not within".into(), |t| format!("{t:.2}")),
            ]
        })
        .collect();
    println!("\nslow convergence on the manifold when |W| is large:");
    print!(
        "{}",
        common::table(&["x0", "W(x0)", "W(x0)^2/2 (extra time)", "t: |x| <= 1e-4"], &rows)
    );
    println!();
    print!("{}", certificate());
    let path = common_manifold::plot(
        "interlaced",
        "IL: Phi decays as designed; W creeps to 0 when large",
        &["x1", "x2", "x3"],
        &runs,
        &sys,
        sys.alpha,
        duration,
    )?;
    println!("\nwrote {}", path.display());
    Ok(())
}
