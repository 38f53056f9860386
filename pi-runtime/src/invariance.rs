//! Run-time checks of the manifold design (docs/method.md §2): is Φ(x) = 0 invariant and
//! attractive at the designed rate along a simulated closed loop, and what does the motion do
//! once it is there?
//!
//! Under `u = −(L_fΦ + (α/2)Φ)/L_gΦ` the passive output obeys `Φ' = −(α/2)Φ`, so along any
//! closed-loop solution `Φ(x(t)) = Φ(x(t₀)) e^{−α(t−t₀)/2}`. [`DecayMonitor`] is fed the
//! samples of a run and reports how far the simulated Φ strays from that law (the *relative
//! residual*) and how far the state is from the manifold (`|Φ(x)|/‖∇Φ(x)‖`, the first-order
//! Euclidean distance to the level set Φ = 0). The formula says nothing about the motion on
//! the manifold (the zero dynamics): [`OrbitDetector`] finds out whether it settles onto a
//! periodic orbit (successive returns to a Poincaré section whose period and amplitude stop
//! changing), as in the inertia-wheel pendulum of the paper's last example.
//!
//! Everything here is `no_std`, allocates nothing, and reports failures as typed errors.
//! Samples of an f32 run (`Sample<N, f32>`) are widened to f64 exactly; the floor then uses
//! f32's machine epsilon, since that is the precision the state was stored with.
//!
//! # What residual to expect
//!
//! For a Φ *affine* in x (∇Φ constant: M3, M4 and M6 of the paper) an explicit Runge–Kutta
//! step maps Φ exactly as it maps the scalar ODE `φ' = −(α/2)φ`, because every stage
//! derivative projects to `∇Φ·kᵢ = −(α/2)Φ(stageᵢ)`. After n steps of size h the simulated
//! Φ is therefore `Φ₀ R(z)ⁿ` with `z = −αh/2` and `R` the method's stability polynomial
//! (`1 + z + … + z⁴/24` for RK4), and the relative residual is exactly
//! `|(R(z) e^{−z})ⁿ − 1| ≈ n |z|⁵/120` for RK4, up to rounding:
//! [`predicted_linear_residual`] computes it. For a nonlinear Φ the curvature of Φ adds an
//! error of the same order `O(h⁴)` whose constant depends on the plant; halving h must then
//! shrink the residual about 16-fold (the tests check this).
//!
//! # The floor
//!
//! The relative residual at time t is `|Φ(x(t)) − Φ_ref(t)| / max(|Φ_ref(t)|, floor(x))`.
//! Once Φ has decayed to rounding level the ratio to `|Φ_ref|` alone means nothing: the state
//! is stored with relative precision ε (machine epsilon), which perturbs Φ by about
//! `ε·scale(x)`, `scale(x) = |Φ(x)| + Σᵢ |∂ᵢΦ(x)·xᵢ|`, at every step, while the closed loop
//! removes only the fraction `αh/2` of any such error per step. If all these errors had the
//! same sign the noise would settle near `ε·scale(x)·2/(αh)`; the floor is [`FLOOR_FACTOR`]
//! (1000) times `ε·scale(x)·(1 + 2/(αh))`, so that rounding contributes at most about 1e-3 to
//! the residual even in that worst case (random signs make it 10–100 times less), while any
//! real departure from the law before Φ reaches rounding level is still measured against
//! |Φ_ref|. [`DecayReport::resolved_until`] tells up to when the law was resolved (the last
//! sample where |Φ_ref| exceeded the floor).
//!
//! Note that the integrator's error is proportional to the size of the *state*, not of Φ: when
//! the zero dynamics decay more slowly than Φ (rate α/2), the relative residual of a curved Φ
//! grows like `h⁴ e^{(α/2 − λ)t}` (λ the zero dynamics' rate) until Φ reaches the floor. It is
//! still integration error: it shrinks 16-fold when h is halved.
//!
//! ```
//! use pi_runtime::invariance::DecayMonitor;
//! use pi_runtime::simulate::Simulation;
//! use pi_runtime::pi_system;
//!
//! // M3 of the paper: Φ = x1 + x2 + x3.
//! #[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2 + x3, rate = alpha,
//!     dynamics = [-x1 + x1 * x1 + x1 * x2 + x1 * x3, x3, -x3 + u])]
//! pub struct M3 { pub alpha: f64 }
//!
//! let sys = M3 { alpha: 4.0 };
//! let dt = 1e-3;
//! let sim = Simulation::new().dt(dt).duration(5.0);
//! let mut monitor = DecayMonitor::new(sys.alpha, dt)?;
//! let mut failure = None;
//! sim.run(&sys, &sys, [0.5, -1.0, 2.0], |s| {
//!     if let Err(e) = monitor.observe(&sys, s) { failure.get_or_insert(e); }
//! })?;
//! assert!(failure.is_none());
//! let report = monitor.report();
//! // RK4 with αh/2 = 2e-3 over 5000 steps: 5000 · (2e-3)⁵/120 ≈ 1.3e-12.
//! assert!(report.max_relative_residual < 1e-11, "{report:?}");
//! assert!(report.final_distance < 1e-4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// NaN must fail range checks, hence `!(a <= b)`.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use core::fmt;

use crate::integrate::Integrator;
use crate::simulate::Sample;
use crate::{ManifoldSystem, Scalar};

/// Multiple of the estimated rounding noise of Φ used as the floor of the relative residual
/// (see the module documentation, "The floor").
pub const FLOOR_FACTOR: f64 = 1000.0;

/// Why a check could not be carried out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InvarianceError {
    /// The rate α must be finite and > 0.
    InvalidRate {
        /// The value given.
        value: f64,
    },
    /// The integration step must be finite and > 0.
    InvalidStep {
        /// The value given.
        value: f64,
    },
    /// A setting of the orbit detector is unusable (the message says which).
    InvalidSetting(&'static str),
    /// A sample's time is not finite or not after the previous sample's.
    TimeNotIncreasing {
        /// The previous sample's time.
        previous: f64,
        /// The offending time.
        t: f64,
    },
    /// A state component of a sample is NaN or infinite.
    NonFiniteState {
        /// Time of the sample.
        t: f64,
        /// 0-based index into the state.
        index: usize,
    },
    /// Φ(x) evaluated to NaN or an infinity.
    NonFiniteManifold {
        /// Time of the sample.
        t: f64,
        /// The value computed.
        value: f64,
    },
    /// ∇Φ(x) has a NaN or infinite component.
    NonFiniteGradient {
        /// Time of the sample.
        t: f64,
        /// 0-based index of the component.
        index: usize,
    },
    /// ∇Φ(x) = 0 while Φ(x) ≠ 0: the distance |Φ|/‖∇Φ‖ to the manifold is undefined there.
    ZeroGradient {
        /// Time of the sample.
        t: f64,
    },
}

impl fmt::Display for InvarianceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            InvarianceError::InvalidRate { value } => write!(f, "the rate α = {value} must be finite and > 0"),
            InvarianceError::InvalidStep { value } => write!(f, "the step h = {value} must be finite and > 0"),
            InvarianceError::InvalidSetting(what) => write!(f, "invalid setting: {what}"),
            InvarianceError::TimeNotIncreasing { previous, t } => {
                write!(f, "sample time {t} does not follow the previous one, {previous}")
            }
            InvarianceError::NonFiniteState { t, index } => write!(f, "x[{index}] is not finite at t = {t}"),
            InvarianceError::NonFiniteManifold { t, value } => write!(f, "Φ(x) = {value} at t = {t}"),
            InvarianceError::NonFiniteGradient { t, index } => {
                write!(f, "component {index} of ∇Φ(x) is not finite at t = {t}")
            }
            InvarianceError::ZeroGradient { t } => {
                write!(f, "∇Φ(x) = 0 with Φ(x) ≠ 0 at t = {t}: the distance to the manifold is undefined")
            }
        }
    }
}

impl core::error::Error for InvarianceError {}

#[inline]
fn abs(v: f64) -> f64 {
    if v < 0.0 {
        -v
    } else {
        v
    }
}

/// What a [`DecayMonitor`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayReport {
    /// Samples observed.
    pub samples: usize,
    /// Time of the first sample, t₀.
    pub t0: f64,
    /// Φ(x(t₀)).
    pub phi0: f64,
    /// Largest `|Φ(x(t)) − Φ_ref(t)| / max(|Φ_ref(t)|, floor(x(t)))`, `Φ_ref(t) = Φ₀ e^{−α(t−t₀)/2}`
    /// (see the module documentation for the floor).
    pub max_relative_residual: f64,
    /// Time at which the largest relative residual occurred.
    pub max_relative_residual_at: f64,
    /// Largest `|Φ(x(t)) − Φ_ref(t)| / max(|Φ₀|, floor(x(t₀)))`: the error relative to the
    /// initial size of Φ (dominated by the early, large-Φ part of the run).
    pub max_residual_vs_phi0: f64,
    /// The last sample time at which |Φ_ref| was above the floor: up to there the law was
    /// resolved; after it Φ is at rounding level.
    pub resolved_until: f64,
    /// Largest distance `|Φ(x)|/‖∇Φ(x)‖` to the manifold over the samples (0 when fed by
    /// [`DecayMonitor::observe_value`]).
    pub max_distance: f64,
    /// The distance to the manifold at the last sample.
    pub final_distance: f64,
    /// Time of the last sample.
    pub final_t: f64,
    /// Φ at the last sample.
    pub final_phi: f64,
}

/// Follows Φ along the samples of a closed-loop run and compares it with
/// `Φ(x(t₀)) e^{−α(t−t₀)/2}`, t₀ being the first sample's time.
///
/// Feed it every sample (or every k-th: the residual is pointwise) with [`Self::observe`],
/// then read [`Self::report`]. `h` is the integration step of the run: it only enters the
/// floor (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayMonitor {
    rate: f64,
    step: f64,
    floor_factor: f64,
    phi0_floor: f64,
    report: DecayReport,
}

impl DecayMonitor {
    /// A monitor for the rate `alpha` (Φ' = −(α/2)Φ) and integration step `h`.
    pub fn new(alpha: f64, h: f64) -> Result<Self, InvarianceError> {
        if !(alpha.is_finite() && alpha > 0.0) {
            return Err(InvarianceError::InvalidRate { value: alpha });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(InvarianceError::InvalidStep { value: h });
        }
        Ok(DecayMonitor {
            rate: alpha,
            step: h,
            floor_factor: FLOOR_FACTOR,
            phi0_floor: 0.0,
            report: DecayReport {
                samples: 0,
                t0: 0.0,
                phi0: 0.0,
                max_relative_residual: 0.0,
                max_relative_residual_at: 0.0,
                max_residual_vs_phi0: 0.0,
                resolved_until: f64::NEG_INFINITY,
                max_distance: 0.0,
                final_distance: 0.0,
                final_t: 0.0,
                final_phi: 0.0,
            },
        })
    }

    /// Replaces [`FLOOR_FACTOR`] (must be finite and ≥ 0; 0 disables the floor except for
    /// exact zeros).
    pub fn floor_factor(mut self, factor: f64) -> Result<Self, InvarianceError> {
        if !(factor.is_finite() && factor >= 0.0) {
            return Err(InvarianceError::InvalidSetting("the floor factor must be finite and >= 0"));
        }
        self.floor_factor = factor;
        Ok(self)
    }

    /// The floor of the relative residual at a state where Φ = `phi` and ∇Φ = `grad`, for a
    /// state stored in the scalar T (its machine epsilon sets the rounding noise).
    pub fn floor<const N: usize, T: Scalar>(&self, x: &[T; N], phi: T, grad: &[T; N]) -> f64 {
        let scale = abs(phi.widen()) + x.iter().zip(grad).map(|(x, g)| abs(x.widen() * g.widen())).sum::<f64>();
        self.floor_factor * T::EPS * scale * (1.0 + 2.0 / (self.rate * self.step))
    }

    /// Takes one sample of a run of `system` into account. The first sample fixes t₀ and Φ₀.
    pub fn observe<const N: usize, T, S, U, R, X>(
        &mut self,
        system: &S,
        sample: &Sample<N, T, U, R, X>,
    ) -> Result<(), InvarianceError>
    where
        T: Scalar,
        S: ManifoldSystem<N, T> + ?Sized,
    {
        let t = sample.t.widen();
        self.check_time(t)?;
        if let Some(index) = sample.x.iter().position(|v| !v.is_finite()) {
            return Err(InvarianceError::NonFiniteState { t, index });
        }
        let phi_t = system.manifold(&sample.x);
        let phi = phi_t.widen();
        if !phi.is_finite() {
            return Err(InvarianceError::NonFiniteManifold { t, value: phi });
        }
        let grad_t = system.manifold_gradient(&sample.x);
        let grad = crate::scalar::widen(&grad_t);
        if let Some(index) = grad.iter().position(|v| !v.is_finite()) {
            return Err(InvarianceError::NonFiniteGradient { t, index });
        }
        let grad_norm = libm::sqrt(grad.iter().map(|g| g * g).sum::<f64>());
        let distance = if phi == 0.0 {
            0.0
        } else if grad_norm > 0.0 {
            abs(phi) / grad_norm
        } else {
            return Err(InvarianceError::ZeroGradient { t });
        };
        let floor = self.floor(&sample.x, phi_t, &grad_t);
        self.record(t, phi, floor);
        let r = &mut self.report;
        if distance > r.max_distance {
            r.max_distance = distance;
        }
        r.final_distance = distance;
        Ok(())
    }

    /// Takes the value `phi` of Φ at time `t` into account, with the absolute `floor` of the
    /// relative residual: for a Φ the monitor cannot evaluate from a [`ManifoldSystem`], such as
    /// a tracking manifold Φ(x, r) (docs/method.md §4). Choose the floor from the size of Φ's
    /// terms, e.g. `1e3 · ε · Σ|terms|`. The distance to the manifold is not measured: the
    /// report's distances stay 0.
    pub fn observe_value(&mut self, t: f64, phi: f64, floor: f64) -> Result<(), InvarianceError> {
        self.check_time(t)?;
        if !phi.is_finite() {
            return Err(InvarianceError::NonFiniteManifold { t, value: phi });
        }
        if !(floor.is_finite() && floor >= 0.0) {
            return Err(InvarianceError::InvalidSetting("the floor must be finite and >= 0"));
        }
        self.record(t, phi, floor);
        Ok(())
    }

    /// A finite time after the previous sample's.
    fn check_time(&self, t: f64) -> Result<(), InvarianceError> {
        let r = &self.report;
        if !t.is_finite() || (r.samples > 0 && !(t > r.final_t)) {
            return Err(InvarianceError::TimeNotIncreasing { previous: r.final_t, t });
        }
        Ok(())
    }

    /// The residuals of Φ = `phi` at time `t` against the law, with the floor `floor`.
    fn record(&mut self, t: f64, phi: f64, floor: f64) {
        let r = &mut self.report;
        if r.samples == 0 {
            r.t0 = t;
            r.phi0 = phi;
            // Floor of the Φ₀-relative residual, fixed at the first sample.
            self.phi0_floor = if abs(phi) > floor { abs(phi) } else { floor };
        }
        let reference = r.phi0 * libm::exp(-0.5 * self.rate * (t - r.t0));
        let err = abs(phi - reference);
        let denom = if abs(reference) > floor { abs(reference) } else { floor };
        let rel = if err == 0.0 { 0.0 } else { err / denom };
        let vs0 = if err == 0.0 { 0.0 } else { err / self.phi0_floor };
        if rel > r.max_relative_residual {
            r.max_relative_residual = rel;
            r.max_relative_residual_at = t;
        }
        if vs0 > r.max_residual_vs_phi0 {
            r.max_residual_vs_phi0 = vs0;
        }
        if abs(reference) > floor {
            r.resolved_until = t;
        }
        r.final_t = t;
        r.final_phi = phi;
        r.samples += 1;
    }

    /// What was found so far.
    pub fn report(&self) -> DecayReport {
        self.report
    }
}

/// The factor by which one step of `integrator` multiplies φ in `φ' = −(α/2)φ`: the method's
/// stability polynomial `R(z)` at `z = −αh/2` (for RK4, `1 + z + z²/2 + z³/6 + z⁴/24`).
pub(crate) fn decay_factor<I: Integrator>(integrator: &I, alpha: f64, h: f64) -> f64 {
    integrator.step(|p: &[f64; 1]| [-0.5 * alpha * p[0]], &[1.0], h)[0]
}

/// The relative residual `|(R(z) e^{−z})ⁿ − 1|`, `z = −αh/2`, that `integrator` makes after
/// `n` steps of size `h` on a Φ *affine* in x (see the module documentation): the exact
/// integration error of the law Φ(t) = Φ₀ e^{−αt/2}, before rounding. For a nonlinear Φ it is
/// the part of the error that does not depend on Φ's curvature.
///
/// `R(z) e^{−z} − 1` is ≈ |z|^{p+1}/(p+1)!, far below ε for small steps, so it is not taken
/// from [`decay_factor`] (which would cancel to rounding) but summed as the series
/// `−e^{−z} Σ_{k>p} z^k/k!` for methods whose stability polynomial is the degree-p Taylor
/// polynomial of e^z, i.e. explicit Runge–Kutta methods with as many stages as their order
/// p ≤ 4 (Euler, Heun, RK4). Other methods fall back to [`decay_factor`].
pub fn predicted_linear_residual<I: Integrator>(integrator: &I, alpha: f64, h: f64, n: usize) -> f64 {
    let z = -0.5 * alpha * h;
    let d = if I::STAGES as u32 == I::ORDER && I::ORDER <= 4 {
        // Tail of the exponential series from k = p + 1 on.
        let mut term = 1.0;
        for k in 1..=I::ORDER {
            term *= z / k as f64;
        }
        let mut tail = 0.0;
        let mut k = I::ORDER + 1;
        loop {
            term *= z / k as f64;
            tail += term;
            if abs(term) <= 1e-17 * abs(tail) || k > 60 {
                break;
            }
            k += 1;
        }
        -tail * libm::exp(-z)
    } else {
        decay_factor(integrator, alpha, h) * libm::exp(-z) - 1.0
    };
    // (1 + d)ⁿ − 1 through log1p/expm1, accurate when n·d is tiny.
    abs(libm::expm1(n as f64 * libm::log1p(d)))
}

/// Which way the section coordinate must cross the section value to count as a return.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From below (`x_i < c`) to at or above (`x_i ≥ c`).
    Upward,
    /// From above (`x_i > c`) to at or below (`x_i ≤ c`).
    Downward,
}

/// One cycle between two successive returns to the section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// Time of the return that opened the cycle (linear interpolation between samples).
    pub start: f64,
    /// Time to the next return.
    pub period: f64,
    /// Largest value of the amplitude coordinate over the cycle (parabolic refinement at
    /// sampled maxima).
    pub max: f64,
    /// Smallest value of the amplitude coordinate over the cycle.
    pub min: f64,
}

impl Cycle {
    /// Half the peak-to-peak excursion, `(max − min)/2`.
    pub fn amplitude(&self) -> f64 {
        0.5 * (self.max - self.min)
    }
    /// The centre of the excursion, `(max + min)/2`.
    pub fn center(&self) -> f64 {
        0.5 * (self.max + self.min)
    }
}

/// What an [`OrbitDetector`] found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitReport {
    /// Complete cycles seen.
    pub cycles: usize,
    /// The last complete cycle.
    pub last: Option<Cycle>,
    /// `|T_k − T_{k−1}| / T_k` between the last two cycles (infinite with fewer than two).
    pub period_change: f64,
    /// `max(|max_k − max_{k−1}|, |min_k − min_{k−1}|) / (max_k − min_k)` between the last two
    /// cycles (infinite with fewer than two).
    pub amplitude_change: f64,
    /// Consecutive pairs of cycles, ending with the last one, whose changes are both within
    /// the tolerance.
    pub agreeing: usize,
    /// Whether `agreeing` reached the required count: the motion has settled onto a periodic
    /// orbit (to the tolerance).
    pub settled: bool,
    /// Start time of the first cycle of the current agreeing streak, when settled.
    pub settled_since: Option<f64>,
}

/// Detects convergence to a periodic orbit from the returns of a trajectory to a Poincaré
/// section `x[section] = value`, crossed in a given [`Direction`].
///
/// Each pair of successive returns delimits a cycle; for each cycle the detector records its
/// period and the extremes of the coordinate `x[amplitude]`. The motion has settled when
/// `required` consecutive pairs of cycles differ by at most `tolerance` in period (relative)
/// and in both extremes (relative to the peak-to-peak excursion). Feed it every sample in
/// time order. Return times are interpolated linearly between the two samples around the
/// crossing (error O(h²·x''/x') per return); extremes are refined with the parabola through
/// the three samples around a sampled extremum (error O(h³)). Noise near the section can
/// produce spurious returns: choose a section crossed transversally.
///
/// ```
/// use pi_runtime::invariance::{Direction, OrbitDetector};
/// use pi_runtime::simulate::Sample;
///
/// // x(t) = (2 cos t, −2 sin t): period 2π, amplitude 2. Section x1 = 0 crossed downward
/// // (at t = π/2 + 2kπ), so the extremes of x1 fall inside the cycles.
/// let mut d = OrbitDetector::<2>::new(0, 0.0, Direction::Downward, 0, 1e-6, 3)?;
/// for k in 0..=40_000 {
///     let t = k as f64 * 1e-3;
///     d.observe(&Sample::<2> { t, x: [2.0 * t.cos(), -2.0 * t.sin()], u: 0.0, r: [], xi: [] })?;
/// }
/// let r = d.report();
/// assert!(r.settled);
/// let c = r.last.unwrap();
/// assert!((c.period - 2.0 * std::f64::consts::PI).abs() < 1e-6);
/// assert!((c.amplitude() - 2.0).abs() < 1e-8);
/// # Ok::<(), pi_runtime::invariance::InvarianceError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitDetector<const N: usize> {
    section: usize,
    value: f64,
    direction: Direction,
    amplitude: usize,
    tolerance: f64,
    required: usize,
    /// The last three (t, x[amplitude]) samples, oldest first; `seen` of them are valid.
    window: [(f64, f64); 3],
    seen: usize,
    /// (t, x[section] − value) at the previous sample.
    previous: Option<(f64, f64)>,
    /// Time of the last return, if any.
    opened: Option<f64>,
    /// Extremes of the open cycle.
    max: f64,
    min: f64,
    streak_start: Option<f64>,
    report: OrbitReport,
}

impl<const N: usize> OrbitDetector<N> {
    /// A detector for the section `x[section] = value` crossed in `direction`, measuring the
    /// extremes of `x[amplitude]`; settled after `required ≥ 1` consecutive agreeing pairs of
    /// cycles within relative `tolerance` (finite, > 0).
    pub fn new(
        section: usize,
        value: f64,
        direction: Direction,
        amplitude: usize,
        tolerance: f64,
        required: usize,
    ) -> Result<Self, InvarianceError> {
        if section >= N || amplitude >= N {
            return Err(InvarianceError::InvalidSetting("state index out of range"));
        }
        if !value.is_finite() {
            return Err(InvarianceError::InvalidSetting("the section value must be finite"));
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(InvarianceError::InvalidSetting("the tolerance must be finite and > 0"));
        }
        if required == 0 {
            return Err(InvarianceError::InvalidSetting("required must be >= 1"));
        }
        Ok(OrbitDetector {
            section,
            value,
            direction,
            amplitude,
            tolerance,
            required,
            window: [(0.0, 0.0); 3],
            seen: 0,
            previous: None,
            opened: None,
            max: f64::NEG_INFINITY,
            min: f64::INFINITY,
            streak_start: None,
            report: OrbitReport {
                cycles: 0,
                last: None,
                period_change: f64::INFINITY,
                amplitude_change: f64::INFINITY,
                agreeing: 0,
                settled: false,
                settled_since: None,
            },
        })
    }

    /// Takes one sample into account (an f32 sample is widened to f64, exactly).
    pub fn observe<T: Scalar, U, R, X>(&mut self, sample: &Sample<N, T, U, R, X>) -> Result<(), InvarianceError> {
        let t = sample.t.widen();
        let x = crate::scalar::widen(&sample.x);
        if let Some((tp, _)) = self.previous {
            if !t.is_finite() || !(t > tp) {
                return Err(InvarianceError::TimeNotIncreasing { previous: tp, t });
            }
        } else if !t.is_finite() {
            return Err(InvarianceError::TimeNotIncreasing { previous: f64::NEG_INFINITY, t });
        }
        if let Some(index) = x.iter().position(|v| !v.is_finite()) {
            return Err(InvarianceError::NonFiniteState { t, index });
        }
        // Extremes of the amplitude coordinate, refined at sampled extrema.
        let v = x[self.amplitude];
        self.window = [self.window[1], self.window[2], (t, v)];
        self.seen = if self.seen < 3 { self.seen + 1 } else { 3 };
        self.include(v);
        if self.seen == 3 {
            let [(_, a), (_, b), (_, c)] = self.window;
            if (b >= a && b > c) || (b <= a && b < c) {
                let refined = vertex(&self.window);
                self.include(refined);
            }
        }
        // Returns to the section.
        let s = x[self.section] - self.value;
        if let Some((tp, sp)) = self.previous {
            let crossed = match self.direction {
                Direction::Upward => sp < 0.0 && s >= 0.0,
                Direction::Downward => sp > 0.0 && s <= 0.0,
            };
            if crossed {
                let tc = tp + (t - tp) * (sp / (sp - s));
                self.close_cycle(tc);
            }
        }
        self.previous = Some((t, s));
        Ok(())
    }

    fn include(&mut self, v: f64) {
        if v > self.max {
            self.max = v;
        }
        if v < self.min {
            self.min = v;
        }
    }

    fn close_cycle(&mut self, tc: f64) {
        if let Some(start) = self.opened {
            let cycle = Cycle { start, period: tc - start, max: self.max, min: self.min };
            let r = &mut self.report;
            if let Some(prev) = r.last {
                r.period_change = abs(cycle.period - prev.period) / cycle.period;
                let range = cycle.max - cycle.min;
                let dmax = abs(cycle.max - prev.max);
                let dmin = abs(cycle.min - prev.min);
                let d = if dmax > dmin { dmax } else { dmin };
                r.amplitude_change = if range > 0.0 { d / range } else { f64::INFINITY };
                if r.period_change <= self.tolerance && r.amplitude_change <= self.tolerance {
                    if r.agreeing == 0 {
                        self.streak_start = Some(prev.start);
                    }
                    r.agreeing += 1;
                } else {
                    r.agreeing = 0;
                    self.streak_start = None;
                }
                r.settled = r.agreeing >= self.required;
                r.settled_since = if r.settled { self.streak_start } else { None };
            }
            r.last = Some(cycle);
            r.cycles += 1;
        }
        self.opened = Some(tc);
        // The new cycle starts from the crossing sample's value (and the refined window).
        let (_, v) = self.window[2];
        self.max = v;
        self.min = v;
    }

    /// What was found so far.
    pub fn report(&self) -> OrbitReport {
        self.report
    }
}

/// Extreme value of the parabola through three points (their middle value if degenerate).
fn vertex(w: &[(f64, f64); 3]) -> f64 {
    let [(t0, v0), (t1, v1), (t2, v2)] = *w;
    let d1 = (v1 - v0) / (t1 - t0);
    let d2 = ((v2 - v1) / (t2 - t1) - d1) / (t2 - t0);
    if !(d2 != 0.0 && d1.is_finite() && d2.is_finite()) {
        return v1;
    }
    let ts = 0.5 * (t0 + t1) - d1 / (2.0 * d2);
    if !(ts >= t0 && ts <= t2) {
        return v1;
    }
    v0 + d1 * (ts - t0) + d2 * (ts - t0) * (ts - t1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Rk4;
    use crate::simulate::Simulation;
    use crate::{pi_system, ControlError, Controller, Plant};

    // M3 of the paper: Φ affine in x.
    #[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2 + x3, rate = alpha,
        dynamics = [-x1 + x1 * x1 + x1 * x2 + x1 * x3, x3, -x3 + u])]
    struct Linear {
        alpha: f64,
    }

    // M1 of the paper: Φ = x2 + x1² is curved.
    #[pi_system(state = [x1, x2], input = u, manifold = x2 + x1 * x1, rate = alpha,
        dynamics = [-x1 + theta_a * x1.powi(3) * x2, u])]
    struct Curved {
        theta_a: f64,
        alpha: f64,
    }

    fn decay<const N: usize, S: ManifoldSystem<N>>(
        sys: &S,
        alpha: f64,
        h: f64,
        duration: f64,
        x0: [f64; N],
        floor_factor: f64,
    ) -> DecayReport {
        let sim = Simulation::new().dt(h).duration(duration);
        let mut m = DecayMonitor::new(alpha, h).unwrap().floor_factor(floor_factor).unwrap();
        let mut err = None;
        sim.run(sys, sys, x0, |s| {
            if let Err(e) = m.observe(sys, s) {
                err.get_or_insert(e);
            }
        })
        .unwrap();
        assert_eq!(err, None);
        m.report()
    }

    #[test]
    fn affine_manifold_residual_is_exactly_the_integrators_decay_error() {
        // A coarse step makes the RK4 error visible: z = −αh/2 = −0.1, per step ≈ |z|⁵/120 =
        // 8.3e-8, after 100 steps 8.3e-6. The simulated residual must equal the prediction to
        // 1e-3 of itself (the prediction is exact up to rounding, ~1e-14 here).
        let (alpha, h) = (4.0, 0.05);
        let r = decay(&Linear { alpha }, alpha, h, 5.0, [0.5, -1.0, 2.0], FLOOR_FACTOR);
        let predicted = predicted_linear_residual(&Rk4, alpha, h, 100);
        // Leading term n|z|⁵/120 · e^{|z|} (the ratio R(z)/e^z); higher terms add ~2 %.
        let leading = 100.0 * 0.1f64.powi(5) / 120.0 * 0.1f64.exp();
        assert!((predicted - leading).abs() < 0.03 * predicted, "{predicted:e} vs {leading:e}");
        // The series agrees with the method's own step where that is not lost to rounding.
        let direct = (decay_factor(&Rk4, alpha, h) * (0.5 * alpha * h).exp()).powi(100) - 1.0;
        assert!((predicted - direct.abs()).abs() < 1e-6 * predicted, "{predicted:e} vs {direct:e}");
        let euler = predicted_linear_residual(&crate::integrate::Euler, alpha, h, 1);
        assert!((euler - ((1.0 - 0.1) * 0.1f64.exp() - 1.0).abs()).abs() < 1e-15);
        assert!((r.max_relative_residual - predicted).abs() <= 1e-3 * predicted, "{r:?} vs {predicted:e}");
        assert!((r.max_relative_residual_at - 5.0).abs() < 1e-9, "the error grows with n");
        assert_eq!(r.samples, 101);
        assert!((r.phi0 - 1.5).abs() < 1e-15);
        // Distance to the manifold: ∇Φ = (1, 1, 1).
        assert!((r.max_distance - 1.5 / 3f64.sqrt()).abs() < 1e-15);
        assert!((r.final_distance - r.final_phi.abs() / 3f64.sqrt()).abs() < 1e-18);
    }

    #[test]
    fn curved_manifold_residual_is_fourth_order_in_the_step() {
        // Halving h must divide an O(h⁴) error by about 16; a wrong law would not converge.
        let sys = Curved { theta_a: 1.0, alpha: 4.0 };
        let coarse = decay(&sys, 4.0, 0.02, 3.0, [1.0, 0.5], FLOOR_FACTOR).max_relative_residual;
        let fine = decay(&sys, 4.0, 0.01, 3.0, [1.0, 0.5], FLOOR_FACTOR).max_relative_residual;
        let ratio = coarse / fine;
        assert!(fine > 0.0 && (12.0..20.0).contains(&ratio), "{coarse:e} / {fine:e} = {ratio}");
    }

    #[test]
    fn a_law_that_misses_the_rate_is_reported() {
        // Controller designed for α = 4, checked against α = 4.4: Φ_ref/Φ = e^{0.2t} − 1 at t = 3
        // is 0.82; the monitor must see it (and not hide it under the floor).
        let r = decay(&Linear { alpha: 4.0 }, 4.4, 1e-3, 3.0, [0.5, -1.0, 2.0], FLOOR_FACTOR);
        let want = (0.2f64 * 3.0).exp() - 1.0;
        assert!((r.max_relative_residual - want).abs() < 1e-6, "{r:?}");
    }

    #[test]
    fn the_floor_hides_rounding_noise_but_only_after_phi_decayed() {
        // x → 0 at rate 1 while Φ decays at rate α/2 = 10: after 40 s Φ/scale ≈ e^{−360} would be
        // far below ε, so Φ is pure cancellation noise. Without the floor the relative residual
        // explodes; with it, rounding adds at most ~1/FLOOR_FACTOR (see the module docs).
        let sys = Linear { alpha: 20.0 };
        let with = decay(&sys, 20.0, 1e-3, 40.0, [0.5, -1.0, 2.0], FLOOR_FACTOR);
        let without = decay(&sys, 20.0, 1e-3, 40.0, [0.5, -1.0, 2.0], 0.0);
        assert!(without.max_relative_residual > 1e3, "{without:?}");
        assert!(with.max_relative_residual < 1e-3, "{with:?}");
        assert!(with.resolved_until > 1.0 && with.resolved_until < 39.0, "{with:?}");
        // Before Φ decayed the floored and unfloored residuals are identical.
        let short_with = decay(&sys, 20.0, 1e-3, 1.0, [0.5, -1.0, 2.0], FLOOR_FACTOR);
        let short_without = decay(&sys, 20.0, 1e-3, 1.0, [0.5, -1.0, 2.0], 0.0);
        assert_eq!(short_with.max_relative_residual, short_without.max_relative_residual);
        assert!(short_with.max_relative_residual < 1e-9, "{short_with:?}");
    }

    /// Φ = x² + 1: its gradient vanishes at x = 0 where Φ = 1.
    struct Bowl;
    impl Plant<1> for Bowl {
        fn dynamics(&self, _: &[f64; 1], u: f64) -> [f64; 1] {
            [u]
        }
    }
    impl Controller<1> for Bowl {
        fn control(&self, _: &[f64; 1]) -> f64 {
            0.0
        }
        fn try_control(&self, _: &[f64; 1]) -> Result<f64, ControlError> {
            Ok(0.0)
        }
    }
    impl ManifoldSystem<1> for Bowl {
        fn manifold(&self, x: &[f64; 1]) -> f64 {
            x[0] * x[0] + 1.0
        }
        fn manifold_gradient(&self, x: &[f64; 1]) -> [f64; 1] {
            [2.0 * x[0]]
        }
        fn metric(&self, x: &[f64; 1]) -> [[f64; 1]; 1] {
            [[4.0 * x[0] * x[0]]]
        }
        fn passive_output(&self, x: &[f64; 1]) -> f64 {
            self.manifold(x)
        }
        fn storage(&self, x: &[f64; 1]) -> f64 {
            0.5 * self.manifold(x) * self.manifold(x)
        }
    }

    #[test]
    fn bad_input_gives_typed_errors() {
        assert_eq!(DecayMonitor::new(0.0, 1e-3), Err(InvarianceError::InvalidRate { value: 0.0 }));
        assert!(matches!(DecayMonitor::new(f64::NAN, 1e-3), Err(InvarianceError::InvalidRate { .. })));
        assert_eq!(DecayMonitor::new(1.0, -1.0), Err(InvarianceError::InvalidStep { value: -1.0 }));
        assert!(DecayMonitor::new(1.0, 1.0).unwrap().floor_factor(f64::INFINITY).is_err());
        let mut m = DecayMonitor::new(1.0, 1e-3).unwrap();
        let s = |t: f64, x: f64| Sample::<1> { t, x: [x], u: 0.0, r: [], xi: [] };
        assert_eq!(m.observe(&Bowl, &s(0.0, 0.0)), Err(InvarianceError::ZeroGradient { t: 0.0 }));
        assert_eq!(m.observe(&Bowl, &s(0.0, 1.0)), Ok(()));
        assert_eq!(
            m.observe(&Bowl, &s(0.0, 1.0)),
            Err(InvarianceError::TimeNotIncreasing { previous: 0.0, t: 0.0 })
        );
        assert_eq!(
            m.observe(&Bowl, &s(1.0, f64::NAN)),
            Err(InvarianceError::NonFiniteState { t: 1.0, index: 0 })
        );
        assert!(matches!(
            m.observe(&Bowl, &s(1.0, 1e200)),
            Err(InvarianceError::NonFiniteManifold { .. })
        ));
        assert_eq!(m.report().samples, 1, "failed samples are not counted");
        assert!(OrbitDetector::<2>::new(2, 0.0, Direction::Upward, 0, 1e-6, 3).is_err());
        assert!(OrbitDetector::<2>::new(0, 0.0, Direction::Upward, 0, 0.0, 3).is_err());
        assert!(OrbitDetector::<2>::new(0, 0.0, Direction::Upward, 0, 1e-6, 0).is_err());
        let mut d = OrbitDetector::<2>::new(0, 0.0, Direction::Upward, 0, 1e-6, 1).unwrap();
        d.observe(&Sample::<2> { t: 1.0, x: [0.0, 0.0], u: 0.0, r: [], xi: [] }).unwrap();
        assert!(d.observe(&Sample::<2> { t: 0.5, x: [0.0, 0.0], u: 0.0, r: [], xi: [] }).is_err());
        assert!(d.observe(&Sample::<2> { t: 2.0, x: [0.0, f64::INFINITY], u: 0.0, r: [], xi: [] }).is_err());
    }

    /// x1' = x2, x2' = −ω² x1 − 2ζω x2 + μ(1 − x1²) x2 (u unused): harmonic, damped, Van der Pol.
    struct Oscillator {
        omega: f64,
        zeta: f64,
        mu: f64,
    }
    impl Plant<2> for Oscillator {
        fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
            let w = self.omega;
            [x[1], -w * w * x[0] - 2.0 * self.zeta * w * x[1] + self.mu * (1.0 - x[0] * x[0]) * x[1] + u]
        }
    }
    struct Zero;
    impl Controller<2> for Zero {
        fn control(&self, _: &[f64; 2]) -> f64 {
            0.0
        }
        fn try_control(&self, _: &[f64; 2]) -> Result<f64, ControlError> {
            Ok(0.0)
        }
    }

    fn orbit(p: &Oscillator, x0: [f64; 2], duration: f64, tol: f64) -> OrbitReport {
        let mut d = OrbitDetector::<2>::new(0, 0.0, Direction::Upward, 0, tol, 3).unwrap();
        Simulation::new()
            .dt(1e-3)
            .duration(duration)
            .run(p, &Zero, x0, |s| d.observe(s).unwrap())
            .unwrap();
        d.report()
    }

    #[test]
    fn harmonic_oscillator_period_and_amplitude_are_exact() {
        // x1 = A sin(ωt): period 2π/ω, extremes ±A. RK4's phase error (ωh)⁴/120 per unit of
        // ωt, 1e-13 here; the linear interpolation of a return is exact to O(h³) because x1''
        // vanishes at x1 = 0; the parabolic vertex errs by O((ωh)³A) ≈ 1e-9·A at worst.
        let p = Oscillator { omega: 2.0, zeta: 0.0, mu: 0.0 };
        let r = orbit(&p, [0.0, 3.0], 20.0, 1e-9);
        assert!(r.settled, "{r:?}");
        let c = r.last.unwrap();
        let period = core::f64::consts::PI;
        assert!((c.period - period).abs() < 1e-10 * period, "{c:?}");
        assert!((c.max - 1.5).abs() < 1e-9 && (c.min + 1.5).abs() < 1e-9, "{c:?}");
        assert!((c.amplitude() - 1.5).abs() < 1e-9 && c.center().abs() < 1e-9);
        // Returns at π, 2π, …, 6π (t = 0 is on the section, not a crossing from below).
        assert_eq!(r.cycles, 5);
        assert!((r.settled_since.unwrap() - period).abs() < 1e-9);
    }

    #[test]
    fn a_damped_oscillator_does_not_settle() {
        // ζ = 0.01: the extremes shrink by e^{−2πζ/√(1−ζ²)} ≈ 6 % per cycle ≫ 1e-6.
        let p = Oscillator { omega: 2.0, zeta: 0.01, mu: 0.0 };
        let r = orbit(&p, [0.0, 3.0], 20.0, 1e-6);
        assert!(r.cycles >= 5 && !r.settled, "{r:?}");
        // Each extreme shrinks by q = e^{−2πζ/√(1−ζ²)} per cycle and the range is about
        // max·(1 + √q), so the reported change is (1 − q)/(q(1 + √q)) ≈ 0.033.
        let q = (-2.0 * core::f64::consts::PI * 0.01 / (1.0f64 - 1e-4).sqrt()).exp();
        let want = (1.0 - q) / (q * (1.0 + q.sqrt()));
        assert!((r.amplitude_change - want).abs() < 0.05 * want, "{} vs {want}", r.amplitude_change);
        assert!(r.settled_since.is_none());
    }

    #[test]
    fn van_der_pol_settles_on_its_limit_cycle_from_inside_and_outside() {
        // μ = 0.1: T = 2π(1 + μ²/16) + O(μ⁴) (Lindstedt–Poincaré), amplitude 2 + O(μ²).
        // Both starts must settle (tolerance 1e-6) onto the same cycle.
        let p = Oscillator { omega: 1.0, zeta: 0.0, mu: 0.1 };
        let inside = orbit(&p, [0.1, 0.0], 250.0, 1e-6);
        let outside = orbit(&p, [4.0, 0.0], 250.0, 1e-6);
        let t = 2.0 * core::f64::consts::PI * (1.0 + 0.01 / 16.0);
        for r in [inside, outside] {
            assert!(r.settled, "{r:?}");
            let c = r.last.unwrap();
            assert!((c.period - t).abs() < 1e-5 * t, "{c:?} vs {t}");
            assert!((c.amplitude() - 2.0).abs() < 5e-3, "{c:?}");
        }
        let (a, b) = (inside.last.unwrap(), outside.last.unwrap());
        assert!((a.period - b.period).abs() < 1e-6 * a.period);
        assert!((a.max - b.max).abs() < 1e-5 && (a.min - b.min).abs() < 1e-5);
    }
}
