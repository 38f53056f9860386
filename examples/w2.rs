//! W2, the paper's three designs for one plant (F1 = −x1 + x1² + x1x2):
//!
//! ```text
//! x1' = F1,   x2' = x3,   x3' = u
//! ```
//!
//! - **W2a** (Case 1): relative degree 2 on Ψ_1 = x1 + x2, rates (α2, α) = (8, 12). The law makes
//!   Ψ' = AΨ exactly, A = [[−4, 1], [0, −6]], so Ψ_1(t) and Ψ_2(t) are known in closed form.
//! - **W2b** (Case 2): relative degree 2 on Ψ_1 = x1(x2 + x1), same rates. L_gΨ_2 = x1 vanishes
//!   on the plane x1 = 0, which the plant keeps invariant (x1' = x1·(…)) and which holds the
//!   equilibrium: on Ψ_1 = 0 with x1 ≠ 0 the motion is x1' = −x1, so every run is drawn towards
//!   the singularity. `try_control` refuses once |x1| < `SINGULARITY_TOLERANCE` (1e-9), and the
//!   run ends there in a typed error, not in NaNs; a start on x1 = 0 is refused at once.
//! - **W2c** (= M2): the plain manifold Φ = x1 + (1 + α2/2)x2 + x3 of relative degree 1,
//!   α2 = 20, α = 10, for comparison (the x2, x3 dynamics on Φ = 0 are then the designer's).
//!
//! Table: per run the largest departure of Ψ(t) from its closed-form prediction (relative to
//! the largest |Ψ_k(0)|, absolute for a start with Ψ(x0) = 0; RK4's error, ~1e-11 with
//! dt = 1e-3), the final ‖x‖, when the run ended and how.
//!
//! `cargo run --release --example w2` prints the tables and writes `target/plots/w2.svg`.

use pi_runtime::plot::{Axis, Curve, Figure, Panel};
use pi_runtime::simulate::norm;

use pi_control::gallery;
use pi_control::gallery::chain::{chain_table, psi_panel, status};
use pi_control::gallery::w2::{DT, runs, w2a, w2b, w2c};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let duration = 30.0;
    let g = runs(duration);
    let (sa, sb, sc) = (w2a(), w2b(), w2c());
    println!("W2: x1' = -x1 + x1^2 + x1 x2, x2' = x3, x3' = u; RK4 dt = {DT}, {duration} s\n");
    println!("W2a: relative degree 2 on Psi_1 = x1 + x2, rates (alpha2, alpha) = (8, 12)");
    print!("{}", chain_table(&g.a));
    println!("\nW2b: relative degree 2 on Psi_1 = x1 (x2 + x1), rates (8, 12); L_g Psi_2 = x1");
    print!("{}", chain_table(&g.b));
    println!(
        "  W2b is singular on x1 = 0, which holds the equilibrium: on Psi_1 = 0 the motion is x1' = -x1, so\n  \
         every run approaches the plane and ends in a typed error once |x1| < 1e-9 (t ~ ln(|x1(0)|/1e-9));\n  \
         a start on x1 = 0 is refused at once."
    );
    println!("\nW2c (= M2): manifold Phi = x1 + (1 + alpha2/2) x2 + x3, alpha2 = 20, alpha = 10");
    let rows: Vec<Vec<String>> =
        g.c.iter()
            .map(|(r, dep)| {
                vec![
                    gallery::vec_str(&r.x0),
                    format!("{dep:.1e}"),
                    format!("{:.2e}", r.trajectory.last().map_or(f64::NAN, |s| norm(&s.x))),
                    r.settling_time.map_or("not within".into(), |t| format!("{t:.2}")),
                    status(r),
                ]
            })
            .collect();
    print!(
        "{}",
        gallery::table(
            &["x0", "max |Phi-pred|/|Phi0|", "|x(T)|", "t: |x| <= 1e-6", "status"],
            &rows
        )
    );

    let t_max = 22.0;
    let path = gallery::plot_path("w2");
    let mut phi = Panel::log(Axis::new("W2c: |Phi|", "model units"));
    for (r, _) in &g.c {
        let pts = r
            .trajectory
            .samples
            .iter()
            .filter(|s| s.t <= t_max)
            .map(|s| (s.t, sc.manifold(&s.x).abs()))
            .collect();
        phi = phi.curve(Curve::new(r.label.clone(), pts));
    }
    // |x1| on a log scale: the runs end where it crosses 1e-9, W2b's singular band.
    let mut x1 = Panel::log(Axis::new("W2b: |x1|", "model units"));
    for c in &g.b {
        x1 = x1.curve(gallery::curve(&c.run, t_max, |s| s.x[0].abs()));
    }
    Figure::new("W2: Psi_1 decay per design (log scale) and W2b's approach to x1 = 0")
        .time_range(0.0, t_max)
        .size(960, 190)
        .panel(psi_panel("W2a", &g.a, |x| sa.manifolds(x), t_max))
        .panel(psi_panel("W2b", &g.b, |x| sb.manifolds(x), t_max))
        .panel(phi.floor(1e-16))
        .panel(x1.floor(1e-12))
        .write_svg(&path)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
