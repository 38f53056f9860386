//! What `examples/track_arm.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;
use core::f64::consts::FRAC_PI_2;

use pi_runtime::reference::{RestToRest, Sum};
use pi_runtime::simulate::InputUpdate;

use crate::gallery;
use crate::gallery::tracking::TrackRun;

/// Declared once for the gallery, tests and benchmarks (E3, `reference = r`): see `pi_control::paper`.
pub use crate::paper::DcMotor;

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
    gallery::tracking::theorem1_runs(cases(), system, zeta, &reference(), (DT, duration), window, strides)
}

/// max |e| over the moves, t ∈ [0.5, 6] (the table's statistics start after them).
pub fn max_error_during_moves(run: &TrackRun<3, 4>) -> f64 {
    let s = run.trajectory.samples.iter().filter(|s| (0.5..=6.0).contains(&s.t));
    s.map(|s| s.error().abs()).fold(0.0, f64::max)
}
