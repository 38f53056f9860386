//! The adaptive design at run time (docs/method.md §9): the trait `#[pi_system(unknown = [..],
//! adaptation = gamma)]` implements, a closed loop of the plant with its true θ and the law with
//! its own estimate θ̂, and the certificate of V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃.
//!
//! ```
//! use pi_runtime::pi_system;
//! use pi_runtime::adaptive::{AdaptiveRun, AdaptiveSystem};
//!
//! // x1' = x2, x2' = -d·x2 + u with the damping d unknown to the law.
//! #[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [d], adaptation = gamma,
//!             dynamics = [x2, -d * x2 + u])]
//! pub struct Cart { pub d: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }
//!
//! let cart = Cart { d: 0.7, alpha: [2.0, 2.0], gamma: [1.0] };
//! let run = AdaptiveRun::new().dt(1e-3).duration(20.0);
//! let end = run.run(&cart, [1.0, 0.0], [0.0], |_| 0.0f64, |_| core::ops::ControlFlow::Continue(())).unwrap();
//! assert!(end.x[0].abs() < 1e-3);
//! // V never increased, and V' = −Σ c_m z_m² along the loop.
//! assert!(cart.lyapunov(&end.x, &end.estimate, &[]) < cart.lyapunov(&[1.0, 0.0], &[0.0], &[]));
//! ```

use core::ops::ControlFlow;

use crate::{ControlError, Plant, Scalar};

/// A plant with an adaptive P&I law: N states, P unknowns, K reference values (0 without a
/// reference; with one, the methods are the tracking law's, which at r = 0 is the regulation
/// law). The estimate `theta` = θ̂ is the law's own state.
pub trait AdaptiveSystem<const N: usize, const P: usize, const K: usize, S = f64>: Plant<N, S> {
    /// The unknowns' true values (the struct's fields), which the plant's dynamics use.
    fn unknowns(&self) -> [S; P];
    /// γ_1..γ_P of Γ = diag(γ).
    fn adaptation_gains(&self) -> [S; P];
    /// u(x, θ̂, r).
    fn control_with(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> S;
    /// u(x, θ̂, r), or why there is none.
    fn try_control_with(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> Result<S, ControlError>;
    /// θ̂' = Γτ(x, θ̂, r).
    fn estimate_rate(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> [S; P];
    /// The error coordinates z_1..z_n (the manifold form: [Φ, 0, …]).
    fn errors(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> [S; N];
    /// V = ½Σz_m² + ½Σ(θ_k − θ̂_k)²/γ_k.
    fn lyapunov(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> S;
    /// Σ c_m z_m², so that V' = −dissipation along the loop.
    fn dissipation(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> S;
}

/// One instant of an adaptive run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveSample<const N: usize, const P: usize, const K: usize, S = f64> {
    /// Time.
    pub t: S,
    /// The plant's state.
    pub x: [S; N],
    /// The law's estimate θ̂.
    pub estimate: [S; P],
    /// The input applied from `t` on.
    pub u: S,
    /// The reference values at `t` (empty without a reference).
    pub r: [S; K],
}

/// Why an adaptive run stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveError<S = f64> {
    /// When.
    pub t: S,
    /// The law's refusal.
    pub error: ControlError,
}

/// Settings of an adaptive closed-loop run: the plant with its true θ, the law with θ̂ from a
/// chosen θ̂(0), integrated together by RK4 (`u` and θ̂' re-evaluated at every stage), or with
/// `sample_period` as firmware runs it: u held between samples, θ̂ stepped once per sample by
/// the estimator's Euler step.
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveRun<S = f64> {
    dt: S,
    duration: S,
    sample_period: Option<S>,
}

impl AdaptiveRun<f64> {
    /// dt = 1e-3, duration = 10, integrated together.
    pub fn new() -> Self {
        AdaptiveRun { dt: 1e-3, duration: 10.0, sample_period: None }
    }
}

impl Default for AdaptiveRun<f64> {
    fn default() -> Self {
        Self::new()
    }
}

impl<S: Scalar> AdaptiveRun<S> {
    /// dt = 1e-3, duration = 10, integrated together, in the scalar S (f32 for firmware-like runs).
    pub fn with_scalar() -> Self {
        AdaptiveRun { dt: S::narrow(1e-3), duration: S::narrow(10.0), sample_period: None }
    }

    /// The integration step.
    pub fn dt(mut self, dt: S) -> Self {
        self.dt = dt;
        self
    }
    /// The run's length.
    pub fn duration(mut self, duration: S) -> Self {
        self.duration = duration;
        self
    }
    /// Hold u and step θ̂ at this period (a multiple of `dt`), as firmware does.
    pub fn sample_period(mut self, period: S) -> Self {
        self.sample_period = Some(period);
        self
    }

    /// Runs `system` from `x0` with the law's estimate from `estimate0`, tracking `reference(t)`
    /// (return `[]` for regulation). `observe` sees every step's sample and may stop the run.
    /// Returns the last sample, or the law's refusal.
    pub fn run<const N: usize, const P: usize, const K: usize, A, R, O>(
        &self,
        system: &A,
        x0: [S; N],
        estimate0: [S; P],
        reference: R,
        mut observe: O,
    ) -> Result<AdaptiveSample<N, P, K, S>, AdaptiveError<S>>
    where
        A: AdaptiveSystem<N, P, K, S>,
        R: Fn(S) -> [S; K],
        O: FnMut(&AdaptiveSample<N, P, K, S>) -> ControlFlow<()>,
    {
        let steps = libm::round((self.duration / self.dt).widen()).max(0.0) as usize;
        let hold = self.sample_period.map(|p| libm::round((p / self.dt).widen()).max(1.0) as usize);
        let (mut x, mut estimate) = (x0, estimate0);
        let mut t = S::zero();
        let r0 = reference(t);
        let u0 = system.try_control_with(&x, &estimate, &r0).map_err(|error| AdaptiveError { t, error })?;
        let mut sample = AdaptiveSample { t, x, estimate, u: u0, r: r0 };
        if observe(&sample).is_break() {
            return Ok(sample);
        }
        let mut held = u0;
        for step in 0..steps {
            let dt = self.dt;
            match hold {
                None => {
                    let f = |t: S, x: &[S; N], e: &[S; P]| {
                        let r = reference(t);
                        let u = system.control_with(x, e, &r);
                        (system.dynamics(x, u), system.estimate_rate(x, e, &r))
                    };
                    let half = S::narrow(0.5) * dt;
                    let (k1x, k1e) = f(t, &x, &estimate);
                    let (k2x, k2e) = f(t + half, &axpy(&x, half, &k1x), &axpy(&estimate, half, &k1e));
                    let (k3x, k3e) = f(t + half, &axpy(&x, half, &k2x), &axpy(&estimate, half, &k2e));
                    let (k4x, k4e) = f(t + dt, &axpy(&x, dt, &k3x), &axpy(&estimate, dt, &k3e));
                    x = rk4_combine(&x, dt, &k1x, &k2x, &k3x, &k4x);
                    estimate = rk4_combine(&estimate, dt, &k1e, &k2e, &k3e, &k4e);
                }
                Some(every) => {
                    if step % every == 0 {
                        let r = reference(t);
                        held = system.try_control_with(&x, &estimate, &r).map_err(|error| AdaptiveError { t, error })?;
                        let period = dt * S::narrow(every as f64);
                        let rate = system.estimate_rate(&x, &estimate, &r);
                        estimate = axpy(&estimate, period, &rate);
                    }
                    let f = |x: &[S; N]| system.dynamics(x, held);
                    let half = S::narrow(0.5) * dt;
                    let k1 = f(&x);
                    let k2 = f(&axpy(&x, half, &k1));
                    let k3 = f(&axpy(&x, half, &k2));
                    let k4 = f(&axpy(&x, dt, &k3));
                    x = rk4_combine(&x, dt, &k1, &k2, &k3, &k4);
                }
            }
            t = dt * S::narrow((step + 1) as f64);
            let r = reference(t);
            let u = match hold {
                None => system.try_control_with(&x, &estimate, &r).map_err(|error| AdaptiveError { t, error })?,
                Some(_) => held,
            };
            sample = AdaptiveSample { t, x, estimate, u, r };
            if observe(&sample).is_break() {
                break;
            }
        }
        Ok(sample)
    }
}

fn axpy<const N: usize, S: Scalar>(x: &[S; N], h: S, k: &[S; N]) -> [S; N] {
    core::array::from_fn(|i| x[i] + h * k[i])
}

fn rk4_combine<const N: usize, S: Scalar>(x: &[S; N], dt: S, k1: &[S; N], k2: &[S; N], k3: &[S; N], k4: &[S; N]) -> [S; N] {
    let two = S::narrow(2.0);
    let sixth = dt / S::narrow(6.0);
    core::array::from_fn(|i| x[i] + sixth * (k1[i] + two * k2[i] + two * k3[i] + k4[i]))
}
