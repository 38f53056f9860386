//! What `examples/track_maglev.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::reference::{RestToRest, Sine, Sum};
use pi_runtime::simulate::InputUpdate;

use crate::gallery;
use crate::gallery::tracking::TrackRun;

/// Declared once for the gallery, tests and benchmarks (E2, `reference = r`): see `pi_control::paper`.
pub use crate::paper::MagLev;

/// The paper's parameters with gains `alpha`.
pub fn system(alpha: [f64; 3]) -> MagLev {
    MagLev {
        alpha,
        ..MagLev::paper()
    }
}

/// The position profile: 0 → 0.2 over [2, 6] (rest to rest, r, r', r'' continuous) plus
/// 0.05 sin 2t.
pub type Profile = Sum<RestToRest<4>, Sine>;

/// The profile of every run.
pub fn reference() -> Profile {
    Sum(RestToRest::new(0.0, 0.2, 2.0, 4.0), Sine::new(0.05, 2.0, 0.0, 0.0))
}

/// (label, gains, initial state, input): from the equilibrium of regulation (the sine's
/// r'(0) = 0.1 makes an initial error), and from a displaced, under-fluxed start; the last as
/// firmware runs it, u sampled at 1 kHz and held.
pub fn cases() -> Vec<(String, [f64; 3], [f64; 3], InputUpdate)> {
    let hold = InputUpdate::ZeroOrderHold { period: 1e-3 };
    vec![
        (
            "alpha = 2, x0 = x*".into(),
            [2.0; 3],
            [0.0, 0.0, 117.72],
            InputUpdate::EveryStage,
        ),
        (
            "alpha = 2, x0 = (0.1, 0, 100)".into(),
            [2.0; 3],
            [0.1, 0.0, 100.0],
            InputUpdate::EveryStage,
        ),
        (
            "alpha = 6, x0 = (0.1, 0, 100)".into(),
            [6.0; 3],
            [0.1, 0.0, 100.0],
            InputUpdate::EveryStage,
        ),
        (
            "alpha = 6, 1 kHz hold, x0 = (0.1, 0, 100)".into(),
            [6.0; 3],
            [0.1, 0.0, 100.0],
            hold,
        ),
    ]
}

/// Error statistics over t ≥ this.
pub const AFTER: f64 = 10.0;
/// Tube of the entry time.
pub const TUBE: f64 = 1e-4;
/// The integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;

/// All runs over `duration`, checking ζ' = A(x)ζ every 100 steps (continuous input only: under
/// a hold the identity is not meant to hold).
pub fn runs(duration: f64) -> Vec<TrackRun<3, 4>> {
    let zeta = |sys: &MagLev, x: &[f64; 3], r: &[f64; 4]| sys.tracking_zeta(x, r);
    let (window, strides) = ((AFTER, TUBE), (10, 100));
    gallery::tracking::theorem1_runs(cases(), system, zeta, &reference(), (DT, duration), window, strides)
}

/// min x3 over the recorded samples of a run (the domain needs x3 > 0).
pub fn min_flux(run: &TrackRun<3, 4>) -> f64 {
    run.trajectory
        .samples
        .iter()
        .map(|s| s.x[2])
        .fold(f64::INFINITY, f64::min)
}
