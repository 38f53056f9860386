//! The unicycle, the counter-example of the several-input design and its remedy
//! (docs/method.md §8). With the speed v as an input, the position outputs see only v at their
//! first derivative: D = [[cos th, 0], [sin th, 0]], det D ≡ 0, and `#[pi_system]` refuses it
//! at compile time, naming the dynamic extension
//! (`tests/ui/multi_input/unicycle_without_extension.rs`). With v a state and its rate a the
//! input, both inputs appear at the second derivative, det D = v, and the law follows a circle;
//! at standstill (v = 0) `try_track` returns `ControlError::SingularDecoupling`.
//!
//! `cargo run --release --example unicycle` prints the table and writes
//! `target/plots/unicycle.svg`.

use pi_control::gallery::unicycle::{unicycle_figure, unicycle_runs};
use pi_control::gallery::multi_input::write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = unicycle_runs()?;
    println!("Extended unicycle on a circle of radius 1 m at 0.5 rad/s, RK4 dt = 1e-3");
    println!("{:<40} {:>16} {:>12}", "run", "max|p-r| t>=15 m", "min v m/s");
    for run in &runs {
        let min_v = run.samples.iter().map(|s| s.x[3]).fold(f64::INFINITY, f64::min);
        println!("{:<40} {:>16.3e} {:>12.3}", run.label, run.max_error(15.0, &[(0, 0), (1, 3)]), min_v);
    }
    println!("wrote {}", write(&unicycle_figure(&runs), "unicycle")?.display());
    Ok(())
}
