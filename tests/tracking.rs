//! The derived tracking laws (`reference = r`, docs/method.md §4) against independent references:
//! - E1: `track` against the tracking law derived by hand from docs/method.md §4 and typed in below;
//!   ST (docs/examples.md): `track` against the corrected closed form of docs/examples.md;
//! - Theorem 1 form (E1–E3, an n = 1 and an n = 6 system): along closed loops driven by a
//!   time-varying reference, d/dt ζ(x(t), r(t)) = A(x) ζ with ζ = `tracking_zeta`;
//! - manifold form (ST): along closed loops, d/dt Φ(x(t), r(t)) = −(α/2) Φ;
//! - each identity check fails on a law with one reference term removed;
//! - `control(x) == track(x, 0)`, `reference_state` has ζ = 0, `try_track` agrees with `track`.
//!
//! Tolerances. Closed forms: as in tests/theorem1.rs, the generated code and the hand form
//! evaluate the same function through different short f64 sequences, so they differ by a few
//! ulps of the largest term: 1e-12 relative to the sum of the magnitudes of the hand form's
//! terms. Identities: a five-point central difference of s ↦ ζ(x + s·f, r(t + s)) (f the
//! closed-loop field at (x, t), r(t + s) the exact reference values) with step h has truncation
//! error h⁴/30·|ζ⁽⁵⁾| and rounding ≈ 1.5·eps·|ζ's terms|/h; with h = 1e-3·min(1, (1 + ‖x‖ +
//! ‖r‖)/‖(f, ṙ)‖) (the point moves by at most 1e-3 of its size, and at most 1 ms of time passes,
//! so a reference of angular frequency ≤ 2 turns by ≤ 2e-3 rad) both stay below 1e-9 of the
//! scale, so 1e-7 is a safe bound, which the laws missing a reference term (residual O(|r_k|),
//! 1e-2 or more) exceed by orders of magnitude.

use pi_control::paper::{DcMotor, Exa2, MagLev, SlotineTracking};
use pi_runtime::{pi_system, PiSystem, Plant, Tracker};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod common;
use common::{assert_close, cube};

/// n = 1: x1 follows r with a state-dependent input gain.
#[pi_system(state = [x], input = u, gains = alpha, reference = r, dynamics = [k * x.sin() + (2 + x.cos()) * u])]
pub struct Scalar1 {
    pub k: f64,
    pub alpha: [f64; 1],
}

/// n = 6, state-dependent couplings ϑ_i and input gain λ, a parameter in a coupling.
#[pi_system(
    state = [x1, x2, x3, x4, x5, x6],
    input = u,
    gains = alpha,
    reference = r,
    dynamics = [
        x1.sin() + (2.0 + x1.cos()) * x2,
        x1 * x2 + (1.5 + x2.tanh()) * x3,
        x3.atan() * x1 + c * x4,
        (x4 * x2).sin() + (1.0 + x3.powi(2)).sqrt() * x5,
        x5.tanh() - x1 * x4 + x6,
        x6 * x1.cos() + (2.0 + x5.sin()) * u,
    ],
)]
pub struct Chain6 {
    pub c: f64,
    pub alpha: [f64; 6],
}

fn rng() -> StdRng {
    StdRng::seed_from_u64(0x7ac4_1e55)
}

/// A sine reference `offset + amplitude·sin(ω t + phase)` and its exact derivatives r_0..r_{K−1}.
#[derive(Clone, Copy, Debug)]
struct Sine {
    amplitude: f64,
    omega: f64,
    phase: f64,
    offset: f64,
}

impl Sine {
    fn random(r: &mut StdRng, amplitude: f64) -> Sine {
        Sine {
            amplitude: r.random_range(0.3..1.0) * amplitude,
            omega: r.random_range(0.5..2.0),
            phase: r.random_range(0.0..6.3),
            offset: r.random_range(-0.5..0.5) * amplitude,
        }
    }
    /// r_1..r_K: the time derivatives of `at`.
    fn rates<const K: usize>(&self, t: f64) -> [f64; K] {
        core::array::from_fn(|k| {
            let angle = self.omega * t + self.phase + (k + 1) as f64 * core::f64::consts::FRAC_PI_2;
            self.amplitude * self.omega.powi(k as i32 + 1) * angle.sin()
        })
    }
    fn at<const K: usize>(&self, t: f64) -> [f64; K] {
        core::array::from_fn(|k| {
            let angle = self.omega * t + self.phase + k as f64 * core::f64::consts::FRAC_PI_2;
            let value = self.amplitude * self.omega.powi(k as i32) * angle.sin();
            if k == 0 {
                value + self.offset
            } else {
                value
            }
        })
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// The five-point derivative of s ↦ value(x + s·f, r(t + s)) at s = 0, with the step of the
/// module doc.
fn along<const N: usize, const K: usize, const M: usize>(
    x: &[f64; N],
    f: &[f64; N],
    t: f64,
    reference: &Sine,
    value: impl Fn(&[f64; N], &[f64; K]) -> [f64; M],
) -> ([f64; M], f64) {
    let r: [f64; K] = reference.at(t);
    let r_dot = reference.rates::<K>(t);
    let speed = (norm(f).powi(2) + norm(&r_dot).powi(2)).sqrt().max(1e-300);
    let h = 1e-3 * ((1.0 + norm(x) + norm(&r)) / speed).min(1.0);
    let at = |s: f64| value(&core::array::from_fn(|i| x[i] + s * f[i]), &reference.at(t + s));
    let (p2, p1, m1, m2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
    (core::array::from_fn(|m| (-p2[m] + 8.0 * p1[m] - 8.0 * m1[m] + m2[m]) / (12.0 * h)), h)
}

/// Largest |d/dt ζ − A(x) ζ| relative to the scale at (x, t) under the tracking law `law`.
fn zeta_residual<const N: usize, const K: usize, S: PiSystem<N> + TrackingZeta<N, K>>(
    sys: &S,
    law: &impl Fn(&[f64; N], &[f64; K]) -> f64,
    x: &[f64; N],
    t: f64,
    reference: &Sine,
) -> f64 {
    let r: [f64; K] = reference.at(t);
    let f = sys.dynamics(x, law(x, &r));
    let (derivative, h) = along(x, &f, t, reference, |x, r| sys.tracking_zeta(x, r));
    let zeta = sys.tracking_zeta(x, &r);
    let a = sys.zeta_matrix(x);
    let mut worst: f64 = 0.0;
    for m in 0..N {
        let a_zeta: f64 = (0..N).map(|k| a[m][k] * zeta[k]).sum();
        let scale = 1.0 + a_zeta.abs() + (0..N).map(|k| (a[m][k] * zeta[k]).abs()).sum::<f64>() + zeta[m].abs() / h * 1e-12;
        worst = worst.max((derivative[m] - a_zeta).abs() / scale);
    }
    worst
}

/// The generated Theorem 1 tracking items, so one checker serves every system.
trait TrackingZeta<const N: usize, const K: usize>: Tracker<N, K> {
    fn tracking_zeta(&self, x: &[f64; N], r: &[f64; K]) -> [f64; N];
    fn tracking_virtual_controls(&self, x: &[f64; N], r: &[f64; K]) -> [f64; N];
    fn reference_state(&self, r: &[f64; K]) -> [f64; N];
}

macro_rules! tracking_zeta {
    ($($ty:ty: $n:literal, $k:literal;)*) => {$(
        impl TrackingZeta<$n, $k> for $ty {
            fn tracking_zeta(&self, x: &[f64; $n], r: &[f64; $k]) -> [f64; $n] { <$ty>::tracking_zeta(self, x, r) }
            fn tracking_virtual_controls(&self, x: &[f64; $n], r: &[f64; $k]) -> [f64; $n] { <$ty>::tracking_virtual_controls(self, x, r) }
            fn reference_state(&self, r: &[f64; $k]) -> [f64; $n] { <$ty>::reference_state(self, r) }
        }
    )*};
}
tracking_zeta! {
    Exa2: 3, 4;
    MagLev: 3, 4;
    DcMotor: 3, 4;
    Scalar1: 1, 2;
    Chain6: 6, 7;
}

/// One classical RK4 step of the closed loop x' = f(x, law(x, r(t))).
fn rk4_step<const N: usize, const K: usize>(
    plant: &impl Plant<N>,
    law: &impl Fn(&[f64; N], &[f64; K]) -> f64,
    reference: &Sine,
    x: &[f64; N],
    t: f64,
    dt: f64,
) -> [f64; N] {
    let field = |x: &[f64; N], t: f64| plant.dynamics(x, law(x, &reference.at(t)));
    let k1 = field(x, t);
    let k2 = field(&core::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]), t + 0.5 * dt);
    let k3 = field(&core::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]), t + 0.5 * dt);
    let k4 = field(&core::array::from_fn(|i| x[i] + dt * k3[i]), t + dt);
    core::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// The worst of `residual(x, t, reference)` every 0.05 s along closed loops of 2 s under
/// `law`, one per `(reference, start)` of `runs`.
fn worst_along_runs<const N: usize, const K: usize>(
    plant: &impl Plant<N>,
    law: &impl Fn(&[f64; N], &[f64; K]) -> f64,
    runs: impl IntoIterator<Item = (Sine, [f64; N])>,
    residual: impl Fn(&[f64; N], f64, &Sine) -> f64,
) -> f64 {
    let mut worst: f64 = 0.0;
    let dt = 1e-3;
    for (reference, start) in runs {
        let mut x = start;
        for step in 0..2000 {
            let t = step as f64 * dt;
            if step % 50 == 0 {
                worst = worst.max(residual(&x, t, &reference));
            }
            x = rk4_step(plant, law, &reference, &x, t, dt);
            assert!(x.iter().all(|v| v.is_finite()), "the closed loop diverged at t = {t}");
        }
    }
    worst
}

/// The worst ζ-identity residual over `runs` closed loops from the desired state perturbed by
/// up to `perturbation`, under `law`.
fn worst_zeta_residual_along_runs<const N: usize, const K: usize, S: PiSystem<N> + TrackingZeta<N, K>>(
    sys: &S,
    law: impl Fn(&[f64; N], &[f64; K]) -> f64,
    amplitude: f64,
    perturbation: [f64; N],
    runs: usize,
) -> f64 {
    let mut r = rng();
    let starts: Vec<(Sine, [f64; N])> = (0..runs)
        .map(|_| {
            let reference = Sine::random(&mut r, amplitude);
            let desired = sys.reference_state(&reference.at(0.0));
            (reference, core::array::from_fn(|i| desired[i] + perturbation[i] * r.random_range(-1.0..1.0)))
        })
        .collect();
    worst_along_runs(sys, &law, starts, |x, t, reference| zeta_residual(sys, &law, x, t, reference))
}

/// Every Theorem 1 tracking check on one system: the identity along closed loops, the
/// consistency of the tracking items, `reference_state`, and `control == track(·, 0)`.
fn check_theorem1<const N: usize, const K: usize, S: PiSystem<N> + TrackingZeta<N, K>>(
    name: &str,
    sys: &S,
    amplitude: f64,
    perturbation: [f64; N],
    sample: impl Fn(&mut StdRng) -> [f64; N],
) {
    assert_eq!(K, N + 1, "{name}: the Theorem 1 law uses r_0..r_n");
    let worst = worst_zeta_residual_along_runs(sys, |x, r| sys.track(x, r), amplitude, perturbation, 4);
    println!("{name}: worst ζ-identity residual along tracking runs {worst:e}");
    assert!(worst <= 1e-7, "{name}: d/dt ζ ≠ A(x)ζ along tracking runs: residual {worst:e}");
    let mut r = rng();
    for _ in 0..200 {
        let x = sample(&mut r);
        let reference = Sine::random(&mut r, amplitude);
        let t = r.random_range(0.0..10.0);
        let res = zeta_residual(sys, &|x, r| sys.track(x, r), &x, t, &reference);
        assert!(res <= 1e-7, "{name}: d/dt ζ ≠ A(x)ζ at x = {x:?}, t = {t}: residual {res:e}");
        let refs: [f64; K] = reference.at(t);
        let (phi, zeta) = (sys.tracking_virtual_controls(&x, &refs), sys.tracking_zeta(&x, &refs));
        assert_eq!(phi[0], refs[0], "{name}: φ_0 = r_0");
        for m in 0..N {
            assert_close(&format!("{name} ζ_{}", m + 1), zeta[m], x[m] - phi[m], 1.0 + x[m].abs() + phi[m].abs(), 1e-15);
        }
        // With r ≡ 0 the tracking items are the regulation ones.
        let zero = [0.0; K];
        let (u, u0) = (sys.control(&x), sys.track(&x, &zero));
        assert_close(&format!("{name} control = track(·, 0)"), u0, u, 1.0 + u.abs(), 1e-13);
        for (m, (a, b)) in sys.tracking_zeta(&x, &zero).iter().zip(sys.zeta(&x)).enumerate() {
            assert_close(&format!("{name} tracking_zeta_{}(·, 0) = zeta", m + 1), *a, b, 1.0 + b.abs() + x[m].abs(), 1e-14);
        }
        assert_eq!(sys.try_track(&x, &refs), Ok(sys.track(&x, &refs)), "{name}: try_track = track");
        // The desired state: ζ = 0 there.
        let desired = sys.reference_state(&refs);
        assert_eq!(desired[0], refs[0]);
        let scale = 1.0 + desired.iter().map(|v| v.abs()).sum::<f64>();
        for (m, z) in sys.tracking_zeta(&desired, &refs).iter().enumerate() {
            assert!(z.abs() <= 1e-13 * scale, "{name}: ζ_{}(x_d) = {z:e}", m + 1);
        }
    }
    let (desired, equilibrium) = (sys.reference_state(&[0.0; K]), sys.equilibrium());
    for m in 0..N {
        assert_close(&format!("{name}: x_d{} at r = 0 = x*", m + 1), desired[m], equilibrium[m], 1.0 + equilibrium[m].abs(), 1e-14);
    }
}

// ---------- E1: the hand-derived tracking law ------------------------------------------------

/// docs/method.md §4 by hand for E1 (x1' = −x1³ + x2, x2' = x3, x3' = u), with k_m = α_m/2 and
/// r = (r0, r1, r2, r3):
///   φ0 = r0,  φ1 = x1³ − k1 (x1 − r0) + r1,
///   φ2 = −k2 (x2 − φ1) + (3x1² − k1)(x2 − x1³) + k1 r1 + r2,
///   L φ2 = [k2 (3x1² − k1) + 6x1 (x2 − x1³) − 3x1² (3x1² − k1)](x2 − x1³) + (3x1² − k1 − k2) x3
///          + k1 k2 r1 + (k1 + k2) r2 + r3,
///   u = −k3 (x3 − φ2) + L φ2.
/// Returns (u, condition scale). `drop_r3` removes the r3 feed-forward (a deliberately wrong law).
fn e1_tracking_law(alpha: [f64; 3], x: [f64; 3], r: [f64; 4], drop_r3: bool) -> (f64, f64) {
    let [k1, k2, k3] = alpha.map(|a| a / 2.0);
    let [x1, x2, x3] = x;
    let [r0, r1, r2, r3] = r;
    let omega1 = x2 - x1.powi(3);
    let phi1 = x1.powi(3) - k1 * (x1 - r0) + r1;
    let phi2 = -k2 * (x2 - phi1) + (3.0 * x1 * x1 - k1) * omega1 + k1 * r1 + r2;
    let dphi2_dx1 = k2 * (3.0 * x1 * x1 - k1) + 6.0 * x1 * omega1 - 3.0 * x1 * x1 * (3.0 * x1 * x1 - k1);
    let dphi2_dx2 = 3.0 * x1 * x1 - k1 - k2;
    let feed_forward = k1 * k2 * r1 + (k1 + k2) * r2 + if drop_r3 { 0.0 } else { r3 };
    let u = -k3 * (x3 - phi2) + dphi2_dx1 * omega1 + dphi2_dx2 * x3 + feed_forward;
    let scale = (k3 * x3).abs()
        + (k3 * phi2).abs()
        + (dphi2_dx1 * omega1).abs()
        + (dphi2_dx2 * x3).abs()
        + (k1 * k2 * r1).abs()
        + ((k1 + k2) * r2).abs()
        + r3.abs()
        + k3 * (x1.powi(3).abs() + (k1 * (x1 - r0)).abs() + r1.abs() + (k2 * x2).abs() + r2.abs());
    (u, scale)
}

#[test]
fn e1_track_matches_hand_derived_law() {
    let mut r = rng();
    for _ in 0..300 {
        let alpha = cube(&mut r, 0.1, 20.0);
        let x = cube(&mut r, -3.0, 3.0);
        let refs = cube(&mut r, -3.0, 3.0);
        let sys = Exa2 { alpha };
        let (want, scale) = e1_tracking_law(alpha, x, refs, false);
        assert_close("E1 track", sys.track(&x, &refs), want, scale, 1e-12);
        // φ_1 and the desired x2 by hand: x_d = (r0, φ1(x_d, r), …) with φ1(x_d) = r0³ + r1.
        let [k1, _, _] = alpha.map(|a| a / 2.0);
        let phi1 = x[0].powi(3) - k1 * (x[0] - refs[0]) + refs[1];
        let phi1_scale = 1.0 + x[0].abs().powi(3) + (k1 * x[0]).abs() + (k1 * refs[0]).abs() + refs[1].abs();
        assert_close("E1 φ1", sys.tracking_virtual_controls(&x, &refs)[1], phi1, phi1_scale, 1e-14);
        let desired = sys.reference_state(&refs);
        assert_close("E1 x_d2", desired[1], refs[0].powi(3) + refs[1], 1.0 + refs[0].abs().powi(3) + refs[1].abs(), 1e-14);
    }
    assert_eq!(Exa2::REFERENCE_ORDER, 3);
}

#[test]
fn e1_hand_law_check_detects_a_missing_reference_term() {
    // The comparison above fails for the law without r3 ...
    let alpha = [12.0, 12.0, 4.0];
    let (x, refs) = ([0.3, -0.2, 0.5], [0.1, 0.4, -0.7, 1.3]);
    let (wrong, scale) = e1_tracking_law(alpha, x, refs, true);
    let got = Exa2 { alpha }.track(&x, &refs);
    assert!((got - wrong).abs() > 1e-3 * scale, "the closed-form check cannot tell a missing r3 term");
}

// ---------- Theorem 1 form: ζ' = A(x) ζ along tracking runs ----------------------------------

#[test]
fn e1_tracking_closed_loop_identity() {
    let sys = Exa2::paper();
    check_theorem1("E1", &sys, 1.0, [0.5; 3], |r| core::array::from_fn(|_| r.random_range(-2.0..2.0)));
}

#[test]
fn e1_identity_check_detects_a_missing_reference_term() {
    // The hand law is right (it passes), and the same law without its r3 term fails.
    let sys = Exa2::paper();
    let right = worst_zeta_residual_along_runs(&sys, |x, r| e1_tracking_law(sys.alpha, *x, *r, false).0, 1.0, [0.5; 3], 2);
    assert!(right <= 1e-7, "the hand law fails the identity: {right:e}");
    let wrong = worst_zeta_residual_along_runs(&sys, |x, r| e1_tracking_law(sys.alpha, *x, *r, true).0, 1.0, [0.5; 3], 2);
    println!("E1 ζ identity: hand law {right:e}, without r3 {wrong:e}");
    assert!(wrong > 1e-2, "the identity check cannot tell a missing r3 term: residual {wrong:e}");
}

#[test]
fn e2_tracking_closed_loop_identity() {
    // A position profile of 0.1 around 0: x3 stays near 2 c_c m_b g > 0 (λ = 2√x3).
    let sys = MagLev { alpha: [2.0, 3.0, 5.0], ..MagLev::paper() };
    check_theorem1("E2", &sys, 0.1, [0.02, 0.1, 2.0], |r| {
        [r.random_range(-1.0..1.0), r.random_range(-5.0..5.0), r.random_range(1.0..300.0)]
    });
}

#[test]
fn e3_tracking_closed_loop_identity() {
    let sys = DcMotor::paper([10.0, 20.0, 30.0]);
    check_theorem1("E3", &sys, 1.0, [0.2, 0.5, 2.0], |r| {
        [r.random_range(-3.0..3.0), r.random_range(-10.0..10.0), r.random_range(-50.0..50.0)]
    });
}

#[test]
fn scalar_system_tracking_closed_loop_identity() {
    let sys = Scalar1 { k: 0.8, alpha: [3.0] };
    check_theorem1("n = 1", &sys, 1.0, [0.5], |r| [r.random_range(-3.0..3.0)]);
    assert_eq!(Scalar1::REFERENCE_ORDER, 1);
}

#[test]
fn six_state_system_tracking_closed_loop_identity() {
    let sys = Chain6 { c: 1.3, alpha: [4.0, 5.0, 6.0, 7.0, 8.0, 9.0] };
    check_theorem1("n = 6", &sys, 0.5, [0.05; 6], |r| core::array::from_fn(|_| r.random_range(-1.0..1.0)));
    assert_eq!(Chain6::REFERENCE_ORDER, 6);
}

// ---------- manifold form: Φ' = −(α/2)Φ for ST -------------------------------------------------

/// docs/examples.md ST, corrected:
/// `u = −[tanh x2 − θc x3 − θd x1² + (α1 + 2x1)(x3 − θa x1) + α2(θb x1² + x2) − (α1 + θa) ẋd − ẍd + (α/2)Φ]`
/// with `Φ = x3 − θa xd − ẋd + α1(x1 − xd) + x1² − α2 x2`. `printed` drops the reference terms
/// `−(α1 + θa) ẋd − ẍd`, which is the paper's printed (trackinglaw). Returns (u, condition scale).
fn st_law(p: &SlotineTracking, x: [f64; 3], r: [f64; 3], printed: bool) -> (f64, f64) {
    let [x1, x2, x3] = x;
    let [xd, xd1, xd2] = r;
    let phi = x3 - p.theta_a * xd - xd1 + p.a1 * (x1 - xd) + x1 * x1 - p.a2 * x2;
    let terms = [
        x2.tanh(),
        -p.theta_c * x3,
        -p.theta_d * x1 * x1,
        (p.a1 + 2.0 * x1) * (x3 - p.theta_a * x1),
        p.a2 * (p.theta_b * x1 * x1 + x2),
        if printed { 0.0 } else { -(p.a1 + p.theta_a) * xd1 },
        if printed { 0.0 } else { -xd2 },
        p.alpha / 2.0 * phi,
    ];
    let phi_scale = x3.abs() + (p.theta_a * xd).abs() + xd1.abs() + (p.a1 * x1).abs() + (p.a1 * xd).abs() + x1 * x1 + (p.a2 * x2).abs();
    (-terms.iter().sum::<f64>(), terms.iter().map(|t| t.abs()).sum::<f64>() + p.alpha / 2.0 * phi_scale)
}

/// Largest |dΦ/dt + (α/2)Φ| relative to the scale at (x, t) under `law`.
fn phi_residual(p: &SlotineTracking, law: &impl Fn(&[f64; 3], &[f64; 3]) -> f64, x: &[f64; 3], t: f64, reference: &Sine) -> f64 {
    let r: [f64; 3] = reference.at(t);
    let f = p.dynamics(x, law(x, &r));
    let (derivative, h) = along(x, &f, t, reference, |x, r| [p.tracking_manifold(x, r)]);
    let phi = p.tracking_manifold(x, &r);
    let want = -p.alpha / 2.0 * phi;
    let gradient_scale = norm(&p.manifold_gradient(x)) * norm(&f) + (p.a1 + p.theta_a.abs()) * norm(&r) * reference.omega + phi.abs() / h * 1e-12;
    (derivative[0] - want).abs() / (1.0 + want.abs() + gradient_scale)
}

/// The worst Φ-identity residual over closed loops of 2 s from (0.5, −0.5, −0.2) with
/// x1d = sin t (docs/examples.md ST) and from random starts and references, under `law`.
fn worst_phi_residual_along_runs(p: &SlotineTracking, law: impl Fn(&[f64; 3], &[f64; 3]) -> f64) -> f64 {
    let mut r = rng();
    let mut runs = vec![(Sine { amplitude: 1.0, omega: 1.0, phase: 0.0, offset: 0.0 }, [0.5, -0.5, -0.2])];
    runs.extend((0..3).map(|_| (Sine::random(&mut r, 1.0), core::array::from_fn(|_| r.random_range(-1.0..1.0)))));
    worst_along_runs(p, &law, runs, |x, t, reference| phi_residual(p, &law, x, t, reference))
}

#[test]
fn st_track_matches_the_corrected_closed_form() {
    let mut r = rng();
    for a1 in [10.0, 100.0, 200.0] {
        let p = SlotineTracking::paper(a1);
        for _ in 0..200 {
            let x: [f64; 3] = core::array::from_fn(|_| r.random_range(-3.0..3.0));
            let refs: [f64; 3] = core::array::from_fn(|_| r.random_range(-3.0..3.0));
            let (want, scale) = st_law(&p, x, refs, false);
            assert_close("ST track", p.track(&x, &refs), want, scale, 1e-12);
            assert_eq!(p.try_track(&x, &refs), Ok(p.track(&x, &refs)));
            // The regulation items are the tracking ones at r = 0.
            assert_close("ST control = track(·, 0)", p.track(&x, &[0.0; 3]), p.control(&x), 1.0 + p.control(&x).abs(), 1e-13);
            let phi = p.manifold(&x);
            assert_close("ST Φ(·, 0) = manifold", p.tracking_manifold(&x, &[0.0; 3]), phi, 1.0 + phi.abs() + p.a1 * x[0].abs() + x[2].abs(), 1e-14);
        }
    }
    assert_eq!(SlotineTracking::REFERENCE_ORDER, 2, "Φ uses xd' so the law uses xd''");
}

#[test]
fn st_tracking_manifold_decays_at_rate_alpha_half() {
    for a1 in [10.0, 200.0] {
        let p = SlotineTracking::paper(a1);
        let worst = worst_phi_residual_along_runs(&p, |x, r| p.track(x, r));
        println!("ST α1 = {a1}: worst Φ-identity residual along tracking runs {worst:e}");
        assert!(worst <= 1e-7, "ST α1 = {a1}: dΦ/dt ≠ −(α/2)Φ along tracking runs: residual {worst:e}");
    }
}

#[test]
fn st_identity_check_detects_the_printed_law() {
    // The corrected closed form passes; the paper's printed law (reference terms missing) fails.
    let p = SlotineTracking::paper(10.0);
    let right = worst_phi_residual_along_runs(&p, |x, r| st_law(&p, *x, *r, false).0);
    assert!(right <= 1e-7, "the corrected ST law fails the identity: {right:e}");
    let printed = worst_phi_residual_along_runs(&p, |x, r| st_law(&p, *x, *r, true).0);
    println!("ST Φ identity: corrected law {right:e}, printed law {printed:e}");
    assert!(printed > 1e-2, "the identity check cannot tell the printed law: residual {printed:e}");
}

// ---------- op counts ------------------------------------------------------------------------

/// The cost of tracking, printed for the record (`cargo test --test tracking -- --nocapture`):
/// `track` against `control` for E1–E3, ST and chain-9 (docs/method.md §3). Bounded so that tracking
/// costs no more growth than regulation: the extra reference terms are a small multiple.
#[test]
fn track_costs_a_small_multiple_of_control() {
    let chain9 = {
        let n = 9;
        let mut eqs = vec!["-x1.powi(3) + x2".to_string()];
        eqs.extend((2..n).map(|i| format!("x{} * x{i}.sin() + x{}", i - 1, i + 1)));
        eqs.push(format!("x{} * x{n}.sin() + (2.0 + x1.cos()) * u", n - 1));
        let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        (format!("state = [{}], input = u, gains = alpha, reference = r, dynamics = [{}]", states.join(", "), eqs.join(", ")), "pub struct Chain9 { pub alpha: [f64; 9] }".to_string())
    };
    let systems = [
        ("E1", "state = [x1, x2, x3], input = u, gains = alpha, reference = r, dynamics = [-x1.powi(3) + x2, x3, u]".to_string(), "pub struct E1 { pub alpha: [f64; 3] }".to_string()),
        ("E2", "state = [x1, x2, x3], input = u, gains = alpha, reference = r, dynamics = [x2 / m_b, x3 / (2.0 * c_c) - m_b * g, -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u]".to_string(), "pub struct E2 { pub m_b: f64, pub g: f64, pub r_c: f64, pub c_c: f64, pub alpha: [f64; 3] }".to_string()),
        ("E3", "state = [x1, x2, x3], input = u, gains = alpha, reference = r, dynamics = [x2, x3 - theta_a * x1.sin() - theta_b * x2, -theta_c * x2 - theta_d * x3 + u]".to_string(), "pub struct E3 { pub theta_a: f64, pub theta_b: f64, pub theta_c: f64, pub theta_d: f64, pub alpha: [f64; 3] }".to_string()),
        ("ST", "state = [x1, x2, x3], input = u, reference = xd, manifold = x3 - theta_a * xd - xd.dot() + a1 * (x1 - xd) + x1 * x1 - a2 * x2, rate = alpha, dynamics = [x3 - theta_a * x1, -theta_b * x1 * x1 - x2, x2.tanh() - theta_c * x3 - theta_d * x1 * x1 + u]".to_string(), "pub struct St { pub theta_a: f64, pub theta_b: f64, pub theta_c: f64, pub theta_d: f64, pub a1: f64, pub a2: f64, pub alpha: f64 }".to_string()),
        ("chain-9", chain9.0, chain9.1),
    ];
    for (name, attr, item) in systems {
        let d = pi_codegen::Derivation::from_tokens(attr.parse().unwrap(), item.parse().unwrap()).unwrap();
        let (control, track) = (d.control_op_count(), d.track_op_count().expect("a reference gives a track op count"));
        println!("{name}: control {control} ops, track {track} ops ({:.2}×)", track as f64 / control as f64);
        assert!(track >= control && track <= 3 * control + 20, "{name}: track {track} ops vs control {control}");
    }
}
