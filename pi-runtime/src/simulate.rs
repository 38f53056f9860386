//! Closed-loop runs of a [`Plant`] under a [`Law`]: one [`Simulation::run`] for a static
//! [`Controller`](crate::Controller), a law with its own state, or a tracker following a
//! reference ([`law::Tracking`](crate::law::Tracking)), in any [`Scalar`].
//!
//! Plant and law are separate values, so a law built for wrong parameter values can drive the
//! true plant (robustness studies). The input is either re-evaluated at every integrator stage
//! (the continuous-time closed loop of the theory), with the law's state ξ integrated together
//! with the plant's in the same stages and the reference read at each stage's own time, or
//! sampled with a zero-order hold (what firmware does; see [`InputUpdate::ZeroOrderHold`] for
//! what is held), and may be saturated. Samples ([`Sample`]: t, x, u, and r and ξ where the law
//! has them) go to a callback that may stop the run: nothing is allocated in the loop, so this
//! runs in `no_std`. With `std`, [`Simulation::record`] collects them into a [`Trajectory`],
//! which writes CSV.
//!
//! A non-finite state, law state, reference value or input stops the run with a [`SimError`]
//! telling when, where, and why (the law's own [`ControlError`] when it refuses).
//!
//! Everything is generic over the [`Scalar`] (`f64` by default): a `Simulation<Rk4, f32>`
//! runs an f32 plant under its f32 law with f32 arithmetic throughout, as firmware would, so
//! it can be compared with the f64 run of the same design (see [`Simulation::scalar`]).
//!
//! ```
//! use core::ops::ControlFlow;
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
//!
//! // A callback that returns `ControlFlow::Break(())` stops the run.
//! let early = sim.run(&DoubleIntegrator, &Pd, [1.0, 0.0], |s| {
//!     if s.x[0].abs() < 0.5 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
//! })?;
//! assert!(early.stopped_early && early.last.t < 20.0);
//! # Ok::<(), pi_runtime::simulate::SimError<2>>(())
//! ```

// NaN must fail range checks, hence `!(a <= b)`; `%` rather than `is_multiple_of` and
// `map_or` rather than `is_none_or` for the crate's rust-version (1.80).
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::manual_is_multiple_of, clippy::unnecessary_map_or)]

use core::cell::Cell;
use core::fmt;
use core::ops::ControlFlow;

use crate::integrate::{Integrator, Rk4};
use crate::law::Law;
use crate::{ControlError, Plant, Scalar, Signal};

/// How the input is updated during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputUpdate<S = f64> {
    /// `u = k(x, ξ, r)` at every stage of every integration step: the continuous-time closed
    /// loop, with the law's state ξ integrated together with x and the reference read at each
    /// stage's own time.
    EveryStage,
    /// `u` sampled at `t_j = j · T` and held constant until the next sample, as firmware
    /// does. The integration step is shortened, if needed, so that it divides the period.
    ///
    /// The law's state is held too, as firmware stores it: at `t_j` the law reads x(t_j), its
    /// state ξ_j and r(t_j), applies `u_j = k(x_j, ξ_j, r_j)` on `[t_j, t_{j+1})`, and computes
    /// ξ_{j+1} by one step of the run's integrator of length T (the time between samples) on
    /// `ξ' = h(x_j, ξ, r_j)`, with x_j and r_j held over the step. ξ_{j+1} takes effect at
    /// t_{j+1}: on `[t_j, t_{j+1})` the samples show ξ_j, the state u_j was computed from.
    ZeroOrderHold {
        /// The control period T, in the model's time unit.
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

/// One recorded instant of a run: time, plant state, input, and the law's reference values
/// `r` and state `ξ` (`[S; 0]` for a law without them, the defaults of `R` and `X`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize, S = f64, U = S, R = [S; 0], X = [S; 0]> {
    /// Time.
    pub t: S,
    /// State at `t`.
    pub x: [S; N],
    /// Input applied from `t` on (after saturation; the held value under zero-order hold).
    pub u: U,
    /// The reference values `[r_0, …, r_{K−1}]` at `t` (the true reference at `t`, also under
    /// a zero-order hold, so that [`Self::error`] is the error the plant really has).
    pub r: R,
    /// The law's state ξ at `t` (under a zero-order hold, the one `u` was computed from).
    pub xi: X,
}

impl<const N: usize, S: Scalar, U, const K: usize, X> Sample<N, S, U, [S; K], X> {
    /// The tracking error `e = x_1 − r_0` (`x_1` for a law without reference).
    pub fn error(&self) -> S {
        let first = |v: &[S]| v.first().copied().unwrap_or_else(S::zero);
        first(&self.x) - first(&self.r)
    }
}

/// What a run that did not fail reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<const N: usize, S = f64, U = S, R = [S; 0], X = [S; 0]> {
    /// The last sample (the final state when the run was not stopped by the callback).
    pub last: Sample<N, S, U, R, X>,
    /// Integration steps taken.
    pub steps: usize,
    /// The integration step used (≤ the configured `dt`; see [`InputUpdate::ZeroOrderHold`]).
    pub step: S,
    /// Largest |u_i| applied, over every component and every evaluation of the input.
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
    /// The law refused to produce an input (`try_control`, `try_track` or `try_input` returned
    /// an error).
    Control(ControlError),
    /// The law returned a non-finite input.
    NonFiniteInput {
        /// The first non-finite component (widened to f64 for an f32 run).
        value: f64,
    },
    /// State component `index` (0-based) became NaN or infinite.
    NonFiniteState {
        /// 0-based index into the state array.
        index: usize,
    },
    /// Component `index` of the law's state ξ became NaN or infinite.
    NonFiniteLawState {
        /// 0-based index into ξ.
        index: usize,
    },
    /// The reference returned NaN or an infinity for `r_order`.
    NonFiniteReference {
        /// k of the offending `r_k`.
        order: usize,
        /// The time at which it was evaluated (a stage time in every-stage mode).
        at: f64,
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
            SimErrorKind::NonFiniteLawState { index } => {
                write!(f, "the law's state component ξ[{index}] became non-finite")
            }
            SimErrorKind::NonFiniteReference { order, at } => {
                write!(f, "the reference returned a non-finite r_{order} at t = {at}")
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

/// What a sample callback returns: `()` to go on, or a [`ControlFlow`] whose `Break(())` stops
/// the run.
pub trait SampleFlow {
    /// Whether the run goes on.
    fn flow(self) -> ControlFlow<()>;
}

impl SampleFlow for () {
    #[inline(always)]
    fn flow(self) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl SampleFlow for ControlFlow<()> {
    #[inline(always)]
    fn flow(self) -> ControlFlow<()> {
        self
    }
}

/// What a run of `law` reports: its [`Outcome`] or the [`SimError`] that ended it.
type RunResult<const N: usize, S, U, L> =
    Result<Outcome<N, S, U, <L as Law<N, S, U>>::Reference, <L as Law<N, S, U>>::State>, SimError<N, S>>;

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
    /// Clamps every component of the input to `[low, high]` (infinite bounds allowed).
    pub fn saturation(mut self, low: S, high: S) -> Self {
        self.saturation = Some((low, high));
        self
    }
    /// Calls the callback after every `k`-th integration step (and always at t = 0 and at the end).
    pub fn sample_every(mut self, k: usize) -> Self {
        self.sample_every = k;
        self
    }

    /// The configured largest integration step.
    pub(crate) fn step(&self) -> S {
        self.dt
    }
    /// The configured duration.
    pub(crate) fn configured_duration(&self) -> S {
        self.duration
    }

    /// Integration step, integration steps per input sample (1 for every-stage) and number of
    /// steps over `duration`, once the settings are checked.
    pub(crate) fn schedule(&self, duration: S) -> Result<(S, usize, usize), &'static str> {
        if !(self.dt.is_finite() && self.dt > S::zero()) {
            return Err("dt must be finite and > 0");
        }
        if !(duration.is_finite() && duration >= S::zero()) {
            return Err("duration must be finite and >= 0");
        }
        if self.sample_every == 0 {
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

    /// Runs the closed loop of `plant` under `law` from `x0` (and the law's
    /// [`initial_state`](Law::initial_state)), calling `on_sample` for each sample; the
    /// callback may return `()`, or a [`ControlFlow`] whose `Break(())` stops the run.
    ///
    /// `law` is any [`Law`]: a [`Controller`](crate::Controller), a
    /// [`law::Tracking`](crate::law::Tracking), or a law with its own state. Allocates nothing.
    /// The law is called through its fallible method; its error, a non-finite input, state, law
    /// state or reference value ends the run with a [`SimError`].
    pub fn run<const N: usize, U, P, L, F, O>(&self, plant: &P, law: &L, x0: [S; N], on_sample: F) -> RunResult<N, S, U, L>
    where
        U: Signal<S>,
        P: Plant<N, S, U> + ?Sized,
        L: Law<N, S, U> + ?Sized,
        F: FnMut(&Sample<N, S, U, L::Reference, L::State>) -> O,
        O: SampleFlow,
    {
        self.run_for(self.duration, plant, law, x0, on_sample)
    }

    /// [`Self::run`] over `duration` instead of the configured one (the certificates choose it
    /// from the rates without copying the integrator).
    pub(crate) fn run_for<const N: usize, U, P, L, F, O>(
        &self,
        duration: S,
        plant: &P,
        law: &L,
        x0: [S; N],
        mut on_sample: F,
    ) -> RunResult<N, S, U, L>
    where
        U: Signal<S>,
        P: Plant<N, S, U> + ?Sized,
        L: Law<N, S, U> + ?Sized,
        F: FnMut(&Sample<N, S, U, L::Reference, L::State>) -> O,
        O: SampleFlow,
    {
        let fail = |t: S, x: [S; N], kind| Err(SimError { t, x, kind });
        let zero = S::zero();
        let (h, per_hold, n_steps) = match self.schedule(duration) {
            Ok(s) => s,
            Err(what) => return fail(zero, x0, SimErrorKind::InvalidConfig(what)),
        };
        let zoh = matches!(self.input, InputUpdate::ZeroOrderHold { .. });
        let with_reference = <L::Reference as Signal<S>>::LEN > 0;
        let (offsets, stages) = if with_reference && !zoh {
            match stage_offsets(&self.integrator, h) {
                Ok(o) => o,
                Err(what) => return fail(zero, x0, SimErrorKind::InvalidConfig(what)),
            }
        } else {
            ([zero; MAX_STAGES], 1)
        };
        if let Some(index) = x0.non_finite() {
            return fail(zero, x0, SimErrorKind::NonFiniteState { index });
        }
        let xi0 = law.initial_state();
        if let Some(index) = xi0.non_finite() {
            return fail(zero, x0, SimErrorKind::NonFiniteLawState { index });
        }
        let limiter = InputLimiter::new(self.saturation);
        let reference_at = |t: S| {
            let r = law.reference(t);
            match r.non_finite() {
                Some(order) => Err(SimErrorKind::NonFiniteReference { order, at: t.widen() }),
                None => Ok(r),
            }
        };
        let input = |x: &[S; N], xi: &L::State, r: &L::Reference| {
            limiter.apply(law.try_input(x, xi, r).map_err(SimErrorKind::Control)?)
        };
        let every = self.sample_every;
        let sampled = |k: usize| k % every == 0 || k == n_steps;
        let mut last = Sample { t: zero, x: x0, u: U::from_fn(|_| zero), r: L::Reference::from_fn(|_| zero), xi: xi0 };
        let ran = if zoh {
            // ξ_j, the state the held input was computed from, and ξ_{j+1}, due at the next sample.
            let (held, xi, next_xi) = (Cell::new(last.u), Cell::new(xi0), Cell::new(xi0));
            let period = h * S::narrow(per_hold as f64);
            let at_step = |k: usize, t: S, x: &[S; N]| {
                let tick = k % per_hold == 0;
                if tick {
                    xi.set(next_xi.get());
                }
                if !(tick || sampled(k)) {
                    return Ok(ControlFlow::Continue(()));
                }
                let r = reference_at(t)?;
                if tick {
                    held.set(input(x, &xi.get(), &r)?);
                    if k < n_steps && <L::State as Signal<S>>::LEN > 0 {
                        let rate = |xi: &L::State| law.state_rate(x, xi, &r);
                        let next = self.integrator.step(rate, &xi.get(), period);
                        if let Some(index) = next.non_finite() {
                            return Err(SimErrorKind::NonFiniteLawState { index });
                        }
                        next_xi.set(next);
                    }
                }
                if !sampled(k) {
                    return Ok(ControlFlow::Continue(()));
                }
                last = Sample { t, x: *x, u: held.get(), r, xi: xi.get() };
                Ok(on_sample(&last).flow())
            };
            let rhs = |_t: S, x: &[S; N]| Ok(plant.dynamics(x, held.get()));
            step_loop(&self.integrator, h, n_steps, x0, at_step, rhs)
        } else {
            // Plant and law state advance as one vector; `stage` counts the right-hand-side
            // evaluations of the current step, to read the reference at each stage's time.
            let stage = Cell::new(0usize);
            let at_step = |k: usize, t: S, z: &([S; N], L::State)| {
                stage.set(0);
                if !sampled(k) {
                    return Ok(ControlFlow::Continue(())); // every stage evaluates its own input
                }
                let r = reference_at(t)?;
                let u = input(&z.0, &z.1, &r)?;
                last = Sample { t, x: z.0, u, r, xi: z.1 };
                Ok(on_sample(&last).flow())
            };
            let rhs = |t: S, z: &([S; N], L::State)| {
                let at = if with_reference {
                    let i = stage.get();
                    stage.set(i + 1);
                    t + offsets[if i < stages { i } else { stages - 1 }]
                } else {
                    t
                };
                let r = reference_at(at)?;
                let u = input(&z.0, &z.1, &r)?;
                Ok((plant.dynamics(&z.0, u), law.state_rate(&z.0, &z.1, &r)))
            };
            step_loop(&self.integrator, h, n_steps, (x0, xi0), at_step, rhs).map_err(|(t, z, kind)| {
                let kind = match kind {
                    SimErrorKind::NonFiniteState { index } if index >= N => SimErrorKind::NonFiniteLawState { index: index - N },
                    kind => kind,
                };
                (t, z.0, kind)
            })
        };
        match ran {
            Ok((steps, stopped_early)) => Ok(limiter.outcome(last, steps, h, stopped_early)),
            Err((t, x, kind)) => fail(t, x, kind),
        }
    }

    /// Runs the closed loop like [`Self::run`] and collects every sample into a [`Trajectory`],
    /// keeping the samples recorded before a failure.
    #[cfg(feature = "std")]
    #[allow(clippy::type_complexity)]
    pub fn record<const N: usize, U, P, L>(
        &self,
        plant: &P,
        law: &L,
        x0: [S; N],
    ) -> (Trajectory<N, S, U, L::Reference, L::State>, RunResult<N, S, U, L>)
    where
        U: Signal<S>,
        P: Plant<N, S, U> + ?Sized,
        L: Law<N, S, U> + ?Sized,
    {
        let mut traj = Trajectory::new();
        let result = self.run(plant, law, x0, |s| traj.push(*s));
        (traj, result)
    }
}

/// The largest number of right-hand-side evaluations per step a run with a reference supports.
const MAX_STAGES: usize = 16;

/// The stage-time offsets `c_i h` of one step of `integrator`, in the order it evaluates `f`.
///
/// Found by integrating the clock `τ' = 1` from τ = 0: an explicit Runge–Kutta method evaluates
/// stage i at `τ = c_i h` exactly, and it evaluates its stages in the same order whatever the
/// dimension, so stage i of the plant's step happens at `t + c_i h`.
fn stage_offsets<I: Integrator, S: Scalar>(integrator: &I, h: S) -> Result<([S; MAX_STAGES], usize), &'static str> {
    let offsets: [Cell<S>; MAX_STAGES] = core::array::from_fn(|_| Cell::new(S::zero()));
    let calls = Cell::new(0usize);
    integrator.step(
        |tau: &[S; 1]| {
            let i = calls.get();
            if i < MAX_STAGES {
                offsets[i].set(tau[0]);
            }
            calls.set(i + 1);
            [S::one()]
        },
        &[S::zero()],
        h,
    );
    if calls.get() > MAX_STAGES {
        return Err("the integrator has more stages than a run with a reference supports (16)");
    }
    Ok((offsets.map(|c| c.get()), calls.get()))
}

/// The input bookkeeping of a run: the finiteness check, the saturation, the largest |u_i| and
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
    /// The input applied for the law's value `u`: refused if a component is not finite, else
    /// clamped component by component, and counted.
    pub(crate) fn apply<U: Signal<S>>(&self, u: U) -> Result<U, SimErrorKind> {
        if let Some(i) = u.non_finite() {
            return Err(SimErrorKind::NonFiniteInput { value: u.component(i).widen() });
        }
        let u = match self.saturation {
            Some((lo, hi)) => U::from_fn(|i| {
                let v = u.component(i);
                if v < lo || v > hi {
                    self.saturated.set(true);
                    if v < lo {
                        lo
                    } else {
                        hi
                    }
                } else {
                    v
                }
            }),
            None => u,
        };
        for i in 0..U::LEN {
            let v = u.component(i);
            let a = if v < S::zero() { -v } else { v };
            if a > self.peak.get() {
                self.peak.set(a);
            }
        }
        Ok(u)
    }
    /// What a run that took `steps` steps of `step` reports.
    pub(crate) fn outcome<const N: usize, U, R, X>(
        &self,
        last: Sample<N, S, U, R, X>,
        steps: usize,
        step: S,
        stopped_early: bool,
    ) -> Outcome<N, S, U, R, X> {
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
pub(crate) fn step_loop<V, I, S, E>(
    integrator: &I,
    h: S,
    n_steps: usize,
    x0: V,
    mut at_step: impl FnMut(usize, S, &V) -> Result<ControlFlow<()>, E>,
    rhs: impl Fn(S, &V) -> Result<V, E>,
) -> Result<(usize, bool), (S, V, E)>
where
    V: Signal<S>,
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
        x = checked_step(integrator, |x: &V| rhs(t, x), &x, h).map_err(|kind| (t, x, kind))?;
        k += 1;
    }
}

/// One step of `integrator` over a right-hand side that may fail at a stage: the first stage
/// failure (the later stages see NaN), else a non-finite component of the new state.
fn checked_step<V, I, S, E, F>(integrator: &I, f: F, x: &V, h: S) -> Result<V, E>
where
    V: Signal<S>,
    I: Integrator,
    S: Scalar,
    E: Copy + From<SimErrorKind>,
    F: Fn(&V) -> Result<V, E>,
{
    let failure: Cell<Option<E>> = Cell::new(None);
    let next = integrator.step(
        |x: &V| match f(x) {
            Ok(dx) => dx,
            Err(kind) => {
                if failure.get().is_none() {
                    failure.set(Some(kind));
                }
                V::from_fn(|_| S::nan())
            }
        },
        x,
        h,
    );
    if let Some(kind) = failure.get() {
        return Err(kind);
    }
    match next.non_finite() {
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

impl<const N: usize, S: Scalar> Settling<N, S> {
    /// A ball of absolute radius `radius` around `target`, in the scalar of `target`.
    pub fn new(target: [S; N], radius: S) -> Self {
        Settling {
            target,
            radius,
            entered: None,
            last_distance: S::infinity(),
        }
    }
    /// The ball `‖x − target‖ ≤ rel · (1 + ‖target‖)`: relative to the equilibrium's size,
    /// absolute near the origin, in the scalar of `target`.
    pub fn relative(target: [S; N], rel: S) -> Self {
        Self::new(target, rel * (S::one() + norm(&target)))
    }
    /// Records one sample (of any run: only its time and state are read).
    pub fn observe<U, R, X>(&mut self, s: &Sample<N, S, U, R, X>) {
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
    pub(crate) fn last_distance(&self) -> S {
        self.last_distance
    }
}

#[cfg(feature = "std")]
pub use self::trajectory::Trajectory;

#[cfg(feature = "std")]
mod trajectory {
    use super::Sample;
    use crate::{Scalar, Signal};
    use std::io::{self, Write};
    use std::vec::Vec;

    /// Samples of one run, in time order (`std` only), as [`Simulation::record`] collects them.
    ///
    /// [`Simulation::record`]: super::Simulation::record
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
    /// let (traj, result) = Simulation::new().dt(0.01).duration(1.0).sample_every(10).record(&Decay, &Law, [1.0]);
    /// result?;
    /// assert_eq!(traj.len(), 11);
    /// let mut csv = Vec::new();
    /// traj.write_csv(&mut csv, Some(&["position"]))?;
    /// assert!(String::from_utf8(csv)?.starts_with("t,position,u\n0e0,1e0,-3e0\n"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[derive(Debug, Clone, Default, PartialEq)]
    pub struct Trajectory<const N: usize, S = f64, U = S, R = [S; 0], X = [S; 0]> {
        /// The samples.
        pub samples: Vec<Sample<N, S, U, R, X>>,
    }

    /// The samples as a slice: `len()`, `is_empty()`, `last()`, `iter()` and indexing.
    impl<const N: usize, S, U, R, X> core::ops::Deref for Trajectory<N, S, U, R, X> {
        type Target = [Sample<N, S, U, R, X>];
        fn deref(&self) -> &Self::Target {
            &self.samples
        }
    }

    impl<const N: usize, S: Scalar, U: Signal<S>, R: Signal<S>, X: Signal<S>> Trajectory<N, S, U, R, X> {
        /// An empty trajectory.
        pub fn new() -> Self {
            Trajectory { samples: Vec::new() }
        }
        /// Appends a sample.
        pub fn push(&mut self, s: Sample<N, S, U, R, X>) {
            self.samples.push(s);
        }
        /// Largest |u_i| over the samples and the input's components.
        pub fn peak_abs_u(&self) -> S {
            let peak = |s: &Sample<N, S, U, R, X>| (0..U::LEN).map(|i| s.u.component(i).abs()).fold(S::zero(), S::max);
            self.samples.iter().map(peak).fold(S::zero(), S::max)
        }
        /// Writes CSV rows with a header line: `t`, the state `x1,…,xN` (or `names`, if it holds
        /// N names), the input `u` (`u1,…,uM` for M inputs), then, for a law with a reference,
        /// `r0,…,r{K−1}` and the error `e = x1 − r0`, and for a law with state, `xi1,…,xiQ`.
        pub fn write_csv<W: Write>(&self, mut w: W, names: Option<&[&str]>) -> io::Result<()> {
            write!(w, "t")?;
            for i in 0..N {
                match names {
                    Some(names) if names.len() == N => write!(w, ",{}", names[i])?,
                    _ => write!(w, ",x{}", i + 1)?,
                }
            }
            if U::LEN == 1 {
                write!(w, ",u")?;
            } else {
                for i in 0..U::LEN {
                    write!(w, ",u{}", i + 1)?;
                }
            }
            if R::LEN > 0 {
                for k in 0..R::LEN {
                    write!(w, ",r{k}")?;
                }
                write!(w, ",e")?;
            }
            for i in 0..X::LEN {
                write!(w, ",xi{}", i + 1)?;
            }
            writeln!(w)?;
            for s in &self.samples {
                write!(w, "{:e}", s.t)?;
                for v in &s.x {
                    write!(w, ",{v:e}")?;
                }
                for i in 0..U::LEN {
                    write!(w, ",{:e}", s.u.component(i))?;
                }
                if R::LEN > 0 {
                    for k in 0..R::LEN {
                        write!(w, ",{:e}", s.r.component(k))?;
                    }
                    let first = |v: &[S]| v.first().copied().unwrap_or_else(S::zero);
                    write!(w, ",{:e}", first(&s.x) - s.r.component(0))?;
                }
                for i in 0..X::LEN {
                    write!(w, ",{:e}", s.xi.component(i))?;
                }
                writeln!(w)?;
            }
            Ok(())
        }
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

    #[test]
    fn stage_times_are_the_runge_kutta_nodes() {
        let (o, n) = stage_offsets(&crate::integrate::Rk4, 0.1).unwrap();
        assert_eq!(n, 4);
        assert_eq!(&o[..4], &[0.0, 0.05, 0.05, 0.1]);
        let (o, n) = stage_offsets(&crate::integrate::Heun, 0.1).unwrap();
        assert_eq!((n, &o[..2]), (2, &[0.0, 0.1][..]));
    }
}
