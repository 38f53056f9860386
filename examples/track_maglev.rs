//! E2, magnetic levitation, tracking a position profile (docs/method.md §4): the paper's
//! parameters m_b = 3, g = 9.81, R_c = 10, c_c = 2, the ball moved from 0 to 0.2 over
//! t ∈ [2, 6] by a rest-to-rest polynomial, with a 0.05 sine at 2 rad/s on top throughout.
//!
//! The law (`reference = r`, K = n + 1 = 4 values r, r', r'', r''') keeps ζ' = A ζ with
//! ζ_1 = x1 − r: the error decays like the regulation error, and the table checks the identity
//! along every run. The desired trajectory (`reference_state`) has x3_d = 2 c_c m_b (g + r''),
//! which stays positive (the model's domain, λ = 2√x3 ≠ 0) as long as r'' > −g: here
//! |r''| ≤ 0.3, so x3 stays near 117.72 and the table reports its minimum along each run.
//!
//! `cargo run --release --example track_maglev` prints the table and writes
//! `target/plots/track_maglev.svg`.

#[path = "common/mod.rs"]
pub mod common;
#[path = "common_tracking/mod.rs"]
pub mod common_tracking;

use pi_runtime::reference::{Reference, RestToRest, Sine, Sum};
use pi_runtime::simulate::InputUpdate;

use common_tracking::TrackRun;

/// Declared once for the gallery, tests and benchmarks (E2, `reference = r`): see `pi_control::paper`.
pub use pi_control::paper::MagLev;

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
    common_tracking::theorem1_runs(cases(), system, zeta, &reference(), (DT, duration), window, strides)
}

/// min x3 over the recorded samples of a run (the domain needs x3 > 0).
pub fn min_flux(run: &TrackRun<3, 4>) -> f64 {
    run.trajectory
        .samples
        .iter()
        .map(|s| s.x[2])
        .fold(f64::INFINITY, f64::min)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = runs(20.0);
    println!("E2 (magnetic levitation) tracking 0 -> 0.2 on [2, 6] plus 0.05 sin 2t; paper parameters");
    println!("RK4 dt = {DT:e}, u at every stage; zeta' = A(x) zeta residual checked every 100 steps\n");
    print!("{}", common_tracking::table(&runs, "zeta' residual"));
    for r in &runs {
        println!("  {}: min x3 = {:.3}", r.label, min_flux(r));
    }
    let x_d: [f64; 3] = system([2.0; 3]).reference_state(&reference().at(4.0));
    println!("\ndesired state at t = 4 (mid-move): {}", common::vec_str(&x_d));
    let path = common::plot_path("track_maglev");
    let [position, _, flux_axis] = common::maglev_axes();
    let flux = common_tracking::run_panel(flux_axis, &runs, 20.0, |s| s.x[2]);
    common_tracking::plot(
        &path,
        "E2 tracking: ball position x1 against r, |e|, flux, u",
        position,
        &runs,
        20.0,
        vec![flux],
        common::input_axis(),
        None,
    )?;
    println!("wrote {}", path.display());
    Ok(())
}
