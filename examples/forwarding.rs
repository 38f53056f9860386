//! The damping (forwarding) design on two strict-feedforward systems of the paper.
//!
//! **FF2** (Sepulchre's example), derived by `#[pi_system(storage = S, nominal = u0)]`:
//!
//! ```text
//! x1' = x2 − x2²·u,   x2' = u,   S = ½x2² + ½W²,  W = x1 + x2 + x2³/3,   u0 = −x2
//! u = u0 − L_gS = −2x2 − W,      S' = −x2² − (x2 + W)² ≤ 0
//! ```
//!
//! The closed loop is linear in (x2, W): x2' = −2x2 − W, W' = −x2 − W, with eigenvalues
//! (−3 ± √5)/2 ≈ −0.382, −2.618 at the origin, which the certificate recovers from the plant and
//! the generated law by finite differences.
//!
//! **FF3**, the paper's bottom-up design (its law (f10)), written by hand here:
//!
//! ```text
//! x1' = x2 + x3² + x2·u,   x2' = x3 − x3²·u,   x3' = u
//! u = −x3 − (x2 + x3 + x3³/3)(1 + x3²)      (the printed law)
//! ```
//!
//! The printed intermediate step has a typo (x2' = x3 + x3³ − x3²v2 is right), so the law's claim
//! S2' ≤ 0 for S2 = ½x3² + ½(x2 + x3 + x3³/3)² fails once x3² > 3, and x1 is never steered:
//! x2 = x3 = 0 is a whole line of equilibria, and x1 settles at a constant that depends on the
//! start. The damping certificate catches all three: S' > 0 on part of the box, a zero
//! eigenvalue at the equilibrium (marginal), and runs that do not return to x*.
//!
//! `cargo run --release --example forwarding` prints the tables and certificates and writes
//! `target/plots/forwarding.svg`.

use pi_runtime::DampedSystem;
use pi_runtime::plot::{Axis, Figure, Panel};

use pi_control::gallery;
use pi_control::gallery::forwarding::{
    ff2_certificate, ff2_eigenvalues, ff3_certificate, runs, storage_decreasing, Ff3Printed, DT,
};
use pi_control::paper::Sepulchre;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let duration = 40.0;
    let (ff2, ff3) = runs(duration);
    let sys = Sepulchre {};
    println!("FF2: x1' = x2 - x2^2 u, x2' = u; S = x2^2/2 + W^2/2, W = x1 + x2 + x2^3/3, u0 = -x2; RK4 dt = {DT}, {duration} s\n");
    let rows: Vec<Vec<String>> = ff2
        .iter()
        .map(|r| {
            let last = r.trajectory.last();
            vec![
                gallery::vec_str(&r.x0),
                format!("{:.3e}", sys.storage(&r.x0)),
                last.map_or("-".into(), |s| format!("{:.2e}", sys.storage(&s.x))),
                if storage_decreasing(r, |x| sys.storage(x)) {
                    "yes".into()
                } else {
                    "NO".into()
                },
                r.settling_time.map_or("not within".into(), |t| format!("{t:.2}")),
            ]
        })
        .collect();
    print!(
        "{}",
        gallery::table(&["x0", "S(x0)", "S(T)", "S decreasing", "t: |x| <= 1e-6"], &rows)
    );
    let [slow, fast] = ff2_eigenvalues();
    println!("\npredicted eigenvalues at the origin: (-3 - sqrt 5)/2 = {slow:.6}, (-3 + sqrt 5)/2 = {fast:.6}\n");
    print!("{}", ff2_certificate());

    println!("\nFF3 under the paper's printed law (f10): x1 is not steered back\n");
    let rows: Vec<Vec<String>> = ff3
        .iter()
        .map(|r| {
            let last = r.trajectory.last().map_or([f64::NAN; 3], |s| s.x);
            vec![
                gallery::vec_str(&r.x0),
                gallery::vec_str(&last),
                if storage_decreasing(r, |x| Ff3Printed.storage(x)) {
                    "yes".into()
                } else {
                    "NO".into()
                },
            ]
        })
        .collect();
    print!("{}", gallery::table(&["x0", "x(T)", "S2 decreasing"], &rows));
    println!();
    print!("{}", ff3_certificate());

    let t_max = 20.0;
    let path = gallery::plot_path("forwarding");
    let mut s_panel = Panel::log(Axis::new("FF2: S(x)", "model units"));
    for r in &ff2 {
        s_panel = s_panel.curve(gallery::curve(r, t_max, |s| sys.storage(&s.x)));
    }
    let mut x1 = Panel::new(Axis::new("FF3 printed law: x1", "model units"));
    for r in &ff3 {
        x1 = x1.curve(gallery::curve(r, t_max, |s| s.x[0]));
    }
    let mut x23 = Panel::log(Axis::new("FF3 printed law: |(x2, x3)|", "model units"));
    for r in &ff3 {
        x23 = x23.curve(gallery::curve(r, t_max, |s| s.x[1].hypot(s.x[2])));
    }
    Figure::new("Damping: FF2's storage decreases to 0; FF3's printed law leaves x1 at a constant")
        .time_range(0.0, t_max)
        .size(960, 190)
        .panel(s_panel.floor(1e-20))
        .panel(x1)
        .panel(x23.floor(1e-12))
        .write_svg(&path)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
