//! M6 (paper §7, orbital stabilisation of the inertia-wheel pendulum, after Ortega et al.):
//!
//! ```text
//! x1' = x3,   x2' = x4,   x3' = θ_m sin x1 − b u,   x4' = u,
//! Φ = (x2 − k x1) + (x4 − k x3)
//! ```
//!
//! x1 is the pendulum angle from the upright position (θ_m sin x1 pushes it away from 0),
//! x2 the wheel angle, x3, x4 their velocities. The derived law equals the paper's
//! `u = −(x4 − k x3 − k θ_m sin x1 + (α/2)Φ)/(1 + k b)` (marked correct in
//! `docs/examples.md`).
//!
//! What the manifold does (derived here, not in the paper): with ψ = x2 − k x1, Φ = ψ + ψ',
//! so Φ → 0 at rate α/2 drives ψ → 0 too, and on ψ ≡ 0 the input is u = kθ_m sin x1/(1 + kb),
//! leaving the pendulum with `x1'' = θ_m sin x1 /(1 + kb)`. For `1 + kb < 0` this is the
//! undamped pendulum `x1'' = −a sin x1`, a = −θ_m/(1 + kb) > 0, *around the upright
//! position*: the paper's target dynamics ξ'' = −a sin ξ. Its orbits are closed, with period
//! `4K(sin²(A/2))/√a` for amplitude A (K the complete elliptic integral of the first kind);
//! which orbit the motion settles on depends on the transient. Note what "attractive" means
//! here: the manifold (and ψ = 0 in it) attracts at rates α/2 and 1, but on it the target is
//! a centre, a continuum of neutrally stable closed orbits, not an isolated limit cycle. The
//! motion converges to one of them (period and amplitude stop changing, which the orbit check
//! measures); a perturbation later moves it to a neighbouring orbit, not back.
//!
//! Parameters (the paper gives none): θ_m = 10 (gravity-to-inertia ratio of a small pendulum),
//! b = 1 (the paper's scaled input), k = −12 (so 1 + kb = −11 and a = 10/11, a
//! small-oscillation period 2π/√a ≈ 6.6 s) and α = 20 (Φ decays as e^{−10t}). ψ itself decays
//! at rate 1 whatever α (Φ = ψ + ψ'), so the transient lasts ~20 s. Starts: the link hanging
//! at rest with the wheel at rest, x0 = (π, 0, 0, 0) as in the paper's figure (not an
//! equilibrium of the closed loop: Φ(x0) = −kπ ≠ 0), a nearby (π − 0.1, 0, 0, 0), and a small
//! tilt from upright (0.3, 0, 0, 0). From hanging, the transient pumps the pendulum up to an
//! orbit of amplitude ≈ 1.44 rad < π/2 around the upright position: it oscillates in the
//! upper half-plane, as the paper describes. (Smaller |k| or other α can leave the pendulum
//! rotating instead: the orbit reached depends on the transient, which the formula does not
//! control.)
//!
//! `cargo run --release --example m6` prints the tables and writes `target/plots/m6.svg`
//! (phase portrait of the pendulum: its angle x1 against its angular velocity x3; then x1 and
//! x3 against time).


use pi_control::gallery;
use pi_control::gallery::m6::{axes, report, runs};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let duration = 80.0;
    let runs = runs(duration);
    print!("{}", report(&runs, duration));
    let series: Vec<(String, &[pi_runtime::simulate::Sample<4>])> =
        runs.iter().map(|r| (r.run.run.label.clone(), r.run.run.trajectory.samples.as_slice())).collect();
    let path = gallery::manifold::plot_phase(
        "m6",
        "M6 inertia-wheel pendulum, k = -12, alpha = 20: the pendulum's phase portrait",
        &axes(),
        (0, 2),
        &[0, 2],
        &series,
        duration,
    )?;
    println!("\nwrote {}", path.display());
    Ok(())
}
