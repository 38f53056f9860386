//! M5 (paper §5, Slotine's contracting example: neither feedback linearisable nor in
//! strict-feedback form, and not stabilisable with a quadratic Lyapunov function):
//!
//! ```text
//! x1' = x3 − θ_a x1,   x2' = −θ_b x1² − x2,   x3' = tanh(x2) − θ_c x3 − θ_d x1² + u,
//! Φ = α1 x1 + x3 + x1² − α2 x2        (parameter-free)
//! ```
//!
//! with the paper's θ = (−0.3, −0.8, −0.25, −0.75), α1 = 10, α2 = 0.1, α = 20 and
//! x0 = (0.5, −0.5, −0.2). The derived law equals the paper's (marked correct in
//! `docs/examples.md`). The struct fields `a1`, `a2` hold α1, α2; `alpha` is α.
//!
//! On the manifold x3 = −α1x1 − x1² + α2x2, so `x1' = −(α1 + θ_a)x1 − x1² + α2x2`,
//! `x2' = −θ_b x1² − x2`: locally exponentially stable (rates α1 + θ_a = 9.7 and 1), not
//! globally (x1' ≈ −x1² escapes for x1 ≪ −(α1 + θ_a)).
//!
//! Robustness study (the paper's second figure): the plant keeps the nominal θ while the
//! controller is built with θ = 0 and with θ = (−2, −3, −4, −6). Φ is parameter-free, but the
//! law is not (it cancels L_fΦ, which contains θ), so Φ' = −(α/2)Φ + Δ(x) with Δ the mismatch
//! of L_fΦ: the table shows how far Φ strays from the designed decay and whether the state
//! still converges. The paper's remark that performance "remains unaffected" is checked, not
//! assumed: see the output.
//!
//! Reading the table: for the nominal law `max |dPhi|/|Phi0|` (≈ 4e-11) is RK4's error; the
//! pointwise residual (≈ 3e-5) is larger for the reason given in `examples/m1.rs` (the zero
//! dynamics decay at rate 1, Φ at rate 10). For the mismatched laws Φ stalls near 1e-4 where
//! (α/2)Φ balances Δ(x): a departure of 1e-2 to 4e-2 of |Φ₀|, while x converges as fast as
//! under the nominal law (settling at 13.07 s in all three runs).
//!
//! `cargo run --release --example m5` prints the tables and writes `target/plots/m5.svg`.


use pi_control::gallery;
use pi_control::gallery::m5::{CONTROLLERS, DT, X0, mismatch, nominal, runs};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = nominal();
    let runs = runs(20.0);
    println!(
        "M5 (Slotine): plant theta = (-0.3, -0.8, -0.25, -0.75), a1 = {}, a2 = {}, alpha = {}, x0 = {:?}, RK4 dt = {DT}, 20 s\n",
        plant.a1, plant.a2, plant.alpha, X0
    );
    print!("{}", gallery::manifold::table(&runs));
    println!("\nWith a mismatched controller Phi' = -(alpha/2) Phi + Delta(x): Phi no longer follows the designed");
    println!("decay (pointwise residual >> 1 once Delta dominates; see the |dPhi|/|Phi0| column), but it stays");
    println!("small and the state still converges, at the rate of the slow zero dynamics (x2' ~ -x2).");
    for (label, theta) in &CONTROLLERS[1..] {
        println!("  {label}: Delta(x0) = {:.4}", mismatch(*theta, &X0));
    }
    let path = gallery::manifold::plot(
        "m5",
        "M5 (Slotine): nominal plant, controllers with nominal / zero / wrong theta",
        &["x1", "x2", "x3"],
        &runs,
        &plant,
        plant.alpha,
        4.0,
    )?;
    println!("\nwrote {}", path.display());
    Ok(())
}
