//! A gain α_m ≤ 0 (or NaN, or infinite) puts the assigned eigenvalue −α_m/2 outside the open left
//! half plane, so the generated `try_control` and `try_track` refuse it with
//! `ControlError::NonPositiveGain { index, value }`, `index` 0-based into the gains (rates)
//! array (0 for a scalar rate), for Theorem 1's gains, the manifold's rate and the chain's
//! rates. `control` and `track` stay unchecked.

use pi_control::paper::{Exa2, Exa2F32, MagLev, SlotineTracking, W2a, M1};
use pi_runtime::{pi_system, ControlError, Tracker};

/// W2a with a reference: the chain's tracking law.
#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2 - r, rate = alpha, reference = r,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
pub struct W2aTracker {
    pub alpha: [f64; 2],
}

fn refused(result: Result<f64, ControlError>, index: usize, value: f64) {
    match result {
        Err(ControlError::NonPositiveGain { index: i, value: v }) => {
            assert_eq!(i, index, "{result:?}");
            assert!(v.to_bits() == value.to_bits() || (v.is_nan() && value.is_nan()), "{v} vs {value}");
        }
        other => panic!("expected NonPositiveGain {{ index: {index}, value: {value} }}, got {other:?}"),
    }
}

const BAD: [f64; 5] = [-2.0, 0.0, -0.0, f64::NAN, f64::INFINITY];

#[test]
fn theorem1_refuses_a_non_positive_gain_at_its_index() {
    let x = [0.3, -0.2, 0.1];
    let r = [0.1, 0.0, 0.0, 0.0];
    for bad in BAD {
        for m in 0..3 {
            let mut alpha = [2.0, 4.0, 8.0];
            alpha[m] = bad;
            let e1 = Exa2 { alpha };
            refused(e1.try_control(&x), m, bad);
            refused(e1.try_track(&x, &r), m, bad);
            refused(Tracker::try_track(&e1, &x, &r), m, bad);
            // E2 (a state-dependent λ) the same way; x3 > 0 keeps λ = 2√x3 regular.
            let e2 = MagLev { alpha, ..MagLev::paper() };
            refused(e2.try_control(&[0.0, 0.0, 100.0]), m, bad);
        }
    }
    // The brief's case: with α = [−2, 4, 8] the closed loop has an eigenvalue at +1.
    refused(Exa2 { alpha: [-2.0, 4.0, 8.0] }.try_control(&x), 0, -2.0);
    // The first bad gain is reported.
    refused(Exa2 { alpha: [2.0, 0.0, -1.0] }.try_control(&x), 1, 0.0);
    // `control` stays unchecked: it evaluates the formula.
    assert!(Exa2 { alpha: [-2.0, 4.0, 8.0] }.control(&x).is_finite());
    // Positive gains pass, with the unchecked law's value.
    let e1 = Exa2 { alpha: [2.0, 4.0, 8.0] };
    assert_eq!(e1.try_control(&x), Ok(e1.control(&x)));
    // A tiny positive gain is a (slow) design, not an error.
    let slow = Exa2 { alpha: [1e-300, 4.0, 8.0] };
    assert_eq!(slow.try_control(&x), Ok(slow.control(&x)));
}

#[test]
fn an_f32_system_refuses_a_non_positive_gain_too() {
    let x = [0.3f32, -0.2, 0.1];
    for (m, bad) in [(0, -2.0f32), (1, 0.0), (2, f32::NAN)] {
        let mut alpha = [2.0f32, 4.0, 8.0];
        alpha[m] = bad;
        match (Exa2F32 { alpha }).try_control(&x) {
            Err(ControlError::NonPositiveGain { index, value }) => {
                assert_eq!(index, m);
                assert!(value == f64::from(bad) || (value.is_nan() && bad.is_nan()));
            }
            other => panic!("{other:?}"),
        }
    }
    let ok = Exa2F32 { alpha: [2.0, 4.0, 8.0] };
    assert_eq!(ok.try_control(&x), Ok(ok.control(&x)));
}

#[test]
fn the_manifold_rate_must_be_positive() {
    let x = [0.3, -0.2];
    for bad in BAD {
        refused(M1 { theta_a: 1.0, alpha: bad }.try_control(&x), 0, bad);
        let st = SlotineTracking { alpha: bad, ..SlotineTracking::paper(10.0) };
        refused(st.try_control(&[0.3, -0.2, 0.1]), 0, bad);
        refused(st.try_track(&[0.3, -0.2, 0.1], &[0.1, 0.0, 0.0]), 0, bad);
    }
    let m1 = M1 { theta_a: 1.0, alpha: 4.0 };
    assert_eq!(m1.try_control(&x), Ok(m1.control(&x)));
    assert!(M1 { theta_a: 1.0, alpha: 0.0 }.control(&x).is_finite(), "control stays unchecked");
}

#[test]
fn the_chain_rates_must_be_positive_each_at_its_index() {
    let x = [0.3, -0.2, 0.1];
    refused(W2a { alpha: [8.0, -1.0] }.try_control(&x), 1, -1.0);
    refused(W2a { alpha: [0.0, 12.0] }.try_control(&x), 0, 0.0);
    refused(W2a { alpha: [f64::NAN, 12.0] }.try_control(&x), 0, f64::NAN);
    let r = [0.1, 0.0, 0.0];
    refused(W2aTracker { alpha: [8.0, -1.0] }.try_track(&x, &r), 1, -1.0);
    refused(W2aTracker { alpha: [8.0, -1.0] }.try_control(&x), 1, -1.0);
    let w = W2a::paper();
    assert_eq!(w.try_control(&x), Ok(w.control(&x)));
    let t = W2aTracker { alpha: [8.0, 12.0] };
    assert_eq!(t.try_track(&x, &r), Ok(t.track(&x, &r)));
}

#[test]
fn the_staged_law_refuses_the_same_gains_as_the_plant() {
    // law() precomputes α_m/2 and its products, so the staged try_control must carry the plant's
    // gain check with it: the same error, for every design with gains or rates.
    let x = [0.3, -0.2, 0.1];
    for bad in BAD {
        for m in 0..3 {
            let mut alpha = [2.0, 4.0, 8.0];
            alpha[m] = bad;
            let plant = Exa2 { alpha };
            refused(plant.law().try_control(&x), m, bad);
            // (Debug text: NaN values are equal as text, not as f64.)
            assert_eq!(format!("{:?}", plant.law().try_control(&x)), format!("{:?}", plant.try_control(&x)));
        }
        refused(M1 { theta_a: 1.0, alpha: bad }.law().try_control(&[0.3, -0.2]), 0, bad);
        refused(W2a { alpha: [8.0, bad] }.law().try_control(&x), 1, bad);
    }
    // Positive gains: the staged law is the plant's law.
    let plant = Exa2 { alpha: [2.0, 4.0, 8.0] };
    let (staged, direct) = (plant.law().try_control(&x).unwrap(), plant.try_control(&x).unwrap());
    assert!((staged - direct).abs() <= 1e-12 * direct.abs().max(1.0));
}
