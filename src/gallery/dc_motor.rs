//! What `examples/dc_motor.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::plot::{Axis, Curve, Figure, Panel};
use pi_runtime::simulate::{distance, Simulation};

use crate::gallery;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use crate::paper::DcMotor;

/// The paper's parameters with all gains equal to `a`.
pub fn system(a: f64) -> DcMotor {
    DcMotor::paper([a; 3])
}

/// Gain of the first figure.
pub const ALPHA: f64 = 10.0;

/// Gains of the sweep (all α_m equal).
pub const ALPHA_SWEEP: [f64; 5] = [2.0, 4.0, 8.0, 16.0, 32.0];

/// Small and large initial states (angle, angular velocity, current).
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![
        [0.1, 0.0, 0.0],
        [-0.5, 0.5, 0.0],
        [1.0, 0.0, 0.0],
        [3.0, -2.0, 5.0],
        [-6.0, 4.0, 30.0],
    ]
}

/// The states with their units.
pub fn axes() -> [Axis; 3] {
    [
        Axis::new("x1: arm angle", "rad"),
        Axis::new("x2: angular velocity", "rad/s"),
        Axis::new("x3: motor current", "A"),
    ]
}

/// Duration of the sweep (α = 2 needs all of it).
pub const SWEEP_DURATION: f64 = 25.0;

/// The sweep's figure: each state, and ‖x − x*‖ on a log scale (where the rates α/2 show as
/// slopes), over the whole run, the legend right of the panels.
pub fn sweep_figure(sweep: &[gallery::Run<3>], x_star: [f64; 3]) -> Figure {
    let title = "E3: sweep of alpha (all alpha_m equal) from x0 = (1, 0, 0)";
    let mut fig = Figure::new(title).time_range(0.0, SWEEP_DURATION);
    for (i, axis) in axes().into_iter().enumerate() {
        let panel = sweep.iter().fold(Panel::new(axis), |p, r| p.curve(gallery::curve(r, SWEEP_DURATION, |s| s.x[i])));
        fig = fig.panel(panel);
    }
    let error = sweep.iter().fold(Panel::log(Axis::new("|x - x*|", "model units")), |p, r| {
        p.curve(Curve::from_samples(r.label.as_str(), &r.trajectory.samples, |s| distance(&s.x, &x_star)))
    });
    fig.panel(error.floor(1e-12))
}

/// Relative settling tolerance: ‖x − x*‖ ≤ TOL·(1 + ‖x*‖).
pub const TOL: f64 = 1e-6;

/// Runs of the first figure (α = ALPHA).
pub fn runs(duration: f64) -> Vec<gallery::Run<3>> {
    let sys = system(ALPHA);
    let sim = Simulation::new().dt(1e-4).duration(duration);
    gallery::run_each(&sim, &sys, initial_states(), sys.equilibrium(), TOL, 10)
}

/// The α sweep from x0 = (1, 0, 0).
pub fn sweep(duration: f64) -> Vec<gallery::Run<3>> {
    let sim = Simulation::new().dt(1e-4).duration(duration);
    ALPHA_SWEEP
        .iter()
        .map(|&a| {
            let sys = system(a);
            gallery::run(
                format!("alpha = {a}"),
                &sim,
                &sys,
                &sys,
                [1.0, 0.0, 0.0],
                sys.equilibrium(),
                TOL,
                10,
            )
        })
        .collect()
}
