//! Closed-loop simulation: zero-order hold, every-stage input, saturation, sampling,
//! early stop, typed errors, CSV.

mod common;

use core::ops::ControlFlow;

use pi_runtime::integrate::Euler;
use pi_runtime::simulate::{Settling, SimErrorKind, Simulation, Trajectory};
use pi_runtime::{ControlError, Controller, Plant};

/// x' = u.
struct Integrator1;
impl Plant<1> for Integrator1 {
    fn dynamics(&self, _x: &[f64; 1], u: f64) -> [f64; 1] {
        [u]
    }
}

/// u = −k x.
struct Gain(f64);
impl Controller<1> for Gain {
    fn control(&self, x: &[f64; 1]) -> f64 {
        -self.0 * x[0]
    }
    fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> {
        Ok(self.control(x))
    }
}

#[test]
fn zero_order_hold_gives_the_exact_discrete_time_loop() {
    // With u held over [jT, (j+1)T), x' = u is constant, so x_{j+1} = (1 − kT) x_j exactly,
    // whatever the integration step (RK4 is exact on constant derivatives).
    let (k, period) = (2.0, 0.1);
    let sim = Simulation::new().dt(0.03).duration(1.0).zero_order_hold(period);
    let mut at_samples = Vec::new();
    let out = sim
        .run(&Integrator1, &Gain(k), [1.0], |s| {
            // samples at control instants j·T (step 0.025 divides 0.1: every 4th step)
            if ((s.t / period).round() * period - s.t).abs() < 1e-12 {
                at_samples.push((s.t, s.x[0], s.u));
            }
        })
        .unwrap();
    // dt = 0.03 does not divide 0.1: the step is shortened to 0.1/4.
    assert!((out.step - 0.025).abs() < 1e-15);
    assert_eq!(out.steps, 40);
    assert_eq!(at_samples.len(), 11);
    for (j, &(t, x, u)) in at_samples.iter().enumerate() {
        let expected = (1.0 - k * period).powi(j as i32);
        assert!((t - j as f64 * period).abs() < 1e-12);
        assert!((x - expected).abs() < 1e-14, "j = {j}: {x} vs {expected}");
        assert!((u + k * x).abs() < 1e-14, "held u is sampled at the instant");
    }
}

#[test]
fn every_stage_input_gives_the_continuous_loop() {
    // x' = −2x: RK4 at dt = 1e-3 is accurate to ~1e-13 over 1 s; ZOH at 0.1 is not (0.8^10
    // = 0.107 vs e^{−2} = 0.135), so this distinguishes the two modes.
    let run = |sim: Simulation| sim.run(&Integrator1, &Gain(2.0), [1.0], |_| {}).unwrap().last.x[0];
    let cont = run(Simulation::new().dt(1e-3).duration(1.0));
    assert!((cont - (-2.0f64).exp()).abs() < 1e-12, "{cont}");
    let zoh = run(Simulation::new().dt(1e-3).duration(1.0).zero_order_hold(0.1));
    assert!((zoh - 0.8f64.powi(10)).abs() < 1e-12, "{zoh}");
}

#[test]
fn saturation_clamps_the_input_and_is_reported() {
    // u = −10x from x = 5 saturates at −1 until x = 0.1 (t = 4.9), so x(1) = 4 exactly.
    let sim = Simulation::new().dt(1e-2).duration(1.0).saturation(-1.0, 1.0);
    let out = sim
        .run(&Integrator1, &Gain(10.0), [5.0], |s| assert!(s.u.abs() <= 1.0))
        .unwrap();
    assert!((out.last.x[0] - 4.0).abs() < 1e-12, "{}", out.last.x[0]);
    assert!(out.saturated);
    assert_eq!(out.peak_abs_u, 1.0);
    let free = Simulation::new()
        .dt(1e-2)
        .duration(1.0)
        .run(&Integrator1, &Gain(10.0), [5.0], |_| {})
        .unwrap();
    assert!(!free.saturated);
    assert!((free.peak_abs_u - 50.0).abs() < 1e-12);
}

#[test]
fn samples_follow_sample_every_and_the_callback_can_stop() {
    let sim = Simulation::new().dt(0.01).duration(1.0).sample_every(10);
    let mut times = Vec::new();
    let out = sim.run(&Integrator1, &Gain(1.0), [1.0], |s| times.push(s.t)).unwrap();
    assert_eq!(times.len(), 11);
    for (j, t) in times.iter().enumerate() {
        assert!((t - 0.1 * j as f64).abs() < 1e-12);
    }
    assert!(!out.stopped_early);
    assert_eq!(out.steps, 100);

    // stop once x < 0.5: e^{−t} = 0.5 at t = ln 2 ≈ 0.693, first sample after: 0.7
    let out = sim
        .run(&Integrator1, &Gain(1.0), [1.0], |s| {
            if s.x[0] < 0.5 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
    assert!(out.stopped_early);
    assert!((out.last.t - 0.7).abs() < 1e-12);
    assert_eq!(out.steps, 70);
}

/// x' = x² + u (finite escape time 1 from x = 1 with u = 0).
struct Blowup;
impl Plant<1> for Blowup {
    fn dynamics(&self, x: &[f64; 1], u: f64) -> [f64; 1] {
        [x[0] * x[0] + u]
    }
}
struct Zero;
impl Controller<1> for Zero {
    fn control(&self, _: &[f64; 1]) -> f64 {
        0.0
    }
    fn try_control(&self, _: &[f64; 1]) -> Result<f64, ControlError> {
        Ok(0.0)
    }
}

#[test]
fn a_diverging_state_is_a_typed_error_not_nan() {
    let err = Simulation::new()
        .dt(1e-3)
        .duration(2.0)
        .run(&Blowup, &Zero, [1.0], |s| assert!(s.x[0].is_finite()))
        .unwrap_err();
    assert_eq!(err.kind, SimErrorKind::NonFiniteState { index: 0 });
    // x = 1/(1 − t) escapes at t = 1; RK4's solution a few steps later (it lags the pole)
    assert!(err.t < 1.05 && err.t > 0.95, "t = {}", err.t);
    assert!(err.x[0].is_finite());
    assert!(err.to_string().contains("x[0]"));
}

/// A controller that refuses negative x and returns NaN at x in [0, 0.195).
struct Picky;
impl Controller<1> for Picky {
    fn control(&self, x: &[f64; 1]) -> f64 {
        if x[0] < 0.195 {
            f64::NAN
        } else {
            -1.0
        }
    }
    fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> {
        if x[0] < 0.0 {
            Err(ControlError::SingularInputGain { value: 0.0 })
        } else {
            Ok(self.control(x))
        }
    }
}

#[test]
fn controller_errors_and_non_finite_inputs_are_reported_with_time_and_state() {
    // from x = 1 with u = −1: x = 0.19 < 0.195 first at t = 0.81, where Ok(NaN) comes back.
    let err = Simulation::new()
        .dt(1e-2)
        .duration(2.0)
        .zero_order_hold(1e-2)
        .run(&Integrator1, &Picky, [1.0], |_| {})
        .unwrap_err();
    assert!(matches!(err.kind, SimErrorKind::NonFiniteInput { value } if value.is_nan()));
    assert!((err.t - 0.81).abs() < 1e-9, "t = {}", err.t);
    // starting where try_control refuses: the controller's own error at t = 0
    let err = Simulation::new().run(&Integrator1, &Picky, [-1.0], |_| {}).unwrap_err();
    assert_eq!(
        err.kind,
        SimErrorKind::Control(ControlError::SingularInputGain { value: 0.0 })
    );
    assert_eq!(err.t, 0.0);
    // a refusal inside the step (every-stage mode) is caught as well: Euler from x = 0.2
    // with dt = 0.01 lands at 0.19, where the input is NaN: an error, not a NaN state.
    let err = Simulation::new()
        .dt(1e-2)
        .integrator(Euler)
        .run(&Integrator1, &Picky, [0.2], |_| {})
        .unwrap_err();
    assert!(matches!(err.kind, SimErrorKind::NonFiniteInput { .. }));
    assert!((err.x[0] - 0.19).abs() < 1e-12 && (err.t - 0.01).abs() < 1e-12, "{err}");
    // with RK4 the NaN appears inside a stage of the first step: reported at t = 0
    let err = Simulation::new()
        .dt(1e-1)
        .run(&Integrator1, &Picky, [0.2], |_| {})
        .unwrap_err();
    assert!(matches!(err.kind, SimErrorKind::NonFiniteInput { .. }));
    assert_eq!((err.t, err.x), (0.0, [0.2]));
}

#[test]
fn invalid_settings_are_errors() {
    let bad = [
        Simulation::new().dt(0.0),
        Simulation::new().dt(f64::NAN),
        Simulation::new().duration(-1.0),
        Simulation::new().zero_order_hold(0.0),
        Simulation::new().saturation(1.0, -1.0),
        Simulation::new().sample_every(0),
    ];
    for sim in bad {
        let err = sim.run(&Integrator1, &Gain(1.0), [1.0], |_| {}).unwrap_err();
        assert!(matches!(err.kind, SimErrorKind::InvalidConfig(_)), "{err}");
    }
    let err = Simulation::new()
        .run(&Integrator1, &Gain(1.0), [f64::INFINITY], |_| {})
        .unwrap_err();
    assert_eq!(err.kind, SimErrorKind::NonFiniteState { index: 0 });
}

#[test]
fn settling_is_the_start_of_the_final_stay_inside() {
    let mut s = Settling::new([0.0], 0.1);
    for (t, x) in [(0.0, 1.0), (1.0, 0.05), (2.0, 0.2), (3.0, 0.05), (4.0, 0.01)] {
        s.observe(&pi_runtime::simulate::Sample::<1> { t, x: [x], u: 0.0, r: [], xi: [] });
    }
    assert_eq!(s.settling_time(), Some(3.0));
    s.observe(&pi_runtime::simulate::Sample::<1> {
        t: 5.0,
        x: [0.5],
        u: 0.0,
        r: [],
        xi: [],
    });
    assert_eq!(s.settling_time(), None);
    assert!((Settling::relative([3.0f64, 4.0], 1e-6).radius() - 6e-6).abs() < 1e-18);
}

#[test]
fn trajectory_collects_samples_and_writes_csv() {
    let sim = Simulation::new().dt(0.1).duration(1.0);
    let (traj, result): (Trajectory<1>, _) = sim.record(&Integrator1, &Gain(1.0), [1.0]);
    result.unwrap();
    assert_eq!(traj.len(), 11);
    let mut buf = Vec::new();
    traj.write_csv(&mut buf, None).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x1,u"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 11);
    for (row, s) in rows.iter().zip(&traj.samples) {
        assert_eq!(row, &vec![s.t, s.x[0], s.u]); // `{:e}` round-trips f64 exactly
    }
    let mut named = Vec::new();
    traj.write_csv(&mut named, Some(&["position"])).unwrap();
    assert!(String::from_utf8(named).unwrap().starts_with("t,position,u\n"));

    // record() keeps what came before a failure
    let (partial, result) = Simulation::new().dt(1e-3).duration(2.0).record(&Blowup, &Zero, [1.0]);
    assert!(result.is_err());
    assert!(partial.len() > 900 && partial.last().unwrap().x[0].is_finite());
}

#[test]
fn plant_and_controller_may_differ() {
    // The hand-written maglev controller designed for m_b = 3.3 (+10 %) drives the true plant.
    let plant = common::MagLev::paper();
    let ctrl = common::MagLev { m_b: 3.3, ..plant };
    let out = Simulation::new()
        .dt(1e-3)
        .duration(20.0)
        .run(&plant, &ctrl, [0.1, 0.0, 110.0], |_| {})
        .unwrap();
    // It settles, but not at the true x*: the controller's equilibrium has x3 = 2 c_c m̂_b g,
    // which holds the ball only with an offset. The run is honest about it.
    assert!(out.last.x.iter().all(|v| v.is_finite()));
    let x_star = pi_runtime::PiSystem::equilibrium(&plant);
    assert!(
        (out.last.x[0] - x_star[0]).abs() > 1e-3,
        "a wrong model leaves a position offset"
    );
}
