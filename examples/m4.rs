//! M4 (paper §5, Manchester's control-contraction-metric example, not feedback linearisable):
//!
//! ```text
//! x1' = −x1 + x3,   x2' = x1² − x2 − 2x1x3 + x3,   x3' = −x2 + u,
//! Φ = α1 x1 + x3 + x2 − α2 x3
//! ```
//!
//! with the paper's α1 = 2, α2 = 10, α = 20 and both of its initial states, (0.5, 0.5, 0.5)
//! and (9, 9, 9). The law is the one `#[pi_system]` derives (L_gΦ = 1 − α2 = −9). The paper's
//! printed law has a typo (its `− x2` should be `− (1 − α2) x2`, see
//! `docs/examples.md`): the method is used, not the print. The struct fields `a1`,
//! `a2` hold the paper's α1, α2; `alpha` is the rate α of Φ' = −(α/2)Φ.
//!
//! On the manifold x2 = (α2 − 1)x3 − α1x1 = 9x3 − 2x1, and differentiating that relation
//! gives the zero dynamics `x1' = −x1 + x3`, `x3' = (x1² − 2x1x3 − 6x3)/9`: locally
//! exponentially stable (eigenvalues −1 and −2/3), but the formula guarantees nothing globally;
//! the paper claims global asymptotic stability, and the simulation shows both starts reach
//! the origin.
//!
//! `cargo run --release --example m4` prints the table and writes `target/plots/m4.svg`.


use pi_control::gallery;
use pi_control::gallery::m4::{DT, runs, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(30.0);
    println!("M4: Phi = a1 x1 + x3 + x2 - a2 x3, a1 = {}, a2 = {}, alpha = {}, RK4 dt = {DT}, 30 s\n", sys.a1, sys.a2, sys.alpha);
    print!("{}", gallery::manifold::table(&runs));
    let path = gallery::manifold::plot("m4", "M4 (Manchester): a1 = 2, a2 = 10, alpha = 20", &["x1", "x2", "x3"], &runs, &sys, sys.alpha, 15.0)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
