//! The closed-loop identities of the designs (ζ' = A(x)ζ, Ψ' = AΨ, S' = `storage_rate`) checked
//! at sampled states, each with the resolution it was measured to: a residual counts as a
//! violation only above its tolerance, and a state counts only where the tolerance is clearly
//! below the size of the identity's terms (so ζ = 0, where every term vanishes, decides nothing).

use super::diff::{noise, rate_along, Estimate};
use super::CheckError;
use super::options::{CertifyOptions, IDENTITY_STATES};
use crate::integrate::Integrator;
use crate::scalar::widen;
use crate::{Controller, Plant, Scalar, Signal};

/// A state resolves the identity when its tolerance is at most this fraction of the terms.
pub(crate) const RESOLVED: f64 = 1e-2;

/// The fewest resolved states a conclusive identity check needs.
pub const MIN_RESOLVED: usize = 4;

/// Multiple of the estimated errors taken as the tolerance (the estimates are estimates).
pub(crate) const SAFETY: f64 = 8.0;

/// Whether a check decided, and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Measured within its tolerance, with a tolerance clearly below what it must detect.
    Pass,
    /// Measured outside its tolerance: a violation.
    Fail,
    /// The tolerance is not clearly below what the check must detect: nothing was decided.
    Inconclusive,
}

/// A closed-loop identity over sampled states, with its resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentityResidual<const N: usize> {
    /// Largest relative residual `|d − e| / (1 + |d| + |e|)` over the components and states
    /// (d by finite differences, e the design's right-hand side).
    pub max: f64,
    /// Largest `|d − e| / tolerance` (a violation when > 1), and where.
    pub worst_ratio: f64,
    /// The state of `worst_ratio`.
    pub at: [f64; N],
    /// The residual `|d − e|` there.
    pub residual_at: f64,
    /// Its tolerance: the derivative's estimated error, the rounding of both sides and of the
    /// law's input, times 8 (a safety factor).
    pub tolerance_at: f64,
    /// The largest relative resolution (tolerance / size of the terms) among the resolved
    /// states: an error in the identity smaller than this fraction of its terms can be missed.
    pub resolution: f64,
    /// States evaluated.
    pub samples: usize,
    /// States whose tolerance was at most 1e-2 of the terms.
    pub resolved: usize,
    /// States skipped because the controller refused them (e.g. outside its domain).
    pub skipped: usize,
}

impl<const N: usize> IdentityResidual<N> {
    pub(super) fn new(at: [f64; N]) -> Self {
        IdentityResidual {
            max: 0.0,
            worst_ratio: 0.0,
            at,
            residual_at: 0.0,
            tolerance_at: 0.0,
            resolution: 0.0,
            samples: 0,
            resolved: 0,
            skipped: 0,
        }
    }

    /// Adds the identity at one state (or a refused state).
    pub(super) fn add(&mut self, point: Result<IdentityAt, CheckError>, x: [f64; N]) {
        let p = match point {
            Ok(p) => p,
            Err(_) => {
                self.skipped += 1;
                return;
            }
        };
        self.samples += 1;
        if !(p.relative <= self.max) {
            self.max = p.relative;
        }
        if !(p.ratio <= self.worst_ratio) || self.samples == 1 {
            self.worst_ratio = if p.ratio.is_nan() { f64::INFINITY } else { p.ratio };
            self.at = x;
            self.residual_at = p.residual;
            self.tolerance_at = p.tolerance;
        }
        if p.resolution <= RESOLVED {
            self.resolved += 1;
            if p.resolution > self.resolution {
                self.resolution = p.resolution;
            }
        }
    }

    /// Fail on any violation; inconclusive with fewer than [`MIN_RESOLVED`] resolved states.
    pub fn decision(&self) -> Decision {
        if !(self.worst_ratio <= 1.0) {
            Decision::Fail
        } else if self.resolved < MIN_RESOLVED {
            Decision::Inconclusive
        } else {
            Decision::Pass
        }
    }
}

/// The identity at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct IdentityAt {
    /// max_i |d_i − e_i| / (1 + |d_i| + |e_i|).
    pub relative: f64,
    /// max_i |d_i − e_i| / τ_i.
    pub ratio: f64,
    /// |d_i − e_i| and τ_i at the component of `ratio`.
    pub residual: f64,
    pub tolerance: f64,
    /// max_i τ_i / max_i (|d_i| + |e_i|).
    pub resolution: f64,
}

/// The identity `d/dt q(x) = e(x)` at state `x` along the closed loop of `plant` under
/// `controller`: d by an error-controlled difference along f(x, u(x)); the tolerance of component
/// i is [`SAFETY`] times the sum of d's estimated error, the rounding noise of `e`, and the change
/// of d when u moves by its own rounding noise (what the law's rounding alone does to the rate).
pub(crate) fn identity_at<const N: usize, const M: usize, T, U, P, C>(
    plant: &P,
    controller: &C,
    q: impl Fn(&[T; N]) -> [T; M],
    e: impl Fn(&[T; N]) -> [f64; M],
    x: &[T; N],
    widths: &[f64; N],
) -> Result<IdentityAt, CheckError>
where
    T: Scalar,
    U: Signal<T>,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
{
    let xw = widen(x);
    let u = controller.try_control(x)?;
    if u.non_finite().is_some() {
        return Err(CheckError::NonFinite);
    }
    let f = widen(&plant.dynamics(x, u));
    let d: Estimate<M> = rate_along(&q, &xw, &f, widths)?;
    let rhs = e(x);
    let rhs_noise = noise(|y: &[T; N]| Ok(e(y)), x)?;
    // Every input moved by its own rounding noise (one input is the case U = T).
    let mut failed = None;
    let shifted_u = U::from_fn(|i| {
        match noise(|y: &[T; N]| controller.try_control(y).map(|v| [v.component(i).widen()]).map_err(CheckError::from), x) {
            Ok(n) => T::narrow(u.component(i).widen() + n[0]),
            Err(err) => {
                failed = Some(err);
                u.component(i)
            }
        }
    });
    if let Some(err) = failed {
        return Err(err);
    }
    // The rate under u + its noise, and along the noise of f itself: the part of the residual
    // the rounding of the law and of the dynamics explains.
    let shifted = widen(&plant.dynamics(x, shifted_u));
    let df: [f64; N] = core::array::from_fn(|i| shifted[i] - f[i]);
    let du: Estimate<M> = rate_along(&q, &xw, &df, widths)?;
    let f_noise = noise(|y: &[T; N]| Ok(widen(&plant.dynamics(y, u))), x)?;
    let dn: Estimate<M> = rate_along(&q, &xw, &f_noise, widths)?;
    let mut out = IdentityAt { relative: 0.0, ratio: 0.0, residual: 0.0, tolerance: 0.0, resolution: 0.0 };
    let (mut tol_max, mut scale_max) = (0.0f64, 0.0f64);
    for i in 0..M {
        let r = libm::fabs(d.value[i] - rhs[i]);
        let tau = SAFETY
            * (d.error[i] + rhs_noise[i] + libm::fabs(du.value[i]) + du.error[i] + libm::fabs(dn.value[i]) + dn.error[i]);
        let size = libm::fabs(d.value[i]) + libm::fabs(rhs[i]);
        if !(r.is_finite() && tau.is_finite()) {
            return Err(CheckError::NonFinite);
        }
        out.relative = out.relative.max(r / (1.0 + size));
        let ratio = if tau > 0.0 { r / tau } else if r > 0.0 { f64::INFINITY } else { 0.0 };
        if ratio > out.ratio || i == 0 {
            out.ratio = ratio;
            out.residual = r;
            out.tolerance = tau;
        }
        tol_max = tol_max.max(tau);
        scale_max = scale_max.max(size);
    }
    out.resolution = if scale_max > 0.0 { tol_max / scale_max } else { f64::INFINITY };
    Ok(out)
}

/// The identity at every sweep start and at [`IDENTITY_STATES`] more states of the Halton
/// design, however few starts the options ask for; `reference` is where `at` points by default.
pub(super) fn over_states<const N: usize, I, T>(
    options: &CertifyOptions<N, I, T>,
    reference: [f64; N],
    mut at: impl FnMut(&[T; N]) -> Result<IdentityAt, CheckError>,
) -> IdentityResidual<N>
where
    I: Integrator,
    T: Scalar,
{
    let mut out = IdentityResidual::new(reference);
    let runs = options.runs();
    for idx in 0..runs + IDENTITY_STATES {
        let x = if idx < runs { options.grid_point(idx) } else { options.halton_point(IDENTITY_OFFSET + idx - runs) };
        out.add(at(&x), widen(&x));
    }
    out
}

/// Where the identity's own Halton states start in the sequence (past any sweep start's).
const IDENTITY_OFFSET: usize = 4096;
