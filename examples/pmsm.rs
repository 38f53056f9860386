//! A salient permanent-magnet synchronous motor with two voltages (docs/method.md §8):
//! `manifold = [id, w - w_ref]`, vector relative degree (1, 2), so the d-current is held at 0
//! while the speed follows 0 → 3,000 rpm rest to rest. The voltages are sampled at 10 kHz and
//! limited per axis (`pi_runtime::multi_input::Saturated`): at ±24 V the limit is never
//! reached; at ±14.5 V it is, near top speed, and the speed falls behind until it is not.
//!
//! `cargo run --release --example pmsm` prints the table and writes `target/plots/pmsm.svg`.

use pi_control::gallery::pmsm::{pmsm_figure, pmsm_runs, TOP_SPEED};
use pi_control::gallery::multi_input::write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = pmsm_runs()?;
    let rpm = 60.0 / (2.0 * std::f64::consts::PI);
    println!("Salient PMSM (ld = 0.2 mH, lq = 0.3 mH), 0 -> {:.0} rpm; RK4 dt = 1e-5, 10 kHz hold", TOP_SPEED * rpm);
    println!("{:<14} {:>10} {:>16} {:>16} {:>10} {:>10}", "limit", "saturated", "max|w-r| t>=0.3", "max|w-r| t>=1.3", "max|id| A", "peak|vq| V");
    for run in &runs {
        println!(
            "{:<14} {:>10} {:>16.3e} {:>16.3e} {:>10.3e} {:>10.2}",
            run.label,
            run.saturated,
            run.max_error(0.3, &[(2, 0)]) * rpm,
            run.max_error(1.3, &[(2, 0)]) * rpm,
            run.samples.iter().map(|s| s.x[0].abs()).fold(0.0, f64::max),
            run.peak_input(1)
        );
    }
    println!("wrote {}", write(&pmsm_figure(&runs), "pmsm")?.display());
    Ok(())
}
