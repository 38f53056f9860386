//! The feedback laws a run takes: the [`Law`] trait (input, the law's own state ξ, reference
//! values), every [`Controller`] as a static regulation law, and [`Tracking`], a [`Tracker`]
//! following a [`Reference`].
//!
//! A law computes the input `u = k(x, ξ, r)` from the plant's state x, its own state ξ (an
//! estimator θ̂, an observer's x̂; `[S; 0]` for none) and the reference values
//! `r = [r_0, …, r_{K−1}]` at the time (`[S; 0]` for none), and advances ξ by `ξ' = h(x, ξ, r)`.
//! [`Simulation::run`](crate::simulate::Simulation::run) integrates x and ξ together, in the same
//! integrator stages, or, under a zero-order hold, updates ξ once per control period as firmware
//! does (see [`InputUpdate::ZeroOrderHold`](crate::simulate::InputUpdate::ZeroOrderHold)).
//!
//! # A law with state: integral action
//!
//! The plant `x' = u + d` with an unknown constant disturbance d, under
//! `u = −3x − 2ξ`, `ξ' = x`: the integral ξ of the error settles at `d/2`, which cancels d.
//!
//! ```
//! use pi_runtime::law::Law;
//! use pi_runtime::simulate::Simulation;
//! use pi_runtime::{ControlError, Plant};
//!
//! struct Disturbed { d: f64 }
//! impl Plant<1> for Disturbed {
//!     fn dynamics(&self, _x: &[f64; 1], u: f64) -> [f64; 1] { [u + self.d] }
//! }
//! struct Integral;
//! impl Law<1> for Integral {
//!     type State = [f64; 1];
//!     type Reference = [f64; 0];
//!     fn initial_state(&self) -> [f64; 1] { [0.0] }
//!     fn reference(&self, _t: f64) -> [f64; 0] { [] }
//!     fn try_input(&self, x: &[f64; 1], xi: &[f64; 1], _r: &[f64; 0]) -> Result<f64, ControlError> {
//!         Ok(-3.0 * x[0] - 2.0 * xi[0])
//!     }
//!     fn state_rate(&self, x: &[f64; 1], _xi: &[f64; 1], _r: &[f64; 0]) -> [f64; 1] { *x }
//! }
//!
//! let out = Simulation::new().dt(1e-2).duration(20.0).run(&Disturbed { d: 0.5 }, &Integral, [1.0], |_| {})?;
//! assert!(out.last.x[0].abs() < 1e-6);
//! assert!((out.last.xi[0] - 0.25).abs() < 1e-6); // ξ → d/2
//! # Ok::<(), pi_runtime::simulate::SimError<1>>(())
//! ```
//!
//! # Tracking
//!
//! ```
//! use pi_runtime::law::Tracking;
//! use pi_runtime::reference::Sine;
//! use pi_runtime::simulate::Simulation;
//! use pi_runtime::tracking::TrackingSummary;
//! use pi_runtime::{ControlError, Plant, Tracker};
//!
//! // x1' = x2, x2' = u following r = sin t: the Theorem 1 law with α = (2, 2) by hand
//! // (docs/method.md §4): ζ1 = x1 − r0, ζ2 = x2 − r1 + ζ1, u = r2 − (x2 − r1) − ζ2.
//! struct DoubleIntegrator;
//! impl Plant<2> for DoubleIntegrator {
//!     fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] { [x[1], u] }
//! }
//! struct Pd;
//! impl Tracker<2, 3> for Pd {
//!     fn track(&self, x: &[f64; 2], r: &[f64; 3]) -> f64 {
//!         let z1 = x[0] - r[0];
//!         r[2] - (x[1] - r[1]) - (x[1] - r[1] + z1)
//!     }
//!     fn try_track(&self, x: &[f64; 2], r: &[f64; 3]) -> Result<f64, ControlError> { Ok(self.track(x, r)) }
//! }
//!
//! let mut summary = TrackingSummary::new(10.0, 1e-6);
//! let reference = Sine::new(1.0, 1.0, 0.0, 0.0);
//! let law = Tracking::new(&Pd, &reference);
//! Simulation::new().dt(1e-3).duration(20.0).run(&DoubleIntegrator, &law, [1.0, 0.0], |s| summary.observe(s))?;
//! assert!(summary.max_abs_error() < 1e-3); // |x1 − r0| over t ≥ 10
//! # Ok::<(), pi_runtime::simulate::SimError<2>>(())
//! ```

use crate::reference::Reference;
use crate::{ControlError, Controller, Scalar, Signal, Tracker};

/// A feedback law `u = k(x, ξ, r)` with its own state `ξ' = h(x, ξ, r)`, for a plant with N
/// states, the scalar S and the input U (`S`, or `[S; M]` for M inputs).
///
/// Every [`Controller`] is one with no state and no reference, and [`Tracking`] makes a
/// [`Tracker`] one with reference values and no state. A law with state implements it directly
/// (the module documentation has an example), at a concrete scalar: `Law<N, f64>` or
/// `Law<N, f32>`. A generic `impl<S: Scalar> Law<N, S> for MyLaw` is refused as overlapping the
/// impl for controllers, since another crate could make `MyLaw` a `Controller` at a scalar type
/// of its own; write one impl per scalar (a macro can stamp them out).
pub trait Law<const N: usize, S = f64, U = S> {
    /// The law's state ξ: `[S; Q]`, or `[S; 0]` for a static law.
    type State: Signal<S>;
    /// The reference values the law reads at each time: `[S; K]`, or `[S; 0]` for none.
    type Reference: Signal<S>;
    /// ξ at the start of a run.
    fn initial_state(&self) -> Self::State;
    /// The reference values at time `t`.
    fn reference(&self, t: S) -> Self::Reference;
    /// The input at plant state `x`, law state `xi` and reference values `r`, or why there is none.
    fn try_input(&self, x: &[S; N], xi: &Self::State, r: &Self::Reference) -> Result<U, ControlError>;
    /// `ξ' = h(x, ξ, r)`.
    fn state_rate(&self, x: &[S; N], xi: &Self::State, r: &Self::Reference) -> Self::State;
}

/// A static regulation law: `u = k(x)`, no state, no reference.
impl<const N: usize, S: Scalar, U, C: Controller<N, S, U> + ?Sized> Law<N, S, U> for C {
    type State = [S; 0];
    type Reference = [S; 0];
    #[inline(always)]
    fn initial_state(&self) -> [S; 0] {
        []
    }
    #[inline(always)]
    fn reference(&self, _t: S) -> [S; 0] {
        []
    }
    #[inline(always)]
    fn try_input(&self, x: &[S; N], _xi: &[S; 0], _r: &[S; 0]) -> Result<U, ControlError> {
        self.try_control(x)
    }
    #[inline(always)]
    fn state_rate(&self, _x: &[S; N], _xi: &[S; 0], _r: &[S; 0]) -> [S; 0] {
        []
    }
}

/// A [`Tracker`] following a [`Reference`]: the law `u = k(x, r(t))`, with the reference values
/// `r(t) = [r_0, …, r_{K−1}]` rounded to the run's scalar (the references compute in f64).
///
/// In every-stage runs the reference is evaluated at each integrator stage's own time, so the
/// closed loop integrated is exactly the non-autonomous `x' = f(x, k(x, r(t)))` of the theory,
/// at the integrator's full order; under a zero-order hold it is sampled with the state.
#[derive(Debug)]
pub struct Tracking<'a, T: ?Sized, R: ?Sized, const K: usize> {
    tracker: &'a T,
    reference: &'a R,
}

impl<T: ?Sized, R: ?Sized, const K: usize> Clone for Tracking<'_, T, R, K> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T: ?Sized, R: ?Sized, const K: usize> Copy for Tracking<'_, T, R, K> {}

impl<'a, T: ?Sized, R: Reference<K> + ?Sized, const K: usize> Tracking<'a, T, R, K> {
    /// `tracker` following `reference`.
    pub fn new(tracker: &'a T, reference: &'a R) -> Self {
        Tracking { tracker, reference }
    }
}

// One impl per scalar and input shape rather than one generic over S: a generic impl could
// overlap the blanket impl for controllers (a downstream crate may implement `Controller` for
// `Tracking` at a scalar type of its own), which these concrete ones cannot.
macro_rules! tracking_law {
    ($s:ty, $u:ty $(, const $m:ident)?) => {
        impl<const N: usize, const K: usize, $(const $m: usize,)? T, R> Law<N, $s, $u> for Tracking<'_, T, R, K>
        where
            T: Tracker<N, K, $s, $u> + ?Sized,
            R: Reference<K> + ?Sized,
        {
            type State = [$s; 0];
            type Reference = [$s; K];
            #[inline(always)]
            fn initial_state(&self) -> [$s; 0] {
                []
            }
            #[inline(always)]
            fn reference(&self, t: $s) -> [$s; K] {
                crate::scalar::narrow(&self.reference.at(t.widen()))
            }
            #[inline(always)]
            fn try_input(&self, x: &[$s; N], _xi: &[$s; 0], r: &[$s; K]) -> Result<$u, ControlError> {
                self.tracker.try_track(x, r)
            }
            #[inline(always)]
            fn state_rate(&self, _x: &[$s; N], _xi: &[$s; 0], _r: &[$s; K]) -> [$s; 0] {
                []
            }
        }
    };
}
tracking_law!(f64, f64);
tracking_law!(f64, [f64; M], const M);
tracking_law!(f32, f32);
tracking_law!(f32, [f32; M], const M);
