//! Fixed-step explicit Runge–Kutta integrators for `x' = f(x)` on any [`Signal`] of a
//! [`Scalar`] S (`f64` or `f32`): a state `[S; N]`, or the pair `([S; N], [S; Q])` of a plant's
//! and a law's state advanced in the same stages. The f32 step is the one firmware would take.
//!
//! `no_std`, no allocation: every stage is a stack value. Time does not appear in the
//! signature because a closed loop under static state feedback is autonomous; a
//! time-varying right-hand side can capture the time in its closure.
//!
//! ```
//! use pi_runtime::integrate::{Integrator, Rk4};
//!
//! // x' = -x from x(0) = 1, ten steps of 0.1: x(1) ≈ e^{-1}.
//! let mut x = [1.0];
//! for _ in 0..10 {
//!     x = Rk4.step(|x: &[f64; 1]| [-x[0]], &x, 0.1);
//! }
//! assert!((x[0] - (-1.0f64).exp()).abs() < 1e-6);
//! ```

use crate::{Scalar, Signal};

/// One step of a fixed-step integration method.
pub trait Integrator {
    /// Order of accuracy p: the global error shrinks like `dt^p`.
    const ORDER: u32;
    /// Right-hand-side evaluations per step.
    const STAGES: usize;
    /// Short name, for tables.
    const NAME: &'static str;

    /// Advances `x' = f(x)` from `x` by `dt`, in the scalar of `x`, component by component.
    fn step<S: Scalar, V: Signal<S>, F: Fn(&V) -> V>(&self, f: F, x: &V, dt: S) -> V;
}

/// `x + h · k`, element-wise.
#[inline(always)]
fn axpy<S: Scalar, V: Signal<S>>(x: &V, h: S, k: &V) -> V {
    V::from_fn(|i| x.component(i) + h * k.component(i))
}

/// Forward Euler: first order, one evaluation per step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Euler;

/// Heun's method (explicit trapezoid): second order, two evaluations per step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Heun;

/// The classical fourth-order Runge–Kutta method: four evaluations per step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rk4;

impl Integrator for Euler {
    const ORDER: u32 = 1;
    const STAGES: usize = 1;
    const NAME: &'static str = "Euler";

    #[inline]
    fn step<S: Scalar, V: Signal<S>, F: Fn(&V) -> V>(&self, f: F, x: &V, dt: S) -> V {
        axpy(x, dt, &f(x))
    }
}

impl Integrator for Heun {
    const ORDER: u32 = 2;
    const STAGES: usize = 2;
    const NAME: &'static str = "Heun";

    #[inline]
    fn step<S: Scalar, V: Signal<S>, F: Fn(&V) -> V>(&self, f: F, x: &V, dt: S) -> V {
        let k1 = f(x);
        let k2 = f(&axpy(x, dt, &k1));
        let half = S::narrow(0.5);
        V::from_fn(|i| x.component(i) + half * dt * (k1.component(i) + k2.component(i)))
    }
}

impl Integrator for Rk4 {
    const ORDER: u32 = 4;
    const STAGES: usize = 4;
    const NAME: &'static str = "RK4";

    #[inline]
    fn step<S: Scalar, V: Signal<S>, F: Fn(&V) -> V>(&self, f: F, x: &V, dt: S) -> V {
        let (half, two, six) = (S::narrow(0.5), S::narrow(2.0), S::narrow(6.0));
        let h2 = half * dt;
        let k1 = f(x);
        let k2 = f(&axpy(x, h2, &k1));
        let k3 = f(&axpy(x, h2, &k2));
        let k4 = f(&axpy(x, dt, &k3));
        let c = |k: &V, i| k.component(i);
        V::from_fn(|i| c(x, i) + dt / six * (c(&k1, i) + two * c(&k2, i) + two * c(&k3, i) + c(&k4, i)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_step_matches_the_taylor_series_on_a_linear_problem() {
        // For x' = λx one step of an order-p Runge–Kutta method with p = s ≤ 4 stages
        // multiplies x by the degree-p Taylor polynomial of e^{λh}: exact identities.
        let (l, h) = (-0.7, 0.3);
        let z: f64 = l * h;
        let f = |x: &[f64; 1]| [l * x[0]];
        let tol = 1e-15; // a few rounding errors on values of order 1
        assert!((Euler.step(f, &[1.0], h)[0] - (1.0 + z)).abs() < tol);
        assert!((Heun.step(f, &[1.0], h)[0] - (1.0 + z + z * z / 2.0)).abs() < tol);
        let t4 = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
        assert!((Rk4.step(f, &[1.0], h)[0] - t4).abs() < tol);
    }
}
