//! A two-link planar arm with two joint torques (docs/method.md §8): `input = [t1, t2]`,
//! `manifold = [q1 - r1, q2 - r2]`, vector relative degree (2, 2), whose law is the
//! computed-torque law. First to a set point from hanging at rest (every stage, and under a
//! 1 kHz hold), then along rest-to-rest joint moves, on the reference and 0.2 rad off it.
//!
//! `cargo run --release --example arm2` prints the table and writes `target/plots/arm2.svg`.

use pi_control::gallery::arm2::{arm_figure, arm_runs};
use pi_control::gallery::multi_input::write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = arm_runs()?;
    println!("2-link arm (computed torque from #[pi_system]), RK4 dt = 1e-3");
    println!("{:<30} {:>14} {:>14} {:>12} {:>12}", "run", "max|e| t>=5.5", "max|e| moves", "peak|t1| Nm", "peak|t2| Nm");
    for run in &runs {
        println!(
            "{:<30} {:>14.3e} {:>14.3e} {:>12.3} {:>12.3}",
            run.label,
            run.max_error(5.5, &[(0, 0), (1, 3)]),
            run.max_error(0.5, &[(0, 0), (1, 3)]),
            run.peak_input(0),
            run.peak_input(1)
        );
    }
    println!("wrote {}", write(&arm_figure(&runs), "arm2")?.display());
    Ok(())
}
