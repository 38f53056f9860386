//! Stability checks: Lyapunov solver against an independent Kronecker solve, linearisation
//! eigenvalues against −α_m/2, the ζ' = A(x)ζ oracle, and `certify` on E1–E3.

mod common;

use common::{DcMotor, Exa2, MagLev};
use nalgebra::{DMatrix, DVector};
use pi_runtime::check::{
    certify, characteristic_polynomial, closed_loop_eigenvalues, eigenvalues, linearize, lyapunov, zeta_residual,
    CertifyOptions, CheckError,
};
use pi_runtime::simulate::Simulation;
use pi_runtime::PiSystem;

/// Independent oracle: vec(AᵀP + PA) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec(P) (column-major vec), solved by
/// dense LU on the N²×N² system.
fn lyapunov_kronecker<const N: usize>(a: &[[f64; N]; N], q: &[[f64; N]; N]) -> [[f64; N]; N] {
    let at = DMatrix::from_fn(N, N, |i, j| a[j][i]);
    let id = DMatrix::<f64>::identity(N, N);
    let k = id.kronecker(&at) + at.kronecker(&id);
    let rhs = DVector::from_fn(N * N, |idx, _| -q[idx % N][idx / N]);
    let p = k.lu().solve(&rhs).expect("nonsingular for a Hurwitz A");
    core::array::from_fn(|i| core::array::from_fn(|j| p[i + N * j]))
}

fn max_diff<const N: usize>(x: &[[f64; N]; N], y: &[[f64; N]; N]) -> f64 {
    (0..N)
        .flat_map(|i| (0..N).map(move |j| (i, j)))
        .map(|(i, j)| (x[i][j] - y[i][j]).abs())
        .fold(0.0, f64::max)
}

fn max_abs<const N: usize>(x: &[[f64; N]; N]) -> f64 {
    x.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max)
}

#[test]
fn lyapunov_matches_the_kronecker_solution() {
    // Non-normal, non-symmetric Hurwitz matrices: a ζ-matrix with large couplings, a matrix
    // with complex eigenvalues, and a full 4×4 one (eigenvalues checked below).
    let a1 = [[-1.0, 5.0, 0.0], [0.0, -2.0, 8.0], [0.0, 0.0, -0.5]];
    let a2 = [[-0.2, 3.0, 0.0], [-3.0, -0.2, 1.0], [0.5, 0.0, -4.0]];
    let q3 = [[2.0, 0.5, 0.0], [0.5, 1.0, 0.1], [0.0, 0.1, 3.0]];
    for a in [a1, a2] {
        assert!(eigenvalues(&a).unwrap().iter().all(|l| l.re < 0.0));
        let p = lyapunov(&a, &q3).unwrap();
        let k = lyapunov_kronecker(&a, &q3);
        // Both are backward stable solves of a well-conditioned system: agreement to 1e-10
        // relative to |P|.
        assert!(max_diff(&p, &k) <= 1e-10 * max_abs(&k), "{p:?} vs {k:?}");
    }
    let a4 = [
        [-3.0, 1.0, 0.5, 0.0],
        [-1.0, -2.0, 0.0, 0.3],
        [0.2, 0.0, -1.0, 2.0],
        [0.0, -0.4, -2.0, -1.5],
    ];
    let q4 = core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 + i as f64 } else { 0.0 }));
    assert!(eigenvalues(&a4).unwrap().iter().all(|l| l.re < 0.0));
    let p = lyapunov(&a4, &q4).unwrap();
    let k = lyapunov_kronecker(&a4, &q4);
    assert!(max_diff(&p, &k) <= 1e-10 * max_abs(&k));
}

#[test]
fn lyapunov_rejects_non_hurwitz_a_and_bad_q() {
    let id = [[1.0, 0.0], [0.0, 1.0]];
    // an unstable eigenvalue, a centre (±i), a zero matrix, a saddle
    for a in [
        [[-1.0, 0.0], [0.0, 0.1]],
        [[0.0, 1.0], [-1.0, 0.0]],
        [[0.0; 2]; 2],
        [[0.0, 1.0], [1.0, 0.0]],
    ] {
        assert_eq!(lyapunov(&a, &id), Err(CheckError::NotHurwitz), "{a:?}");
    }
    let a = [[-1.0, 0.0], [0.0, -2.0]];
    assert_eq!(
        lyapunov(&a, &[[1.0, 0.3], [0.0, 1.0]]),
        Err(CheckError::QNotSymmetricPositiveDefinite)
    );
    assert_eq!(
        lyapunov(&a, &[[1.0, 0.0], [0.0, -1.0]]),
        Err(CheckError::QNotSymmetricPositiveDefinite)
    );
    assert_eq!(
        lyapunov(&a, &[[1.0, 2.0], [2.0, 1.0]]),
        Err(CheckError::QNotSymmetricPositiveDefinite)
    );
    assert_eq!(
        lyapunov(&[[f64::NAN, 0.0], [0.0, -1.0]], &id),
        Err(CheckError::NonFinite)
    );
}

#[test]
fn linearisation_of_a_known_linear_loop_is_exact() {
    // The double integrator under u = −x1 − 2x2 has Jacobian [[0, 1], [−1, −2]].
    use pi_runtime::{ControlError, Controller, Plant};
    struct P;
    impl Plant<2> for P {
        fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
            [x[1], u]
        }
    }
    struct C;
    impl Controller<2> for C {
        fn control(&self, x: &[f64; 2]) -> f64 {
            -x[0] - 2.0 * x[1]
        }
        fn try_control(&self, x: &[f64; 2]) -> Result<f64, ControlError> {
            Ok(self.control(x))
        }
    }
    let j = linearize(&P, &C, &[0.3, -0.7]).unwrap();
    assert!(max_diff(&j, &[[0.0, 1.0], [-1.0, -2.0]]) < 1e-9);
}

#[test]
fn theorem1_linearisation_eigenvalues_are_minus_half_alpha() {
    // Distinct gains: the eigenvalues are simple and well conditioned, so the finite-difference
    // Jacobian (error ~1e-12) gives them to ~1e-9 (condition number of the eigenbasis ~ 1e3).
    let sys = Exa2 {
        alpha: [2.0, 6.0, 10.0],
    };
    let ev = closed_loop_eigenvalues(&sys, &sys, &sys.equilibrium()).unwrap();
    for (l, e) in ev.iter().zip([-5.0, -3.0, -1.0]) {
        assert!((l.re - e).abs() < 1e-8 && l.im.abs() < 1e-8, "{ev:?}");
    }
    // Equal gains (maglev, all α = 2): A(x*) is a 3×3 Jordan block, whose eigenvalues move
    // like (perturbation)^{1/3}; the characteristic polynomial is the well-conditioned check:
    // (s + 1)³ = s³ + 3s² + 3s + 1.
    let ml = MagLev::paper();
    let j = linearize(&ml, &ml, &ml.equilibrium()).unwrap();
    let c = characteristic_polynomial(&j);
    for (x, y) in c.iter().zip([1.0, 3.0, 3.0]) {
        assert!((x - y).abs() < 1e-9, "{c:?}");
    }
    // ~(1e-13)^{1/3} ≈ 5e-5 for the Jordan block
    let ev = eigenvalues(&j).unwrap();
    assert!(
        ev.iter().all(|l| (l.re + 1.0).abs() < 2e-4 && l.im.abs() < 2e-4),
        "{ev:?}"
    );
}

#[test]
fn zeta_residual_is_tiny_for_the_method_and_large_for_the_printed_typo() {
    let good = DcMotor::paper([2.0, 2.0, 2.0]);
    let bad = DcMotor {
        printed_typo: true,
        ..good
    };
    let xs = [[0.5, -0.3, 1.0], [1.5, 2.0, -3.0], [-2.0, 0.7, 10.0]];
    for x in xs {
        let r = zeta_residual(&good, &x).unwrap();
        // Richardson differences: ~ε^{4/5} ≈ 3e-13 relative; 1e-10 leaves margin for θ_d = 3110
        assert!(r < 1e-10, "residual {r:e} at {x:?}");
    }
    // the typo (α1/2)·x1 in b_2 breaks ζ2' = −(α2/2)ζ2 + ζ3 wherever x1 ≠ x2
    let worst = xs.iter().map(|x| zeta_residual(&bad, x).unwrap()).fold(0.0, f64::max);
    assert!(worst > 1e-2, "the oracle must see the typo, got {worst:e}");
    // maglev, where the couplings 1/m_b and 1/(2c_c) are not 1
    let ml = MagLev::paper();
    for x in [[0.1, 0.2, 100.0], [-0.3, 1.0, 20.0], [0.0, 0.0, 117.72]] {
        assert!(zeta_residual(&ml, &x).unwrap() < 1e-10);
    }
}

#[test]
fn certify_maglev() {
    let ml = MagLev::paper();
    let opts = CertifyOptions::new([-0.2, -0.5, 80.0], [0.2, 0.5, 150.0])
        .grid(2)
        .simulation(Simulation::new().dt(1e-3).duration(25.0))
        .tolerance(1e-6);
    let cert = certify(&ml, &opts);
    println!("{cert}");
    assert!((cert.equilibrium[2] - 117.72).abs() < 1e-12);
    assert!(cert.equilibrium_residual < 1e-12);
    assert!(cert.zeta.max < 1e-10 && cert.zeta.samples == 8 + pi_runtime::check::IDENTITY_STATES && cert.zeta.skipped == 0);
    assert_eq!(cert.expected_eigenvalues, [-1.0; 3]);
    assert!(cert.charpoly_error < 1e-9);
    assert!(cert.eigenvalue_error < 2e-4, "Jordan block: ~(1e-13)^(1/3)");
    let l = cert.lyapunov.unwrap();
    // P for A = [[−1, 1/3, 0], [0, −1, 1/4], [0, 0, −1]], Q = I, against the Kronecker solve
    let k = lyapunov_kronecker(&cert.a_star, &l.q);
    assert!(max_diff(&l.p, &k) < 1e-12);
    assert!(l.decay_rate > 0.0 && l.decay_rate <= 2.0, "rate ≤ 2·min α/2 for this A");
    assert_eq!(cert.sweep.runs, 8);
    assert_eq!(cert.sweep.converged, 8, "{cert}");
    assert_eq!(cert.sweep.failed, 0);
    assert!(cert.sweep.worst_settling.unwrap().0 < 25.0);
    assert!(cert.sweep.peak_abs_u.0 > 0.0);
    let text = cert.to_string();
    for needle in ["equilibrium", "eigenvalue", "decay rate", "converged", "peak |u|"] {
        assert!(text.contains(needle), "{needle} missing from\n{text}");
    }
}

#[test]
fn certify_reports_failures_instead_of_panicking() {
    // Maglev from states with x3 ≤ 0: λ = 2√x3 is zero or NaN there, the controller refuses.
    let ml = MagLev::paper();
    let opts = CertifyOptions::new([-0.1, 0.0, -10.0], [0.1, 0.0, 50.0])
        .grid(2)
        .simulation(Simulation::new().dt(1e-3).duration(1.0));
    let cert = certify(&ml, &opts);
    assert_eq!(cert.sweep.runs, 8);
    assert!(cert.sweep.failed >= 4, "{cert}");
    assert!(cert.sweep.first_error.is_some());
    assert!(cert.zeta.skipped >= 4);
    assert!(cert.sweep.converged < cert.sweep.runs);
}

#[test]
fn certify_dc_motor_and_exa2() {
    let dc = DcMotor::paper([20.0, 20.0, 20.0]);
    let cert = certify(
        &dc,
        &CertifyOptions::new([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])
            .grid(2)
            .simulation(Simulation::new().dt(1e-4).duration(5.0)),
    );
    assert!(cert.zeta.max < 1e-10);
    assert_eq!(cert.sweep.converged, 8, "{cert}");
    assert!(cert.charpoly_error < 1e-9);

    let e1 = Exa2 {
        alpha: [12.0, 12.0, 4.0],
    };
    let cert = certify(
        &e1,
        &CertifyOptions::new([-1.0; 3], [1.0; 3])
            .grid(3)
            .simulation(Simulation::new().dt(1e-3).duration(15.0)),
    );
    assert_eq!(cert.sweep.runs, 27);
    assert_eq!(cert.sweep.converged, 27, "{cert}");
    assert_eq!(cert.expected_eigenvalues, [-6.0, -6.0, -2.0]);
    assert!(cert.charpoly_error < 1e-9);
    assert!(cert.zeta.max < 1e-10);
}
