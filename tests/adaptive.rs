//! The adaptive design (docs/method.md §9) against its closed-loop identity: along the plant with
//! the true θ and the estimator θ̂' of the law, V = ½Σz_m² + ½Σ(θ_k − θ̂_k)²/γ_k obeys
//! V' = −Σ c_m z_m² (c_m = α_m/2) exactly. V' is measured independently of the derivation: the
//! z's the generated code returns are differentiated by a central stencil along the closed-loop
//! vector field (ẋ = the plant's dynamics at u = the adaptive law, θ̂' = the estimator, r_k' =
//! r_{k+1}), so the test trusts only the generated values of z, u and θ̂', not their derivatives.
//!
//! Also: hand-derived closed forms for n = 2 and n = 3 match the generated law, and three
//! hand-built wrong laws (without the ∂φ/∂θ̂·Γτ term, without the cross term −ϑ_1 z_1, and at
//! n = 3 without only the Σ_{j≥2} z_j(∂φ_{j−1}/∂θ̂)Γw̄_m term) fail the same identity.

use pi_runtime::adaptive::AdaptiveSystem;
use pi_runtime::pi_system;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The stencil's step along the flow, relative to the state's size.
const STEP: f64 = 1e-3;
/// Residual allowed, relative to the identity's terms. The stencil (fourth-order central
/// differences at h and h/2, extrapolated to sixth order) has truncation ~h⁶·|z⁽⁷⁾| with h =
/// 1e-3 relative to the state's size, and rounding ~eps·|z|/h ≈ 1e-12 of z's scale; the law's
/// own f64 rounding adds eps times its cancelling terms, which dominates at n = 4 where |u|
/// reaches 10⁶ in the box (measured worst 7.5e-8 there, ≤ 3e-9 for n ≤ 3). A missing term in the
/// law leaves an O(1) relative residual (the companions measure ≥ 0.25), so 1e-7 decides.
const TOLERANCE: f64 = 1e-7;

/// z(x, θ̂, r) over flat vectors.
type Errors<'a> = &'a dyn Fn(&[f64], &[f64], &[f64]) -> Vec<f64>;
/// The closed-loop vector field (ẋ, θ̂', ṙ) at (x, θ̂, r).
type Field<'a> = &'a dyn Fn(&[f64], &[f64], &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>);

/// The closed loop at one point, as closures over flat vectors: z(x, θ̂, r), and the vector
/// field (ẋ, θ̂', ṙ).
struct Loop<'a> {
    z: Errors<'a>,
    field: Field<'a>,
    /// c_m = α_m/2.
    c: Vec<f64>,
    /// γ_k.
    gamma: Vec<f64>,
    /// The true θ.
    theta: Vec<f64>,
}

/// The identity at one point.
struct Measured {
    /// |V' + Σc z²|.
    residual: f64,
    /// Σ of the identity's terms' magnitudes.
    scale: f64,
    /// The stencil's own error estimate, Σ|z_m|·|ż_m(h) − ż_m(h/2)|: where it is not small
    /// against the tolerance the point cannot decide (the law's rounding, amplified by 1/h,
    /// swamps the difference quotient).
    uncertainty: f64,
}

fn residual(l: &Loop, x: &[f64], est: &[f64], r: &[f64]) -> Measured {
    let (dx, dest, dr) = (l.field)(x, est, r);
    let size = 1.0 + x.iter().chain(est).chain(r).fold(0.0f64, |m, v| m.max(v.abs()));
    let speed = dx.iter().chain(&dest).chain(&dr).fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
    let h = STEP * size / speed.max(1.0);
    let at = |s: f64| {
        let shift = |v: &[f64], d: &[f64]| v.iter().zip(d).map(|(a, b)| a + s * b).collect::<Vec<_>>();
        (l.z)(&shift(x, &dx), &shift(est, &dest), &shift(r, &dr))
    };
    // The fourth-order central difference at h and h/2, combined (Richardson) to sixth order.
    let stencil = |h: f64| {
        let (p2, p1, m1, m2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
        (0..p1.len()).map(|m| (-p2[m] + 8.0 * p1[m] - 8.0 * m1[m] + m2[m]) / (12.0 * h)).collect::<Vec<_>>()
    };
    let (coarse, fine) = (stencil(h), stencil(h / 2.0));
    let z = (l.z)(x, est, r);
    let mut vdot = 0.0;
    let mut scale = 0.0;
    let mut decay = 0.0;
    let mut uncertainty = 0.0;
    for m in 0..z.len() {
        let zdot = (16.0 * fine[m] - coarse[m]) / 15.0;
        uncertainty += (z[m] * (fine[m] - coarse[m])).abs();
        vdot += z[m] * zdot;
        scale += (z[m] * zdot).abs();
        decay += l.c[m] * z[m] * z[m];
    }
    for k in 0..est.len() {
        let term = (l.theta[k] - est[k]) * dest[k] / l.gamma[k];
        vdot -= term;
        scale += term.abs();
    }
    Measured { residual: (vdot + decay).abs(), scale: scale + decay, uncertainty }
}

/// Over many points: the worst relative residual among the points that decide, and the
/// fraction that cannot.
#[derive(Debug)]
struct Verdict {
    worst: f64,
    inconclusive: f64,
}

impl Verdict {
    fn of(points: impl IntoIterator<Item = Measured>) -> Verdict {
        let (mut worst, mut undecided, mut count) = (0.0f64, 0usize, 0usize);
        for m in points {
            assert!(m.residual.is_finite() && m.scale.is_finite(), "non-finite identity terms");
            count += 1;
            if m.uncertainty > 0.1 * TOLERANCE * m.scale {
                undecided += 1;
                continue;
            }
            worst = worst.max(m.residual / m.scale.max(1e-300));
        }
        Verdict { worst, inconclusive: undecided as f64 / count as f64 }
    }

    /// Every deciding point within the tolerance, and at least 90 % of the points deciding.
    fn assert_holds(&self) {
        eprintln!("{self:?}");
        assert!(self.inconclusive <= 0.1, "the stencil cannot decide at {:.0} % of the points", 100.0 * self.inconclusive);
        assert!(self.worst <= TOLERANCE, "worst relative residual {:e}", self.worst);
    }
}

/// The identity at 200 random points of the box `x ∈ [−span, span]`, θ̂ ∈ [−2, 2], r ∈ [−1, 1].
fn worst<const N: usize, const P: usize, const K: usize, A: AdaptiveSystem<N, P, K>>(system: &A, c: Vec<f64>, span: f64, seed: u64) -> Verdict {
    let mut rng = StdRng::seed_from_u64(seed);
    let z = |x: &[f64], e: &[f64], r: &[f64]| {
        system.errors(&x.try_into().unwrap(), &e.try_into().unwrap(), &r.try_into().unwrap()).to_vec()
    };
    let field = |x: &[f64], e: &[f64], r: &[f64]| {
        let (x, e, r): ([f64; N], [f64; P], [f64; K]) = (x.try_into().unwrap(), e.try_into().unwrap(), r.try_into().unwrap());
        let u = system.control_with(&x, &e, &r);
        let dx = pi_runtime::Plant::dynamics(system, &x, u).to_vec();
        let de = system.estimate_rate(&x, &e, &r).to_vec();
        // r_k' = r_{k+1}; z never uses the last value, whose derivative is left 0.
        let dr = (0..K).map(|k| if k + 1 < K { r[k + 1] } else { 0.0 }).collect();
        (dx, de, dr)
    };
    let l = Loop { z: &z, field: &field, c, gamma: system.adaptation_gains().to_vec(), theta: system.unknowns().to_vec() };
    Verdict::of((0..200).map(|_| {
        let x: Vec<f64> = (0..N).map(|_| rng.random_range(-span..span)).collect();
        let e: Vec<f64> = (0..P).map(|_| rng.random_range(-2.0..2.0)).collect();
        let r: Vec<f64> = (0..K).map(|_| rng.random_range(-1.0..1.0)).collect();
        residual(&l, &x, &e, &r)
    }))
}

fn half(alpha: &[f64]) -> Vec<f64> {
    alpha.iter().map(|a| a / 2.0).collect()
}

// n = 1, p = 1, no reference.
#[pi_system(state = [x1], input = u, gains = alpha, unknown = [a], adaptation = gamma,
            dynamics = [x1.sin() + a * x1 * x1 + (2.0 + x1.cos()) * u])]
pub struct One { pub a: f64, pub alpha: [f64; 1], pub gamma: [f64; 1] }

// n = 2, p = 2, state-dependent ϑ_1, with a reference.
#[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [a, b], adaptation = gamma, reference = r,
            dynamics = [a * x1.powi(2) + (1.5 + x1.sin()) * x2,
                        b * x2 + x1 * x2 + a * x1.cos() + (2.0 + x1.cos()) * u])]
pub struct Two { pub a: f64, pub b: f64, pub alpha: [f64; 2], pub gamma: [f64; 2] }

// n = 3, p = 2, state-dependent ϑ_1, ϑ_2 and λ, with a reference.
#[pi_system(state = [x1, x2, x3], input = u, gains = alpha, unknown = [a, b], adaptation = gamma, reference = r,
            dynamics = [a * x1 + (1.0 + 0.5 * x1.sin()) * x2,
                        x1 * x2 + b * x1.cos() + (1.5 + (x1 * x2).tanh()) * x3,
                        a * x2 * x3 + b + x1 * x3 + (2.0 + x2.sin()) * u])]
pub struct Three { pub a: f64, pub b: f64, pub alpha: [f64; 3], pub gamma: [f64; 2] }

// n = 4, p = 3, no reference; a known parameter k next to the unknowns.
#[pi_system(state = [x1, x2, x3, x4], input = u, gains = alpha, unknown = [a, b, c], adaptation = gamma,
            dynamics = [a * x1.sin() + x2,
                        b * x1 * x2 + (1.0 + 0.3 * x1.cos()) * x3,
                        c * x3 + k * x2 + x4,
                        a * x4 + b * x3.powi(2) + c * x1 + (1.0 + 0.5 * x1 * x1) * u])]
pub struct Four { pub a: f64, pub b: f64, pub c: f64, pub k: f64, pub alpha: [f64; 4], pub gamma: [f64; 3] }

// n = 3, p = 1, no reference: the tuning functions' Σ_{j=2}^{m−1} terms appear from m = 3.
#[pi_system(state = [x1, x2, x3], input = u, gains = alpha, unknown = [a], adaptation = gamma,
            dynamics = [a * x1.powi(2) + x2, a * x2 * x1 + x3, a * x1 * x3 + u])]
pub struct ThreeOne { pub a: f64, pub alpha: [f64; 3], pub gamma: [f64; 1] }

// The manifold form (n = 1 case of the recursion), p = 2, with a reference in Φ.
#[pi_system(state = [x1, x2], input = u, manifold = x2 - r.dot() + lam * (x1 - r), rate = alpha,
            unknown = [a, b], adaptation = gamma, reference = r,
            dynamics = [x2, a * x2 * (x2 * x2 + 1.0).sqrt() + b * x1.sin() + (1.0 + 0.5 * x1.cos()) * u])]
pub struct Slide { pub a: f64, pub b: f64, pub lam: f64, pub alpha: f64, pub gamma: [f64; 2] }

#[test]
fn identity_n1_p1() {
    let s = One { a: 0.8, alpha: [3.0], gamma: [2.0] };
    let w = worst(&s, half(&s.alpha), 2.0, 1);
    w.assert_holds();
}

#[test]
fn identity_n2_p2_reference_state_dependent_coupling() {
    let s = Two { a: -0.6, b: 1.3, alpha: [2.0, 5.0], gamma: [1.5, 0.4] };
    let w = worst(&s, half(&s.alpha), 1.0, 2);
    w.assert_holds();
}

#[test]
fn identity_n3_p2_reference() {
    let s = Three { a: 0.9, b: -1.1, alpha: [2.0, 3.0, 4.0], gamma: [0.7, 1.9] };
    let w = worst(&s, half(&s.alpha), 1.0, 3);
    w.assert_holds();
}

#[test]
fn identity_n3_p1_tuning_cross_terms() {
    let s = ThreeOne { a: 0.5, alpha: [2.0, 2.0, 2.0], gamma: [3.0] };
    let w = worst(&s, half(&s.alpha), 1.0, 4);
    w.assert_holds();
}

#[test]
fn identity_n4_p3() {
    let s = Four { a: 0.4, b: -0.3, c: 0.8, k: 1.2, alpha: [2.0, 3.0, 2.5, 4.0], gamma: [1.0, 0.5, 2.0] };
    let w = worst(&s, half(&s.alpha), 0.8, 5);
    w.assert_holds();
}

#[test]
fn identity_manifold_p2_reference() {
    let s = Slide { a: 0.3, b: -1.2, lam: 2.0, alpha: 3.0, gamma: [0.8, 1.7] };
    let mut c = vec![0.0; 2];
    c[0] = s.alpha / 2.0;
    let w = worst(&s, c, 1.5, 6);
    w.assert_holds();
}

// The n = 2 system of the hand derivation: x1' = x2 + a·x1², x2' = sin x1 + u (ϑ_1 = λ = 1).
#[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [a], adaptation = gamma, reference = r,
            dynamics = [x2 + a * x1 * x1, x1.sin() + u])]
pub struct Hand { pub a: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }

/// Which terms the hand-built law keeps.
#[derive(Clone, Copy)]
struct Terms {
    /// (∂φ_1/∂θ̂)·Γ·τ_2.
    estimate_rate: bool,
    /// −ϑ_1·z_1.
    cross: bool,
}

/// The tuning-function law for `Hand`, derived by hand (c_m = α_m/2, Γ = γ):
/// z_1 = x1 − r0, φ_1 = −c1 z1 − â x1² + r1, τ_1 = x1² z1, z_2 = x2 − φ_1,
/// ∂φ_1/∂x1 = −c1 − 2â x1, w̄_2 = −(∂φ_1/∂x1)·x1², τ_2 = τ_1 + w̄_2 z_2,
/// u = −c2 z2 − z1 − sin x1 − w̄_2 â + (∂φ_1/∂x1)·x2 + c1 r1 + r2 − x1²·γ·τ_2, θ̂' = γ τ_2.
/// Returns (z, u, θ̂').
fn hand(s: &Hand, x: &[f64], est: f64, r: &[f64], terms: Terms) -> ([f64; 2], f64, f64) {
    let (c1, c2, gamma) = (s.alpha[0] / 2.0, s.alpha[1] / 2.0, s.gamma[0]);
    let (x1, x2) = (x[0], x[1]);
    let z1 = x1 - r[0];
    let phi1 = -c1 * z1 - est * x1 * x1 + r[1];
    let z2 = x2 - phi1;
    let dphi_dx1 = -c1 - 2.0 * est * x1;
    let wbar2 = -dphi_dx1 * x1 * x1;
    let tau2 = x1 * x1 * z1 + wbar2 * z2;
    let mut u = -c2 * z2 - x1.sin() - wbar2 * est + dphi_dx1 * x2 + c1 * r[1] + r[2];
    if terms.cross {
        u -= z1;
    }
    if terms.estimate_rate {
        u -= x1 * x1 * gamma * tau2;
    }
    ([z1, z2], u, gamma * tau2)
}

fn hand_worst(s: &Hand, terms: Terms) -> Verdict {
    let z = |x: &[f64], e: &[f64], r: &[f64]| hand(s, x, e[0], r, terms).0.to_vec();
    let field = |x: &[f64], e: &[f64], r: &[f64]| {
        let (_, u, rate) = hand(s, x, e[0], r, terms);
        // The plant as written, with the true a.
        let dx = vec![x[1] + s.a * x[0] * x[0], x[0].sin() + u];
        (dx, vec![rate], vec![r[1], r[2], 0.0])
    };
    let l = Loop { z: &z, field: &field, c: half(&s.alpha), gamma: s.gamma.to_vec(), theta: vec![s.a] };
    let mut rng = StdRng::seed_from_u64(7);
    Verdict::of((0..200).map(|_| {
        let x = [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)];
        let e = [rng.random_range(-2.0..2.0)];
        let r = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        residual(&l, &x, &e, &r)
    }))
}

const HAND: Hand = Hand { a: 0.7, alpha: [2.0, 3.0], gamma: [1.5] };
const ALL: Terms = Terms { estimate_rate: true, cross: true };

#[test]
fn hand_derived_closed_form_n2_matches_the_generated_law() {
    let s = HAND;
    let mut rng = StdRng::seed_from_u64(8);
    for _ in 0..200 {
        let x = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
        let e = [rng.random_range(-2.0..2.0)];
        let r = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        let (z, u, rate) = hand(&s, &x, e[0], &r, ALL);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs() + b.abs());
        assert!(close(s.adaptive_track(&x, &e, &r), u), "u at {x:?}, {e:?}, {r:?}");
        assert!(close(s.tracking_adaptation(&x, &e, &r)[0], rate));
        let gz = s.adaptive_tracking_zeta(&x, &e, &r);
        assert!(close(gz[0], z[0]) && close(gz[1], z[1]));
        // The regulation law is the tracking law at r = 0.
        let (_, u0, rate0) = hand(&s, &x, e[0], &[0.0; 3], ALL);
        assert!(close(s.adaptive_control(&x, &e), u0) && close(s.adaptation(&x, &e)[0], rate0));
    }
}

#[test]
fn hand_derived_law_satisfies_the_identity() {
    hand_worst(&HAND, ALL).assert_holds();
    // And the generated law of the same system.
    worst(&HAND, half(&HAND.alpha), 1.5, 9).assert_holds();
}

#[test]
fn companion_without_the_estimate_rate_term_fails() {
    let w = hand_worst(&HAND, Terms { estimate_rate: false, cross: true });
    eprintln!("{w:?}");
    assert!(w.inconclusive <= 0.1 && w.worst > 1e-2, "a law without (∂φ/∂θ̂)Γτ passed the identity: {w:?}");
}

#[test]
fn companion_without_the_cross_term_fails() {
    let w = hand_worst(&HAND, Terms { estimate_rate: true, cross: false });
    eprintln!("{w:?}");
    assert!(w.inconclusive <= 0.1 && w.worst > 1e-2, "a law without −ϑ_1 z_1 passed the identity: {w:?}");
}


// The n = 3 system of the second hand derivation: x1' = x2 + a·x1², x2' = x3, x3' = u
// (ϑ_1 = ϑ_2 = λ = 1, w = (x1², 0, 0)), where the Σ_{j=2}^{m−1} z_j(∂φ_{j−1}/∂θ̂)Γw̄_m term of the
// tuning functions first appears (m = 3) and is nonzero: z_2·(−x1²)·γ·w̄_3.
#[pi_system(state = [x1, x2, x3], input = u, gains = alpha, unknown = [a], adaptation = gamma,
            dynamics = [x2 + a * x1 * x1, x3, u])]
pub struct HandThree { pub a: f64, pub alpha: [f64; 3], pub gamma: [f64; 1] }

/// The tuning-function law for `HandThree`, derived by hand (c_m = α_m/2, Γ = γ, e = θ̂), every
/// partial derivative written out; `sum_term` keeps z_2(∂φ_1/∂θ̂)Γw̄_3 in u. Returns (z, u, θ̂').
///
/// φ_1 = −c1 x1 − e x1², d1 = ∂φ_1/∂x1 = −c1 − 2e x1, z_2 = x2 − φ_1, w̄_2 = −d1 x1², τ_2 = x1³ + w̄_2 z_2,
/// φ_2 = −c2 z2 − z1 − w̄_2 e + d1 x2 + (∂φ_1/∂θ̂)γτ_2 with ∂φ_1/∂θ̂ = −x1²,
/// z_3 = x3 − φ_2, w̄_3 = −(∂φ_2/∂x1) x1², τ_3 = τ_2 + w̄_3 z_3,
/// u = −c3 z3 − z2 − w̄_3 e + (∂φ_2/∂x1) x2 + (∂φ_2/∂x2) x3 + (∂φ_2/∂θ̂)γτ_3 + z_2(∂φ_1/∂θ̂)γw̄_3.
fn hand_three(s: &HandThree, x: &[f64], e: f64, sum_term: bool) -> ([f64; 3], f64, f64) {
    let (c1, c2, c3, g) = (s.alpha[0] / 2.0, s.alpha[1] / 2.0, s.alpha[2] / 2.0, s.gamma[0]);
    let (x1, x2, x3) = (x[0], x[1], x[2]);
    let z1 = x1;
    let phi1 = -c1 * x1 - e * x1 * x1;
    let d1 = -c1 - 2.0 * e * x1;
    let dphi1_de = -x1 * x1;
    let z2 = x2 - phi1;
    let (dz2_dx1, dz2_de) = (-d1, x1 * x1);
    // w̄_2 = (c1 + 2e x1) x1².
    let wbar2 = -d1 * x1 * x1;
    let (dwbar2_dx1, dwbar2_de) = (2.0 * c1 * x1 + 6.0 * e * x1 * x1, 2.0 * x1.powi(3));
    let tau2 = x1.powi(3) + wbar2 * z2;
    let dtau2_dx1 = 3.0 * x1 * x1 + dwbar2_dx1 * z2 + wbar2 * dz2_dx1;
    let dtau2_dx2 = wbar2;
    let dtau2_de = dwbar2_de * z2 + wbar2 * dz2_de;
    let phi2 = -c2 * z2 - z1 - wbar2 * e + d1 * x2 + dphi1_de * g * tau2;
    // ∂d1/∂x1 = −2e, ∂d1/∂e = −2x1, ∂(∂φ_1/∂θ̂)/∂x1 = −2x1.
    let dphi2_dx1 = -c2 * dz2_dx1 - 1.0 - e * dwbar2_dx1 - 2.0 * e * x2 - 2.0 * x1 * g * tau2 + dphi1_de * g * dtau2_dx1;
    let dphi2_dx2 = -c2 + d1 + dphi1_de * g * dtau2_dx2;
    let dphi2_de = -c2 * dz2_de - wbar2 - e * dwbar2_de - 2.0 * x1 * x2 + dphi1_de * g * dtau2_de;
    let z3 = x3 - phi2;
    let wbar3 = -dphi2_dx1 * x1 * x1;
    let tau3 = tau2 + wbar3 * z3;
    let mut u = -c3 * z3 - z2 - wbar3 * e + dphi2_dx1 * x2 + dphi2_dx2 * x3 + dphi2_de * g * tau3;
    if sum_term {
        u += z2 * dphi1_de * g * wbar3;
    }
    ([z1, z2, z3], u, g * tau3)
}

fn hand_three_worst(s: &HandThree, sum_term: bool) -> Verdict {
    let z = |x: &[f64], e: &[f64], _: &[f64]| hand_three(s, x, e[0], sum_term).0.to_vec();
    let field = |x: &[f64], e: &[f64], _: &[f64]| {
        let (_, u, rate) = hand_three(s, x, e[0], sum_term);
        // The plant as written, with the true a.
        (vec![x[1] + s.a * x[0] * x[0], x[2], u], vec![rate], vec![])
    };
    let l = Loop { z: &z, field: &field, c: half(&s.alpha), gamma: s.gamma.to_vec(), theta: vec![s.a] };
    let mut rng = StdRng::seed_from_u64(17);
    Verdict::of((0..200).map(|_| {
        let x: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let e = [rng.random_range(-2.0..2.0)];
        residual(&l, &x, &e, &[])
    }))
}

const HAND_THREE: HandThree = HandThree { a: 0.6, alpha: [2.0, 3.0, 4.0], gamma: [1.3] };

#[test]
fn hand_derived_closed_form_n3_matches_the_generated_law_and_the_identity() {
    let s = HAND_THREE;
    let mut rng = StdRng::seed_from_u64(18);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs() + b.abs());
    for _ in 0..200 {
        let x: [f64; 3] = core::array::from_fn(|_| rng.random_range(-1.5..1.5));
        let e = [rng.random_range(-2.0..2.0)];
        let (z, u, rate) = hand_three(&s, &x, e[0], true);
        assert!(close(s.adaptive_control(&x, &e), u), "u at {x:?}, {e:?}: {} vs {u}", s.adaptive_control(&x, &e));
        assert!(close(s.adaptation(&x, &e)[0], rate));
        let gz = s.adaptive_zeta(&x, &e);
        assert!((0..3).all(|m| close(gz[m], z[m])));
    }
    hand_three_worst(&s, true).assert_holds();
}

#[test]
fn companion_without_the_sum_over_earlier_levels_fails() {
    // The term is nonzero where the identity is sampled: |z_2(∂φ_1/∂θ̂)γw̄_3| averages O(1).
    let s = HAND_THREE;
    let mut rng = StdRng::seed_from_u64(19);
    let mean_term = (0..200)
        .map(|_| {
            let x: Vec<f64> = (0..3).map(|_| rng.random_range(-1.0..1.0)).collect();
            let e = rng.random_range(-2.0..2.0);
            (hand_three(&s, &x, e, true).1 - hand_three(&s, &x, e, false).1).abs()
        })
        .sum::<f64>()
        / 200.0;
    eprintln!("mean |Σ term| = {mean_term:e}");
    assert!(mean_term > 1e-2);
    let w = hand_three_worst(&s, false);
    eprintln!("{w:?}");
    assert!(w.inconclusive <= 0.1 && w.worst > 1e-2, "a law without Σ_j z_j(∂φ_(j−1)/∂θ̂)Γw̄_m passed the identity: {w:?}");
}
