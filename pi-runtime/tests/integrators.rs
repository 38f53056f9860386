//! Integrators: observed order of accuracy, and a closed-loop RK4 run against `ode_solvers`' Dopri5.

mod common;

use common::MagLev;
use ode_solvers::dop_shared::OutputType;
use ode_solvers::{Dopri5, System, Vector3};
use pi_runtime::integrate::{Euler, Heun, Integrator, Rk4};
use pi_runtime::simulate::Simulation;
use pi_runtime::{Controller, Plant};

/// A nonlinear 2-D problem with a known solution: the logistic equation x' = x(1 − x) in the
/// first component and the rotation y' = (y2, −y1) coupled through nothing (so the solver has
/// to handle both a nonlinear and an oscillatory component at once).
fn rhs(x: &[f64; 3]) -> [f64; 3] {
    [x[0] * (1.0 - x[0]), x[2], -x[1]]
}
fn exact(t: f64) -> [f64; 3] {
    let x0 = 0.1;
    [x0 * t.exp() / (1.0 - x0 + x0 * t.exp()), t.sin(), t.cos()]
}

fn global_error<I: Integrator>(method: I, dt: f64) -> f64 {
    let t_end = 2.0;
    let n = (t_end / dt).round() as usize;
    let mut x = exact(0.0);
    for _ in 0..n {
        x = method.step(rhs, &x, dt);
    }
    let e = exact(t_end);
    x.iter().zip(e).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
}

/// log2 of the error ratio when halving dt; dt chosen so the errors are far above rounding
/// (≥ 1e-9) and in the asymptotic range (the next term changes the order by < 0.1).
fn observed_order<I: Integrator + Copy>(method: I, dt: f64) -> f64 {
    let e1 = global_error(method, dt);
    let e2 = global_error(method, dt / 2.0);
    assert!(e2 > 1e-11, "error {e2:e} too close to rounding to measure an order");
    (e1 / e2).log2()
}

#[test]
fn euler_is_first_order() {
    let p = observed_order(Euler, 1e-3);
    assert!((p - 1.0).abs() < 0.05, "observed order {p}");
    assert_eq!(Euler::ORDER, 1);
}

#[test]
fn heun_is_second_order() {
    let p = observed_order(Heun, 1e-2);
    assert!((p - 2.0).abs() < 0.05, "observed order {p}");
    assert_eq!(Heun::ORDER, 2);
}

#[test]
fn rk4_is_fourth_order() {
    // ratio ≈ 16 when halving dt
    let p = observed_order(Rk4, 0.1);
    assert!((p - 4.0).abs() < 0.1, "observed order {p}");
    assert_eq!(Rk4::ORDER, 4);
}

struct ClosedLoop(MagLev);

impl System<f64, Vector3<f64>> for ClosedLoop {
    fn system(&self, _t: f64, y: &Vector3<f64>, dy: &mut Vector3<f64>) {
        let x = [y[0], y[1], y[2]];
        let f = self.0.dynamics(&x, self.0.control(&x));
        dy.copy_from_slice(&f);
    }
}

#[test]
fn closed_loop_rk4_agrees_with_dopri5() {
    // Magnetic levitation (E2) from a start far from x*, over 3 s (the transient).
    let sys = MagLev::paper();
    let x0 = [0.2, -0.5, 60.0];
    let t_end = 3.0;
    let out = Simulation::new()
        .dt(1e-4)
        .duration(t_end)
        .run(&sys, &sys, x0, |_| {})
        .expect("the closed loop is well defined along this run");

    // Sparse output: the solver's own accepted steps, the last one landing on t_end.
    let mut solver = Dopri5::from_param(
        ClosedLoop(sys),
        0.0,
        t_end,
        t_end,
        Vector3::from(x0),
        1e-13,
        1e-13,
        0.9,
        0.04,
        0.2,
        10.0,
        0.1,
        0.0,
        1_000_000,
        1000,
        OutputType::Sparse,
    );
    solver.integrate().expect("Dopri5 integrates the closed loop");
    let y = solver.y_out().last().unwrap();
    let (t_last, _) = (solver.x_out().last().copied().unwrap(), ());
    assert!((t_last - t_end).abs() < 1e-12);
    assert!((out.last.t - t_end).abs() < 1e-9);
    // RK4 at dt = 1e-4 has a global error of order dt⁴·C ≈ 1e-12 here, Dopri5 is run at 1e-13:
    // the two must agree to 1e-9 relative to the state's size (x3 ≈ 100).
    let scale = 1.0 + out.last.x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    for i in 0..3 {
        let d = (out.last.x[i] - y[i]).abs();
        assert!(
            d < 1e-9 * scale,
            "component {i}: rk4 {} vs dopri5 {} (diff {d:e})",
            out.last.x[i],
            y[i]
        );
    }
    // The comparison is sharp: Euler at the same step misses by far more.
    let euler = Simulation::new()
        .dt(1e-4)
        .duration(t_end)
        .integrator(Euler)
        .run(&sys, &sys, x0, |_| {})
        .unwrap();
    let d = (0..3).map(|i| (euler.last.x[i] - y[i]).abs()).fold(0.0, f64::max);
    assert!(d > 1e-6 * scale, "Euler should be visibly less accurate, diff {d:e}");
}
