//! M3 (paper §3.2, the system without suitable structure from Wang et al.):
//!
//! ```text
//! x1' = −x1 + x1² + x1 x2 + x1 x3,   x2' = x3,   x3' = −x3 + u,   Φ = x1 + x2 + x3
//! ```
//!
//! The law is the one `#[pi_system]` derives, `u = −(L_fΦ + (α/2)Φ)/L_gΦ` with L_gΦ = 1 and
//! `L_fΦ = −x1 + x1² + x1x2 + x1x3 + x3 − x3`: the paper's printed law has an extra `+x3`
//! (a typo, see `docs/examples.md`), so the method is used, not the print.
//!
//! On the manifold x1' = x1(Φ − 1) = −x1 and x2' = x3 = −x1 − x2: the zero dynamics are
//! globally exponentially stable. Off it, `x1(t) = x1(0) exp(−t + (2Φ₀/α)(1 − e^{−αt/2}))`
//! exactly, which the gallery test uses as an independent oracle. The paper gives no α or
//! initial states: α = 4 and a spread of starts.
//!
//! `cargo run --release --example m3` prints the table and writes `target/plots/m3.svg`.


use pi_control::gallery;
use pi_control::gallery::m3::{DT, runs, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(20.0);
    println!("M3: Phi = x1 + x2 + x3, alpha = {}, RK4 dt = {DT}, 20 s\n", sys.alpha);
    print!("{}", gallery::manifold::table(&runs));
    let path = gallery::manifold::plot("m3", "M3: Phi = x1 + x2 + x3, alpha = 4", &["x1", "x2", "x3"], &runs, &sys, sys.alpha, 10.0)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
