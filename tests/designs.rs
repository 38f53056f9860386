//! The chain design of relative degree R (docs/method.md §5) and the damping design (§6) against
//! independent references:
//!
//! - the closed forms of the paper's W2a, W2b (corrected), NT, FF2 and IL typed by hand here, at
//!   300 random states each, to 1e-12 relative to the reference's condition scale (the sum of
//!   the magnitudes of its terms: the rounding of either side is a few eps of that);
//! - the defining identity Ψ' = AΨ along the closed loop for R = 2 (W2a, W2b, NT) and an R = 3
//!   system of this file, with Ψ' by a five-point central difference of `manifolds` along the
//!   closed-loop field, not from generated derivatives. As in tests/manifold.rs the step is
//!   h·‖F‖ = 1e-3·(1 + ‖x‖): truncation O((h‖F‖)⁴·|Ψ⁽⁵⁾|) and rounding ≈ 1.5·eps·|Ψ|/h stay
//!   below 1e-9 of the scale, so 1e-7 is a safe bound that a wrong law exceeds by orders;
//! - FF2's `storage_rate` against S' by the same stencil and against its hand closed form.
//!
//! Each check has a companion that runs it on a law with one term off and requires it to fail.

use pi_control::paper::{Interlaced, NormalForm, Sepulchre, W2a, W2b, M2};
use pi_runtime::{pi_system, ControlError, DampedSystem, ManifoldChain, ManifoldSystem};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod common;
use common::{assert_close, cube};

fn rng() -> StdRng {
    StdRng::seed_from_u64(0xde51_9a5e)
}

/// 300 (rates, state) samples for a design of relative degree 2: the paper's `rates` first,
/// then rates in (0.1, 30), each with a state in [−2, 2]³.
fn rates_and_states(paper: [f64; 2]) -> Vec<([f64; 2], [f64; 3])> {
    let mut r = rng();
    (0..300)
        .map(|i| {
            let alpha = if i == 0 { paper } else { cube(&mut r, 0.1, 30.0) };
            (alpha, cube(&mut r, -2.0, 2.0))
        })
        .collect()
}

/// A hand-written law as its terms: the value is their sum, the scale the sum of magnitudes.
struct Terms(Vec<f64>);

impl Terms {
    fn value(&self) -> f64 {
        self.0.iter().sum()
    }
    fn scale(&self) -> f64 {
        self.0.iter().map(|t| t.abs()).sum::<f64>()
    }
}

// ---- closed forms ------------------------------------------------------------------------

fn f1(x1: f64, x2: f64) -> f64 {
    -x1 + x1 * x1 + x1 * x2
}

/// W2a: u = −(F1(−1 + 2x1 + x2 + α2/2) + x3(x1 + α2/2) + (α/2)Ψ2), term by term.
fn w2a_law(alpha: [f64; 2], [x1, x2, x3]: [f64; 3]) -> Terms {
    let (a2, a) = (alpha[0] / 2.0, alpha[1] / 2.0);
    let f = f1(x1, x2);
    let psi2 = [x3, f, a2 * (x1 + x2)];
    let mut terms = vec![-f * (-1.0 + 2.0 * x1 + x2 + a2), -x3 * (x1 + a2)];
    terms.extend(psi2.iter().map(|t| -a * t));
    Terms(terms)
}

#[test]
fn w2a_matches_paper() {
    for (alpha, x) in rates_and_states(W2a::paper().alpha) {
        let s = W2a { alpha };
        let [x1, x2, x3] = x;
        let (a2, f) = (s.alpha[0] / 2.0, f1(x1, x2));
        let law = w2a_law(s.alpha, x);
        assert_close("W2a u", s.control(&x), law.value(), law.scale(), 1e-12);
        assert_close("W2a Ψ2", s.manifolds(&x)[1], x3 + f + a2 * (x1 + x2), x3.abs() + f.abs() + a2 * (x1.abs() + x2.abs()), 1e-12);
        assert_eq!(s.manifolds(&x)[0], x1 + x2);
    }
}

#[test]
fn w2a_closed_form_check_catches_a_law_with_one_term_off() {
    // The same comparison against the law without its x3·α2/2 term must fail somewhere.
    let mut r = rng();
    let s = W2a::paper();
    let failures = (0..300)
        .filter(|_| {
            let x = cube(&mut r, -2.0, 2.0);
            let mut law = w2a_law(s.alpha, x);
            law.0[1] = -x[2] * x[0];
            (s.control(&x) - law.value()).abs() > 1e-12 * law.scale()
        })
        .count();
    assert!(failures > 290, "only {failures} of 300 states told the wrong law apart");
}

/// W2b, corrected (docs/examples.md): Ψ2 and u = −(1/x1)[…].
fn w2b_reference(alpha: [f64; 2], [x1, x2, x3]: [f64; 3]) -> (Terms, Terms) {
    let (a2, a) = (alpha[0] / 2.0, alpha[1] / 2.0);
    let f = f1(x1, x2);
    let psi2 = Terms(vec![x1 * x3, (2.0 * x1 + x2) * f, a2 * (x1 * x1 + x1 * x2)]);
    let dx1 = [x3, -4.0 * x1, -x2, 6.0 * x1 * x1, 6.0 * x1 * x2, x2 * x2, a2 * (2.0 * x1 + x2)];
    let dx2 = [-x1, 3.0 * x1 * x1, 2.0 * x1 * x2, a2 * x1];
    let mut terms: Vec<f64> = dx1.iter().map(|t| -t * f / x1).collect();
    terms.extend(dx2.iter().map(|t| -t * x3 / x1));
    terms.extend(psi2.0.iter().map(|t| -a * t / x1));
    (psi2, Terms(terms))
}

#[test]
fn w2b_matches_corrected_law() {
    let mut r = rng();
    for _ in 0..300 {
        let s = W2b { alpha: cube(&mut r, 0.1, 30.0) };
        let mut x: [f64; 3] = cube(&mut r, -2.0, 2.0);
        // Away from the singular plane x1 = 0, where both sides are ill-conditioned.
        if x[0].abs() < 0.05 {
            x[0] += 0.1f64.copysign(x[0]);
        }
        let (psi2, law) = w2b_reference(s.alpha, x);
        assert_close("W2b Ψ2", s.manifolds(&x)[1], psi2.value(), psi2.scale(), 1e-12);
        assert_close("W2b u", s.control(&x), law.value(), law.scale(), 1e-12);
        assert_close("W2b L_gΨ2", s.manifold_gradient(&x)[2], x[0], x[0].abs(), 1e-15);
    }
}

#[test]
fn w2b_try_control_reports_the_singularity_at_x1_zero() {
    let s = W2b { alpha: [8.0, 12.0] };
    assert_eq!(s.try_control(&[0.0, 0.3, -0.7]), Err(ControlError::SingularManifoldGain { value: 0.0 }));
    assert!(!s.control(&[0.0, 0.3, -0.7]).is_finite());
    let x = [0.4, 0.3, -0.7];
    assert_eq!(s.try_control(&x), Ok(s.control(&x)));
    assert_eq!(s.try_control(&[0.4, f64::INFINITY, 0.0]), Err(ControlError::NonFiniteState { index: 1 }));
}

/// NT with f = z², g1 = 1, g2 = z, σ1 = −z − z²: Ψ1 = x1 + z + z², with ż = z² + x1 + z·x2,
/// Ψ2 = x2 + (1 + 2z)ż + (α1/2)Ψ1 and u = −(L_fΨ2 + (α2/2)Ψ2)/M, M = 1 + z + 2z², where
/// L_fΨ2 = [2ż + (1 + 2z)(2z + x2) + (α1/2)(1 + 2z)]·ż + [(1 + 2z) + α1/2]·x2 by hand.
fn nt_reference(alpha: [f64; 2], [z, x1, x2]: [f64; 3]) -> (Terms, Terms) {
    let (a1, a2) = (alpha[0] / 2.0, alpha[1] / 2.0);
    let zd = z * z + x1 + z * x2;
    let psi1 = [x1, z, z * z];
    let mut psi2 = vec![x2, (1.0 + 2.0 * z) * zd];
    psi2.extend(psi1.iter().map(|t| a1 * t));
    let m = 1.0 + z + 2.0 * z * z;
    let lie_f = [2.0 * zd * zd, (1.0 + 2.0 * z) * (2.0 * z + x2) * zd, a1 * (1.0 + 2.0 * z) * zd, (1.0 + 2.0 * z) * x2, a1 * x2];
    let mut terms: Vec<f64> = lie_f.iter().map(|t| -t / m).collect();
    terms.extend(psi2.iter().map(|t| -a2 * t / m));
    (Terms(psi2), Terms(terms))
}

#[test]
fn normal_form_matches_hand_derived_law() {
    for (alpha, x) in rates_and_states(NormalForm::paper().alpha) {
        let s = NormalForm { alpha };
        let (psi2, law) = nt_reference(s.alpha, x);
        assert_close("NT Ψ2", s.manifolds(&x)[1], psi2.value(), psi2.scale(), 1e-12);
        assert_close("NT u", s.control(&x), law.value(), law.scale(), 1e-12);
        let [z, _, _] = x;
        assert_close("NT L_gΨ2 = M", s.manifold_gradient(&x)[2], 1.0 + z + 2.0 * z * z, 1.0 + z.abs() + 2.0 * z * z, 1e-15);
    }
}

#[test]
fn sepulchre_matches_paper_and_its_storage_rate_its_closed_form() {
    let s = Sepulchre {};
    let mut r = rng();
    for _ in 0..300 {
        let x = cube(&mut r, -2.0, 2.0);
        let [x1, x2] = x;
        let w = x1 + x2 + x2.powi(3) / 3.0;
        let law = Terms(vec![-x2, -x2, -x1, -x2, -x2.powi(3) / 3.0]);
        assert_close("FF2 u", s.control(&x), law.value(), law.scale(), 1e-12);
        let storage = Terms(vec![0.5 * x2 * x2, 0.5 * w * w]);
        assert_close("FF2 S", s.storage(&x), storage.value(), storage.scale(), 1e-12);
        // W' = x2 + u, so S' = x2·u + W·(x2 + u) = −2x2² − 2x2W − W² under u = −2x2 − W.
        let rate = Terms(vec![-2.0 * x2 * x2, -2.0 * x2 * w, -w * w]);
        let rate_scale = rate.scale() + (x1.abs() + x2.abs() + x2.abs().powi(3) / 3.0).powi(2) + 1.0;
        assert_close("FF2 S'", s.storage_rate(&x), rate.value(), rate_scale, 1e-12);
        assert_eq!(DampedSystem::storage_rate(&s, &x), s.storage_rate(&x));
        assert_eq!(s.try_control(&x), Ok(s.control(&x)));
    }
    assert_eq!(s.try_control(&[f64::NAN, 0.0]), Err(ControlError::NonFiniteState { index: 0 }));
}

#[test]
fn interlaced_matches_corrected_law() {
    let mut r = rng();
    for _ in 0..300 {
        let s = Interlaced { alpha: r.random_range(0.1..30.0) };
        let x = cube(&mut r, -2.0, 2.0);
        let [x1, x2, x3] = x;
        let a = s.alpha / 2.0;
        let w = x1 + x2 - x2 * x2 / 2.0 - x2.powi(3) / 3.0;
        let (xd1, xd2) = (x2 + x2 * x3, x3 + x2 * x2);
        let phi = [x3, x2, x2 * x2, (1.0 - x2 * x2) * w];
        let mut terms = vec![
            -x1 * x2 * x3,
            -(1.0 + 2.0 * x2) * xd2,
            -(1.0 - x2 * x2) * xd1,
            -(1.0 - x2 * x2) * (1.0 - x2 - x2 * x2) * xd2,
            2.0 * x2 * w * xd2,
        ];
        terms.extend(phi.iter().map(|t| -a * t));
        let law = Terms(terms);
        assert_close("IL u", s.control(&x), law.value(), law.scale(), 1e-12);
        assert_close("IL Φ", s.manifold(&x), phi.iter().sum(), phi.iter().map(|t| t.abs()).sum(), 1e-12);
    }
}

// ---- Ψ' = AΨ along the closed loop ------------------------------------------------------

/// An R = 3 chain of this file's own: Ψ_1 = x1 reaches u after three steps (L_gΨ_3 = 1 + x1²),
/// with one residual state z.
#[pi_system(state = [x1, x2, x3, z], input = u, manifold = x1, rate = alpha,
    dynamics = [x2 + x1 * z, x3 + x1 * x1, (1.0 + x1 * x1) * u + z.sin(), -z + x1 * x2])]
pub struct Chain3 {
    pub alpha: [f64; 3],
}

/// The largest |Ψ' − AΨ|/scale over 200 states, Ψ' by a five-point stencil of `manifolds`
/// along the closed-loop field F = f(x) + g(x)·law(x).
fn chain_residual<const N: usize, const R: usize, S: ManifoldChain<N, R>>(
    s: &S,
    law: impl Fn(&[f64; N]) -> f64,
    sample: impl Fn(&mut StdRng) -> [f64; N],
) -> f64 {
    let mut r = rng();
    let a = s.manifold_matrix();
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let x = sample(&mut r);
        let f = s.dynamics(&x, law(&x));
        let norm_x = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm_f = f.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        let h = 1e-3 * (1.0 + norm_x) / norm_f;
        let at = |t: f64| s.manifolds(&core::array::from_fn(|i| x[i] + t * f[i]));
        let (p2, p1, m1, m2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
        let psi = s.manifolds(&x);
        for k in 0..R {
            let derivative = (-p2[k] + 8.0 * p1[k] - 8.0 * m1[k] + m2[k]) / (12.0 * h);
            let want: f64 = (0..R).map(|j| a[k][j] * psi[j]).sum();
            let scale = 1.0 + (0..R).map(|j| (a[k][j] * psi[j]).abs()).sum::<f64>() + derivative.abs();
            worst = worst.max((derivative - want).abs() / scale);
        }
    }
    worst
}

/// A = diagonal −α_k/2, superdiagonal 1, and the other items against their definitions.
fn check_items<const N: usize, const R: usize, S: ManifoldChain<N, R> + ManifoldSystem<N>>(s: &S, alpha: [f64; R], x: [f64; N]) {
    let a = s.manifold_matrix();
    for (k, row) in a.iter().enumerate() {
        for (j, &entry) in row.iter().enumerate() {
            let want = if j == k { -alpha[k] / 2.0 } else if j == k + 1 { 1.0 } else { 0.0 };
            assert_eq!(entry, want, "A[{k}][{j}]");
        }
    }
    let psi = s.manifolds(&x);
    assert_eq!(ManifoldSystem::manifold(s, &x), psi[0]);
    assert_eq!(s.passive_output(&x), psi[R - 1]);
    assert_close("storage", ManifoldSystem::storage(s, &x), 0.5 * psi[R - 1].powi(2), psi[R - 1].powi(2), 1e-15);
    let grad = s.manifold_gradient(&x);
    let metric = s.metric(&x);
    for i in 0..N {
        let mut p = x;
        let mut m = x;
        p[i] += 1e-5;
        m[i] -= 1e-5;
        let numeric = (s.manifolds(&p)[R - 1] - s.manifolds(&m)[R - 1]) / 2e-5;
        assert_close("∇Ψ_R", grad[i], numeric, 1.0 + numeric.abs(), 1e-7);
        for j in 0..N {
            assert_eq!(metric[i][j], grad[i] * grad[j]);
        }
    }
}

#[test]
fn psi_obeys_a_psi_for_relative_degree_two_and_three() {
    let w2a = W2a::paper();
    assert!(chain_residual(&w2a, |x| w2a.control(x), |r| cube(r, -2.0, 2.0)) <= 1e-7);
    let w2b = W2b { alpha: [8.0, 12.0] };
    // Away from x1 = 0, where u is unbounded.
    let off_singular = |r: &mut StdRng| {
        let x: [f64; 3] = cube(r, -2.0, 2.0);
        [if x[0].abs() < 0.2 { 0.2f64.copysign(x[0]) } else { x[0] }, x[1], x[2]]
    };
    assert!(chain_residual(&w2b, |x| w2b.control(x), off_singular) <= 1e-7);
    let nt = NormalForm::paper();
    assert!(chain_residual(&nt, |x| nt.control(x), |r| cube(r, -2.0, 2.0)) <= 1e-7);
    let c3 = Chain3 { alpha: [3.0, 5.0, 7.0] };
    assert_eq!(Chain3::RELATIVE_DEGREE, 3);
    assert!(chain_residual(&c3, |x| c3.control(x), |r| cube(r, -1.5, 1.5)) <= 1e-7);
    check_items(&w2a, w2a.alpha, [0.3, -0.8, 1.1]);
    check_items(&w2b, w2b.alpha, [0.3, -0.8, 1.1]);
    check_items(&nt, nt.alpha, [0.3, -0.8, 1.1]);
    check_items(&c3, c3.alpha, [0.3, -0.8, 1.1, 0.4]);
    assert_eq!(W2a::RELATIVE_DEGREE, 2);
}

#[test]
fn the_psi_check_fails_on_a_law_with_one_term_off() {
    // The law without its (α_R/2)Ψ_R term: u + (α_R/2)Ψ_R/L_gΨ_R.
    let w2a = W2a::paper();
    let wrong = |x: &[f64; 3]| w2a.control(x) + w2a.alpha[1] / 2.0 * w2a.manifolds(x)[1];
    assert!(chain_residual(&w2a, wrong, |r| cube(r, -2.0, 2.0)) > 1e-3);
    let c3 = Chain3 { alpha: [3.0, 5.0, 7.0] };
    let wrong = |x: &[f64; 4]| c3.control(x) + c3.alpha[2] / 2.0 * c3.manifolds(x)[2] / (1.0 + x[0] * x[0]);
    assert!(chain_residual(&c3, wrong, |r| cube(r, -1.5, 1.5)) > 1e-3);
}

// ---- R = 1 through the array, and the damping identity ----------------------------------

/// M2 with its rate as `[f64; 1]`: the same law as the scalar-rate manifold design.
#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + (1.0 + a2 / 2.0) * x2 + x3, rate = alpha,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
pub struct M2Chain {
    pub a2: f64,
    pub alpha: [f64; 1],
}

#[test]
fn a_one_entry_rate_array_is_the_scalar_manifold_law() {
    let mut r = rng();
    for _ in 0..300 {
        let (a2, alpha) = (r.random_range(0.1..30.0), r.random_range(0.1..30.0));
        let (scalar, array) = (M2 { a2, alpha }, M2Chain { a2, alpha: [alpha] });
        let x = cube(&mut r, -2.0, 2.0);
        let u = scalar.control(&x);
        assert_close("[f64; 1] vs f64", array.control(&x), u, 1.0 + u.abs(), 1e-13);
        assert_eq!(array.manifolds(&x)[0], scalar.manifold(&x));
    }
    assert_eq!(M2Chain::RELATIVE_DEGREE, 1);
}

/// max |S' − storage_rate|/scale over 200 states, S' by a stencil of S along the closed loop
/// under `law`.
fn storage_rate_residual(s: &Sepulchre, law: impl Fn(&[f64; 2]) -> f64) -> f64 {
    let mut r = rng();
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let x = cube(&mut r, -2.0, 2.0);
        let f = s.dynamics(&x, law(&x));
        let norm_x = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm_f = f.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        let h = 1e-3 * (1.0 + norm_x) / norm_f;
        let at = |t: f64| s.storage(&[x[0] + t * f[0], x[1] + t * f[1]]);
        let derivative = (-at(2.0 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2.0 * h)) / (12.0 * h);
        let rate = s.storage_rate(&x);
        worst = worst.max((derivative - rate).abs() / (1.0 + rate.abs() + derivative.abs() + s.storage(&x)));
    }
    worst
}

#[test]
fn sepulchre_storage_rate_is_s_dot_along_the_closed_loop() {
    let s = Sepulchre {};
    assert!(storage_rate_residual(&s, |x| s.control(x)) <= 1e-7);
    // Companion: with the damping term −L_gS dropped (u = u0), storage_rate no longer is S'.
    assert!(storage_rate_residual(&s, |x| -x[1]) > 1e-3);
}

// ---- the chain with a reference (docs/method.md §4, §5) -----------------------------------

/// W2a tracking r: Ψ_1 = x1 + x2 − r − r', so K = 1 + R + 1 = 4 reference values.
#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2 - r - r.dot(), rate = alpha, reference = r,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
pub struct W2aTracker {
    pub alpha: [f64; 2],
}

/// max |dΨ/dt − AΨ|/scale over 200 (x, t), along the closed loop x' = f(x, track(x, r(t))) with
/// r = sin(ωt): the stencil runs in t, moving x along the closed-loop field and r exactly.
fn tracking_residual(s: &W2aTracker, law: impl Fn(&[f64; 3], &[f64; 4]) -> f64) -> f64 {
    let omega = 1.3;
    let reference = |t: f64| [(omega * t).sin(), omega * (omega * t).cos(), -omega * omega * (omega * t).sin(), -omega.powi(3) * (omega * t).cos()];
    let mut r = rng();
    let a = s.manifold_matrix();
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let x: [f64; 3] = cube(&mut r, -2.0, 2.0);
        let t0: f64 = r.random_range(0.0..10.0);
        let f = s.dynamics(&x, law(&x, &reference(t0)));
        let h = 1e-3 * (1.0 + x.iter().map(|v| v * v).sum::<f64>().sqrt()) / f.iter().map(|v| v * v).sum::<f64>().sqrt().max(1.0);
        let at = |d: f64| s.tracking_manifolds(&core::array::from_fn(|i| x[i] + d * f[i]), &reference(t0 + d));
        let (p2, p1, m1, m2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
        let psi = s.tracking_manifolds(&x, &reference(t0));
        for k in 0..2 {
            let derivative = (-p2[k] + 8.0 * p1[k] - 8.0 * m1[k] + m2[k]) / (12.0 * h);
            let want: f64 = (0..2).map(|j| a[k][j] * psi[j]).sum();
            let scale = 1.0 + (0..2).map(|j| (a[k][j] * psi[j]).abs()).sum::<f64>() + derivative.abs();
            worst = worst.max((derivative - want).abs() / scale);
        }
    }
    worst
}

#[test]
fn the_tracking_chain_obeys_psi_a_psi_along_the_reference() {
    use pi_runtime::Tracker;
    let s = W2aTracker { alpha: [8.0, 12.0] };
    assert_eq!(W2aTracker::REFERENCE_ORDER, 3);
    assert!(tracking_residual(&s, |x, r| s.track(x, r)) <= 1e-7);
    // Companion: the regulation law does not track, and the check sees it.
    assert!(tracking_residual(&s, |x, _| s.control(x)) > 1e-3);
    let mut r = rng();
    for _ in 0..50 {
        let x: [f64; 3] = cube(&mut r, -2.0, 2.0);
        assert_eq!(s.track(&x, &[0.0; 4]), s.control(&x));
        let rv: [f64; 4] = cube(&mut r, -1.0, 1.0);
        assert_eq!(Tracker::try_track(&s, &x, &rv), Ok(s.track(&x, &rv)));
        // On W2a's own Ψ_1 at r = 0 the regulation chain is W2a's.
        let w = W2a { alpha: s.alpha };
        assert_close("regulation", s.control(&x), w.control(&x), 1.0 + w.control(&x).abs(), 1e-13);
        assert_eq!(s.tracking_manifolds(&x, &[0.0; 4])[0], s.manifolds(&x)[0]);
    }
}

// ---- closed loops: Ψ(t) = e^{At}Ψ(0), and the residual dynamics settle -------------------

/// Runs `s` under its own law from `x0` for `duration` (RK4, dt = 1e-3) and returns the worst
/// |Ψ(x(t)) − e^{At}Ψ(0)| relative to |Ψ(0)|, and ‖x(T)‖. For R = 2, A = [[−a1, 1], [0, −a2]]:
/// Ψ2(t) = Ψ2(0)e^{−a2 t}, Ψ1(t) = Ψ1(0)e^{−a1 t} + Ψ2(0)(e^{−a2 t} − e^{−a1 t})/(a1 − a2).
fn run_chain2<S: ManifoldChain<3, 2>>(s: &S, alpha: [f64; 2], x0: [f64; 3], duration: f64) -> (f64, f64) {
    let (a1, a2) = (alpha[0] / 2.0, alpha[1] / 2.0);
    let p0 = s.manifolds(&x0);
    let (traj, result) = pi_runtime::simulate::Simulation::new().duration(duration).record(s, s, x0);
    result.expect("the run fails");
    let scale = 1.0 + p0[0].abs() + p0[1].abs();
    let worst = traj
        .samples
        .iter()
        .map(|sample| {
            let t = sample.t;
            let want = [
                p0[0] * (-a1 * t).exp() + p0[1] * ((-a2 * t).exp() - (-a1 * t).exp()) / (a1 - a2),
                p0[1] * (-a2 * t).exp(),
            ];
            let got = s.manifolds(&sample.x);
            ((got[0] - want[0]).abs()).max((got[1] - want[1]).abs()) / scale
        })
        .fold(0.0, f64::max);
    (worst, pi_runtime::simulate::norm(&traj.last().expect("samples").x))
}

#[test]
fn closed_loops_follow_the_predicted_psi_and_the_residual_dynamics_settle() {
    // RK4 at dt = 1e-3 on these smooth loops: Ψ stays within ~3e-12 of |Ψ(0)| of the prediction
    // (measured), so 1e-9 leaves margin.
    // NT's residual dynamics on Ψ = 0 are z' = (f + g1σ1)/M = −z/M, M = 1 + z + 2z² (rate ≈ 1
    // near 0); W2a's are x1' = −x1 (x2 = −x1 there). After 20 s both states are below 1e-6.
    let starts = [[0.5, -0.3, 0.2], [-0.4, 0.4, -0.6], [0.2, 0.1, 1.0], [-0.1, -0.5, 0.3]];
    let nt = NormalForm::paper();
    let w2a = W2a::paper();
    for x0 in starts {
        let (worst, last) = run_chain2(&nt, nt.alpha, x0, 20.0);
        assert!(worst <= 1e-9 && last <= 1e-6, "NT from {x0:?}: Ψ off the prediction by {worst:e}, ‖x(20)‖ = {last:e}");
        let (worst, last) = run_chain2(&w2a, w2a.alpha, x0, 20.0);
        assert!(worst <= 1e-9 && last <= 1e-6, "W2a from {x0:?}: Ψ off the prediction by {worst:e}, ‖x(20)‖ = {last:e}");
    }
}
