//! E3, DC motor driving a manipulator arm with a load (paper's θ; θ_d = 3110 makes the open
//! loop stiff): several initial states, small and large, and a sweep of the gains.
//! Writes `target/plots/dc_motor.svg` and `target/plots/dc_motor_alpha.svg`.
//!
//! `cargo run --release --example dc_motor`

#[path = "common/mod.rs"]
mod common;

use pi_runtime::check::{certify, CertifyOptions};
use pi_runtime::simulate::Simulation;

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
    println!("\nsweep of alpha (all alpha_m equal) from x0 = (1, 0, 0), 25 s:\n");
    let sweep = sweep(25.0);
    print!("{}", common::runs_table(&sweep, &sys.equilibrium(), TOL));
    let cert = certify(
        &sys,
        &CertifyOptions::new([-3.0, -3.0, -10.0], [3.0, 3.0, 10.0])
            .grid(3)
            .simulation(Simulation::new().dt(1e-4).duration(10.0)),
    );
    println!("\n{cert}");
    let path = common::plot_path("dc_motor");
    common::plot_runs(
        &path,
        "E3: DC motor + arm, alpha = 10",
        &["x1 (angle)", "x2 (velocity)", "x3 (current)"],
        &runs,
        3.0,
    )?;
    println!("wrote {}", path.display());
    let path = common::plot_path("dc_motor_alpha");
    let panels: Vec<common::Panel> = (0..3)
        .map(|i| {
            let name = ["x1 (angle)", "x2 (velocity)", "x3 (current)"][i].to_string();
            let series = sweep
                .iter()
                .map(|r| {
                    (
                        r.label.clone(),
                        r.trajectory
                            .samples
                            .iter()
                            .filter(|s| s.t <= 8.0)
                            .map(|s| (s.t, s.x[i]))
                            .collect(),
                    )
                })
                .collect();
            (name, series).into()
        })
        .collect();
    common::plot_panels(&path, "E3: sweep of alpha from x0 = (1, 0, 0)", &panels, 220)?;
    println!("wrote {}", path.display());
    Ok(())
}
