//! E2, magnetic levitation, tracking a position profile (docs/method.md §4): the paper's
//! parameters m_b = 3, g = 9.81, R_c = 10, c_c = 2, the ball moved from 0 to 0.2 over
//! t ∈ [2, 6] by a rest-to-rest polynomial, with a 0.05 sine at 2 rad/s on top throughout.
//!
//! The law (`reference = r`, K = n + 1 = 4 values r, r', r'', r''') keeps ζ' = A ζ with
//! ζ_1 = x1 − r: the error decays like the regulation error, and the table checks the identity
//! along every run. The desired trajectory (`reference_state`) has x3_d = 2 c_c m_b (g + r''),
//! which stays positive (the model's domain, λ = 2√x3 ≠ 0) as long as r'' > −g: here
//! |r''| ≤ 0.3, so x3 stays near 117.72 and the table reports its minimum along each run.
//!
//! `cargo run --release --example track_maglev` prints the table and writes
//! `target/plots/track_maglev.svg`.

use pi_runtime::reference::Reference;

use pi_control::gallery;
use pi_control::gallery::track_maglev::{DT, min_flux, reference, runs, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let runs = runs(20.0);
    println!("E2 (magnetic levitation) tracking 0 -> 0.2 on [2, 6] plus 0.05 sin 2t; paper parameters");
    println!("RK4 dt = {DT:e}, u at every stage; zeta' = A(x) zeta residual checked every 100 steps\n");
    print!("{}", gallery::tracking::table(&runs, "zeta' residual"));
    for r in &runs {
        println!("  {}: min x3 = {:.3}", r.label, min_flux(r));
    }
    let x_d: [f64; 3] = system([2.0; 3]).reference_state(&reference().at(4.0));
    println!("\ndesired state at t = 4 (mid-move): {}", gallery::vec_str(&x_d));
    let path = gallery::plot_path("track_maglev");
    let [position, _, flux_axis] = gallery::maglev_axes();
    let flux = gallery::tracking::run_panel(flux_axis, &runs, 20.0, |s| s.x[2]);
    gallery::tracking::plot(
        &path,
        "E2 tracking: ball position x1 against r, |e|, flux, u",
        position,
        &runs,
        20.0,
        vec![flux],
        gallery::input_axis(),
        None,
    )?;
    println!("wrote {}", path.display());
    Ok(())
}
