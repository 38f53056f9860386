//! The manifold design (docs/method.md §2) against independent references: the paper's closed forms
//! for M1, M2, M5, M6 (marked correct in docs/examples.md) at 300 random points, and for all of
//! M1–M7 the defining identity Φ' = −(α/2)Φ along the closed loop, with Φ' taken by a
//! five-point central difference of `manifold` along the closed-loop field (not from the
//! generated gradient). Tolerances as in tests/theorem1.rs: closed forms 1e-12 relative to the
//! reference's condition scale; the stencil identity 1e-7 (truncation and rounding ≤ 1e-9 there).

use pi_control::paper::{Slotine, Wheel, M1, M2, M3, M4, M7};
use pi_runtime::ManifoldSystem;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod common;
use common::{assert_close, cube};

fn rng() -> StdRng {
    StdRng::seed_from_u64(0x3a71_f01d)
}

#[test]
fn m1_matches_paper() {
    let mut r = rng();
    for _ in 0..300 {
        let s = M1 { theta_a: r.random_range(-3.0..3.0), alpha: r.random_range(0.1..30.0) };
        let [x1, x2]: [f64; 2] = cube(&mut r, -2.0, 2.0);
        let terms = [-0.5 * (s.alpha - 4.0) * x1 * x1, -(s.alpha / 2.0) * x2, -2.0 * s.theta_a * x1.powi(4) * x2];
        let scale = terms.iter().map(|t| t.abs()).sum::<f64>() + s.alpha * x1 * x1;
        assert_close("M1 u", s.control(&[x1, x2]), terms.iter().sum(), scale, 1e-12);
    }
}

#[test]
fn m2_matches_hand_derived_law() {
    let mut r = rng();
    for i in 0..300 {
        let s = if i == 0 { M2 { a2: 20.0, alpha: 10.0 } } else { M2 { a2: r.random_range(0.1..30.0), alpha: r.random_range(0.1..30.0) } };
        let x: [f64; 3] = core::array::from_fn(|_| r.random_range(-2.0..2.0));
        let [x1, x2, x3] = x;
        let c = 1.0 + s.a2 / 2.0;
        let phi = x1 + c * x2 + x3;
        let terms = [-(-x1 + x1 * x1 + x1 * x2), -c * x3, -(s.alpha / 2.0) * phi];
        let scale = x1.abs() + x1 * x1 + (x1 * x2).abs() + (c * x3).abs() + s.alpha / 2.0 * (x1.abs() + (c * x2).abs() + x3.abs());
        assert_close("M2 u", s.control(&x), terms.iter().sum(), scale, 1e-12);
    }
}

fn slotine_nominal() -> Slotine {
    Slotine::paper()
}

#[test]
fn m5_matches_paper() {
    let mut r = rng();
    for i in 0..300 {
        let s = if i == 0 {
            slotine_nominal()
        } else {
            Slotine {
                theta_a: r.random_range(-5.0..5.0), theta_b: r.random_range(-5.0..5.0),
                theta_c: r.random_range(-5.0..5.0), theta_d: r.random_range(-5.0..5.0),
                a1: r.random_range(0.1..20.0), a2: r.random_range(0.01..2.0), alpha: r.random_range(0.1..40.0),
            }
        };
        let x: [f64; 3] = core::array::from_fn(|_| r.random_range(-2.0..2.0));
        let [x1, x2, x3] = x;
        let phi = s.a1 * x1 + x3 + x1 * x1 - s.a2 * x2;
        let lie_f = (s.a1 + 2.0 * x1) * (x3 - s.theta_a * x1) - s.a2 * (-s.theta_b * x1 * x1 - x2) + x2.tanh()
            - s.theta_c * x3 - s.theta_d * x1 * x1;
        let want = -(lie_f + s.alpha / 2.0 * phi);
        let scale = (s.a1 + 2.0 * x1.abs()) * (x3.abs() + (s.theta_a * x1).abs()) + s.a2 * ((s.theta_b * x1 * x1).abs() + x2.abs())
            + 1.0 + (s.theta_c * x3).abs() + (s.theta_d * x1 * x1).abs()
            + s.alpha / 2.0 * ((s.a1 * x1).abs() + x3.abs() + x1 * x1 + (s.a2 * x2).abs());
        assert_close("M5 u", s.control(&x), want, scale, 1e-12);
    }
}

#[test]
fn m6_matches_paper() {
    let mut r = rng();
    for _ in 0..300 {
        let s = Wheel { theta_m: r.random_range(0.1..50.0), b: r.random_range(0.1..5.0), k: r.random_range(0.1..5.0), alpha: r.random_range(0.1..30.0) };
        let x: [f64; 4] = core::array::from_fn(|_| r.random_range(-3.0..3.0));
        let [x1, x2, x3, x4] = x;
        let phi = x2 - s.k * x1 + x4 - s.k * x3;
        let want = -(x4 - s.k * x3 - s.k * s.theta_m * x1.sin() + s.alpha / 2.0 * phi) / (1.0 + s.k * s.b);
        let scale = (x4.abs() + (s.k * x3).abs() + (s.k * s.theta_m).abs()
            + s.alpha / 2.0 * (x2.abs() + (s.k * x1).abs() + x4.abs() + (s.k * x3).abs()))
            / (1.0 + s.k * s.b);
        assert_close("M6 u", s.control(&x), want, scale, 1e-12);
    }
}

/// Largest relative |Φ' + (α/2)Φ| over samples, Φ' by a stencil along the closed loop.
fn identity<const N: usize, S: ManifoldSystem<N>>(name: &str, s: &S, alpha: f64, sample: impl Fn(&mut StdRng) -> [f64; N]) {
    let mut r = rng();
    for _ in 0..200 {
        let x = sample(&mut r);
        let f = s.dynamics(&x, s.control(&x));
        let norm_x = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm_f = f.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
        let h = 1e-3 * (1.0 + norm_x) / norm_f;
        let at = |t: f64| s.manifold(&core::array::from_fn(|i| x[i] + t * f[i]));
        let derivative = (-at(2.0 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2.0 * h)) / (12.0 * h);
        let phi = s.manifold(&x);
        let want = -alpha / 2.0 * phi;
        let grad = s.manifold_gradient(&x);
        let scale = 1.0 + want.abs() + grad.iter().zip(&f).map(|(g, f)| (g * f).abs()).sum::<f64>();
        assert!((derivative - want).abs() <= 1e-7 * scale, "{name}: Φ' = {derivative}, −(α/2)Φ = {want} at {x:?}");
        // The other generated objects, against their definitions.
        assert_eq!(s.passive_output(&x), phi);
        assert_close(&format!("{name} storage"), s.storage(&x), 0.5 * phi * phi, 0.5 * phi * phi + 1e-300, 1e-15);
        let metric = s.metric(&x);
        for i in 0..N {
            for j in 0..N {
                assert_eq!(metric[i][j], grad[i] * grad[j]);
            }
        }
        assert_eq!(s.try_control(&x), Ok(s.control(&x)));
    }
}

#[test]
fn phi_decays_at_rate_alpha_over_two_for_m1_to_m7() {
    fn cube<const N: usize>(lo: f64, hi: f64) -> impl Fn(&mut StdRng) -> [f64; N] {
        move |r| core::array::from_fn(|_| r.random_range(lo..hi))
    }
    identity("M1", &M1 { theta_a: 0.7, alpha: 3.0 }, 3.0, cube(-2.0, 2.0));
    identity("M2", &M2 { a2: 20.0, alpha: 10.0 }, 10.0, cube(-2.0, 2.0));
    identity("M3", &M3 { alpha: 4.0 }, 4.0, cube(-2.0, 2.0));
    identity("M4", &M4 { a1: 2.0, a2: 10.0, alpha: 20.0 }, 20.0, cube(-9.0, 9.0));
    identity("M5", &slotine_nominal(), 20.0, cube(-2.0, 2.0));
    identity("M6", &Wheel { theta_m: 9.81, b: 1.5, k: 0.7, alpha: 2.0 }, 2.0, cube(-3.0, 3.0));
    identity("M7", &M7 { alpha: 1.0 }, 1.0, cube(-2.0, 2.0));
}

#[test]
fn gradient_matches_central_differences() {
    let s = slotine_nominal();
    let x = [0.5, -0.5, -0.2];
    let grad = s.manifold_gradient(&x);
    for i in 0..3 {
        let h = 1e-5;
        let mut p = x;
        let mut m = x;
        p[i] += h;
        m[i] -= h;
        let numeric = (s.manifold(&p) - s.manifold(&m)) / (2.0 * h);
        assert_close("∇Φ", grad[i], numeric, 1.0 + numeric.abs(), 1e-8);
    }
}

#[test]
fn try_control_reports_a_vanishing_input_gain() {
    use pi_runtime::ControlError;
    // M7: L_gΦ = 1 + x2² never vanishes; M6 with k·b = −1 makes L_gΦ ≡ 0 numerically.
    let s = Wheel { theta_m: 9.81, b: -1.0, k: 1.0, alpha: 2.0 };
    assert!(matches!(s.try_control(&[0.1, 0.2, 0.3, 0.4]), Err(ControlError::SingularManifoldGain { .. })));
    let m7 = M7 { alpha: 1.0 };
    assert_eq!(m7.try_control(&[f64::NAN, 0.0]), Err(ControlError::NonFiniteState { index: 0 }));
}
