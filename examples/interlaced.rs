//! IL, Sepulchre's interlaced system, on the paper's manifold (relative degree 1):
//!
//! ```text
//! x1' = x2 + x2·x3,   x2' = x3 + x2²,   x3' = x1·x2·x3 + u
//! Φ = x3 + x2 + x2² + (1 − x2²)·W,   W = x1 + x2 − x2²/2 − x2³/3
//! ```
//!
//! The derived law (the paper's printed one has a typo in its α term; `tests/designs.rs` checks
//! the corrected closed form) makes Φ(t) = Φ(0)e^{−αt/2} exactly. What happens on Φ = 0 is the
//! designer's choice, and there W only creeps to 0: its decay is nonlinear and slow when |W| is
//! large, adding about W(x0)²/2 time units to the settling time of a small start, which is what
//! the last table shows. The linearisation at the origin is stable (the certificate prints its
//! residual eigenvalues), but it says nothing about that slow nonlinear phase.
//!
//! `cargo run --release --example interlaced` prints the tables and writes
//! `target/plots/interlaced.svg`.


use pi_control::gallery;
use pi_control::gallery::interlaced::{DT, certificate, runs, system, w};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let duration = 60.0;
    let runs = runs(duration);
    println!("IL: Phi = x3 + x2 + x2^2 + (1 - x2^2) W, W = x1 + x2 - x2^2/2 - x2^3/3, alpha = {}; RK4 dt = {DT}, {duration} s\n", sys.alpha);
    print!("{}", gallery::manifold::table(&runs));
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|m| {
            let w0 = w(&m.run.x0);
            vec![
                gallery::vec_str(&m.run.x0),
                format!("{w0:.3}"),
                format!("{:.1}", w0 * w0 / 2.0),
                m.run.settling_time.map_or("not within".into(), |t| format!("{t:.2}")),
            ]
        })
        .collect();
    println!("\nslow convergence on the manifold when |W| is large:");
    print!(
        "{}",
        gallery::table(&["x0", "W(x0)", "W(x0)^2/2 (extra time)", "t: |x| <= 1e-4"], &rows)
    );
    println!();
    print!("{}", certificate());
    let path = gallery::manifold::plot(
        "interlaced",
        "IL: Phi decays as designed; W creeps to 0 when large",
        &["x1", "x2", "x3"],
        &runs,
        &sys,
        sys.alpha,
        duration,
    )?;
    println!("\nwrote {}", path.display());
    Ok(())
}
