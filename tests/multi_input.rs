//! The several-input design (docs/method.md §8) against independent references: the 2-link
//! arm's law is the computed-torque law written out by hand here, and Ψ' = AΨ holds along the
//! closed loop by a central-difference stencil in time, for several systems; each check has a
//! companion that must fail.

use pi_runtime::check::{Decision, Verdict};
use pi_control::multi_input::{computed_torque, Arm2};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn arm() -> Arm2 {
    Arm2 { m1: 1.3, m2: 0.8, l1: 0.9, l2: 0.7, g: 9.81, alpha: [3.0, 5.0, 2.0, 7.0] }
}

fn random_state(rng: &mut StdRng) -> [f64; 4] {
    [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0), rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)]
}

fn random_reference(rng: &mut StdRng) -> [[f64; 3]; 2] {
    std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)))
}

fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

#[test]
fn the_arms_law_is_the_computed_torque_law() {
    let p = arm();
    assert_eq!(Arm2::RELATIVE_DEGREES, [2, 2]);
    assert_eq!(Arm2::REFERENCE_ORDER, 2);
    let mut rng = StdRng::seed_from_u64(19);
    let mut worst = 0.0f64;
    for _ in 0..500 {
        let x = random_state(&mut rng);
        let r = random_reference(&mut rng);
        let want = computed_torque(&p, &x, &r);
        worst = worst.max(relative_gap(&p.track(&x, &r), &want));
        worst = worst.max(relative_gap(&p.try_track(&x, &r).unwrap(), &want));
        worst = worst.max(relative_gap(&p.law().track(&x, &r), &want));
        // `control` is the set point q = 0.
        worst = worst.max(relative_gap(&p.control(&x), &computed_torque(&p, &x, &[[0.0; 3]; 2])));
        worst = worst.max(relative_gap(&p.law().control(&x), &computed_torque(&p, &x, &[[0.0; 3]; 2])));
    }
    println!("arm vs computed torque: worst relative gap {worst:.2e}");
    assert!(worst <= 1e-12, "worst relative gap {worst:e}");
}

#[test]
fn a_computed_torque_law_with_other_gains_is_told_apart() {
    // Companion: the same comparison with one gain off by 1 % must fail.
    let p = arm();
    let mut wrong = arm();
    wrong.alpha[1] *= 1.01;
    let mut rng = StdRng::seed_from_u64(20);
    let x = random_state(&mut rng);
    let r = random_reference(&mut rng);
    let gap = relative_gap(&p.track(&x, &r), &computed_torque(&wrong, &x, &r));
    assert!(gap > 1e-6, "a 1 % gain error went unnoticed: {gap:e}");
}

#[test]
fn the_decoupling_matrix_is_the_inverse_inertia() {
    // D = M(q)⁻¹ for Φ = q − r: D·M = I.
    let p = arm();
    let mut rng = StdRng::seed_from_u64(21);
    for _ in 0..100 {
        let x = random_state(&mut rng);
        let d = p.decoupling_matrix(&x);
        let c2 = x[1].cos();
        let m11 = (p.m1 + p.m2) * p.l1 * p.l1 + p.m2 * p.l2 * p.l2 + 2.0 * p.m2 * p.l1 * p.l2 * c2;
        let m12 = p.m2 * p.l2 * p.l2 + p.m2 * p.l1 * p.l2 * c2;
        let m22 = p.m2 * p.l2 * p.l2;
        let product = [
            [d[0][0] * m11 + d[0][1] * m12, d[0][0] * m12 + d[0][1] * m22],
            [d[1][0] * m11 + d[1][1] * m12, d[1][0] * m12 + d[1][1] * m22],
        ];
        let identity = [1.0, 0.0, 0.0, 1.0];
        let flat = [product[0][0], product[0][1], product[1][0], product[1][1]];
        assert!(relative_gap(&flat, &identity) < 1e-12, "{product:?}");
        let det = d[0][0] * d[1][1] - d[0][1] * d[1][0];
        assert!((p.decoupling_determinant(&x) - det).abs() <= 1e-12 * det.abs());
    }
}

/// The largest gap between the central-difference time derivative of Ψ along the closed loop
/// and AΨ, relative to 1 + |AΨ|, at `states` with their reference values.
/// `flow(x, r)` gives (x', r'); `psi(x, r)` the manifolds; `a_psi(x, r)` AΨ.
fn stencil_gap<X: Copy, R: Copy>(
    samples: &[(X, R)],
    step: &dyn Fn(&X, &R, f64) -> (X, R),
    psi: &dyn Fn(&X, &R) -> Vec<f64>,
    a_psi: &dyn Fn(&X, &R) -> Vec<f64>,
) -> f64 {
    let h = 1e-5;
    let mut worst = 0.0f64;
    for (x, r) in samples {
        let (xp, rp) = step(x, r, h);
        let (xm, rm) = step(x, r, -h);
        let (forward, backward) = (psi(&xp, &rp), psi(&xm, &rm));
        let rate: Vec<f64> = forward.iter().zip(&backward).map(|(f, b)| (f - b) / (2.0 * h)).collect();
        let want = a_psi(x, r);
        let scale = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let gap = rate.iter().zip(&want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        worst = worst.max(gap / scale);
    }
    worst
}

fn times(a: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
    a.iter().map(|row| row.iter().zip(v).map(|(x, y)| x * y).sum()).collect()
}

/// `x ± h·x'` and `r ± h·r'` with `r_(l,k)' = r_(l,k+1)` (the top derivative's rate is `jerk`):
/// one Euler step of the flow each way, which the central difference needs.
fn moved<const N: usize, const K: usize, const L: usize>(x: &[f64; N], dx: &[f64; N], r: &[[f64; K]; L], jerk: f64, h: f64) -> ([f64; N], [[f64; K]; L]) {
    let x = std::array::from_fn(|i| x[i] + h * dx[i]);
    let r = std::array::from_fn(|l| std::array::from_fn(|k| r[l][k] + h * if k + 1 < K { r[l][k + 1] } else { jerk }));
    (x, r)
}

/// The reference values with every derivative zeroed.
fn frozen<const K: usize, const L: usize>(r: &[[f64; K]; L]) -> [[f64; K]; L] {
    std::array::from_fn(|l| std::array::from_fn(|k| if k == 0 { r[l][0] } else { 0.0 }))
}

/// Ψ' = AΨ by stencil for one generated system: the closed loop under `track`, and the two
/// companions that must fail, a wrong rate in A and a law that drops the ∂_t terms (it is given
/// the reference with its derivatives zeroed while the reference moves).
macro_rules! closed_loop_identity {
    ($system:expr, $wrong:expr, $samples:expr) => {{
        let s = $system;
        let wrong = $wrong;
        let samples = $samples;
        let a = |p: &_| -> Vec<Vec<f64>> { pi_runtime::multi_input::MultiInputSystem::manifold_matrix(p).iter().map(|row: &[f64; _]| row.to_vec()).collect() };
        let a_true = a(&s);
        let a_wrong = a(&wrong);
        let psi = |x: &_, r: &_| s.tracking_manifolds(x, r).to_vec();
        let exact = |x: &_, r: &_, h: f64| moved(x, &s.dynamics(x, &s.track(x, r)), r, 0.37, h);
        let static_reference = |x: &_, r: &_, h: f64| moved(x, &s.dynamics(x, &s.track(x, &frozen(r))), r, 0.37, h);
        let right = stencil_gap(&samples, &exact, &psi, &|x, r| times(&a_true, &psi(x, r)));
        let wrong_rate = stencil_gap(&samples, &exact, &psi, &|x, r| times(&a_wrong, &psi(x, r)));
        let dropped = stencil_gap(&samples, &static_reference, &psi, &|x, r| times(&a_true, &psi(x, r)));
        (right, wrong_rate, dropped)
    }};
}

fn report(name: &str, (right, wrong_rate, dropped): (f64, f64, f64)) {
    println!("{name}: Ψ' − AΨ {right:.1e}; with a wrong rate {wrong_rate:.1e}; with ∂_t dropped {dropped:.1e}");
    // Central differences with h = 1e-5: truncation ~h²·Ψ''' and rounding ~1e-16/h, both far
    // below 1e-6 at these moderate states; the companions are off by O(1).
    assert!(right <= 1e-6, "{name}: Ψ' ≠ AΨ by {right:e}");
    assert!(wrong_rate > 1e-3, "{name}: a wrong rate passed ({wrong_rate:e})");
    assert!(dropped > 1e-3, "{name}: a law without ∂_t passed ({dropped:e})");
}

#[test]
fn psi_obeys_a_psi_along_the_closed_loop_for_the_arm() {
    let mut rng = StdRng::seed_from_u64(22);
    let samples: Vec<_> = (0..200).map(|_| (random_state(&mut rng), random_reference(&mut rng))).collect();
    let mut wrong = arm();
    wrong.alpha[3] *= 1.1;
    report("arm", closed_loop_identity!(arm(), wrong, samples));
}

#[test]
fn psi_obeys_a_psi_along_the_closed_loop_for_the_attitude() {
    use pi_control::multi_input::Attitude;
    let body = Attitude { jx: 0.8, jy: 1.1, jz: 1.7, alpha: [2.0, 3.0, 4.0, 5.0, 1.5, 2.5] };
    let mut wrong = body;
    wrong.alpha[0] *= 1.1;
    let mut rng = StdRng::seed_from_u64(23);
    let samples: Vec<([f64; 6], [[f64; 3]; 3])> = (0..200)
        .map(|_| {
            let x = std::array::from_fn(|i| if i == 1 { rng.random_range(-1.2..1.2) } else { rng.random_range(-2.0..2.0) });
            (x, std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0))))
        })
        .collect();
    assert_eq!(Attitude::RELATIVE_DEGREES, [2, 2, 2]);
    report("attitude", closed_loop_identity!(body, wrong, samples));
}

#[test]
fn psi_obeys_a_psi_along_the_closed_loop_for_the_pmsm() {
    use pi_control::multi_input::Pmsm;
    let motor = Pmsm { rs: 0.4, ld: 2.0e-3, lq: 3.0e-3, psi_m: 0.08, np: 4.0, j: 1e-3, b: 1e-4, t_load: 0.2, alpha: [800.0, 60.0, 240.0] };
    let mut wrong = motor;
    wrong.alpha[2] *= 1.1;
    let mut rng = StdRng::seed_from_u64(24);
    let samples: Vec<([f64; 3], [[f64; 3]; 1])> = (0..200)
        .map(|_| {
            let x = [rng.random_range(-5.0..5.0), rng.random_range(-10.0..10.0), rng.random_range(-300.0..300.0)];
            (x, [[rng.random_range(-300.0..300.0), rng.random_range(-500.0..500.0), rng.random_range(-500.0..500.0)]])
        })
        .collect();
    assert_eq!(Pmsm::RELATIVE_DEGREES, [1, 2]);
    assert_eq!(Pmsm::REFERENCE_ORDER, 2);
    report("pmsm", closed_loop_identity!(motor, wrong, samples));
}

#[test]
fn psi_obeys_a_psi_along_the_closed_loop_for_the_extended_unicycle() {
    use pi_control::multi_input::Unicycle;
    let cart = Unicycle { alpha: [1.0, 2.0, 3.0, 4.0] };
    let mut wrong = cart;
    wrong.alpha[1] *= 1.1;
    let mut rng = StdRng::seed_from_u64(25);
    let samples: Vec<([f64; 4], [[f64; 3]; 2])> = (0..200)
        .map(|_| {
            let v = rng.random_range(0.3..2.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            let x = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-3.0..3.0), v];
            (x, std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0))))
        })
        .collect();
    report("unicycle", closed_loop_identity!(cart, wrong, samples));
}

#[test]
fn a_singular_decoupling_matrix_is_a_typed_error_naming_the_determinant() {
    use pi_control::multi_input::Unicycle;
    use pi_runtime::ControlError;
    let cart = Unicycle { alpha: [1.0, 2.0, 3.0, 4.0] };
    // det D = v: at standstill the inputs cannot steer the position.
    let at_rest = [0.3, -0.2, 0.5, 0.0];
    let r = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    assert_eq!(cart.decoupling_determinant(&at_rest), 0.0);
    assert_eq!(cart.try_track(&at_rest, &r), Err(ControlError::SingularDecoupling { determinant: 0.0 }));
    assert_eq!(cart.law().try_track(&at_rest, &r), Err(ControlError::SingularDecoupling { determinant: 0.0 }));
    assert_eq!(cart.try_control(&at_rest), Err(ControlError::SingularDecoupling { determinant: 0.0 }));
    let message = ControlError::SingularDecoupling { determinant: 0.0 }.to_string();
    assert!(message.contains("det D(x)"), "{message}");
    // Moving, it is regular, and the checked law equals the unchecked one.
    let moving = [0.3, -0.2, 0.5, 0.7];
    assert!((cart.decoupling_determinant(&moving) - 0.7).abs() < 1e-15);
    assert_eq!(cart.try_track(&moving, &r).unwrap(), cart.track(&moving, &r));
    // A rate that is not > 0 is refused before anything else.
    let bad = Unicycle { alpha: [1.0, -2.0, 3.0, 4.0] };
    assert_eq!(bad.try_track(&moving, &r), Err(ControlError::NonPositiveGain { index: 1, value: -2.0 }));
    assert_eq!(bad.law().try_track(&moving, &r), Err(ControlError::NonPositiveGain { index: 1, value: -2.0 }));
    assert!(matches!(cart.try_track(&[f64::NAN, 0.0, 0.0, 1.0], &r), Err(ControlError::NonFiniteState { index: 0 })));
}

#[test]
fn the_decoupling_system_is_what_the_law_solves() {
    // D(x)·u = −b(x) for the u `track` returns, with D and b from `decoupling_system`.
    use pi_control::multi_input::Attitude;
    let body = Attitude { jx: 0.8, jy: 1.1, jz: 1.7, alpha: [2.0, 3.0, 4.0, 5.0, 1.5, 2.5] };
    let mut rng = StdRng::seed_from_u64(26);
    for _ in 0..100 {
        let x: [f64; 6] = std::array::from_fn(|i| if i == 1 { rng.random_range(-1.2..1.2) } else { rng.random_range(-2.0..2.0) });
        let u = body.control(&x);
        let (d, b) = body.decoupling_system(&x);
        assert_eq!(d, body.decoupling_matrix(&x));
        let residual: Vec<f64> = (0..3).map(|i| (0..3).map(|j| d[i][j] * u[j]).sum::<f64>() + b[i]).collect();
        let scale = 1.0 + b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(residual.iter().all(|r| r.abs() <= 1e-12 * scale), "{residual:?}");
        // det D = 1/(jx·jy·jz·cos(pitch)), by hand.
        let det = 1.0 / (body.jx * body.jy * body.jz * x[1].cos());
        assert!((body.decoupling_determinant(&x) - det).abs() <= 1e-12 * det.abs());
    }
}

#[test]
fn the_f32_arm_computes_the_f64_arms_law_in_single_precision() {
    use pi_control::multi_input::Arm2F32;
    let p = arm();
    let q = Arm2F32 { m1: 1.3, m2: 0.8, l1: 0.9, l2: 0.7, g: 9.81, alpha: [3.0, 5.0, 2.0, 7.0] };
    let mut rng = StdRng::seed_from_u64(27);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let x = random_state(&mut rng);
        let r = random_reference(&mut rng);
        let x32 = x.map(|v| v as f32);
        let r32 = r.map(|row| row.map(|v| v as f32));
        // The f64 law at the f32-rounded point, so only the arithmetic differs.
        let want = p.track(&x32.map(f64::from), &r32.map(|row| row.map(f64::from)));
        for got in [q.track(&x32, &r32), q.law().track(&x32, &r32), q.try_track(&x32, &r32).unwrap()] {
            worst = worst.max(relative_gap(&got.map(f64::from), &want));
        }
    }
    println!("f32 arm vs f64 arm: worst relative gap {worst:.2e}");
    // A few hundred f32 operations, each within ½ ulp (6e-8), on a well-conditioned law.
    assert!(worst <= 1e-5, "worst relative gap {worst:e}");
}

#[test]
fn the_arm_is_certified_and_a_mistuned_law_is_not() {
    use pi_runtime::check::{certify, certify_with, CertifyOptions, Item};
    use pi_runtime::simulate::Simulation;
    let p = arm();
    let options = CertifyOptions::new([-1.0, -1.0, -1.0, -1.0], [1.0, 1.0, 1.0, 1.0]).grid(2).simulation(Simulation::new().dt(2e-3)).duration_from_rates();
    let cert = certify(&p, &options);
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    assert_eq!(cert.relative_degrees, [2, 2]);
    assert_eq!(cert.output_of_rate, [0, 0, 1, 1]);
    assert!(cert.identity.max < 1e-8 && cert.identity_along_runs.max < 1e-8, "{cert}");
    assert!(cert.identity_along_runs.samples > 100);
    let equilibrium = cert.equilibrium.unwrap();
    assert!(equilibrium.iter().all(|v| v.abs() < 1e-9), "{equilibrium:?}");
    // Each −α/2 is matched; no residual dynamics (ΣR_i = n).
    let l = cert.linearisation.unwrap();
    assert!(l.assigned_decision() == Decision::Pass && l.residual_eigenvalues().is_empty());
    assert!(cert.determinant_ratio() > 0.1);
    // The staged law realises the same design.
    assert!(certify_with(&p, &p.law(), &options).is_certified());
    // Companion: a law tuned with other rates does not realise this design's Ψ' = AΨ.
    let mut other = arm();
    other.alpha[0] = 6.0;
    let wrong = certify_with(&p, &other, &options);
    assert!(wrong.failures().contains(Item::Identity), "{wrong}");
    assert!(wrong.failures().contains(Item::AssignedEigenvalues), "{wrong}");
}

#[test]
fn a_decoupling_matrix_singular_at_the_set_point_is_reported() {
    use pi_control::multi_input::{Attitude, Unicycle};
    use pi_runtime::check::{certify, CertifyOptions, Item};
    use pi_runtime::simulate::Simulation;
    // The attitude loop: det D = 1/(jx·jy·jz·cos pitch) is regular in the box, every item holds.
    let body = Attitude { jx: 0.8, jy: 1.1, jz: 1.7, alpha: [2.0, 3.0, 4.0, 5.0, 1.5, 2.5] };
    let box_ = [0.3, 0.5, 0.3, 0.3, 0.3, 0.3];
    let options = CertifyOptions::new(box_.map(|v: f64| -v), box_).grid(2).simulation(Simulation::new().dt(2e-3)).duration_from_rates();
    let attitude = certify(&body, &options);
    assert!(attitude.is_certified(), "{attitude}");
    assert_eq!(attitude.relative_degrees, [2, 2, 2]);
    // The extended unicycle parked at the origin: det D = v = 0 at the set point, so no smooth
    // static law holds it there (Brockett's condition); the certificate says so.
    let cart = Unicycle { alpha: [1.0, 2.0, 3.0, 4.0] };
    let options = CertifyOptions::new([-1.0, -1.0, -0.5, -0.5], [1.0, 1.0, 0.5, 0.5]).grid(2).simulation(Simulation::new().dt(2e-3)).duration_from_rates();
    let parked = certify(&cart, &options);
    println!("{parked}");
    assert!(parked.failures().contains(Item::Decoupling), "{parked}");
    assert!(parked.determinant_ratio().is_nan() || parked.determinant_ratio() < 1e-3);
    assert!(parked.to_string().contains("NEAR SINGULAR"), "{parked}");
}
