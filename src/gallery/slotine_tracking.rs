//! What `examples/slotine_tracking.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use crate::gallery;
use pi_runtime::reference::Sine;
use pi_runtime::simulate::Simulation;
use pi_runtime::check::tracking_manifold_residual;
use pi_runtime::{ControlError, Tracker};

use crate::gallery::tracking::TrackRun;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use crate::paper::SlotineTracking;

/// The paper's nominal θ = (θ_a, θ_b, θ_c, θ_d).
pub const THETA: [f64; 4] = [-0.3, -0.8, -0.25, -0.75];
/// The α1 of the sweep.
pub const A1_SWEEP: [f64; 3] = [10.0, 100.0, 200.0];
/// The controllers' θ of the robustness runs (the plant keeps [`THETA`]).
pub const ROBUST_THETA: [(&str, [f64; 4]); 2] = [
    ("theta = 0", [0.0; 4]),
    ("theta = (-2,-3,-4,-6)", [-2.0, -3.0, -4.0, -6.0]),
];
/// α2 and α.
pub const A2: f64 = 0.1;
/// The rate α.
pub const ALPHA: f64 = 2.0;
/// The initial state.
pub const X0: [f64; 3] = [0.5, -0.5, -0.2];
/// The error statistics are taken over t ≥ this (the paper's window [10, 20]).
pub const AFTER: f64 = 10.0;
/// Tube of the entry time.
pub const TUBE: f64 = 1e-2;

/// ST with parameters `theta` and weight `a1`.
pub fn system(theta: [f64; 4], a1: f64) -> SlotineTracking {
    let [theta_a, theta_b, theta_c, theta_d] = theta;
    SlotineTracking {
        theta_a,
        theta_b,
        theta_c,
        theta_d,
        a1,
        a2: A2,
        alpha: ALPHA,
    }
}

/// x1d = sin t.
pub fn reference() -> Sine {
    Sine::new(1.0, 1.0, 0.0, 0.0)
}

/// The law of docs/examples.md (ST, "Right"), written by hand from docs/method.md §4:
/// `u = −[tanh x2 − θc x3 − θd x1² + (α1 + 2x1)(x3 − θa x1) + α2(θb x1² + x2) − (α1 + θa) x1d'
/// − x1d'' + (α/2)Φ]`.
pub fn law_by_hand(s: &SlotineTracking, x: &[f64; 3], r: &[f64; 3]) -> f64 {
    let [x1, x2, x3] = *x;
    let phi = x3 - s.theta_a * r[0] - r[1] + s.a1 * (x1 - r[0]) + x1 * x1 - s.a2 * x2;
    -(x2.tanh() - s.theta_c * x3 - s.theta_d * x1 * x1
        + (s.a1 + 2.0 * x1) * (x3 - s.theta_a * x1)
        + s.a2 * (s.theta_b * x1 * x1 + x2)
        - (s.a1 + s.theta_a) * r[1]
        - r[2]
        + 0.5 * s.alpha * phi)
}

/// The paper's printed law (trackinglaw): the regulation law, with Φ at x1d = 0 and no reference
/// terms. It ignores the reference values it is given.
pub struct PrintedLaw(pub SlotineTracking);

impl Tracker<3, 3> for PrintedLaw {
    fn track(&self, x: &[f64; 3], _r: &[f64; 3]) -> f64 {
        let (s, [x1, x2, x3]) = (&self.0, *x);
        let phi = s.a1 * x1 + x3 + x1 * x1 - s.a2 * x2;
        -(x2.tanh() - s.theta_c * x3 - s.theta_d * x1 * x1
            + (s.a1 + 2.0 * x1) * (x3 - s.theta_a * x1)
            + s.a2 * (s.theta_b * x1 * x1 + x2)
            + 0.5 * s.alpha * phi)
    }
    fn try_track(&self, x: &[f64; 3], r: &[f64; 3]) -> Result<f64, ControlError> {
        Ok(self.track(x, r))
    }
}

/// The simulation of every run: RK4, dt = 1e-3, u at every stage, 20 s.
pub fn simulation(duration: f64) -> Simulation {
    Simulation::new().dt(1e-3).duration(duration)
}

/// One run of `tracker` (whose tracking manifold is `ctrl`'s) on the nominal plant, checking
/// Φ' = −(α/2)Φ (the controller's Φ, the true plant) every 50 steps.
pub fn run<T: Tracker<3, 3>>(label: String, ctrl: &SlotineTracking, tracker: &T, duration: f64) -> TrackRun<3, 3> {
    let plant = system(THETA, ctrl.a1);
    let identity = |s: &super::tracking::TrackingSample<3, 3>| {
        let phi = |x: &[f64; 3], r: &[f64; 3]| ctrl.tracking_manifold(x, r);
        tracking_manifold_residual(&plant, tracker, phi, ctrl.alpha, &s.x, &s.r).unwrap_or(f64::NAN)
    };
    let sim = simulation(duration);
    gallery::tracking::run(
        label,
        &sim,
        &plant,
        tracker,
        &reference(),
        X0,
        (AFTER, TUBE),
        20,
        (50, &identity),
    )
}

/// The α1 sweep with the nominal controller.
pub fn sweep(duration: f64) -> Vec<TrackRun<3, 3>> {
    A1_SWEEP
        .iter()
        .map(|&a1| {
            let ctrl = system(THETA, a1);
            run(format!("alpha1 = {a1}"), &ctrl, &ctrl, duration)
        })
        .collect()
}

/// The robustness runs: for each α1, the controller built with each θ of [`ROBUST_THETA`].
pub fn robustness(duration: f64) -> Vec<TrackRun<3, 3>> {
    let mut runs = Vec::new();
    for &a1 in &A1_SWEEP {
        for (name, theta) in ROBUST_THETA {
            let ctrl = system(theta, a1);
            runs.push(run(format!("{name}, alpha1 = {a1}"), &ctrl, &ctrl, duration));
        }
    }
    runs
}

/// The paper's printed law for each α1.
pub fn printed(duration: f64) -> Vec<TrackRun<3, 3>> {
    A1_SWEEP
        .iter()
        .map(|&a1| {
            let ctrl = system(THETA, a1);
            run(
                format!("printed law, alpha1 = {a1}"),
                &ctrl,
                &PrintedLaw(ctrl),
                duration,
            )
        })
        .collect()
}

/// `(α1 + θ_a) · max|e1|` of a sweep run: O(1/α1) keeps it near max |x1² − α2 x2|.
pub fn scaled_error(run: &TrackRun<3, 3>, a1: f64) -> f64 {
    (a1 + THETA[0]) * run.summary.max_abs_error()
}
