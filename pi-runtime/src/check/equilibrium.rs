//! The closed-loop equilibrium of the designs that have no `equilibrium()`: damped Newton on
//! `f(x, u(x)) = 0`.

use core::fmt;

use nalgebra::{SMatrix, SVector};

use super::diff::jacobian_estimate;
use super::linearisation::closed_loop_f64;
use super::CheckError;
use crate::scalar::{narrow, widen};
use crate::{ControlError, Controller, Plant, Scalar};

/// Why the equilibrium search failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EquilibriumError {
    /// The guess or an iterate is not finite, or the vector field is not finite there.
    NonFinite,
    /// The controller refused an iterate.
    Control(ControlError),
    /// The closed-loop Jacobian is singular at an iterate: Newton cannot step.
    SingularJacobian {
        /// The iterate.
        at: [f64; 8],
        /// How many of `at`'s components are the state (min(N, 8)).
        dim: usize,
    },
    /// No convergence within the iteration limit.
    NoConvergence {
        /// Newton iterations made.
        iterations: usize,
        /// ‖f(x, u(x))‖_∞ at the last iterate.
        residual: f64,
    },
}

impl fmt::Display for EquilibriumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EquilibriumError::NonFinite => write!(f, "the closed loop is not finite at an iterate"),
            EquilibriumError::Control(e) => write!(f, "controller failed at an iterate: {e}"),
            EquilibriumError::SingularJacobian { at, dim } => {
                write!(f, "the closed-loop Jacobian is singular at {:?}", &at[..*dim])
            }
            EquilibriumError::NoConvergence { iterations, residual } => {
                write!(
                    f,
                    "Newton did not converge in {iterations} iterations (|f| = {residual:e})"
                )
            }
        }
    }
}

impl core::error::Error for EquilibriumError {}

impl From<CheckError> for EquilibriumError {
    fn from(e: CheckError) -> Self {
        match e {
            CheckError::Control(c) => EquilibriumError::Control(c),
            _ => EquilibriumError::NonFinite,
        }
    }
}

/// Newton iterations before [`find_equilibrium`] gives up.
pub(crate) const NEWTON_MAX_ITER: usize = 50;

/// A closed-loop equilibrium, `f(x*, u(x*)) = 0`, by Newton's method from `guess`: the
/// Jacobian by error-controlled finite differences (the estimates of `check::diff`), the step by
/// nalgebra's (LU-based) inverse, halved while it does not reduce ‖f‖ (damped Newton). Converged when
/// ‖f‖_∞ ≤ 1e3 · ε · (1 + ‖x‖_∞) · max(1, max |J_ij|) (ε the system's machine epsilon), i.e.
/// at rounding level for the size of the terms, or when a full step moves x by less than
/// 4ε(1 + ‖x‖_∞).
///
/// ```
/// use pi_runtime::check::find_equilibrium;
/// use pi_runtime::{ControlError, Controller, Plant};
/// // x' = u − 2 under u = −x: the equilibrium is x = −2.
/// struct P;
/// impl Plant<1> for P { fn dynamics(&self, x: &[f64; 1], u: f64) -> [f64; 1] { [u - 2.0 + 0.0 * x[0]] } }
/// impl Controller<1> for P {
///     fn control(&self, x: &[f64; 1]) -> f64 { -x[0] }
///     fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> { Ok(-x[0]) }
/// }
/// let x = find_equilibrium(&P, &P, &[5.0])?;
/// assert!((x[0] + 2.0).abs() < 1e-12);
/// # Ok::<(), pi_runtime::check::EquilibriumError>(())
/// ```
pub fn find_equilibrium<const N: usize, T, U, P, C>(
    plant: &P,
    controller: &C,
    guess: &[T; N],
) -> Result<[T; N], EquilibriumError>
where
    T: Scalar,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
{
    let field = |x: &[f64; N]| closed_loop_f64(plant, controller, x);
    let sup = |v: &[f64; N]| v.iter().fold(0.0f64, |m, x| m.max(libm::fabs(*x)));
    let mut x = widen(guess);
    if x.iter().any(|v| !v.is_finite()) {
        return Err(EquilibriumError::NonFinite);
    }
    let mut fx = field(&x)?;
    for iteration in 0..NEWTON_MAX_ITER {
        if fx.iter().any(|v| !v.is_finite()) {
            return Err(EquilibriumError::NonFinite);
        }
        let (jac, _) = jacobian_estimate::<N, T, _>(field, &x, &[0.0; N])?;
        let scale = jac.iter().flatten().fold(1.0f64, |m, v| m.max(libm::fabs(*v)));
        if sup(&fx) <= 1e3 * T::EPS * (1.0 + sup(&x)) * scale {
            return Ok(narrow(&x));
        }
        let j = SMatrix::<f64, N, N>::from_fn(|r, c| jac[r][c]);
        let rhs = SVector::<f64, N>::from_fn(|r, _| -fx[r]);
        // nalgebra's inverse (LU with partial pivoting beyond 4×4): its `lu().solve` needs
        // type-level dimension bounds a generic N cannot name.
        let step = match j.try_inverse().map(|inv| inv * rhs) {
            Some(s) if s.iter().all(|v| v.is_finite()) => s,
            _ => {
                let mut at = [0.0; 8];
                for (a, v) in at.iter_mut().zip(x.iter()) {
                    *a = *v;
                }
                return Err(EquilibriumError::SingularJacobian { at, dim: N.min(8) });
            }
        };
        let full: [f64; N] = core::array::from_fn(|i| step[i]);
        if sup(&full) <= 4.0 * T::EPS * (1.0 + sup(&x)) {
            return Ok(narrow(&x));
        }
        // Damped step: halve until ‖f‖ decreases (or accept the smallest one tried).
        let mut lambda = 1.0;
        let mut best: Option<([f64; N], [f64; N])> = None;
        for _ in 0..30 {
            let trial: [f64; N] = core::array::from_fn(|i| x[i] + lambda * full[i]);
            if let Ok(ft) = field(&trial) {
                if ft.iter().all(|v| v.is_finite()) && sup(&ft) < sup(&fx) {
                    best = Some((trial, ft));
                    break;
                }
            }
            lambda *= 0.5;
        }
        match best {
            Some((trial, ft)) => {
                x = trial;
                fx = ft;
            }
            None => {
                return Err(EquilibriumError::NoConvergence {
                    iterations: iteration + 1,
                    residual: sup(&fx),
                })
            }
        }
    }
    Err(EquilibriumError::NoConvergence {
        iterations: NEWTON_MAX_ITER,
        residual: sup(&fx),
    })
}
