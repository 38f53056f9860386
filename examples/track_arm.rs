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

#[path = "common/mod.rs"]
pub mod common;
#[path = "common_tracking/mod.rs"]
pub mod common_tracking;

use core::f64::consts::FRAC_PI_2;

use pi_runtime::plot::Axis;
use pi_runtime::reference::{RestToRest, Sum};
use pi_runtime::simulate::InputUpdate;

use common_tracking::TrackRun;

/// Declared once for the gallery, tests and benchmarks (E3, `reference = r`): see `pi_control::paper`.
pub use pi_control::paper::DcMotor;

/// The paper's θ with gains `alpha`.
pub fn system(alpha: [f64; 3]) -> DcMotor {
    DcMotor::paper(alpha)
}

/// 0 → π/2 over [0.5, 2.5], back to 0 over [4, 6].
pub type MoveAndBack = Sum<RestToRest<4>, RestToRest<4>>;

/// The reference of every run.
pub fn reference() -> MoveAndBack {
    Sum(
        RestToRest::new(0.0, FRAC_PI_2, 0.5, 2.0),
        RestToRest::new(0.0, -FRAC_PI_2, 4.0, 2.0),
    )
}

/// (label, gains, initial state, input).
pub fn cases() -> Vec<(String, [f64; 3], [f64; 3], InputUpdate)> {
    vec![
        (
            "alpha = 10, from rest".into(),
            [10.0; 3],
            [0.0; 3],
            InputUpdate::EveryStage,
        ),
        (
            "alpha = 10, x0 = (0.3, 0, 0)".into(),
            [10.0; 3],
            [0.3, 0.0, 0.0],
            InputUpdate::EveryStage,
        ),
        (
            "alpha = 20, 1 kHz hold, from rest".into(),
            [20.0; 3],
            [0.0; 3],
            InputUpdate::ZeroOrderHold { period: 1e-3 },
        ),
    ]
}

/// Error statistics over t ≥ this (the second move ends at 6 s).
pub const AFTER: f64 = 7.0;
/// Tube of the entry time (rad).
pub const TUBE: f64 = 1e-6;
/// The integration step: RK4 with h θ_d = 0.31, well inside its stability interval.
pub const DT: f64 = 1e-4;

/// All runs over `duration`, checking ζ' = A(x)ζ every 200 steps (continuous-input runs only:
/// under a hold the identity is not meant to hold).
pub fn runs(duration: f64) -> Vec<TrackRun<3, 4>> {
    let zeta = |sys: &DcMotor, x: &[f64; 3], r: &[f64; 4]| sys.tracking_zeta(x, r);
    let (window, strides) = ((AFTER, TUBE), (20, 200));
    common_tracking::theorem1_runs(cases(), system, zeta, &reference(), (DT, duration), window, strides)
}

/// max |e| over the moves, t ∈ [0.5, 6] (the table's statistics start after them).
pub fn max_error_during_moves(run: &TrackRun<3, 4>) -> f64 {
    let s = run.trajectory.samples.iter().filter(|s| (0.5..=6.0).contains(&s.t));
    s.map(|s| s.error().abs()).fold(0.0, f64::max)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = runs(8.0);
    println!("E3 (DC motor and arm) tracking 0 -> pi/2 -> 0 (rest-to-rest, degree 7); paper theta");
    println!("RK4 dt = {DT:e}; zeta' = A(x) zeta residual checked every 200 steps (continuous input)\n");
    print!("{}", common_tracking::table(&runs, "zeta' residual"));
    for r in &runs {
        println!(
            "  {}: max|e| during the moves = {:.3e}",
            r.label,
            max_error_during_moves(r)
        );
    }
    let path = common::plot_path("track_arm");
    let current = Axis::new("x3: motor current", "A");
    let x3 = common_tracking::run_panel(current, &runs, 8.0, |s| s.x[2]);
    common_tracking::plot(
        &path,
        "E3 tracking: arm angle x1 against r, |e|, current, u",
        Axis::new("x1: arm angle", "rad"),
        &runs,
        8.0,
        vec![x3],
        common::input_axis(),
        None,
    )?;
    println!("wrote {}", path.display());
    Ok(())
}
