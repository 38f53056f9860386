//! E2 carrying a payload of unknown weight (it enters γ_2 linearly): the known-parameter law built
//! for the empty ball leaves a steady offset, the adaptive law (docs/method.md §9) none, and its
//! estimate θ̂(t) finds the weight. Writes `target/plots/adaptive_maglev.svg`.
//!
//! `cargo run --release --example adaptive_maglev`

use pi_control::gallery::adaptive::figures;
use pi_control::gallery::adaptive_maglev::{maglev, LevLoad, MAGLEV_X0};
use pi_runtime::check::{certify, CertifyOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let load = 5.0;
    let s = maglev(load, 40.0);
    println!("E2, payload weight {load} (unknown to the adaptive law), x0 = {MAGLEV_X0:?}, RK4 dt = 1e-3, 40 s");
    println!("  fixed law (built for the empty ball): x1(T) = {:+.6e}", s.fixed_offset);
    println!("  adaptive law from θ̂(0) = 0:         x1(T) = {:+.6e}, θ̂(T) = {:.9}", s.adaptive_offset, s.estimate);
    println!("  V(t) never increased: largest step change {:.2e} of V(0)\n", s.v_increase);
    let plant = LevLoad::paper(load);
    // The known-parameter law's certificate (Theorem 1) and the adaptive law's checks, in one.
    let certificate = certify(&plant, &CertifyOptions::new([-0.1, -0.1, 130.0], [0.1, 0.1, 145.0]));
    println!("{certificate}");
    let path = pi_control::gallery::plot_path("adaptive_maglev");
    figures::maglev(&s).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
