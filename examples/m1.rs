//! M1 (paper §3.2, Example 1, from Astolfi–Ortega and Wang et al.):
//!
//! ```text
//! x1' = −x1 + θ_a x1³ x2,   x2' = u,   Φ = x2 + x1²
//! ```
//!
//! The derived law equals the paper's `u = −½(α−4)x1² − (α/2)x2 − 2θ_a x1⁴x2` (marked correct
//! in `docs/examples.md`; `tests/manifold.rs` checks it at 300 random points). On
//! the manifold x2 = −x1², so x1' = −x1 − θ_a x1⁵: globally exponentially stable for θ_a > 0.
//! Off it, x1' = −x1 − θ_a x1⁵ + θ_a x1³ Φ(t) with Φ(t) = Φ₀e^{−αt/2}, which stays bounded.
//! The paper gives no numbers for this example: θ_a = 1, α = 6 and a spread of starts.
//!
//! Reading the table: `max |dPhi|/|Phi0|` (≤ 4e-8) is RK4's error on Φ relative to its
//! initial size; the pointwise `max rel. residual` grows to ~4e-4 by t = 20 because RK4's
//! error scales with the state (x1² decays at rate 2) while Φ decays faster (rate 3), so the
//! ratio grows like e^{t} until Φ reaches the rounding floor. It is integration error all the
//! same: halving the step divides it by 16 (`tests/manifold_gallery.rs`).
//!
//! `cargo run --release --example m1` prints the table and writes `target/plots/m1.svg`.

#[path = "common/mod.rs"]
pub mod common;
#[path = "common_manifold/mod.rs"]
pub mod common_manifold;

use pi_runtime::simulate::Simulation;
/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use pi_control::paper::M1;


/// θ_a = 1, α = 6 (Φ decays as e^{−3t}).
pub fn system() -> M1 {
    M1 { theta_a: 1.0, alpha: 6.0 }
}

/// A spread of starts, including x2 > 0 where the open loop x1' = −x1 + θ_a x1³x2 escapes.
pub fn initial_states() -> Vec<[f64; 2]> {
    vec![[1.0, 1.0], [-1.5, 2.0], [2.0, -3.0], [0.5, -0.5], [-2.0, 4.0]]
}

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Settling tolerance: ‖x‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<common_manifold::ManifoldRun<2>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    initial_states()
        .into_iter()
        .map(|x0| common_manifold::run(common::short(&x0), &sim, &sys, &sys, &sys, sys.alpha, x0, [0.0; 2], TOL))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(20.0);
    println!("M1: Phi = x2 + x1^2, theta_a = {}, alpha = {}, RK4 dt = {DT}, 20 s\n", sys.theta_a, sys.alpha);
    print!("{}", common_manifold::table(&runs));
    let path = common_manifold::plot("m1", "M1: Phi = x2 + x1^2, theta_a = 1, alpha = 6", &["x1", "x2"], &runs, &sys, sys.alpha, 8.0)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
