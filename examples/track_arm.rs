//! E3, a DC motor driving an arm with a load, tracking a rest-to-rest move and back
//! (docs/method.md §4): θ = (35.5391, 0.2821, 2.3112, 3.11e3), the arm swung from 0 to π/2 over
//! t ∈ [0.5, 2.5] and back over [4, 6], each leg the degree-7 polynomial whose velocity,
//! acceleration and jerk vanish at both ends (K = n + 1 = 4 reference values).
//!
//! ζ' = A ζ with ζ_1 = x1 − r holds along the runs (checked); the error is set by the start and
//! then decays at the rates α_m/2. Started at rest on the reference it stays at rounding level
//! through both moves. Holding the arm at π/2 needs x3 = θ_a (the motor current against
//! gravity), and with θ_d = 3110 the input is large (u ≈ θ_d θ_a ≈ 1.1e5 at π/2).
//! The zero-order-hold row samples u at 1 kHz as firmware would (α = 20: see the firmware
//! README for why a 1 kHz hold needs the faster gains on this stiff plant).
//!
//! `cargo run --release --example track_arm` prints the table and writes
//! `target/plots/track_arm.svg`.

use pi_runtime::plot::Axis;

use pi_control::gallery;
use pi_control::gallery::track_arm::{DT, max_error_during_moves, runs};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = runs(8.0);
    println!("E3 (DC motor and arm) tracking 0 -> pi/2 -> 0 (rest-to-rest, degree 7); paper theta");
    println!("RK4 dt = {DT:e}; zeta' = A(x) zeta residual checked every 200 steps (continuous input)\n");
    print!("{}", gallery::tracking::table(&runs, "zeta' residual"));
    for r in &runs {
        println!(
            "  {}: max|e| during the moves = {:.3e}",
            r.label,
            max_error_during_moves(r)
        );
    }
    let path = gallery::plot_path("track_arm");
    let current = Axis::new("x3: motor current", "A");
    let x3 = gallery::tracking::run_panel(current, &runs, 8.0, |s| s.x[2]);
    gallery::tracking::plot(
        &path,
        "E3 tracking: arm angle x1 against r, |e|, current, u",
        Axis::new("x1: arm angle", "rad"),
        &runs,
        8.0,
        vec![x3],
        gallery::input_axis(),
        None,
    )?;
    println!("wrote {}", path.display());
    Ok(())
}
