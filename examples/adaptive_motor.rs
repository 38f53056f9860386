//! E3 (DC motor and arm) tracking a rest-to-rest move 0 → π/2 with an unknown load torque and
//! unknown viscous friction: the known-parameter tracking law built for neither misses the
//! target, the adaptive tracking law (docs/method.md §9, tuning functions with a reference) does
//! not. Writes `target/plots/adaptive_motor.svg`.
//!
//! `cargo run --release --example adaptive_motor`

use pi_control::gallery::adaptive::figures;
use pi_control::gallery::adaptive_motor::motor;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (friction, load) = (0.8, 5.0);
    let s = motor(friction, load, 8.0);
    println!("E3, true θ_b = {friction}, load torque = {load} (both unknown), move 0 → π/2 over t ∈ [0.5, 2.5], RK4 dt = 1e-4, 8 s");
    println!("  fixed law (θ_b = load = 0): |x1 − r|(T) = {:.3e}", s.fixed_error);
    println!("  adaptive law from θ̂(0) = 0: |x1 − r|(T) = {:.3e}, max during the move {:.3e}", s.adaptive_error, s.adaptive_peak_error);
    println!("  θ̂(T) = [{:+.6}, {:+.6}] (the load is identified at rest; friction only while moving)", s.estimate[0], s.estimate[1]);
    let path = pi_control::gallery::plot_path("adaptive_motor");
    figures::motor(&s).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
