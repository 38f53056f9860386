//! The staged law `plant.law()` against the plant's own `control` and `try_control`, for E1–E3,
//! M1–M7 (`pi_control::paper`) and the 7-state system `pi_control::paper::Chain7`, and its `track` and
//! `try_track` against the plant's for the trackers E1–E3 and ST (`SlotineTracking`), and the
//! f32 E2's staged law through the f32 `Controller` and `Tracker` traits.
//!
//! Tolerance. Staging regroups the same real arithmetic (parameter-only parts precomputed, like
//! terms of the state collected over precomputed coefficients, `x/m` as `x·(1/m)`), so the two
//! laws differ by rounding of their intermediate terms only: a few ulps (≈ 1e-16) of the largest
//! term, which on these samples is within a factor 100 of the largest |u|. The bound is 1e-12 of
//! the largest |u| over the sample; a law from parameters off by one part in 10⁹ exceeds it
//! (`a_law_from_other_parameters_is_detected`), so the check sees errors far below any that
//! matters for control.

use pi_control::paper::{Chain7, DcMotor, Exa2, MagLev, Slotine, SlotineTracking, Wheel, M1, M2, M3, M4, M7};
use pi_runtime::check::{certify, certify_with, CertifyOptions};
use pi_runtime::reference::Sine;
use pi_runtime::simulate::Simulation;
use pi_runtime::law::Tracking;
use pi_runtime::{ControlError, Controller, Tracker};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};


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
            (Err(e), Err(f)) => same_error(&format!("{name} at {x:?}"), e, f),
            (p, l) => panic!("{name} at {x:?}: plant {p:?}, staged {l:?}"),
        }
    }
}

/// The plant's error `e` and the staged law's `f` are the same variant, at the same equation or
/// state index.
fn same_error(at: &str, e: ControlError, f: ControlError) {
    assert_eq!(std::mem::discriminant(&e), std::mem::discriminant(&f), "{at}: {e:?} vs {f:?}");
    match (e, f) {
        (ControlError::SingularCoupling { equation: a, .. }, ControlError::SingularCoupling { equation: b, .. })
        | (ControlError::NonFiniteState { index: a }, ControlError::NonFiniteState { index: b })
        | (ControlError::NonPositiveGain { index: a, .. }, ControlError::NonPositiveGain { index: b, .. }) => {
            assert_eq!(a, b, "{at}: {e:?} vs {f:?}")
        }
        _ => {}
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

/// `agree` on `xs`, and `errors_agree` on `xs` with `singular` and the bad inputs of `with_bad`.
fn staged_equals<const N: usize>(name: &str, plant: &impl Controller<N>, law: &impl Controller<N>, xs: &[[f64; N]], singular: &[[f64; N]]) {
    agree(name, plant, law, xs);
    errors_agree(name, plant, law, &with_bad(xs.to_vec(), singular));
}

#[test]
fn theorem1_examples_staged_equal_unstaged() {
    let e1 = Exa2::paper();
    staged_equals("E1", &e1, &e1.law(), &states(1, [-1.5; 3], [1.5; 3]), &[]);

    for alpha in [[2.0; 3], [3.0, 5.0, 7.0]] {
        let e2 = MagLev { alpha, ..MagLev::paper() };
        // λ = 2√x3 vanishes at x3 = 0 and is NaN below.
        staged_equals("E2", &e2, &e2.law(), &states(2, [-0.5, -0.5, 50.0], [0.5, 0.5, 200.0]), &[[0.1, 0.2, 0.0], [0.1, 0.2, -1.0], [0.0, 0.0, 1e-20]]);
    }

    for alpha in [[4.0, 6.0, 8.0], [20.0; 3]] {
        let e3 = DcMotor::paper(alpha);
        staged_equals("E3", &e3, &e3.law(), &states(3, [-2.0; 3], [2.0; 3]), &[]);
    }
}

#[test]
fn chain7_staged_equals_unstaged() {
    let sys = Chain7 { c: 0.8, alpha: [2.0, 3.0, 4.0, 2.5, 3.5, 2.0, 5.0] };
    let xs = states(7, [-1.0; 7], [1.0; 7]);
    staged_equals("chain-7", &sys, &sys.law(), &xs, &[]);
    // c = 0: ϑ_3 = c·(1 + x3²) vanishes (SingularCoupling, equation 3) and x7/c divides by zero.
    let degenerate = Chain7 { c: 0.0, ..sys };
    errors_agree("chain-7, c = 0", &degenerate, &degenerate.law(), &xs);
    assert!(matches!(degenerate.law().try_control(&xs[0]), Err(ControlError::SingularCoupling { equation: 3, .. })));
}

#[test]
fn manifold_examples_staged_equal_unstaged() {
    let m1 = M1 { theta_a: 0.5, alpha: 4.0 };
    staged_equals("M1", &m1, &m1.law(), &states(11, [-1.5; 2], [1.5; 2]), &[]);

    let m2 = M2 { a2: 20.0, alpha: 10.0 };
    staged_equals("M2", &m2, &m2.law(), &states(12, [-1.5; 3], [1.5; 3]), &[]);

    let m3 = M3 { alpha: 6.0 };
    staged_equals("M3", &m3, &m3.law(), &states(13, [-1.5; 3], [1.5; 3]), &[]);

    let m4 = M4 { a1: 2.0, a2: 10.0, alpha: 20.0 };
    let xs = states(14, [-1.5; 3], [1.5; 3]);
    staged_equals("M4", &m4, &m4.law(), &xs, &[]);
    // a2 = 1: L_gΦ = 1 − a2 ≡ 0, a parameter-only singular gain.
    let singular = M4 { a2: 1.0, ..m4 };
    errors_agree("M4, a2 = 1", &singular, &singular.law(), &xs);
    assert!(matches!(singular.law().try_control(&xs[0]), Err(ControlError::SingularManifoldGain { .. })));

    let m5 = Slotine::paper();
    staged_equals("M5", &m5, &m5.law(), &states(15, [-1.5; 3], [1.5; 3]), &[]);

    let m6 = Wheel { theta_m: 9.0, b: 0.5, k: 1.5, alpha: 2.0 };
    staged_equals("M6", &m6, &m6.law(), &states(16, [-1.5; 4], [1.5; 4]), &[]);

    let m7 = M7 { alpha: 2.0 };
    staged_equals("M7", &m7, &m7.law(), &states(17, [-1.5; 2], [1.5; 2]), &[]);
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

/// (largest |a(x, r) − b(x, r)|, largest |b(x, r)|) over the pairs; both laws finite everywhere.
fn track_gap<const N: usize, const K: usize>(
    a: &impl Tracker<N, K>,
    b: &impl Tracker<N, K>,
    pairs: &[([f64; N], [f64; K])],
) -> (f64, f64) {
    pairs.iter().fold((0.0f64, 0.0f64), |(gap, scale), (x, r)| {
        let (u, v) = (a.track(x, r), b.track(x, r));
        assert!(u.is_finite() && v.is_finite(), "non-finite tracking law at {x:?}, {r:?}: {u} vs {v}");
        (gap.max((u - v).abs()), scale.max(v.abs()))
    })
}

/// `track` agrees as `agree` does, and `try_track` errors as `errors_agree` does, over random
/// (x, r) plus bad states and bad reference values.
fn tracks_agree<const N: usize, const K: usize>(
    name: &str,
    plant: &impl Tracker<N, K>,
    law: &impl Tracker<N, K>,
    pairs: &[([f64; N], [f64; K])],
    singular: &[([f64; N], [f64; K])],
) {
    let (gap, scale) = track_gap(law, plant, pairs);
    assert!(scale > 0.0, "{name}: the tracking law is zero on the whole sample");
    eprintln!("{name}: max |staged track − unstaged track| / max |u| = {:.1e}", gap / scale);
    assert!(gap <= TOLERANCE * scale, "{name}: staged − unstaged = {gap:e}, over {TOLERANCE:e} · max|u| = {scale:e}");

    let mut checked = pairs.to_vec();
    checked.extend_from_slice(singular);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for i in 0..N {
            let (mut x, r) = pairs[i];
            x[i] = bad;
            checked.push((x, r));
        }
        for k in 0..K {
            let (x, mut r) = pairs[k];
            r[k] = bad;
            checked.push((x, r));
        }
    }
    for (x, r) in &checked {
        match (plant.try_track(x, r), law.try_track(x, r)) {
            (Ok(u), Ok(v)) => assert!((u - v).abs() <= TOLERANCE * scale.max(1.0), "{name} at {x:?}, {r:?}: {u} vs {v}"),
            (Err(e), Err(f)) => same_error(&format!("{name} at {x:?}, {r:?}"), e, f),
            (p, l) => panic!("{name} at {x:?}, {r:?}: plant {p:?}, staged {l:?}"),
        }
    }
}

/// `SAMPLES` random (x, r): x in the box [low, high], every reference value in ±`reference`.
fn pairs<const N: usize, const K: usize>(
    seed: u64,
    low: [f64; N],
    high: [f64; N],
    reference: f64,
) -> Vec<([f64; N], [f64; K])> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..SAMPLES)
        .map(|_| {
            let x = core::array::from_fn(|i| rng.random_range(low[i]..high[i]));
            let r = core::array::from_fn(|_| rng.random_range(-reference..reference));
            (x, r)
        })
        .collect()
}

#[test]
fn tracking_examples_staged_equal_unstaged() {
    let e1 = Exa2::paper();
    tracks_agree::<3, 4>("E1 track", &e1, &e1.law(), &pairs(21, [-1.5; 3], [1.5; 3], 1.5), &[]);

    for alpha in [[2.0; 3], [3.0, 5.0, 7.0]] {
        let e2 = MagLev { alpha, ..MagLev::paper() };
        let sample = pairs(22, [-0.5, -0.5, 50.0], [0.5, 0.5, 200.0], 0.5);
        // λ = 2√x3 vanishes at x3 = 0 and is NaN below.
        let singular = [([0.1, 0.2, 0.0], [0.1; 4]), ([0.1, 0.2, -1.0], [0.1; 4]), ([0.0, 0.0, 1e-20], [0.0; 4])];
        tracks_agree::<3, 4>("E2 track", &e2, &e2.law(), &sample, &singular);
    }

    for alpha in [[4.0, 6.0, 8.0], [20.0; 3]] {
        let e3 = DcMotor::paper(alpha);
        tracks_agree::<3, 4>("E3 track", &e3, &e3.law(), &pairs(23, [-2.0; 3], [2.0; 3], 2.0), &[]);
    }

    for a1 in [10.0, 100.0] {
        let st = SlotineTracking::paper(a1);
        tracks_agree::<3, 3>("ST track", &st, &st.law(), &pairs(24, [-1.5; 3], [1.5; 3], 1.5), &[]);
    }
}

#[test]
fn bad_gains_are_refused_by_the_staged_track_as_by_the_plant() {
    let e2 = MagLev { alpha: [2.0, -1.0, 2.0], ..MagLev::paper() };
    let (x, r) = ([0.1, 0.2, 100.0], [0.1; 4]);
    assert!(matches!(e2.try_track(&x, &r), Err(ControlError::NonPositiveGain { index: 1, .. })));
    assert!(matches!(e2.law().try_track(&x, &r), Err(ControlError::NonPositiveGain { index: 1, .. })));
    let st = SlotineTracking { alpha: 0.0, ..SlotineTracking::paper(10.0) };
    let (x, r) = ([0.1, 0.2, 0.3], [0.1; 3]);
    assert!(matches!(st.try_track(&x, &r), Err(ControlError::NonPositiveGain { index: 0, .. })));
    assert!(matches!(st.law().try_track(&x, &r), Err(ControlError::NonPositiveGain { index: 0, .. })));
}

#[test]
fn a_tracking_law_from_other_parameters_is_detected() {
    // The companion of `tracks_agree`: a tracking law one part in 10⁹ off must fail it.
    let e2 = MagLev::paper();
    let off = MagLev { m_b: e2.m_b * (1.0 + 1e-9), ..e2 };
    let sample: Vec<([f64; 3], [f64; 4])> = pairs(22, [-0.5, -0.5, 50.0], [0.5, 0.5, 200.0], 0.5);
    let (difference, scale) = track_gap(&off.law(), &e2, &sample);
    assert!(difference > TOLERANCE * scale, "a wrong tracking law passed: {difference:e} vs {scale:e}");
    let result = std::panic::catch_unwind(|| tracks_agree("E2 with m_b off", &e2, &off.law(), &sample, &[]));
    assert!(result.is_err());

    let st = SlotineTracking::paper(10.0);
    let off = SlotineTracking { theta_c: st.theta_c * (1.0 + 1e-9), ..st };
    let sample: Vec<([f64; 3], [f64; 3])> = pairs(24, [-1.5; 3], [1.5; 3], 1.5);
    let (difference, scale) = track_gap(&off.law(), &st, &sample);
    assert!(difference > TOLERANCE * scale, "a wrong tracking law passed: {difference:e} vs {scale:e}");
}

#[test]
fn the_law_is_a_tracker_for_tracking_runs() {
    let e3 = DcMotor::paper([20.0; 3]);
    let law = e3.law();
    let reference = Sine::new(0.5, 1.0, 0.0, 0.0);
    let sim = Simulation::new().dt(1e-4).duration(2.0);
    let staged = sim.run(&e3, &Tracking::new(&law, &reference), [0.5, 0.0, 0.0], |_| {}).expect("staged tracking run");
    let unstaged = sim.run(&e3, &Tracking::new(&e3, &reference), [0.5, 0.0, 0.0], |_| {}).expect("unstaged tracking run");
    let (a, b) = (staged.last.x, unstaged.last.x);
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() <= 1e-9, "{a:?} vs {b:?}");
    }
    // x1 follows r = 0.5 sin t: at t = 2 the error has decayed far below the reference's size.
    let error = a[0] - 0.5 * 2.0f64.sin();
    assert!(error.abs() < 1e-3, "did not track: x1 − r = {error:e}");
}

#[test]
fn the_staged_e2_law_certifies_as_the_plant_does() {
    let e2 = MagLev::paper();
    let options = CertifyOptions::new([-0.3, -1.0, 60.0], [0.3, 1.0, 150.0])
        .grid(3)
        .simulation(Simulation::new().dt(1e-3).duration(30.0));
    let staged = certify_with(&e2, &e2.law(), &options);
    assert!(staged.is_certified(), "{staged}");
    let unstaged = certify(&e2, &options);
    assert!(unstaged.is_certified(), "{unstaged}");
    assert_eq!(staged.sweep.converged, unstaged.sweep.converged);
    assert!(staged.zeta.worst_ratio <= 1.0, "{}", staged.zeta.max);
    eprintln!("E2 certify: zeta residual staged {:.1e}, unstaged {:.1e}", staged.zeta.max, unstaged.zeta.max);

    // The companion: the law of other gains is a different closed loop, so the check of the
    // system's design (−α_m/2 matched, ζ' = A(x)ζ) must refuse it.
    let other = MagLev { alpha: [3.0, 5.0, 7.0], ..e2 };
    let wrong = certify_with(&e2, &other.law(), &options);
    assert!(!wrong.is_certified(), "a law of other gains was certified: {wrong}");
}

/// E2 in f32, tracking `reference = r`: its staged law is the controller and tracker an f32
/// firmware runs, at f32.
#[pi_runtime::pi_system(scalar = f32, state = [x1, x2, x3], input = u, gains = alpha, reference = r,
    dynamics = [x2 / m_b, x3 / (2.0 * c_c) - m_b * g, -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u])]
pub struct MagLev32 {
    pub m_b: f32,
    pub g: f32,
    pub r_c: f32,
    pub c_c: f32,
    pub alpha: [f32; 3],
}

/// f32 staged against f32 unstaged. Both round each operation at ε_f32 = 1.2e-7 of terms that,
/// over this box, stay within a factor 100 of max |u|, through a few dozen operations: 1e-4 of
/// max |u| bounds that with a margin, while a law whose m_b is off by 1e-3 is off by O(1e-3).
const TOLERANCE_F32: f32 = 1e-4;

/// (largest |law − plant| over `control` and `track`, largest |plant|), both called through the
/// f32 runtime traits.
fn f32_gap(plant: &MagLev32, law: &(impl Controller<3, f32> + Tracker<3, 4, f32>), seed: u64) -> (f32, f32) {
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut gap, mut scale) = (0.0f32, 0.0f32);
    for _ in 0..SAMPLES {
        let x: [f32; 3] = [rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(50.0..200.0)];
        let r: [f32; 4] = core::array::from_fn(|_| rng.random_range(-0.5..0.5));
        let pairs = [
            (Controller::control(law, &x), plant.control(&x)),
            (Tracker::track(law, &x, &r), plant.track(&x, &r)),
            (Controller::try_control(law, &x).unwrap(), plant.control(&x)),
            (Tracker::try_track(law, &x, &r).unwrap(), plant.track(&x, &r)),
        ];
        for (a, b) in pairs {
            assert!(a.is_finite() && b.is_finite(), "non-finite at {x:?}, {r:?}: {a} vs {b}");
            gap = gap.max((a - b).abs());
            scale = scale.max(b.abs());
        }
    }
    (gap, scale)
}

#[test]
fn the_f32_staged_law_is_an_f32_controller_and_tracker() {
    let e2 = MagLev32 { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0, 3.0, 4.0] };
    let law = e2.law();
    // The trait methods are the inherent ones.
    let (x, r) = ([0.1f32, -0.2, 100.0], [0.05f32, 0.0, 0.0, 0.0]);
    assert_eq!(Controller::<3, f32>::control(&law, &x).to_bits(), law.control(&x).to_bits());
    assert_eq!(Tracker::<3, 4, f32>::track(&law, &x, &r).to_bits(), law.track(&x, &r).to_bits());
    let (gap, scale) = f32_gap(&e2, &law, 31);
    eprintln!("E2 f32: max |staged − unstaged| / max |u| = {:.1e}", gap / scale);
    assert!(scale > 0.0 && gap <= TOLERANCE_F32 * scale, "{gap:e} vs {scale:e}");
    // Bad gains are refused through the traits as by the plant.
    let bad = MagLev32 { alpha: [2.0, -1.0, 2.0], ..e2 };
    assert!(matches!(Controller::try_control(&bad.law(), &x), Err(ControlError::NonPositiveGain { index: 1, .. })));
    assert!(matches!(Tracker::try_track(&bad.law(), &x, &r), Err(ControlError::NonPositiveGain { index: 1, .. })));
    // And an f32 simulation runs the staged law as it runs the plant's.
    let sim = Simulation::<pi_runtime::integrate::Rk4, f32>::default().dt(1e-3).duration(5.0);
    let x0 = [0.1f32, -0.2, 100.0];
    let staged = sim.run(&e2, &law, x0, |_| {}).expect("staged f32 run");
    let unstaged = sim.run(&e2, &e2, x0, |_| {}).expect("unstaged f32 run");
    for i in 0..3 {
        let (a, b) = (staged.last.x[i], unstaged.last.x[i]);
        assert!((a - b).abs() <= 1e-3 * (1.0 + b.abs()), "{:?} vs {:?}", staged.last.x, unstaged.last.x);
    }
}

#[test]
fn an_f32_law_from_other_parameters_is_detected() {
    // The companion: the f32 tolerance must refuse a law whose m_b is off by one part in 10³.
    let e2 = MagLev32 { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0, 3.0, 4.0] };
    let off = MagLev32 { m_b: 3.0 * (1.0 + 1e-3), ..e2 };
    let (gap, scale) = f32_gap(&e2, &off.law(), 31);
    assert!(gap > TOLERANCE_F32 * scale, "a wrong f32 law passed: {gap:e} vs {scale:e}");
}
