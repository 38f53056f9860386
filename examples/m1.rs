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


use pi_control::gallery;
use pi_control::gallery::m1::{DT, runs, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(20.0);
    println!("M1: Phi = x2 + x1^2, theta_a = {}, alpha = {}, RK4 dt = {DT}, 20 s\n", sys.theta_a, sys.alpha);
    print!("{}", gallery::manifold::table(&runs));
    let path = gallery::manifold::plot("m1", "M1: Phi = x2 + x1^2, theta_a = 1, alpha = 6", &["x1", "x2"], &runs, &sys, sys.alpha, 8.0)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
