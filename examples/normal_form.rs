//! NT, the paper's nontriangular (Olfati-Saber) normal form, on the test instance
//! f = z², g1 = 1, g2 = z, σ1 = −z − z²:
//!
//! ```text
//! z' = z² + x1 + z·x2,   x1' = x2,   x2' = u,   Ψ_1 = x1 − σ1(z) = x1 + z + z²
//! ```
//!
//! Ψ_1 has relative degree 2 (L_gΨ_2 = M = 1 + z + 2z² > 0 everywhere), so the recursive design
//! with rates (α1, α2) = (4, 6) makes Ψ' = AΨ exactly, A = [[−2, 1], [0, −3]]. That fixes two of
//! the three closed-loop eigenvalues; the third belongs to the residual (zero) dynamics on
//! Ψ = 0, z' = (f + g1σ1)/M = −z/(1 + z + 2z²), whose linearisation at 0 is −1. The formula
//! guarantees nothing about it: the certificate computes it from the closed loop (finite
//! differences at the equilibrium found by Newton's method) and says whether it is stable.
//!
//! `cargo run --release --example normal_form` prints the tables and the certificate and writes
//! `target/plots/normal_form.svg`.

use pi_runtime::plot::{Axis, Figure, Panel};

use pi_control::gallery;
use pi_control::gallery::chain::{chain_table, psi_panel};
use pi_control::gallery::normal_form::{DT, RESIDUAL_EIGENVALUE, certificate, runs, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let duration = 20.0;
    let runs = runs(duration);
    println!("NT: z' = z^2 + x1 + z x2, x1' = x2, x2' = u; Psi_1 = x1 + z + z^2, rates (4, 6); RK4 dt = {DT}, {duration} s\n");
    print!("{}", chain_table(&runs));
    let rows: Vec<Vec<String>> = runs
        .iter()
        .map(|c| {
            let z_at = |t: f64| {
                c.run
                    .trajectory
                    .samples
                    .iter()
                    .find(|s| s.t >= t)
                    .map_or(f64::NAN, |s| s.x[0])
            };
            vec![
                gallery::vec_str(&c.run.x0),
                format!("{:.3e}", z_at(5.0)),
                format!("{:.3e}", z_at(10.0)),
                format!("{:.3e}", z_at(duration)),
            ]
        })
        .collect();
    println!("\nz -> 0 on the residual dynamics (z' = -z/(1 + z + 2z^2) once Psi = 0):");
    print!("{}", gallery::table(&["x0", "z(5)", "z(10)", "z(20)"], &rows));
    println!("\nresidual eigenvalue predicted at z = 0: {RESIDUAL_EIGENVALUE}\n");
    print!("{}", certificate());

    let t_max = 12.0;
    let path = gallery::plot_path("normal_form");
    let mut z = Panel::new(Axis::new("z", "model units"));
    for c in &runs {
        z = z.curve(gallery::curve(&c.run, t_max, |s| s.x[0]));
    }
    let mut z_log = Panel::log(Axis::new("|z|", "model units"));
    for c in &runs {
        z_log = z_log.curve(gallery::curve(&c.run, t_max, |s| s.x[0].abs()));
    }
    Figure::new("NT: Psi_1 decays as designed; z follows the residual dynamics (rate -1)")
        .time_range(0.0, t_max)
        .size(960, 190)
        .panel(psi_panel("NT", &runs, |x| sys.manifolds(x), t_max))
        .panel(z)
        .panel(z_log.floor(1e-12))
        .write_svg(&path)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
