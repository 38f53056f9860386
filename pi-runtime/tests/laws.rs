//! Runs of every kind of law through the one `Simulation::run`: a hand-written single-input
//! controller, a plant with two inputs, a law with its own state (integral action) checked
//! against its closed-form solution and its order of convergence, the zero-order hold of the
//! law's state against the firmware recursion, and an f32 tracking run.

use pi_runtime::integrate::{Integrator, Rk4};
use pi_runtime::law::{Law, Tracking};
use pi_runtime::reference::Sine;
use pi_runtime::simulate::{SimErrorKind, Simulation};
use pi_runtime::tracking::TrackingSummary;
use pi_runtime::{ControlError, Controller, Plant, Tracker};

/// `x' = u + d`: an integrator with a constant disturbance d.
struct Disturbed {
    d: f64,
}
impl Plant<1> for Disturbed {
    fn dynamics(&self, _x: &[f64; 1], u: f64) -> [f64; 1] {
        [u + self.d]
    }
}

/// Integral action `u = −3x − 2ξ`, `ξ' = c·x` (c = 1 is the law; any other c is a wrong state
/// rate), from `ξ(0) = xi0`.
struct Integral {
    c: f64,
    xi0: f64,
}
impl Law<1> for Integral {
    type State = [f64; 1];
    type Reference = [f64; 0];
    fn initial_state(&self) -> [f64; 1] {
        [self.xi0]
    }
    fn reference(&self, _t: f64) -> [f64; 0] {
        []
    }
    fn try_input(&self, x: &[f64; 1], xi: &[f64; 1], _r: &[f64; 0]) -> Result<f64, ControlError> {
        Ok(-3.0 * x[0] - 2.0 * xi[0])
    }
    fn state_rate(&self, x: &[f64; 1], _xi: &[f64; 1], _r: &[f64; 0]) -> [f64; 1] {
        [self.c * x[0]]
    }
}

/// The closed loop `x' = −3x − 2ξ + d`, `ξ' = x` by hand: with e = ξ − d/2, `e'' + 3e' + 2e = 0`,
/// so e = A e^{−t} + B e^{−2t} with A = 2e0 + x0, B = −(x0 + e0), and x = e'.
fn exact(x0: f64, xi0: f64, d: f64, t: f64) -> (f64, f64) {
    let e0 = xi0 - d / 2.0;
    let (a, b) = (2.0 * e0 + x0, -(x0 + e0));
    let (e1, e2) = ((-t).exp(), (-2.0 * t).exp());
    (-a * e1 - 2.0 * b * e2, a * e1 + b * e2 + d / 2.0)
}

/// Largest |x − x_exact| + |ξ − ξ_exact| over the samples of a run of `sim`.
fn error_against_closed_form(sim: Simulation, law: &Integral) -> f64 {
    let (x0, d) = (1.0, 0.5);
    let mut worst = 0.0f64;
    sim.run(&Disturbed { d }, law, [x0], |s| {
        let (x, xi) = exact(x0, law.xi0, d, s.t);
        worst = worst.max((s.x[0] - x).abs() + (s.xi[0] - xi).abs());
    })
    .unwrap();
    worst
}

#[test]
fn law_state_is_integrated_with_the_plant_at_full_order() {
    // The joint (x, ξ) system is linear with eigenvalues −1 and −2, so the run can be compared
    // with its exact solution; RK4 over both states in the same stages is fourth order: the
    // error falls ~16× per halving of dt (integrating ξ apart from x, e.g. frozen over a step,
    // would be first order).
    let law = Integral { c: 1.0, xi0: -0.3 };
    let run = |dt: f64| error_against_closed_form(Simulation::new().dt(dt).duration(5.0), &law);
    let (coarse, fine) = (run(0.1), run(0.05));
    assert!(fine < 1e-5, "{fine:e}");
    let ratio = coarse / fine;
    assert!(ratio > 12.0 && ratio < 20.0, "{coarse:e} / {fine:e} = {ratio}");
}

#[test]
fn trajectories_of_a_law_with_state_write_its_state() {
    let (traj, result) = Simulation::new().dt(0.1).duration(0.1).record(&Disturbed { d: 0.5 }, &Integral { c: 1.0, xi0: 0.25 }, [1.0]);
    result.unwrap();
    let mut csv = Vec::new();
    traj.write_csv(&mut csv, None).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    // u(0) = −3·1 − 2·0.25.
    assert!(csv.starts_with("t,x1,u,xi1\n0e0,1e0,-3.5e0,2.5e-1\n"), "{csv}");
    assert_eq!(csv.lines().count(), 3);
}

#[test]
fn a_wrong_state_rate_fails_the_closed_form() {
    // ξ' = 2x instead of x: the same comparison must reject it.
    let wrong = Integral { c: 2.0, xi0: -0.3 };
    let err = error_against_closed_form(Simulation::new().dt(0.05).duration(5.0), &wrong);
    assert!(err > 1e-2, "{err:e}");
}

#[test]
fn a_held_law_state_is_only_first_order_in_the_period() {
    // Under a zero-order hold the loop is the sampled one, not the continuous one: against the
    // continuous closed form the error shrinks ~2× per halving of the period, so it fails the
    // fourth-order check above.
    let law = Integral { c: 1.0, xi0: -0.3 };
    let run = |period: f64| error_against_closed_form(Simulation::new().dt(1e-3).duration(5.0).zero_order_hold(period), &law);
    let (coarse, fine) = (run(0.02), run(0.01));
    let ratio = coarse / fine;
    assert!(fine > 1e-3 && ratio > 1.7 && ratio < 2.3, "{coarse:e} / {fine:e} = {ratio}");
}

#[test]
fn every_stage_runs_advance_plant_and_law_state_as_one_vector() {
    // The run's (x, ξ) after each step is exactly one RK4 step of the augmented system
    // [x, ξ]' = [−3x − 2ξ + d, x] on a plain array: the same stages, the same arithmetic.
    let (d, h) = (0.5, 0.01);
    let law = Integral { c: 1.0, xi0: 0.2 };
    let augmented = |z: &[f64; 2]| [-3.0 * z[0] - 2.0 * z[1] + d, z[0]];
    let mut z = [1.0, 0.2];
    let mut k = 0usize;
    Simulation::new()
        .dt(h)
        .duration(1.0)
        .run(&Disturbed { d }, &law, [1.0], |s| {
            assert_eq!([s.x[0], s.xi[0]], z, "step {k}");
            assert_eq!(s.u, -3.0 * z[0] - 2.0 * z[1]);
            z = Rk4.step(augmented, &z, h);
            k += 1;
        })
        .unwrap();
    assert_eq!(k, 101);
}

#[test]
fn zero_order_hold_updates_the_law_state_once_per_period_as_firmware_does() {
    // Held u and ξ: x' = u_j + d is constant over a period, so RK4 gives x_{j+1} = x_j + T(u_j + d),
    // and ξ_{j+1} = ξ_j + T x_j (one step of ξ' = x_j). Between samples ξ stays ξ_j.
    let (d, period) = (0.5, 0.05);
    let law = Integral { c: 1.0, xi0: 0.2 };
    let (mut x, mut xi) = (1.0f64, 0.2f64);
    let (mut k, mut held) = (0usize, f64::NAN);
    Simulation::new()
        .dt(0.01)
        .duration(1.0)
        .zero_order_hold(period)
        .run(&Disturbed { d }, &law, [1.0], |s| {
            if k % 5 == 0 {
                assert!((s.x[0] - x).abs() < 1e-12, "step {k}: {} vs {x}", s.x[0]);
                assert!((s.xi[0] - xi).abs() < 1e-12, "step {k}: {} vs {xi}", s.xi[0]);
                let u = -3.0 * x - 2.0 * xi;
                assert!((s.u - u).abs() < 1e-12);
                (x, xi) = (x + period * (u + d), xi + period * x);
                held = s.xi[0];
            } else {
                assert_eq!(s.xi[0], held, "step {k}: ξ changed between samples");
            }
            k += 1;
        })
        .unwrap();
    assert_eq!(k, 101);
}

#[test]
fn a_non_finite_law_state_is_reported_as_such() {
    struct Blows;
    impl Law<1> for Blows {
        type State = [f64; 1];
        type Reference = [f64; 0];
        fn initial_state(&self) -> [f64; 1] {
            [0.0]
        }
        fn reference(&self, _t: f64) -> [f64; 0] {
            []
        }
        fn try_input(&self, x: &[f64; 1], _xi: &[f64; 1], _r: &[f64; 0]) -> Result<f64, ControlError> {
            Ok(-x[0])
        }
        fn state_rate(&self, _x: &[f64; 1], xi: &[f64; 1], _r: &[f64; 0]) -> [f64; 1] {
            [1e300 + xi[0] * 1e300] // overflows within a few steps
        }
    }
    let e = Simulation::new().dt(0.1).duration(10.0).run(&Disturbed { d: 0.0 }, &Blows, [1.0], |_| {}).unwrap_err();
    assert_eq!(e.kind, SimErrorKind::NonFiniteLawState { index: 0 });
    let e = Simulation::new()
        .dt(0.1)
        .duration(10.0)
        .zero_order_hold(0.2)
        .run(&Disturbed { d: 0.0 }, &Blows, [1.0], |_| {})
        .unwrap_err();
    assert_eq!(e.kind, SimErrorKind::NonFiniteLawState { index: 0 });
}

/// A downstream crate's hand-written single-input law, exactly as written before inputs became
/// vectors, and a wrapper comparing two laws.
mod single_input_code_is_unchanged {
    use super::*;

    pub struct MyLaw {
        pub k: f64,
    }
    impl Controller<1> for MyLaw {
        fn control(&self, x: &[f64; 1]) -> f64 {
            -self.k * x[0]
        }
        fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> {
            Ok(self.control(x))
        }
    }
    /// The larger of two laws' inputs.
    pub struct Max<'a, A, B>(pub &'a A, pub &'a B);
    impl<A: Controller<1>, B: Controller<1>> Controller<1> for Max<'_, A, B> {
        fn control(&self, x: &[f64; 1]) -> f64 {
            self.0.control(x).max(self.1.control(x))
        }
        fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> {
            Ok(self.0.try_control(x)?.max(self.1.try_control(x)?))
        }
    }

    #[test]
    fn runs_as_a_static_law() {
        // x' = u + 0 under u = −2x from x = 1: x(t) = e^{−2t}.
        let law = MyLaw { k: 2.0 };
        let out = Simulation::new().dt(1e-3).duration(1.0).run(&Disturbed { d: 0.0 }, &law, [1.0], |_| {}).unwrap();
        assert!((out.last.x[0] - (-2.0f64).exp()).abs() < 1e-12);
        assert_eq!(out.last.xi, [0.0; 0]);
        // For x > 0, max(−x, −2x) = −x: x(t) = e^{−t}.
        let both = Max(&MyLaw { k: 1.0 }, &law);
        let out = Simulation::new().dt(1e-3).duration(1.0).run(&Disturbed { d: 0.0 }, &both, [1.0], |_| {}).unwrap();
        assert!((out.last.x[0] - (-1.0f64).exp()).abs() < 1e-12);
        // And through a trait object.
        let dynamic: &dyn Controller<1> = &law;
        let out = Simulation::new().dt(1e-3).duration(1.0).run(&Disturbed { d: 0.0 }, dynamic, [1.0], |_| {}).unwrap();
        assert!((out.last.x[0] - (-2.0f64).exp()).abs() < 1e-12);
    }
}

/// `x_i' = u_i`: two decoupled integrators with two inputs.
struct TwoIntegrators;
impl Plant<2, f64, [f64; 2]> for TwoIntegrators {
    fn dynamics(&self, _x: &[f64; 2], u: [f64; 2]) -> [f64; 2] {
        u
    }
}
/// `u = −(a_1 x_1, a_2 x_2)`.
struct Diagonal([f64; 2]);
impl Controller<2, f64, [f64; 2]> for Diagonal {
    fn control(&self, x: &[f64; 2]) -> [f64; 2] {
        [-self.0[0] * x[0], -self.0[1] * x[1]]
    }
    fn try_control(&self, x: &[f64; 2]) -> Result<[f64; 2], ControlError> {
        Ok(self.control(x))
    }
}

#[test]
fn a_plant_with_two_inputs_runs_through_the_same_code() {
    // x_i(t) = x_i(0) e^{−a_i t}.
    let sim = Simulation::new().dt(1e-3).duration(2.0);
    let out = sim.run(&TwoIntegrators, &Diagonal([1.0, 3.0]), [1.0, -2.0], |_| {}).unwrap();
    assert!((out.last.x[0] - (-2.0f64).exp()).abs() < 1e-12);
    assert!((out.last.x[1] + 2.0 * (-6.0f64).exp()).abs() < 1e-12);
    assert_eq!(out.peak_abs_u, 6.0); // |u_2(0)| = 3 · 2
    // Saturation clamps each component: |u_2| ≤ 1 while the first stays free.
    let (traj, result) = sim.saturation(-1.0, 1.0).record(&TwoIntegrators, &Diagonal([1.0, 3.0]), [1.0, -2.0]);
    let out = result.unwrap();
    assert!(out.saturated && out.peak_abs_u == 1.0);
    assert_eq!(traj.samples[0].u, [-1.0, 1.0]);
    let mut csv = Vec::new();
    traj.write_csv(&mut csv, None).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    assert!(csv.starts_with("t,x1,x2,u1,u2\n0e0,1e0,-2e0,-1e0,1e0\n"), "{csv}");
}

#[test]
fn a_non_finite_component_of_a_vector_input_stops_the_run() {
    let e = Simulation::new()
        .dt(0.1)
        .run(&TwoIntegrators, &Diagonal([f64::NAN, 1.0]), [1.0, 1.0], |_| {})
        .unwrap_err();
    assert!(matches!(e.kind, SimErrorKind::NonFiniteInput { value } if value.is_nan()));
}

/// x1' = x2, x2' = u in f32, following r = sin t under the α = (2, 2) Theorem 1 law by hand.
struct DoubleIntegrator32;
impl Plant<2, f32> for DoubleIntegrator32 {
    fn dynamics(&self, x: &[f32; 2], u: f32) -> [f32; 2] {
        [x[1], u]
    }
}
struct Pd32;
impl Tracker<2, 3, f32> for Pd32 {
    fn track(&self, x: &[f32; 2], r: &[f32; 3]) -> f32 {
        let z1 = x[0] - r[0];
        r[2] - (x[1] - r[1]) - (x[1] - r[1] + z1)
    }
    fn try_track(&self, x: &[f32; 2], r: &[f32; 3]) -> Result<f32, ControlError> {
        Ok(self.track(x, r))
    }
}

#[test]
fn f32_tracking_runs_and_is_summarised_like_f64() {
    // The tracking error obeys ζ' = Aζ with A = [[−1, 1], [0, −1]]: from x(0) = (1, 0),
    // r(0) = (0, 1, 0), ζ(0) = (1, 0), so e(t) = e^{−t} exactly. The f32 run rounds each of its
    // 10⁴ steps to ε_f32 ≈ 1.2e-7 of values of order 2, and the loop (rate 1) forgets an error
    // over a time 1, i.e. 10³ steps: at most about 2.4e-4 of accumulated rounding.
    let reference = Sine::new(1.0, 1.0, 0.0, 0.0);
    let sim = Simulation::<Rk4, f32>::default().dt(1e-3).duration(10.0);
    let mut summary = TrackingSummary::new(0.0, 1e-3);
    let mut worst = 0.0f64;
    let (traj, result) = sim.record(&DoubleIntegrator32, &Tracking::new(&Pd32, &reference), [1.0, 0.0]);
    result.unwrap();
    for s in &traj.samples {
        summary.observe(s);
        let t = s.t as f64;
        worst = worst.max((s.error() as f64 - (-t).exp()).abs());
    }
    assert!(worst < 5e-4, "{worst:e}");
    assert!((summary.max_abs_error() - 1.0).abs() < 1e-6); // e(0) = 1
    assert!(summary.tube_entry_time().is_some());
    let mut csv = Vec::new();
    traj.write_csv(&mut csv, None).unwrap();
    assert!(String::from_utf8(csv).unwrap().starts_with("t,x1,x2,u,r0,r1,r2,e\n"));
}
