//! E3, DC motor driving a manipulator arm with a load (paper's θ; θ_d = 3110 makes the open
//! loop stiff): several initial states, small and large, and a sweep of the gains.
//! Writes `target/plots/dc_motor.svg` and `target/plots/dc_motor_alpha.svg`.
//!
//! `cargo run --release --example dc_motor`

#[path = "common/mod.rs"]
mod common;

use pi_runtime::check::{certify, CertifyOptions};
use pi_runtime::plot::{Axis, Curve, Figure, Panel};
use pi_runtime::simulate::{distance, Simulation};

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use pi_control::paper::DcMotor;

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
pub fn sweep_figure(sweep: &[common::Run<3>], x_star: [f64; 3]) -> Figure {
    let mut fig = Figure::new("E3: sweep of alpha (all alpha_m equal) from x0 = (1, 0, 0)").time_range(0.0, SWEEP_DURATION);
    for (i, axis) in axes().into_iter().enumerate() {
        fig = fig.panel(sweep.iter().fold(Panel::new(axis), |p, r| p.curve(common::curve(r, SWEEP_DURATION, |s| s.x[i]))));
    }
    let error = sweep.iter().fold(Panel::log(Axis::new("|x - x*|", "model units")), |p, r| {
        p.curve(Curve::from_samples(r.label.as_str(), &r.trajectory.samples, |s| distance(&s.x, &x_star)))
    });
    fig.panel(error.floor(1e-12))
}

/// Relative settling tolerance: ‖x − x*‖ ≤ TOL·(1 + ‖x*‖).
pub const TOL: f64 = 1e-6;

/// Runs of the first figure (α = ALPHA).
pub fn runs(duration: f64) -> Vec<common::Run<3>> {
    let sys = system(ALPHA);
    let sim = Simulation::new().dt(1e-4).duration(duration);
    initial_states()
        .into_iter()
        .map(|x0| common::run(common::short(&x0), &sim, &sys, &sys, x0, sys.equilibrium(), TOL, 10))
        .collect()
}

/// The α sweep from x0 = (1, 0, 0).
pub fn sweep(duration: f64) -> Vec<common::Run<3>> {
    let sim = Simulation::new().dt(1e-4).duration(duration);
    ALPHA_SWEEP
        .iter()
        .map(|&a| {
            let sys = system(a);
            common::run(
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

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system(ALPHA);
    println!(
        "E3 (DC motor + arm), paper theta, alpha = {:?}, RK4 dt = 1e-4, 10 s\n",
        sys.alpha
    );
    let runs = runs(10.0);
    print!("{}", common::runs_table(&runs, &sys.equilibrium(), TOL));
    println!("\nsweep of alpha (all alpha_m equal) from x0 = (1, 0, 0), {SWEEP_DURATION} s:\n");
    let sweep = sweep(SWEEP_DURATION);
    print!("{}", common::runs_table(&sweep, &sys.equilibrium(), TOL));
    let cert = certify(
        &sys,
        &CertifyOptions::new([-3.0, -3.0, -10.0], [3.0, 3.0, 10.0])
            .grid(3)
            .simulation(Simulation::new().dt(1e-4).duration(10.0)),
    );
    println!("\n{cert}");
    let path = common::plot_path("dc_motor");
    let input = Axis::new("u: input", "model units");
    common::state_figure("E3: DC motor + arm, alpha = 10", &axes(), input, &runs, 3.0).write_svg(&path)?;
    println!("wrote {}", path.display());
    let path = common::plot_path("dc_motor_alpha");
    sweep_figure(&sweep, sys.equilibrium()).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
