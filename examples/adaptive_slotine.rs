//! The paper's robustness study of M5 (Slotine's example) redone adaptively: all four θ unknown,
//! the adaptive law (docs/method.md §9, manifold form) from θ̂(0) = 0 and from the paper's wrong
//! θ = (−2, −3, −4, −6). Φ and e_1 go to 0 from both, where the fixed laws built with those θ
//! leave Φ off its designed decay (README, manifold gallery). Writes
//! `target/plots/adaptive_slotine.svg`.
//!
//! `cargo run --release --example adaptive_slotine`

use pi_control::gallery::adaptive::figures;
use pi_control::gallery::adaptive_slotine::{slotine, SlotineUnknown, SLOTINE_X0};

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
    let path = pi_control::gallery::plot_path("adaptive_slotine");
    figures::slotine(&runs, theta).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
