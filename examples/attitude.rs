//! A rigid body's attitude with three torques (docs/method.md §8): Euler angles to a target,
//! each reached rest to rest, vector relative degree (2, 2, 2), from rest and tumbling.
//!
//! `cargo run --release --example attitude` prints the table and writes
//! `target/plots/attitude.svg`.

use pi_control::gallery::attitude::{attitude_figure, attitude_runs};
use pi_control::gallery::multi_input::write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = attitude_runs()?;
    println!("Rigid-body attitude (J = diag(0.02, 0.03, 0.04) kg m^2), RK4 dt = 1e-3");
    println!("{:<22} {:>16} {:>10} {:>10} {:>10}", "run", "max|e| t>=2.5 rad", "peak|tx|", "peak|ty|", "peak|tz|");
    for run in &runs {
        println!(
            "{:<22} {:>16.3e} {:>10.3} {:>10.3} {:>10.3}",
            run.label,
            run.max_error(2.5, &[(0, 0), (1, 3), (2, 6)]),
            run.peak_input(0),
            run.peak_input(1),
            run.peak_input(2)
        );
    }
    println!("wrote {}", write(&attitude_figure(&runs), "attitude")?.display());
    Ok(())
}
