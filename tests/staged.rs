//! The staged law `plant.law()` against the plant's own `control` and `try_control`, for E1–E3,
//! M1–M7 (`pi_control::paper`) and the 7-state system of tests/theorem1.rs.
//!
//! Tolerance. Staging regroups the same real arithmetic (parameter-only parts precomputed, like
//! terms of the state collected over precomputed coefficients, `x/m` as `x·(1/m)`), so the two
//! laws differ by rounding of their intermediate terms only: a few ulps (≈ 1e-16) of the largest
//! term, which on these samples is within a factor 100 of the largest |u|. The bound is 1e-12 of
//! the largest |u| over the sample; a law from parameters off by one part in 10⁹ exceeds it
//! (`a_law_from_other_parameters_is_detected`), so the check sees errors far below any that
//! matters for control.

use pi_control::paper::{DcMotor, Exa2, MagLev, Slotine, Wheel, M1, M2, M3, M4, M7};
use pi_runtime::simulate::Simulation;
use pi_runtime::{pi_system, ControlError, Controller};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The 7-state system of tests/theorem1.rs (every ϑ_i and λ state dependent, `x7 / c`).
#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + (2.0 + x1.cos()) * x2,
        x1 * x2.sin() + (1.5 + x1.tanh()) * x3,
        x2.atan() * x3 + c * (1 + x3.powi(2)) * x4,
        x3 * x4.cos() + (x4.exp() + 1.0).recip() * 4 * x5,
        (1.0 + x5 * x5).ln() + (1.0 + x4.powi(2)).sqrt() * x6,
        x5.sinh() / (1.0 + x6.cosh()) + x7 / c,
        x6 * x7.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain7 {
    pub c: f64,
    pub alpha: [f64; 7],
}

const SAMPLES: usize = 256;
const TOLERANCE: f64 = 1e-12;

fn states<const N: usize>(seed: u64, low: [f64; N], high: [f64; N]) -> Vec<[f64; N]> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..SAMPLES).map(|_| core::array::from_fn(|i| rng.random_range(low[i]..high[i]))).collect()
}

/// (largest |a(x) − b(x)|, largest |b(x)|) over `xs`; both laws must be finite everywhere.
fn gap<const N: usize>(a: &impl Controller<N>, b: &impl Controller<N>, xs: &[[f64; N]]) -> (f64, f64) {
    xs.iter().fold((0.0f64, 0.0f64), |(gap, scale), x| {
        let (u, v) = (a.control(x), b.control(x));
        assert!(u.is_finite() && v.is_finite(), "non-finite law at {x:?}: {u} vs {v}");
        (gap.max((u - v).abs()), scale.max(v.abs()))
    })
}

fn agree<const N: usize>(name: &str, plant: &impl Controller<N>, law: &impl Controller<N>, xs: &[[f64; N]]) {
    let (gap, scale) = gap(law, plant, xs);
    assert!(scale > 0.0, "{name}: the law is zero on the whole sample");
    eprintln!("{name}: max |staged − unstaged| / max |u| = {:.1e}", gap / scale);
    assert!(gap <= TOLERANCE * scale, "{name}: staged − unstaged = {gap:e}, over {TOLERANCE:e} · max|u| = {scale:e}");
}

/// The two `try_control`s give the same variant (and equation) everywhere in `xs`, and equal
/// values (as in `agree`) where both succeed.
fn errors_agree<const N: usize>(name: &str, plant: &impl Controller<N>, law: &impl Controller<N>, xs: &[[f64; N]]) {
    for x in xs {
        match (plant.try_control(x), law.try_control(x)) {
            (Ok(u), Ok(v)) => assert!((u - v).abs() <= TOLERANCE * u.abs().max(1.0), "{name} at {x:?}: {u} vs {v}"),
            (Err(e), Err(f)) => {
                assert_eq!(std::mem::discriminant(&e), std::mem::discriminant(&f), "{name} at {x:?}: {e:?} vs {f:?}");
                if let (
                    ControlError::SingularCoupling { equation: a, .. },
                    ControlError::SingularCoupling { equation: b, .. },
                ) = (e, f)
                {
                    assert_eq!(a, b, "{name} at {x:?}");
                }
            }
            (p, l) => panic!("{name} at {x:?}: plant {p:?}, staged {l:?}"),
        }
    }
}

/// States where the laws are singular or the input is bad, appended to a regular sample.
fn with_bad<const N: usize>(mut xs: Vec<[f64; N]>, singular: &[[f64; N]]) -> Vec<[f64; N]> {
    xs.extend_from_slice(singular);
    for i in 0..N {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut x = xs[i];
            x[i] = bad;
            xs.push(x);
        }
    }
    xs
}

#[test]
fn theorem1_examples_staged_equal_unstaged() {
    let e1 = Exa2::paper();
    let xs = states(1, [-1.5; 3], [1.5; 3]);
    agree("E1", &e1, &e1.law(), &xs);
    errors_agree("E1", &e1, &e1.law(), &with_bad(xs, &[]));

    for alpha in [[2.0; 3], [3.0, 5.0, 7.0]] {
        let e2 = MagLev { alpha, ..MagLev::paper() };
        let xs = states(2, [-0.5, -0.5, 50.0], [0.5, 0.5, 200.0]);
        agree("E2", &e2, &e2.law(), &xs);
        // λ = 2√x3 vanishes at x3 = 0 and is NaN below.
        errors_agree("E2", &e2, &e2.law(), &with_bad(xs, &[[0.1, 0.2, 0.0], [0.1, 0.2, -1.0], [0.0, 0.0, 1e-20]]));
    }

    for alpha in [[4.0, 6.0, 8.0], [20.0; 3]] {
        let e3 = DcMotor::paper(alpha);
        let xs = states(3, [-2.0; 3], [2.0; 3]);
        agree("E3", &e3, &e3.law(), &xs);
        errors_agree("E3", &e3, &e3.law(), &with_bad(xs, &[]));
    }
}

#[test]
fn chain7_staged_equals_unstaged() {
    let sys = Chain7 { c: 0.8, alpha: [2.0, 3.0, 4.0, 2.5, 3.5, 2.0, 5.0] };
    let xs = states(7, [-1.0; 7], [1.0; 7]);
    agree("chain-7", &sys, &sys.law(), &xs);
    errors_agree("chain-7", &sys, &sys.law(), &with_bad(xs.clone(), &[]));
    // c = 0: ϑ_3 = c·(1 + x3²) vanishes (SingularCoupling, equation 3) and x7/c divides by zero.
    let degenerate = Chain7 { c: 0.0, ..sys };
    errors_agree("chain-7, c = 0", &degenerate, &degenerate.law(), &xs);
    assert!(matches!(degenerate.law().try_control(&xs[0]), Err(ControlError::SingularCoupling { equation: 3, .. })));
}

#[test]
fn manifold_examples_staged_equal_unstaged() {
    let m1 = M1 { theta_a: 0.5, alpha: 4.0 };
    let xs = states(11, [-1.5; 2], [1.5; 2]);
    agree("M1", &m1, &m1.law(), &xs);
    errors_agree("M1", &m1, &m1.law(), &with_bad(xs, &[]));

    let m2 = M2 { a2: 20.0, alpha: 10.0 };
    let xs = states(12, [-1.5; 3], [1.5; 3]);
    agree("M2", &m2, &m2.law(), &xs);
    errors_agree("M2", &m2, &m2.law(), &with_bad(xs, &[]));

    let m3 = M3 { alpha: 6.0 };
    let xs = states(13, [-1.5; 3], [1.5; 3]);
    agree("M3", &m3, &m3.law(), &xs);
    errors_agree("M3", &m3, &m3.law(), &with_bad(xs, &[]));

    let m4 = M4 { a1: 2.0, a2: 10.0, alpha: 20.0 };
    let xs = states(14, [-1.5; 3], [1.5; 3]);
    agree("M4", &m4, &m4.law(), &xs);
    errors_agree("M4", &m4, &m4.law(), &with_bad(xs.clone(), &[]));
    // a2 = 1: L_gΦ = 1 − a2 ≡ 0, a parameter-only singular gain.
    let singular = M4 { a2: 1.0, ..m4 };
    errors_agree("M4, a2 = 1", &singular, &singular.law(), &xs);
    assert!(matches!(singular.law().try_control(&xs[0]), Err(ControlError::SingularManifoldGain { .. })));

    let m5 = Slotine::paper();
    let xs = states(15, [-1.5; 3], [1.5; 3]);
    agree("M5", &m5, &m5.law(), &xs);
    errors_agree("M5", &m5, &m5.law(), &with_bad(xs, &[]));

    let m6 = Wheel { theta_m: 9.0, b: 0.5, k: 1.5, alpha: 2.0 };
    let xs = states(16, [-1.5; 4], [1.5; 4]);
    agree("M6", &m6, &m6.law(), &xs);
    errors_agree("M6", &m6, &m6.law(), &with_bad(xs, &[]));

    let m7 = M7 { alpha: 2.0 };
    let xs = states(17, [-1.5; 2], [1.5; 2]);
    agree("M7", &m7, &m7.law(), &xs);
    errors_agree("M7", &m7, &m7.law(), &with_bad(xs, &[]));
}

#[test]
fn a_law_from_other_parameters_is_detected() {
    // The companion of the checks above: a law one part in 10⁹ off must fail them.
    let e2 = MagLev::paper();
    let off = MagLev { m_b: e2.m_b * (1.0 + 1e-9), ..e2 };
    let xs = states(2, [-0.5, -0.5, 50.0], [0.5, 0.5, 200.0]);
    let (difference, scale) = gap(&off.law(), &e2, &xs);
    assert!(difference > TOLERANCE * scale, "a wrong law passed: {difference:e} vs {scale:e}");
    let result = std::panic::catch_unwind(|| agree("E2 with m_b off", &e2, &off.law(), &xs));
    assert!(result.is_err());

    let e3 = DcMotor::paper([4.0, 6.0, 8.0]);
    let off = DcMotor { theta_a: e3.theta_a * (1.0 + 1e-9), ..e3 };
    let xs = states(3, [-2.0; 3], [2.0; 3]);
    let (difference, scale) = gap(&off.law(), &e3, &xs);
    assert!(difference > TOLERANCE * scale, "a wrong law passed: {difference:e} vs {scale:e}");
}

#[test]
fn the_law_is_a_copy_controller_for_simulation() {
    let e3 = DcMotor::paper([20.0; 3]);
    let law = e3.law();
    let copy = law;
    assert_eq!(copy, law);
    let sim = Simulation::new().dt(1e-4).duration(2.0);
    let staged = sim.run(&e3, &law, [0.5, 0.0, 0.0], |_| {}).expect("staged run");
    let unstaged = sim.run(&e3, &e3, [0.5, 0.0, 0.0], |_| {}).expect("unstaged run");
    let (a, b) = (staged.last.x, unstaged.last.x);
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() <= 1e-9, "{a:?} vs {b:?}");
    }
    assert!(a.iter().all(|v| v.abs() < 1e-3), "did not converge: {a:?}");
}
