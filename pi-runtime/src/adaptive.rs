//! The adaptive design at run time (docs/method.md §9): the trait `#[pi_system(unknown = [..],
//! adaptation = gamma)]` implements, a closed loop of the plant with its true θ and the law with
//! its own estimate θ̂, and the certificate of V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃.
//!
//! ```
//! use pi_runtime::pi_system;
//! use pi_runtime::adaptive::{Adaptive, AdaptiveSystem};
//! use pi_runtime::simulate::Simulation;
//!
//! // x1' = x2, x2' = -d·x2 + u with the damping d unknown to the law.
//! #[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [d], adaptation = gamma,
//!             dynamics = [x2, -d * x2 + u])]
//! pub struct Cart { pub d: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }
//!
//! let cart = Cart { d: 0.7, alpha: [2.0, 2.0], gamma: [1.0] };
//! // The plant runs with the true d, the law from the estimate θ̂(0) = 0.
//! let law = Adaptive::new(&cart, [0.0]);
//! let end = Simulation::new().dt(1e-3).duration(20.0).run(&cart, &law, [1.0, 0.0], |_| {})?.last;
//! assert!(end.x[0].abs() < 1e-3);
//! // V = ½Σz² + ½θ̃²/γ never increases (V' = −Σ c_m z_m²).
//! assert!(cart.lyapunov(&end.x, &end.xi, &[]) < cart.lyapunov(&[1.0, 0.0], &[0.0], &[]));
//! # Ok::<(), pi_runtime::simulate::SimError<2>>(())
//! ```

use crate::law::Law;
use crate::reference::Reference;
use crate::simulate::Simulation;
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

/// The adaptive law as a [`Law`] with θ̂ as its state, for [`Simulation::run`]: the plant runs
/// with its true θ, the law from the chosen θ̂(0), integrated together in the same integrator
/// stages or, under a zero-order hold, with θ̂ stepped once per control period. [`Adaptive::new`]
/// regulates (the law at r ≡ 0); [`Adaptive::tracking`] follows a [`Reference`].
pub struct Adaptive<'a, A: ?Sized, const P: usize, const K: usize, S = f64> {
    system: &'a A,
    estimate: [S; P],
    reference: Option<&'a dyn Reference<K>>,
}

impl<'a, A: ?Sized, const P: usize, const K: usize, S: Scalar> Adaptive<'a, A, P, K, S> {
    /// `system`'s adaptive regulation law from θ̂(0) = `estimate`.
    pub fn new(system: &'a A, estimate: [S; P]) -> Self {
        Adaptive { system, estimate, reference: None }
    }
    /// `system`'s adaptive tracking law from θ̂(0) = `estimate`, following `reference`.
    pub fn tracking(system: &'a A, estimate: [S; P], reference: &'a dyn Reference<K>) -> Self {
        Adaptive { system, estimate, reference: Some(reference) }
    }
}

// One impl per scalar, as for `law::Tracking`: a generic one could overlap the blanket impl of
// `Law` for every `Controller`.
macro_rules! adaptive_law {
    ($($s:ty),*) => {$(
        impl<const N: usize, const P: usize, const K: usize, A> Law<N, $s, $s> for Adaptive<'_, A, P, K, $s>
        where
            A: AdaptiveSystem<N, P, K, $s> + ?Sized,
        {
            type State = [$s; P];
            type Reference = [$s; K];
            #[inline(always)]
            fn initial_state(&self) -> [$s; P] {
                self.estimate
            }
            #[inline(always)]
            fn reference(&self, t: $s) -> [$s; K] {
                match self.reference {
                    Some(r) => crate::scalar::narrow(&r.at(t.widen())),
                    None => [0.0; K],
                }
            }
            #[inline(always)]
            fn try_input(&self, x: &[$s; N], xi: &[$s; P], r: &[$s; K]) -> Result<$s, ControlError> {
                self.system.try_control_with(x, xi, r)
            }
            #[inline(always)]
            fn state_rate(&self, x: &[$s; N], xi: &[$s; P], r: &[$s; K]) -> [$s; P] {
                self.system.estimate_rate(x, xi, r)
            }
        }
    )*};
}
adaptive_law!(f64, f32);

/// Settings of [`certify`]: the box of starts, the run, and the tolerances.
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveOptions<const N: usize> {
    lower: [f64; N],
    upper: [f64; N],
    starts: usize,
    run: Simulation,
    settle: f64,
}

impl<const N: usize> AdaptiveOptions<N> {
    /// Starts in the box `[lower, upper]` (its corners, its centre, then pseudo-random points; 16
    /// runs), each for 30 time units at dt = 1e-3, z → 0 meaning |z(T)| ≤ 1e-3·max(1, |z(0)|).
    pub fn new(lower: [f64; N], upper: [f64; N]) -> Self {
        AdaptiveOptions { lower, upper, starts: 16, run: Simulation::new().dt(1e-3).duration(30.0), settle: 1e-3 }
    }
    /// The number of runs.
    pub fn starts(mut self, starts: usize) -> Self {
        self.starts = starts;
        self
    }
    /// Each run's settings (integrator, step, duration; continuous input, so that V' = −Σc z²
    /// holds along it).
    pub fn run(mut self, run: Simulation) -> Self {
        self.run = run;
        self
    }
    /// |z(T)| ≤ settle·max(1, |z(0)|) counts as z → 0.
    pub fn settle(mut self, settle: f64) -> Self {
        self.settle = settle;
        self
    }

    fn start(&self, i: usize) -> [f64; N] {
        // Corners first (for N ≤ 4), then a fixed low-discrepancy sequence: reproducible.
        let corners = if N <= 4 { 1usize << N } else { 0 };
        core::array::from_fn(|j| {
            let (lo, hi) = (self.lower[j], self.upper[j]);
            let f = if i < corners {
                ((i >> j) & 1) as f64
            } else {
                let k = (i - corners + 1) as f64;
                // Weyl sequence with the j-th prime's square root.
                let primes = [2.0f64, 3.0, 5.0, 7.0, 11.0, 13.0, 17.0, 19.0];
                let a = libm::sqrt(primes[j % 8]);
                k * a - libm::floor(k * a)
            };
            lo + f * (hi - lo)
        })
    }
}

/// What [`certify`] measured on an adaptive system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveCertificate {
    /// Runs made.
    pub runs: usize,
    /// The time of the first run that failed (the law refused, or the state left the domain).
    pub refused: Option<f64>,
    /// max |V' + Σc z²| / scale over samples of the runs and over random states (stencil of V
    /// along the closed-loop field), and the number of samples that decided.
    pub identity: f64,
    /// Samples where the stencil decided / where it could not.
    pub identity_samples: (usize, usize),
    /// The largest increase of V between two steps, relative to V(0) of the run.
    pub v_increase: f64,
    /// The largest |z(T)| / max(1, |z(0)|).
    pub final_error: f64,
    /// The largest |θ_k − θ̂_k(t)| / √(2γ_k V(0)) along the runs: ≤ 1 is the bound V ≤ V(0) gives.
    pub estimate_bound: f64,
    /// Runs that ended with θ̂ within 1 % of θ (persistent excitation): reported, not required.
    pub estimates_converged: usize,
    /// The largest final |θ̂_k − θ_k| / max(1, |θ_k|).
    pub estimate_error: f64,
    settle: f64,
}

/// Tolerance of the identity, relative to its terms: the stencil (Richardson of central
/// differences, step 1e-3 along the flow) is good to ~1e-10 on smooth laws.
const IDENTITY_TOLERANCE: f64 = 1e-6;
/// V may rise between steps by RK4's local error only: relative to V(0).
const V_TOLERANCE: f64 = 1e-8;

impl AdaptiveCertificate {
    /// The items that failed, by name; empty when certified.
    pub fn failures(&self) -> AdaptiveFailures {
        AdaptiveFailures {
            refused: self.refused.is_some(),
            identity: self.identity_samples.0 == 0 || !(self.identity <= IDENTITY_TOLERANCE),
            monotone: !(self.v_increase <= V_TOLERANCE),
            settled: !(self.final_error <= self.settle),
            bounded: !(self.estimate_bound <= 1.0 + 1e-6),
        }
    }
    /// Certified: the law never refused, V' = −Σc z² within tolerance wherever the stencil
    /// decides, V never increased, z → 0 from every start with θ̂(0) = 0, and θ̂ stayed in the
    /// bound V ≤ V(0) gives.
    pub fn is_certified(&self) -> bool {
        self.failures().is_empty()
    }
}

/// The failed items of an [`AdaptiveCertificate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AdaptiveFailures {
    /// The law refused somewhere.
    pub refused: bool,
    /// V' + Σc z² ≠ 0.
    pub identity: bool,
    /// V increased along a run.
    pub monotone: bool,
    /// z did not reach 0.
    pub settled: bool,
    /// θ̂ left its bound.
    pub bounded: bool,
}

impl AdaptiveFailures {
    /// Nothing failed.
    pub fn is_empty(&self) -> bool {
        !(self.refused || self.identity || self.monotone || self.settled || self.bounded)
    }
}

impl core::fmt::Display for AdaptiveCertificate {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let mark = |failed: bool| if failed { "FAIL" } else { "ok" };
        let fl = self.failures();
        writeln!(f, "adaptive design (V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃), {} runs from θ̂(0) = 0", self.runs)?;
        if let Some(t) = self.refused {
            writeln!(f, "  a run failed at t = {t} (the law refused or the state left its domain)  FAIL")?;
        }
        writeln!(
            f,
            "  V' + Σc z² = 0      {:>9.2e} (≤ {:.0e}; {} samples decided, {} could not)  {}",
            self.identity, IDENTITY_TOLERANCE, self.identity_samples.0, self.identity_samples.1, mark(fl.identity)
        )?;
        writeln!(f, "  V non-increasing    {:>9.2e} (≤ {:.0e} of V(0))  {}", self.v_increase, V_TOLERANCE, mark(fl.monotone))?;
        writeln!(f, "  z → 0               {:>9.2e} (≤ {:.0e})  {}", self.final_error, self.settle, mark(fl.settled))?;
        writeln!(f, "  θ̂ bounded           {:>9.2e} (≤ 1 of √(2γV(0)))  {}", self.estimate_bound, mark(fl.bounded))?;
        writeln!(
            f,
            "  θ̂ → θ (reported)    {} of {} runs within 1 %; worst final error {:.2e}",
            self.estimates_converged, self.runs, self.estimate_error
        )?;
        write!(f, "verdict: {}", if self.is_certified() { "CERTIFIED" } else { "NOT CERTIFIED" })
    }
}

/// The identity at (x, θ̂): V' = Σ z_m ż_m − Σ θ̃_k θ̂'_k/γ_k with ż by Richardson of central
/// differences (steps h and h/2 along the closed-loop flow), against −Σc z². Returns the
/// residual relative to the sum of the terms' magnitudes, and whether the stencil's own error
/// estimate (the difference of its two steps) is small enough for the point to decide.
fn identity_at<const N: usize, const P: usize, const K: usize, A: AdaptiveSystem<N, P, K>>(
    system: &A,
    x: &[f64; N],
    estimate: &[f64; P],
    r: &[f64; K],
) -> (f64, bool) {
    let u = system.control_with(x, estimate, r);
    let dx = system.dynamics(x, u);
    let de = system.estimate_rate(x, estimate, r);
    let size = x.iter().chain(estimate).fold(1.0f64, |m, v| m.max(v.abs()));
    let speed = dx.iter().chain(&de).fold(1.0f64, |m, v| m.max(v.abs()));
    let h = 1e-3 * size / speed;
    let z_at = |s: f64| {
        let x: [f64; N] = core::array::from_fn(|i| x[i] + s * dx[i]);
        let e: [f64; P] = core::array::from_fn(|k| estimate[k] + s * de[k]);
        system.errors(&x, &e, r)
    };
    let central = |h: f64| {
        let (p2, p1, m1, m2) = (z_at(2.0 * h), z_at(h), z_at(-h), z_at(-2.0 * h));
        let d: [f64; N] = core::array::from_fn(|m| (-p2[m] + 8.0 * p1[m] - 8.0 * m1[m] + m2[m]) / (12.0 * h));
        d
    };
    let (coarse, fine) = (central(h), central(h / 2.0));
    let z = system.errors(x, estimate, r);
    let (theta, gains) = (system.unknowns(), system.adaptation_gains());
    let (mut vdot, mut scale, mut uncertainty) = (0.0, 0.0, 0.0);
    for m in 0..N {
        let zdot = (16.0 * fine[m] - coarse[m]) / 15.0;
        vdot += z[m] * zdot;
        scale += (z[m] * zdot).abs();
        uncertainty += (z[m] * (fine[m] - coarse[m])).abs();
    }
    for k in 0..P {
        let term = (theta[k] - estimate[k]) * de[k] / gains[k];
        vdot -= term;
        scale += term.abs();
    }
    let decay = system.dissipation(x, estimate, r);
    let scale = scale + decay.abs() + 1e-300;
    let residual = (vdot + decay).abs() / scale;
    (residual, uncertainty <= 0.1 * IDENTITY_TOLERANCE * scale && residual.is_finite())
}

/// Certifies the adaptive regulation law of `system` (with a reference: its law at r ≡ 0): runs
/// from the box's starts with θ̂(0) = 0, the plant with its true θ, and checks V' = −Σc z² (at
/// samples of the runs and at random states), V non-increasing, z → 0, θ̂ bounded, and reports
/// whether θ̂ → θ.
pub fn certify<const N: usize, const P: usize, const K: usize, A: AdaptiveSystem<N, P, K>>(
    system: &A,
    options: &AdaptiveOptions<N>,
) -> AdaptiveCertificate {
    let r = [0.0; K];
    let theta = system.unknowns();
    let gains = system.adaptation_gains();
    let mut cert = AdaptiveCertificate {
        runs: 0,
        refused: None,
        identity: 0.0,
        identity_samples: (0, 0),
        v_increase: 0.0,
        final_error: 0.0,
        estimate_bound: 0.0,
        estimates_converged: 0,
        estimate_error: 0.0,
        settle: options.settle,
    };
    let norm = |z: &[f64; N]| libm::sqrt(z.iter().map(|v| v * v).sum::<f64>());
    let note = |cert: &mut AdaptiveCertificate, x: &[f64; N], e: &[f64; P]| {
        let (residual, decides) = identity_at(system, x, e, &r);
        if decides {
            cert.identity_samples.0 += 1;
            cert.identity = cert.identity.max(residual);
        } else {
            cert.identity_samples.1 += 1;
        }
    };
    for i in 0..options.starts {
        let x0 = options.start(i);
        // θ̂ at random values in [θ − 1, θ + 1] for the state checks: the identity holds for any θ̂.
        note(&mut cert, &x0, &core::array::from_fn(|k| theta[k] + libm::sin(1.7 * (i + k) as f64)));
        let e0 = [0.0; P];
        let v0 = system.lyapunov(&x0, &e0, &r);
        let z0 = norm(&system.errors(&x0, &e0, &r)).max(1.0);
        let mut last_v = v0;
        let mut step = 0usize;
        let steps_between_checks = 97;
        let law = Adaptive::<A, P, K, f64>::new(system, e0);
        let result = options.run.run(system, &law, x0, |s| {
            let v = system.lyapunov(&s.x, &s.xi, &r);
            cert.v_increase = cert.v_increase.max((v - last_v) / v0.max(1e-300));
            last_v = v;
            for k in 0..P {
                let bound = libm::sqrt(2.0 * gains[k] * v0);
                cert.estimate_bound = cert.estimate_bound.max((theta[k] - s.xi[k]).abs() / bound.max(1e-300));
            }
            if step % steps_between_checks == 0 {
                let (x, e) = (s.x, s.xi);
                note(&mut cert, &x, &e);
            }
            step += 1;
        });
        cert.runs += 1;
        match result {
            Err(e) => {
                cert.refused.get_or_insert(e.t);
            }
            Ok(outcome) => {
                let end = outcome.last;
                cert.final_error = cert.final_error.max(norm(&system.errors(&end.x, &end.xi, &r)) / z0);
                let error = (0..P).fold(0.0f64, |m, k| m.max((end.xi[k] - theta[k]).abs() / theta[k].abs().max(1.0)));
                cert.estimate_error = cert.estimate_error.max(error);
                if error <= 1e-2 {
                    cert.estimates_converged += 1;
                }
            }
        }
    }
    cert
}
