//! The paper's robustness study of M5 (Slotine's example) redone adaptively: all four θ unknown,
//! the adaptive law (docs/method.md §9, manifold form) from θ̂(0) = 0 and from the paper's wrong
//! θ = (−2, −3, −4, −6). Φ and e_1 go to 0 from both, where the fixed laws built with those θ
//! leave Φ off its designed decay (README, manifold gallery). Writes
//! `target/plots/adaptive_slotine.svg`.
//!
//! Then ST, the tracking variant. Its Φ = x3 − θ_a·xd − xd' + α1(x1 − xd) + x1² − α2x2 holds θ_a,
//! and θ in Φ is outside the adaptive design (a compile error): the law must evaluate Φ without θ,
//! and with θ̂ in its place the manifold would move with the estimate, so neither Φ' = −(α/2)Φ +
//! (∇Φ·W)θ̃ nor the residual dynamics designed on Φ = 0 would hold. Taking the feedforward θ_a·xd
//! out of Φ makes it
//! θ-free; on Φ = 0 the error then obeys e' = −(α1 + θ_a)e − θ_a·xd − x1² + α2x2, so the dropped
//! term joins the O(1/α1) forcing ST's own law leaves. With all four θ unknown the adaptive law
//! on that Φ tracks from both wrong θ about as well as ST's law with the true θ.
//!
//! `cargo run --release --example adaptive_slotine`

use pi_control::gallery::adaptive::figures;
use pi_control::gallery::adaptive_slotine::{slotine, slotine_tracking, SlotineUnknown, SLOTINE_X0};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = SlotineUnknown::paper();
    let theta = [plant.theta_a, plant.theta_b, plant.theta_c, plant.theta_d];
    println!("M5, plant θ = {theta:?} (all unknown to the law), x0 = {SLOTINE_X0:?}, α = 20, Γ = I, RK4 dt = 1e-3, 20 s");
    let runs = slotine(20.0);
    for r in &runs {
        println!(
            "  {}: |Φ(T)| = {:.2e}, |e1(T)| = {:.2e}, θ̂(T) = [{}], V non-increasing (max step change {:.1e} of V(0))",
            r.label,
            r.final_phi,
            r.final_e1,
            r.estimate.iter().map(|v| format!("{v:+.4}")).collect::<Vec<_>>().join(", "),
            r.v_increase
        );
    }
    println!("θ̂ need not reach θ: the motion excites the regressors only while Φ ≠ 0 (no persistent excitation).");
    let (a1, duration) = (10.0, 60.0);
    println!("\nST tracking xd = sin t, α1 = {a1}, α = 2, Γ = I, RK4 dt = 1e-3, {duration} s; the plant keeps the true θ");
    println!("  {:<48} {:>12} {:>10}", "law", "RMS e [10,T]", "|Φ(T)|");
    for r in slotine_tracking(a1, duration) {
        println!("  {:<48} {:>12.4e} {:>10.2e}", r.label, r.rms_error, r.final_phi);
    }
    println!("Φ of the adaptive law goes to 0 only asymptotically (V' = −(α/2)Φ², α = 2), not monotonically under the sine.");
    let path = pi_control::gallery::plot_path("adaptive_slotine");
    figures::slotine(&runs, theta).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
