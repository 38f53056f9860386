//! M3 (paper §3.2, the system without suitable structure from Wang et al.):
//!
//! ```text
//! x1' = −x1 + x1² + x1 x2 + x1 x3,   x2' = x3,   x3' = −x3 + u,   Φ = x1 + x2 + x3
//! ```
//!
//! The law is the one `#[pi_system]` derives, `u = −(L_fΦ + (α/2)Φ)/L_gΦ` with L_gΦ = 1 and
//! `L_fΦ = −x1 + x1² + x1x2 + x1x3 + x3 − x3`: the paper's printed law has an extra `+x3`
//! (a typo, see `docs/examples.md`), so the method is used, not the print.
//!
//! On the manifold x1' = x1(Φ − 1) = −x1 and x2' = x3 = −x1 − x2: the zero dynamics are
//! globally exponentially stable. Off it, `x1(t) = x1(0) exp(−t + (2Φ₀/α)(1 − e^{−αt/2}))`
//! exactly, which the gallery test uses as an independent oracle. The paper gives no α or
//! initial states: α = 4 and a spread of starts.
//!
//! `cargo run --release --example m3` prints the table and writes `target/plots/m3.svg`.

#[path = "common/mod.rs"]
pub mod common;
#[path = "common_manifold/mod.rs"]
pub mod common_manifold;

use pi_runtime::simulate::Simulation;
/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use pi_control::paper::M3;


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
pub fn runs(duration: f64) -> Vec<common_manifold::ManifoldRun<3>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    initial_states()
        .into_iter()
        .map(|x0| common_manifold::run(common::short(&x0), &sim, &sys, &sys, &sys, sys.alpha, x0, [0.0; 3], TOL))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(20.0);
    println!("M3: Phi = x1 + x2 + x3, alpha = {}, RK4 dt = {DT}, 20 s\n", sys.alpha);
    print!("{}", common_manifold::table(&runs));
    let path = common_manifold::plot("m3", "M3: Phi = x1 + x2 + x3, alpha = 4", &["x1", "x2", "x3"], &runs, &sys, sys.alpha, 10.0)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
