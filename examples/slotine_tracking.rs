//! ST (paper §5, Slotine's tracking example): M5's plant
//!
//! ```text
//! x1' = x3 − θ_a x1,   x2' = −θ_b x1² − x2,   x3' = tanh(x2) − θ_c x3 − θ_d x1² + u
//! ```
//!
//! made to follow x1d(t) = sin t on the tracking manifold (docs/method.md §4)
//! `Φ = x3 − θ_a x1d − x1d' + α1 (x1 − x1d) + x1² − α2 x2` at rate α = 2, with α2 = 0.1,
//! x0 = (0.5, −0.5, −0.2) and the paper's θ = (−0.3, −0.8, −0.25, −0.75). The macro derives
//! `u = −(L_fΦ + ∂_tΦ + (α/2)Φ)/L_gΦ`, which needs x1d, x1d', x1d'' (K = 3).
//!
//! On Φ = 0 the error obeys `e1' = −(α1 + θ_a) e1 − (x1² − α2 x2)`: Φ = 0 does not make e1 = 0,
//! it makes e1 small, O(1/α1). The table gives max |e1| over t ∈ [10, 20] for α1 = 10, 100, 200
//! and `(α1 + θ_a) · max|e1|`, which O(1/α1) keeps near max |x1² − α2 x2| ≈ 1.
//!
//! Also shown: the paper's robustness runs (controller built with θ = 0 and with
//! θ = (−2, −3, −4, −6), plant nominal), and the paper's printed law (trackinglaw), which is the
//! regulation law with the reference terms `−(α1 + θ_a) x1d' − x1d''` missing: it drives x1 to 0
//! and does not track.
//!
//! `cargo run --release --example slotine_tracking` prints the tables and writes
//! `target/plots/slotine_tracking.svg`.

use pi_runtime::plot::Axis;

use pi_control::gallery;
use pi_control::gallery::slotine_tracking::{A1_SWEEP, A2, ALPHA, THETA, X0, printed, robustness, scaled_error, sweep};
use pi_control::gallery::tracking::TrackRun;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (sweep, robust, printed) = (sweep(20.0), robustness(20.0), printed(20.0));
    println!(
        "ST: x1d = sin t, alpha2 = {A2}, alpha = {ALPHA}, x0 = {:?}, plant theta = {THETA:?}",
        X0
    );
    println!("RK4 dt = 1e-3, u at every stage; Phi' = -(alpha/2)Phi residual checked every 50 steps\n");
    println!("alpha1 sweep (nominal controller):");
    print!("{}", gallery::tracking::table(&sweep, "Phi' residual"));
    for (r, a1) in sweep.iter().zip(A1_SWEEP) {
        println!(
            "  alpha1 = {a1:>5}: max|e1| on [10, 20] = {:.3e}, (alpha1 + theta_a) max|e1| = {:.3}",
            r.summary.max_abs_error(),
            scaled_error(r, a1)
        );
    }
    println!("\nrobustness (controller theta differs, plant nominal):");
    print!("{}", gallery::tracking::table(&robust, "Phi' residual"));
    println!("\nthe paper's printed law (regulation law, reference terms missing):");
    print!("{}", gallery::tracking::table(&printed, "Phi' residual"));

    let mut shown: Vec<TrackRun<3, 3>> = sweep;
    shown.push(robust.into_iter().nth(4).expect("theta = 0, alpha1 = 200"));
    shown.extend(printed.into_iter().nth(2));
    let path = gallery::plot_path("slotine_tracking");
    gallery::tracking::plot(
        &path,
        "ST: Slotine's tracking example, x1d = sin t (nominal sweep, theta = 0 controller, printed law)",
        Axis::new("x1 against x1d", "model units"),
        &shown,
        20.0,
        vec![],
        gallery::input_axis(),
        Some((-10.0, 10.0)),
    )?;
    println!("\nwrote {}", path.display());
    Ok(())
}
