//! What `examples/m6.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::invariance::{Direction, OrbitDetector, OrbitReport};
use pi_runtime::plot::Axis;
use pi_runtime::simulate::Simulation;

use crate::gallery;

/// Declared once for the gallery and the tests: see `pi_control::paper`.
pub use crate::paper::Wheel;


/// θ_m = 10, b = 1, k = −12, α = 20 (see the module documentation).
pub fn system() -> Wheel {
    Wheel { theta_m: 10.0, b: 1.0, k: -12.0, alpha: 20.0 }
}

/// a = −θ_m/(1 + kb): the target pendulum x1'' = −a sin x1.
pub fn target_a(s: &Wheel) -> f64 {
    -s.theta_m / (1.0 + s.k * s.b)
}

/// Starts: hanging at rest (the paper's), hanging slightly off, and tilted 0.3 rad from upright.
pub fn initial_states() -> Vec<[f64; 4]> {
    vec![[std::f64::consts::PI, 0.0, 0.0, 0.0], [std::f64::consts::PI - 0.1, 0.0, 0.0, 0.0], [0.3, 0.0, 0.0, 0.0]]
}

/// Labels of the starts.
pub const LABELS: [&str; 3] = ["hanging (pi,0,0,0)", "(pi-0.1,0,0,0)", "tilted (0.3,0,0,0)"];

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Relative tolerance of the periodic-orbit check (period and extremes, cycle to cycle).
pub const ORBIT_TOL: f64 = 1e-6;
/// Consecutive agreeing cycle pairs required.
pub const ORBIT_CYCLES: usize = 3;

/// One run: the samples, the Φ-decay check and the orbit check (section x1 = 0 crossed upward,
/// extremes of x1).
pub struct WheelRun {
    /// The run and its Φ check.
    pub run: gallery::manifold::ManifoldRun<4>,
    /// The periodic-orbit check.
    pub orbit: OrbitReport,
}

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<WheelRun> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    initial_states()
        .into_iter()
        .zip(LABELS)
        .map(|(x0, label)| {
            let run = gallery::manifold::run(label, &sim, &sys, &sys, &sys, sys.alpha, x0, [0.0; 4], 1e-6);
            let mut detector =
                OrbitDetector::<4>::new(0, 0.0, Direction::Upward, 0, ORBIT_TOL, ORBIT_CYCLES).expect("valid settings");
            for s in &run.run.trajectory.samples {
                detector.observe(s).expect("finite samples in time order");
            }
            WheelRun { run, orbit: detector.report() }
        })
        .collect()
}

/// The complete elliptic integral of the first kind K(m) = ∫₀^{π/2} dθ/√(1 − m sin²θ), by
/// the arithmetic–geometric mean: K(m) = π/(2 AGM(1, √(1 − m))).
pub fn elliptic_k(m: f64) -> f64 {
    let (mut a, mut g) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..40 {
        let (a1, g1) = (0.5 * (a + g), (a * g).sqrt());
        a = a1;
        g = g1;
        if (a - g).abs() <= 1e-16 * a {
            break;
        }
    }
    std::f64::consts::PI / (2.0 * a)
}

/// Period of x'' = −a sin x at amplitude A (|A| < π): 4K(sin²(A/2))/√a.
pub fn pendulum_period(a: f64, amplitude: f64) -> f64 {
    4.0 * elliptic_k((0.5 * amplitude).sin().powi(2)) / a.sqrt()
}

/// The states with their units (angles from the model's trigonometry; time in s).
pub fn axes() -> [Axis; 4] {
    [
        Axis::new("x1: pendulum angle from upright", "rad"),
        Axis::new("x2: wheel angle", "rad"),
        Axis::new("x3: pendulum angular velocity", "rad/s"),
        Axis::new("x4: wheel angular velocity", "rad/s"),
    ]
}

/// The periodic-orbit table (runs numbered as in the manifold tables above it), within
/// `gallery::manifold::MAX_TABLE_WIDTH` columns, with its legend.
pub fn orbit_table(runs: &[WheelRun], a: f64) -> String {
    let rows: Vec<Vec<String>> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let o = &r.orbit;
            let (period, max, min, predicted) = match o.last {
                Some(c) => (
                    format!("{:.9}", c.period),
                    format!("{:.6}", c.max),
                    format!("{:.6}", c.min),
                    format!("{:.9}", pendulum_period(a, c.amplitude())),
                ),
                None => ("-".into(), "-".into(), "-".into(), "-".into()),
            };
            vec![
                (k + 1).to_string(),
                o.cycles.to_string(),
                period,
                predicted,
                max,
                min,
                format!("{:.1e}", o.period_change),
                format!("{:.1e}", o.amplitude_change),
                if o.settled { format!("{:.2}", o.settled_since.unwrap_or(f64::NAN)) } else { "no".into() },
            ]
        })
        .collect();
    let table = gallery::table(
        &["#", "cycles", "period T", "T of target", "max x1", "min x1", "dT/T", "d(ext)/range", "settled at t"],
        &rows,
    );
    format!(
        "{table}T of target: 4K(sin^2(A/2))/sqrt(a) for amplitude A; d(ext)/range: change of the x1 extremes\n\
         relative to their range; settled: period and extremes agree to {ORBIT_TOL:e} over {ORBIT_CYCLES}\n\
         cycle pairs.\n"
    )
}

/// What the example prints: the parameters, the manifold tables and the orbit table, every
/// line within `gallery::manifold::MAX_TABLE_WIDTH` columns.
pub fn report(runs: &[WheelRun], duration: f64) -> String {
    let sys = system();
    let a = target_a(&sys);
    format!(
        "M6 (inertia-wheel pendulum): theta_m = {}, b = {}, k = {}, alpha = {}, RK4 dt = {DT}, {duration} s\n\
         target dynamics on the manifold: x1'' = -{a} sin x1\n\n{}\
         (x* = 0 is not the target here: the aim is a periodic orbit, so |x(T)-x*| is not small.)\n\n{}",
        sys.theta_m,
        sys.b,
        sys.k,
        sys.alpha,
        gallery::manifold::table(runs.iter().map(|r| &r.run)),
        orbit_table(runs, a)
    )
}
