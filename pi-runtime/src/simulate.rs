//! Closed-loop simulation of a [`Plant`] under a [`Controller`].
//!
//! Plant and controller are separate values, so a controller built for wrong parameter
//! values can drive the true plant (robustness studies). The input is either re-evaluated
//! at every integrator stage (the continuous-time closed loop of the theory) or sampled
//! with a zero-order hold (what firmware does), and may be saturated. Samples go to a
//! callback: nothing is allocated in the loop, so this runs in `no_std`. With `std`,
//! [`Trajectory`] collects the samples and writes CSV.
//!
//! A non-finite state or input stops the run with a [`SimError`] telling when, where, and
//! why (the controller's own [`ControlError`] when `try_control` refuses).
//!
//! Everything is generic over the [`Scalar`] (`f64` by default): a `Simulation<Rk4, f32>`
//! runs an f32 plant under its f32 law with f32 arithmetic throughout, as firmware would, so
//! it can be compared with the f64 run of the same design (see [`Simulation::scalar`]).
//!
//! ```
//! use pi_runtime::{ControlError, Controller, Plant};
//! use pi_runtime::simulate::{Simulation, Settling};
//!
//! // A double integrator x1' = x2, x2' = u under u = -x1 - 2 x2 (both poles at -1).
//! struct DoubleIntegrator;
//! impl Plant<2> for DoubleIntegrator {
//!     fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] { [x[1], u] }
//! }
//! struct Pd;
//! impl Controller<2> for Pd {
//!     fn control(&self, x: &[f64; 2]) -> f64 { -x[0] - 2.0 * x[1] }
//!     fn try_control(&self, x: &[f64; 2]) -> Result<f64, ControlError> { Ok(self.control(x)) }
//! }
//!
//! let sim = Simulation::new()
//!     .dt(1e-3)                 // integration step (RK4 by default)
//!     .duration(20.0)
//!     .zero_order_hold(1e-2)    // u sampled every 10 ms and held
//!     .saturation(-5.0, 5.0);
//! let mut settle = Settling::relative([0.0, 0.0], 1e-6);
//! let outcome = sim.run(&DoubleIntegrator, &Pd, [1.0, 0.0], |s| settle.observe(s))?;
//! assert!(outcome.last.x[0].abs() < 1e-6);
//! assert!(settle.settling_time().unwrap() < 20.0);
//! assert!(outcome.peak_abs_u <= 1.0 + 1e-12);
//! # Ok::<(), pi_runtime::simulate::SimError<2>>(())
//! ```

// NaN must fail range checks, hence `!(a <= b)`; `%` rather than `is_multiple_of` and
// `map_or` rather than `is_none_or` for the crate's rust-version (1.80).
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::manual_is_multiple_of, clippy::unnecessary_map_or)]

use core::cell::Cell;
use core::fmt;
use core::ops::ControlFlow;

use crate::integrate::{Integrator, Rk4};
use crate::{ControlError, Controller, Plant, Scalar};

/// How the input is updated during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputUpdate<S = f64> {
    /// `u = k(x)` at every stage of every integration step: the continuous-time closed loop.
    EveryStage,
    /// `u` sampled at `t = j · period` and held constant until the next sample, as firmware
    /// does. The integration step is shortened, if needed, so that it divides the period.
    ZeroOrderHold {
        /// The control period, in the model's time unit.
        period: S,
    },
}

/// Configuration of a closed-loop run, built with chained methods.
///
/// Defaults: [`Rk4`], `dt = 1e-3`, `duration = 10`, [`InputUpdate::EveryStage`], no
/// saturation, a sample after every integration step. The scalar S (f64 by default) is
/// the type of the state, the input, the time and every setting.
#[derive(Debug, Clone, Copy)]
pub struct Simulation<I = Rk4, S = f64> {
    integrator: I,
    dt: S,
    duration: S,
    input: InputUpdate<S>,
    saturation: Option<(S, S)>,
    sample_every: usize,
}

impl<S: Scalar> Default for Simulation<Rk4, S> {
    fn default() -> Self {
        Simulation {
            integrator: Rk4,
            dt: S::narrow(1e-3),
            duration: S::narrow(10.0),
            input: InputUpdate::EveryStage,
            saturation: None,
            sample_every: 1,
        }
    }
}

impl Simulation<Rk4> {
    /// The default f64 configuration (see the type's documentation). For another scalar use
    /// `Simulation::<Rk4, f32>::default()`, or [`Simulation::scalar`] on a configured one.
    pub fn new() -> Self {
        Self::default()
    }
}

/// One recorded instant of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize, S = f64> {
    /// Time.
    pub t: S,
    /// State at `t`.
    pub x: [S; N],
    /// Input applied from `t` on (after saturation; the held value under zero-order hold).
    pub u: S,
}

/// What a run that did not fail reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<const N: usize, S = f64> {
    /// The last sample (the final state when the run was not stopped by the callback).
    pub last: Sample<N, S>,
    /// Integration steps taken.
    pub steps: usize,
    /// The integration step used (≤ the configured `dt`; see [`InputUpdate::ZeroOrderHold`]).
    pub step: S,
    /// Largest |u| applied, over every evaluation of the input.
    pub peak_abs_u: S,
    /// Whether the saturation was ever active.
    pub saturated: bool,
    /// Whether the callback stopped the run before the configured duration.
    pub stopped_early: bool,
}

/// Why a run failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimErrorKind {
    /// The configuration is unusable (the message says which setting).
    InvalidConfig(&'static str),
    /// The controller refused to produce an input (`try_control` returned an error).
    Control(ControlError),
    /// The controller returned a non-finite input.
    NonFiniteInput {
        /// The value returned (widened to f64 for an f32 run).
        value: f64,
    },
    /// State component `index` (0-based) became NaN or infinite.
    NonFiniteState {
        /// 0-based index into the state array.
        index: usize,
    },
}

/// A failed run: when, at which state, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimError<const N: usize, S = f64> {
    /// Start time of the integration step that failed (0 for a bad initial state or config).
    pub t: S,
    /// The last state known to be finite: the state at `t`.
    pub x: [S; N],
    /// What went wrong.
    pub kind: SimErrorKind,
}

impl fmt::Display for SimErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimErrorKind::InvalidConfig(what) => write!(f, "invalid simulation setting: {what}"),
            SimErrorKind::Control(e) => write!(f, "controller failed: {e}"),
            SimErrorKind::NonFiniteInput { value } => write!(f, "the controller returned u = {value}"),
            SimErrorKind::NonFiniteState { index } => {
                write!(f, "state component x[{index}] became non-finite")
            }
        }
    }
}

impl<const N: usize, S: fmt::Display + fmt::Debug> fmt::Display for SimError<N, S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (at t = {}, from x = {:?})", self.kind, self.t, self.x)
    }
}

impl<const N: usize, S: fmt::Display + fmt::Debug> core::error::Error for SimError<N, S> {}

impl<const N: usize, S: Scalar> SimError<N, S> {
    /// The same error with time and state widened to f64 (exact).
    pub fn widen(&self) -> SimError<N> {
        SimError { t: self.t.widen(), x: crate::scalar::widen(&self.x), kind: self.kind }
    }
}

impl<I: Integrator, S: Scalar> Simulation<I, S> {
    /// The same configuration in another scalar (settings rounded to it): e.g. the f32 run of
    /// an f64 configuration, to compare a firmware law with its f64 original.
    pub fn scalar<T: Scalar>(self) -> Simulation<I, T> {
        let to = |v: S| T::narrow(v.widen());
        Simulation {
            integrator: self.integrator,
            dt: to(self.dt),
            duration: to(self.duration),
            input: match self.input {
                InputUpdate::EveryStage => InputUpdate::EveryStage,
                InputUpdate::ZeroOrderHold { period } => InputUpdate::ZeroOrderHold { period: to(period) },
            },
            saturation: self.saturation.map(|(lo, hi)| (to(lo), to(hi))),
            sample_every: self.sample_every,
        }
    }
    /// Uses another integrator, keeping the other settings.
    pub fn integrator<J: Integrator>(self, integrator: J) -> Simulation<J, S> {
        Simulation {
            integrator,
            dt: self.dt,
            duration: self.duration,
            input: self.input,
            saturation: self.saturation,
            sample_every: self.sample_every,
        }
    }
    /// The (largest) integration step.
    pub fn dt(mut self, dt: S) -> Self {
        self.dt = dt;
        self
    }
    /// The simulated time span, from t = 0. The run ends at the first step boundary ≥ it.
    pub fn duration(mut self, duration: S) -> Self {
        self.duration = duration;
        self
    }
    /// Samples u every `period` and holds it (see [`InputUpdate::ZeroOrderHold`]).
    pub fn zero_order_hold(mut self, period: S) -> Self {
        self.input = InputUpdate::ZeroOrderHold { period };
        self
    }
    /// Re-evaluates u at every integrator stage (the default).
    pub fn every_stage(mut self) -> Self {
        self.input = InputUpdate::EveryStage;
        self
    }
    /// Clamps the input to `[low, high]` (infinite bounds allowed).
    pub fn saturation(mut self, low: S, high: S) -> Self {
        self.saturation = Some((low, high));
        self
    }
    /// Removes the input saturation.
    pub fn no_saturation(mut self) -> Self {
        self.saturation = None;
        self
    }
    /// Calls the callback after every `k`-th integration step (and always at t = 0 and at the end).
    pub fn sample_every(mut self, k: usize) -> Self {
        self.sample_every = k;
        self
    }

    /// The configured largest integration step.
    pub fn get_dt(&self) -> S {
        self.dt
    }
    /// The configured duration.
    pub fn get_duration(&self) -> S {
        self.duration
    }
    /// The configured input update.
    pub fn get_input(&self) -> InputUpdate<S> {
        self.input
    }
    /// The configured saturation bounds.
    pub fn get_saturation(&self) -> Option<(S, S)> {
        self.saturation
    }
    /// The configured integrator (tracking runs step with it too).
    pub(crate) fn get_integrator(&self) -> &I {
        &self.integrator
    }

    /// Integration step, integration steps per input sample (1 for every-stage) and number of
    /// steps over `duration`, once the settings are checked; `sample_every` is the sampling the
    /// run uses (tracking runs sample every step, whatever is configured).
    pub(crate) fn schedule(&self, duration: S, sample_every: usize) -> Result<(S, usize, usize), &'static str> {
        if !(self.dt.is_finite() && self.dt > S::zero()) {
            return Err("dt must be finite and > 0");
        }
        if !(duration.is_finite() && duration >= S::zero()) {
            return Err("duration must be finite and >= 0");
        }
        if sample_every == 0 {
            return Err("sample_every must be >= 1");
        }
        if let Some((lo, hi)) = self.saturation {
            if !(lo <= hi) {
                return Err("saturation needs low <= high (and no NaN)");
            }
        }
        let (h, per_hold) = match self.input {
            InputUpdate::EveryStage => (self.dt, 1usize),
            InputUpdate::ZeroOrderHold { period } => {
                if !(period.is_finite() && period > S::zero()) {
                    return Err("the control period must be finite and > 0");
                }
                let k = round_up_count(period / self.dt);
                (period / S::narrow(k as f64), k)
            }
        };
        Ok((h, per_hold, round_up_count(duration / h)))
    }

    /// Runs the closed loop from `x0`, calling `on_sample` for each sample; see [`Self::run_until`]
    /// for a callback that can stop the run.
    pub fn run<const N: usize, P, C, F>(
        &self,
        plant: &P,
        controller: &C,
        x0: [S; N],
        mut on_sample: F,
    ) -> Result<Outcome<N, S>, SimError<N, S>>
    where
        P: Plant<N, S> + ?Sized,
        C: Controller<N, S> + ?Sized,
        F: FnMut(&Sample<N, S>),
    {
        self.run_until(plant, controller, x0, |s| {
            on_sample(s);
            ControlFlow::Continue(())
        })
    }

    /// Runs the closed loop from `x0`; `on_sample` may return `ControlFlow::Break(())` to stop.
    ///
    /// Allocates nothing. The controller is called through `try_control`; its error, a
    /// non-finite input, or a non-finite state ends the run with a [`SimError`].
    pub fn run_until<const N: usize, P, C, F>(
        &self,
        plant: &P,
        controller: &C,
        x0: [S; N],
        on_sample: F,
    ) -> Result<Outcome<N, S>, SimError<N, S>>
    where
        P: Plant<N, S> + ?Sized,
        C: Controller<N, S> + ?Sized,
        F: FnMut(&Sample<N, S>) -> ControlFlow<()>,
    {
        self.run_for(self.duration, plant, controller, x0, on_sample)
    }

    /// [`Self::run_until`] over `duration` instead of the configured one (the certificates
    /// choose it from the rates without copying the integrator).
    pub(crate) fn run_for<const N: usize, P, C, F>(
        &self,
        duration: S,
        plant: &P,
        controller: &C,
        x0: [S; N],
        mut on_sample: F,
    ) -> Result<Outcome<N, S>, SimError<N, S>>
    where
        P: Plant<N, S> + ?Sized,
        C: Controller<N, S> + ?Sized,
        F: FnMut(&Sample<N, S>) -> ControlFlow<()>,
    {
        let fail = |t: S, x: [S; N], kind| Err(SimError { t, x, kind });
        let (h, per_hold, n_steps) = match self.schedule(duration, self.sample_every) {
            Ok(s) => s,
            Err(what) => return fail(S::zero(), x0, SimErrorKind::InvalidConfig(what)),
        };
        if let Some(index) = x0.iter().position(|v| !v.is_finite()) {
            return fail(S::zero(), x0, SimErrorKind::NonFiniteState { index });
        }
        let limiter = InputLimiter::new(self.saturation);
        let input = |x: &[S; N]| limiter.apply(controller.try_control(x).map_err(SimErrorKind::Control)?);
        let zoh = matches!(self.input, InputUpdate::ZeroOrderHold { .. });
        let sample_every = self.sample_every;
        let held = Cell::new(S::zero());
        let mut last = Sample { t: S::zero(), x: x0, u: S::zero() };
        let at_step = |k: usize, t: S, x: &[S; N]| {
            let sampled = k % sample_every == 0 || k == n_steps;
            // The input applied on [t, t + h).
            let u_now = if zoh {
                if k % per_hold == 0 {
                    held.set(input(x)?);
                }
                held.get()
            } else if sampled {
                input(x)?
            } else {
                S::zero() // not recorded: every stage evaluates its own input
            };
            if !sampled {
                return Ok(ControlFlow::Continue(()));
            }
            last = Sample { t, x: *x, u: u_now };
            Ok(on_sample(&last))
        };
        let rhs = |_t: S, x: &[S; N]| {
            if zoh {
                Ok(plant.dynamics(x, held.get()))
            } else {
                input(x).map(|u| plant.dynamics(x, u))
            }
        };
        match step_loop(&self.integrator, h, n_steps, x0, at_step, rhs) {
            Ok((steps, stopped_early)) => Ok(limiter.outcome(last, steps, h, stopped_early)),
            Err((t, x, kind)) => fail(t, x, kind),
        }
    }

    /// Runs the closed loop and collects every sample into a [`Trajectory`].
    #[cfg(feature = "std")]
    pub fn trajectory<const N: usize, P, C>(
        &self,
        plant: &P,
        controller: &C,
        x0: [S; N],
    ) -> Result<Trajectory<N, S>, SimError<N, S>>
    where
        P: Plant<N, S> + ?Sized,
        C: Controller<N, S> + ?Sized,
    {
        let (traj, result) = self.record(plant, controller, x0);
        result.map(|_| traj)
    }

    /// Like [`Self::trajectory`], but keeps the samples recorded before a failure.
    #[cfg(feature = "std")]
    pub fn record<const N: usize, P, C>(
        &self,
        plant: &P,
        controller: &C,
        x0: [S; N],
    ) -> (Trajectory<N, S>, Result<Outcome<N, S>, SimError<N, S>>)
    where
        P: Plant<N, S> + ?Sized,
        C: Controller<N, S> + ?Sized,
    {
        let mut traj = Trajectory::new();
        let result = self.run(plant, controller, x0, |s| traj.push(*s));
        (traj, result)
    }
}

/// The input bookkeeping of a run: the finiteness check, the saturation, the largest |u| and
/// whether the saturation was ever active.
pub(crate) struct InputLimiter<S> {
    saturation: Option<(S, S)>,
    peak: Cell<S>,
    saturated: Cell<bool>,
}

impl<S: Scalar> InputLimiter<S> {
    pub(crate) fn new(saturation: Option<(S, S)>) -> Self {
        InputLimiter {
            saturation,
            peak: Cell::new(S::zero()),
            saturated: Cell::new(false),
        }
    }
    /// The input applied for the law's value `u`: refused if not finite, else clamped, and counted.
    pub(crate) fn apply(&self, u: S) -> Result<S, SimErrorKind> {
        if !u.is_finite() {
            return Err(SimErrorKind::NonFiniteInput { value: u.widen() });
        }
        let u = match self.saturation {
            Some((lo, hi)) if u < lo || u > hi => {
                self.saturated.set(true);
                if u < lo {
                    lo
                } else {
                    hi
                }
            }
            _ => u,
        };
        let a = if u < S::zero() { -u } else { u };
        if a > self.peak.get() {
            self.peak.set(a);
        }
        Ok(u)
    }
    /// What a run that took `steps` steps of `step` reports.
    pub(crate) fn outcome<const N: usize>(
        &self,
        last: Sample<N, S>,
        steps: usize,
        step: S,
        stopped_early: bool,
    ) -> Outcome<N, S> {
        Outcome {
            last,
            steps,
            step,
            peak_abs_u: self.peak.get(),
            saturated: self.saturated.get(),
            stopped_early,
        }
    }
}

/// The stepping loop of every run. At each step boundary k (`t = k h`, k = 0 ..= `n_steps`)
/// `at_step(k, t, x)` updates the input, samples, and may stop the run (`Break`); then one
/// integration step of `rhs(t, ·)`, the closed loop of the step starting at t. Reports the steps
/// taken and whether `at_step` stopped the run early; a failure comes with its step's t and x.
#[allow(clippy::type_complexity)]
pub(crate) fn step_loop<const N: usize, I, S, E>(
    integrator: &I,
    h: S,
    n_steps: usize,
    x0: [S; N],
    mut at_step: impl FnMut(usize, S, &[S; N]) -> Result<ControlFlow<()>, E>,
    rhs: impl Fn(S, &[S; N]) -> Result<[S; N], E>,
) -> Result<(usize, bool), (S, [S; N], E)>
where
    I: Integrator,
    S: Scalar,
    E: Copy + From<SimErrorKind>,
{
    let mut x = x0;
    let mut k = 0usize;
    loop {
        let t = S::narrow(k as f64) * h;
        match at_step(k, t, &x) {
            Ok(ControlFlow::Continue(())) => {}
            Ok(ControlFlow::Break(())) => return Ok((k, k < n_steps)),
            Err(kind) => return Err((t, x, kind)),
        }
        if k == n_steps {
            return Ok((k, false));
        }
        x = checked_step(integrator, |x: &[S; N]| rhs(t, x), &x, h).map_err(|kind| (t, x, kind))?;
        k += 1;
    }
}

/// One step of `integrator` over a right-hand side that may fail at a stage: the first stage
/// failure (the later stages see NaN), else a non-finite component of the new state.
fn checked_step<const N: usize, I, S, E, F>(integrator: &I, f: F, x: &[S; N], h: S) -> Result<[S; N], E>
where
    I: Integrator,
    S: Scalar,
    E: Copy + From<SimErrorKind>,
    F: Fn(&[S; N]) -> Result<[S; N], E>,
{
    let failure: Cell<Option<E>> = Cell::new(None);
    let next = integrator.step(
        |x: &[S; N]| match f(x) {
            Ok(dx) => dx,
            Err(kind) => {
                if failure.get().is_none() {
                    failure.set(Some(kind));
                }
                [S::nan(); N]
            }
        },
        x,
        h,
    );
    if let Some(kind) = failure.get() {
        return Err(kind);
    }
    match next.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SimErrorKind::NonFiniteState { index }.into()),
        None => Ok(next),
    }
}

/// `ceil(r)` as a count, treating values within `rel` (relative) of an integer as that integer,
/// so that `1.0 / 1e-4` gives 10 000 steps and not 10 001.
fn round_up_count_within(r: f64, rel: f64) -> usize {
    let n = libm::round(r);
    let close = libm::fabs(r - n) <= rel * if n > 1.0 { n } else { 1.0 };
    let n = if close { n } else { libm::ceil(r) };
    if n < 1.0 {
        if r > 0.0 {
            1
        } else {
            0
        }
    } else {
        n as usize
    }
}

/// [`round_up_count_within`] 1e-9 for f64; for f32 the ratio of two settings carries a few
/// f32 roundings, so 16 ε_f32.
fn round_up_count<S: Scalar>(r: S) -> usize {
    let rel = if 16.0 * S::EPS > 1e-9 { 16.0 * S::EPS } else { 1e-9 };
    round_up_count_within(r.widen(), rel)
}

/// Euclidean distance between two states.
pub fn distance<const N: usize, S: Scalar>(a: &[S; N], b: &[S; N]) -> S {
    a.iter().zip(b).fold(S::zero(), |acc, (&p, &q)| acc + (p - q) * (p - q)).sqrt()
}

/// Euclidean norm of a state.
pub fn norm<const N: usize, S: Scalar>(a: &[S; N]) -> S {
    a.iter().fold(S::zero(), |acc, &p| acc + p * p).sqrt()
}

/// Settling detector: the time from which every observed sample stays within a ball
/// `‖x − target‖ ≤ radius`.
///
/// Feed it every sample (`observe`); `settling_time()` is the time of the first sample of the
/// final run of samples inside the ball, `None` if the last sample is outside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settling<const N: usize, S = f64> {
    target: [S; N],
    radius: S,
    entered: Option<S>,
    last_distance: S,
}

impl<const N: usize> Settling<N> {
    /// A ball of absolute radius `radius` around `target` (f64; [`Settling::around`] for any scalar).
    pub fn new(target: [f64; N], radius: f64) -> Self {
        Self::around(target, radius)
    }
    /// The ball `‖x − target‖ ≤ rel · (1 + ‖target‖)`: relative to the equilibrium's size,
    /// absolute near the origin (f64; [`Settling::around_relative`] for any scalar).
    pub fn relative(target: [f64; N], rel: f64) -> Self {
        Self::around_relative(target, rel)
    }
}

impl<const N: usize, S: Scalar> Settling<N, S> {
    /// A ball of absolute radius `radius` around `target`, in the scalar of `target`.
    pub fn around(target: [S; N], radius: S) -> Self {
        Settling {
            target,
            radius,
            entered: None,
            last_distance: S::infinity(),
        }
    }
    /// The ball `‖x − target‖ ≤ rel · (1 + ‖target‖)`, in the scalar of `target`.
    pub fn around_relative(target: [S; N], rel: S) -> Self {
        Self::around(target, rel * (S::one() + norm(&target)))
    }
    /// Records one sample.
    pub fn observe(&mut self, s: &Sample<N, S>) {
        let d = distance(&s.x, &self.target);
        self.last_distance = d;
        if d <= self.radius {
            if self.entered.is_none() {
                self.entered = Some(s.t);
            }
        } else {
            self.entered = None;
        }
    }
    /// The settling time, if the last observed sample is inside the ball.
    pub fn settling_time(&self) -> Option<S> {
        self.entered
    }
    /// The radius of the ball.
    pub fn radius(&self) -> S {
        self.radius
    }
    /// ‖x − target‖ at the last observed sample (infinite before any).
    pub fn last_distance(&self) -> S {
        self.last_distance
    }
}

#[cfg(feature = "std")]
pub use self::trajectory::Trajectory;
#[cfg(feature = "std")]
pub(crate) use self::trajectory::{save_csv_with, write_time_and_state_header};

#[cfg(feature = "std")]
mod trajectory {
    use super::Sample;
    use crate::Scalar;
    use std::io::{self, Write};
    use std::vec::Vec;

    /// Samples of one run, in time order (`std` only).
    ///
    /// ```
    /// use pi_runtime::{ControlError, Controller, Plant};
    /// use pi_runtime::simulate::Simulation;
    ///
    /// struct Decay;
    /// impl Plant<1> for Decay {
    ///     fn dynamics(&self, x: &[f64; 1], u: f64) -> [f64; 1] { [x[0] + u] }
    /// }
    /// struct Law;
    /// impl Controller<1> for Law {
    ///     fn control(&self, x: &[f64; 1]) -> f64 { -3.0 * x[0] }
    ///     fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> { Ok(self.control(x)) }
    /// }
    ///
    /// let traj = Simulation::new().dt(0.01).duration(1.0).sample_every(10).trajectory(&Decay, &Law, [1.0])?;
    /// assert_eq!(traj.len(), 11);
    /// let mut csv = Vec::new();
    /// traj.write_csv(&mut csv, Some(&["position"]))?;
    /// assert!(String::from_utf8(csv)?.starts_with("t,position,u\n0e0,1e0,-3e0\n"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[derive(Debug, Clone, Default, PartialEq)]
    pub struct Trajectory<const N: usize, S = f64> {
        /// The samples.
        pub samples: Vec<Sample<N, S>>,
    }

    impl<const N: usize, S: Scalar> Trajectory<N, S> {
        /// An empty trajectory.
        pub fn new() -> Self {
            Trajectory { samples: Vec::new() }
        }
        /// Appends a sample.
        pub fn push(&mut self, s: Sample<N, S>) {
            self.samples.push(s);
        }
        /// Number of samples.
        pub fn len(&self) -> usize {
            self.samples.len()
        }
        /// Whether there is no sample.
        pub fn is_empty(&self) -> bool {
            self.samples.is_empty()
        }
        /// The last sample.
        pub fn last(&self) -> Option<&Sample<N, S>> {
            self.samples.last()
        }
        /// Largest |u| over the samples.
        pub fn peak_abs_u(&self) -> S {
            self.samples.iter().map(|s| s.u.abs()).fold(S::zero(), S::max)
        }
        /// Writes `t,x1,…,xN,u` rows with a header line. `names` overrides the state
        /// column names (it must then hold N names).
        pub fn write_csv<W: Write>(&self, mut w: W, names: Option<&[&str]>) -> io::Result<()> {
            write_time_and_state_header(&mut w, N, names)?;
            writeln!(w, ",u")?;
            for s in &self.samples {
                write!(w, "{:e}", s.t)?;
                for v in &s.x {
                    write!(w, ",{v:e}")?;
                }
                writeln!(w, ",{:e}", s.u)?;
            }
            Ok(())
        }
        /// Writes the CSV to a file (see [`Self::write_csv`]).
        pub fn save_csv<P: AsRef<std::path::Path>>(&self, path: P, names: Option<&[&str]>) -> io::Result<()> {
            save_csv_with(path, |w| self.write_csv(w, names))
        }
    }

    /// The start of a CSV header: `t`, then the `n` state columns, named by `names` if it holds
    /// `n` names, else `x1,…,xn` (no line end: the caller's columns follow).
    pub(crate) fn write_time_and_state_header<W: Write>(w: &mut W, n: usize, names: Option<&[&str]>) -> io::Result<()> {
        write!(w, "t")?;
        for i in 0..n {
            match names {
                Some(names) if names.len() == n => write!(w, ",{}", names[i])?,
                _ => write!(w, ",x{}", i + 1)?,
            }
        }
        Ok(())
    }

    /// Creates the file at `path` and fills it with `write`, buffered.
    pub(crate) fn save_csv_with<P: AsRef<std::path::Path>>(
        path: P,
        write: impl FnOnce(&mut io::BufWriter<std::fs::File>) -> io::Result<()>,
    ) -> io::Result<()> {
        let mut w = io::BufWriter::new(std::fs::File::create(path)?);
        write(&mut w)?;
        w.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_counts_are_not_off_by_one() {
        assert_eq!(round_up_count(1.0 / 1e-4), 10_000);
        assert_eq!(round_up_count(0.3 / 0.1), 3);
        assert_eq!(round_up_count(2.5), 3);
        assert_eq!(round_up_count(0.0), 0);
        assert_eq!(round_up_count(1e-3), 1);
        // f32 settings: 0.01/0.001 and 20/(0.01/10) carry f32 roundings.
        assert_eq!(round_up_count(0.01f32 / 0.001f32), 10);
        assert_eq!(round_up_count(20.0f32 / (0.01f32 / 10.0)), 20_000);
        assert_eq!(round_up_count(2.5f32), 3);
    }
}
