//! One test per gallery example of the relative-degree, normal-form, damping and interlaced
//! designs (w2, normal_form, forwarding, interlaced): each runs the example's own systems,
//! rates and starts (`pi_control::gallery::<example>`, what the example prints) and asserts what the example claims, with
//! the tolerance stated in each test.

use pi_control::gallery::chain::ChainRun;
use pi_control::gallery::{forwarding, interlaced, normal_form, w2};

use pi_runtime::check::Item;
use pi_runtime::check::{ResidualStability, Verdict};
use pi_runtime::simulate::{norm, SimErrorKind};
use pi_runtime::ControlError;

/// RK4 with dt = 1e-3 on these laws: the chain's Ψ is known in closed form, and RK4's global error
/// on Ψ relative to |Ψ(0)| is ~h⁴·(rate)⁵·T/5! ≈ 1e-10 for rates ≤ 6 (the examples print ≤ 1.2e-11);
/// 1e-8 leaves a hundredfold margin and still fails any law with a wrong term (a departure of
/// order 1e-2 or more).
const CHAIN_TOL: f64 = 1e-8;

/// The run of `who` stayed on its chain of manifolds within [`CHAIN_TOL`].
fn stays_on_the_chain(who: &str, c: &ChainRun<3>) {
    assert!(c.max_departure < CHAIN_TOL, "{who} {}: Psi departs by {:e}", c.run.label, c.max_departure);
}

#[test]
fn gallery_w2a_and_w2c_follow_their_predicted_decay_and_converge() {
    let g = w2::runs(30.0);
    for c in &g.a {
        assert!(c.run.error.is_none(), "W2a {}: {:?}", c.run.label, c.run.error);
        stays_on_the_chain("W2a", c);
        // The slowest mode is W2a's residual dynamics on Ψ = 0 (x2 = −x1, so x1' = −x1: rate 1,
        // the eigenvalue the certificate reports): ‖x(30)‖ ~ e^{−30}‖x0‖ ≈ 1e-13; 1e-9 leaves margin.
        let x_end = c.run.trajectory.last().unwrap().x;
        assert!(norm(&x_end) < 1e-9, "W2a {}: |x(T)| = {:e}", c.run.label, norm(&x_end));
    }
    for (r, departure) in &g.c {
        assert!(r.error.is_none(), "W2c {}: {:?}", r.label, r.error);
        assert!(*departure < CHAIN_TOL, "W2c {}: Phi departs by {departure:e}", r.label);
    }
}

#[test]
fn gallery_w2b_runs_end_in_the_typed_singularity_error_near_x1_zero() {
    let g = w2::runs(30.0);
    for c in &g.b {
        let e = c
            .run
            .error
            .as_ref()
            .unwrap_or_else(|| panic!("W2b {}: expected the singularity error", c.run.label));
        let SimErrorKind::Control(ControlError::SingularManifoldGain { value }) = e.kind else {
            panic!("W2b {}: wrong error {e}", c.run.label);
        };
        // L_gΨ_2 = x1: the error fires where |x1| drops below the tolerance 1e-9. It is raised at
        // an RK4 stage inside the step that starts at e.x, where x1 has moved by at most
        // ~dt·|x1'| = 1e-3·|x1| (x1' = −x1 on the manifold): hence the relative 1e-2.
        assert!(
            value.abs() < 1e-9 && (value - e.x[0]).abs() <= 1e-2 * e.x[0].abs(),
            "{}: {value:e} vs x1 = {:e}",
            c.run.label,
            e.x[0]
        );
        if c.run.x0[0] == 0.0 {
            assert_eq!(e.t, 0.0, "a start on x1 = 0 is refused at once");
        } else {
            // On Ψ_1 = 0, x1' = −x1: |x1| reaches 1e-9 after about ln(|x1(0)|/1e-9) ≈ 20 s.
            assert!((15.0..25.0).contains(&e.t), "{}: error at t = {}", c.run.label, e.t);
            stays_on_the_chain("W2b", c);
        }
    }
}

#[test]
fn gallery_normal_form_decays_as_designed_and_certifies_its_residual_eigenvalue() {
    let runs = normal_form::runs(20.0);
    for c in &runs {
        assert!(c.run.error.is_none(), "{}: {:?}", c.run.label, c.run.error);
        stays_on_the_chain("NT", c);
        // z decays at the residual rate 1: |z(20)| ≤ |z-scale| e^{−20}·(transient) — 1e-6 is loose.
        let z_end = c.run.trajectory.last().unwrap().x[0];
        assert!(z_end.abs() < 1e-6, "{}: z(20) = {z_end:e}", c.run.label);
    }
    let cert = normal_form::certificate();
    assert!(cert.is_certified(), "{cert}");
    let lin = cert.linearisation.expect("an equilibrium was found");
    assert_eq!(lin.stability, ResidualStability::Stable);
    let residual = lin.residual_eigenvalues();
    assert_eq!(residual.len(), 1);
    // Finite-difference eigenvalue of a simple root: accurate to ~η = 3e-10; 1e-6 is generous.
    assert!(
        (residual[0].re - normal_form::RESIDUAL_EIGENVALUE).abs() < 1e-6 && residual[0].im.abs() < 1e-6,
        "{:?}",
        residual[0]
    );
}

#[test]
fn gallery_forwarding_ff2_certifies_and_ff3_printed_law_is_caught() {
    let cert = forwarding::ff2_certificate();
    assert!(cert.is_certified(), "{cert}");
    let lin = cert.linearisation.expect("an equilibrium was found");
    let mut eig: Vec<f64> = lin.residual_eigenvalues().iter().map(|e| e.re).collect();
    eig.sort_by(f64::total_cmp);
    let want = forwarding::ff2_eigenvalues();
    for (got, want) in eig.iter().zip(want) {
        assert!((got - want).abs() < 1e-6, "FF2 eigenvalue {got} vs {want}");
    }

    let (ff2, ff3) = forwarding::runs(40.0);
    let sys = forwarding::Sepulchre {};
    for r in &ff2 {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(
            forwarding::storage_decreasing(r, |x| pi_runtime::DampedSystem::storage(&sys, x)),
            "FF2 {}: S increased",
            r.label
        );
    }
    // The printed FF3 law: x2, x3 → 0 but x1 settles at a start-dependent constant ≠ 0.
    let ends: Vec<[f64; 3]> = ff3.iter().map(|r| r.trajectory.last().unwrap().x).collect();
    for (r, x) in ff3.iter().zip(&ends) {
        assert!(
            x[1].hypot(x[2]) < 1e-6,
            "FF3 {}: (x2, x3) = ({:e}, {:e})",
            r.label,
            x[1],
            x[2]
        );
        assert!(x[0].abs() > 0.5, "FF3 {}: x1(T) = {}", r.label, x[0]);
    }
    let spread = ends.iter().map(|x| x[0]).fold(f64::NEG_INFINITY, f64::max)
        - ends.iter().map(|x| x[0]).fold(f64::INFINITY, f64::min);
    assert!(spread > 0.1, "x1(T) should depend on the start: spread {spread}");
    let cert = forwarding::ff3_certificate();
    assert!(!cert.is_certified());
    let failures = cert.failures();
    for item in [Item::ResidualEigenvalues, Item::StorageRate, Item::Sweep] {
        assert!(failures.contains(item), "FF3 should fail {item:?}: {cert}");
    }
    // The hand-written S2' is right (it is the printed law that is wrong): the identity holds.
    assert!(!failures.contains(Item::Identity), "{cert}");
    // Its runs come to rest on the line of equilibria x2 = x3 = 0, away from x*: "settled
    // elsewhere", not "diverged".
    println!("{cert}");
    assert!(cert.sweep.settled_elsewhere > 0, "{cert}");
    assert!(cert.to_string().contains("settled elsewhere"), "{cert}");
}

#[test]
fn gallery_interlaced_decays_as_designed_and_is_slow_when_w_is_large() {
    let runs = interlaced::runs(60.0);
    for m in &runs {
        assert!(m.run.error.is_none(), "{}: {:?}", m.run.label, m.run.error);
        let d = m.decay.as_ref().expect("decay report");
        // Φ departs from Φ₀e^{−2t} by RK4's error only: ≤ 2.5e-11 printed; 1e-8 margin.
        assert!(
            d.max_residual_vs_phi0 < 1e-8,
            "{}: {:e}",
            m.run.label,
            d.max_residual_vs_phi0
        );
        assert!(m.run.settling_time.is_some(), "{} did not settle in 60 s", m.run.label);
    }
    let settle = |x0: [f64; 3]| runs.iter().find(|m| m.run.x0 == x0).unwrap().run.settling_time.unwrap();
    // |W(x0)| = 5 against 0.83: the large-|W| start takes ≥ 5 s longer (W²/2 ≈ 12 predicted).
    assert!(settle([5.0, 0.0, 0.0]) > settle([0.5, 0.5, 0.5]) + 5.0);
    let cert = interlaced::certificate();
    assert!(cert.is_certified(), "{cert}");
}
