//! E3, DC motor driving a manipulator arm with a load (paper's θ; θ_d = 3110 makes the open
//! loop stiff): several initial states, small and large, and a sweep of the gains.
//! Writes `target/plots/dc_motor.svg` and `target/plots/dc_motor_alpha.svg`.
//!
//! `cargo run --release --example dc_motor`

use pi_runtime::check::{certify, CertifyOptions};
use pi_runtime::plot::Axis;
use pi_runtime::simulate::Simulation;

use pi_control::gallery;
use pi_control::gallery::dc_motor::{ALPHA, SWEEP_DURATION, TOL, axes, runs, sweep, sweep_figure, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system(ALPHA);
    println!(
        "E3 (DC motor + arm), paper theta, alpha = {:?}, RK4 dt = 1e-4, 10 s\n",
        sys.alpha
    );
    let runs = runs(10.0);
    print!("{}", gallery::runs_table(&runs, &sys.equilibrium(), TOL));
    println!("\nsweep of alpha (all alpha_m equal) from x0 = (1, 0, 0), {SWEEP_DURATION} s:\n");
    let sweep = sweep(SWEEP_DURATION);
    print!("{}", gallery::runs_table(&sweep, &sys.equilibrium(), TOL));
    let cert = certify(
        &sys,
        &CertifyOptions::new([-3.0, -3.0, -10.0], [3.0, 3.0, 10.0])
            .grid(3)
            .simulation(Simulation::new().dt(1e-4).duration(10.0)),
    );
    println!("\n{cert}");
    let path = gallery::plot_path("dc_motor");
    let input = Axis::new("u: input", "model units");
    gallery::state_figure("E3: DC motor + arm, alpha = 10", &axes(), input, &runs, 3.0).write_svg(&path)?;
    println!("wrote {}", path.display());
    let path = gallery::plot_path("dc_motor_alpha");
    sweep_figure(&sweep, sys.equilibrium()).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
