//! The closed loop `x ↦ f(x, k(x))`, its linearisation, and the split of its spectrum into
//! what a design assigns and what it leaves to the residual dynamics (docs/method.md §7).

use nalgebra::{Complex, Const};

use super::diff::jacobian_with_precision;
use super::linalg::{eigenvalues, match_assigned, matrix_scale, MatchedEigenvalue, Spectrum};
use super::CheckError;
use crate::scalar::{narrow, widen};
use crate::{Controller, Plant, Scalar};

/// The closed-loop vector field `x ↦ f(x, k(x))`, with the controller's error if it refuses x.
pub fn closed_loop<const N: usize, T, P, C>(plant: &P, controller: &C, x: &[T; N]) -> Result<[T; N], CheckError>
where
    P: Plant<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
{
    let u = controller.try_control(x)?;
    Ok(plant.dynamics(x, u))
}

/// The closed loop of a system in scalar T, as an f64 function: the state rounded to T, the
/// result widened.
pub(crate) fn closed_loop_f64<const N: usize, T, P, C>(plant: &P, controller: &C, x: &[f64; N]) -> Result<[f64; N], CheckError>
where
    T: Scalar,
    P: Plant<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
{
    closed_loop(plant, controller, &narrow::<N, T>(x)).map(|f| widen(&f))
}

/// Jacobian at `x` of the closed loop `x ↦ f(x, k(x))` (central differences), in f64 whatever
/// the system's scalar T, with the step chosen for T's precision (module documentation).
pub fn linearize<const N: usize, T, P, C>(plant: &P, controller: &C, x: &[T; N]) -> Result<[[f64; N]; N], CheckError>
where
    T: Scalar,
    P: Plant<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
{
    jacobian_with_precision(|y: &[f64; N]| closed_loop_f64(plant, controller, y), &widen(x), T::EPS)
}

/// Eigenvalues of the closed-loop linearisation at `x`, sorted by real part.
/// For a Theorem 1 controller at the equilibrium they are the `−α_m/2`.
pub fn closed_loop_eigenvalues<const N: usize, T, P, C>(
    plant: &P,
    controller: &C,
    x: &[T; N],
) -> Result<[Complex<f64>; N], CheckError>
where
    T: Scalar,
    P: Plant<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
    Const<N>: Spectrum<N>,
{
    eigenvalues(&linearize(plant, controller, x)?)
}

/// Local stability of the residual dynamics, from the real parts of their eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResidualStability {
    /// No residual dynamics (R = n: Theorem 1).
    None,
    /// Every residual eigenvalue has real part < −band: locally exponentially stable.
    Stable,
    /// The largest real part is within ±band of 0: linearisation decides nothing (e.g. a line
    /// of equilibria, or a slow nonlinear decay).
    Marginal,
    /// A residual eigenvalue has real part > band: unstable.
    Unstable,
    /// The eigenvalues could not be computed.
    Unknown,
}

/// The closed-loop linearisation at an equilibrium, split into the R eigenvalues the design
/// assigns (each matched to its −α_k/2) and the n − R it leaves to the residual dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitLinearisation<const N: usize, const R: usize> {
    /// Where it was taken.
    pub at: [f64; N],
    /// The finite-difference Jacobian of x ↦ f(x, u(x)).
    pub jacobian: Result<[[f64; N]; N], CheckError>,
    /// All its eigenvalues, sorted by real part.
    pub eigenvalues: Result<[Complex<f64>; N], CheckError>,
    /// Each assigned value with the eigenvalue matched to it.
    pub assigned: [MatchedEigenvalue; R],
    /// The unmatched eigenvalues (`residual[..N − R]`), sorted by real part.
    pub residual: [Complex<f64>; N],
    /// Their verdict.
    pub stability: ResidualStability,
    /// |Re λ| below which a residual eigenvalue is called marginal: `scale · η^{1/(n−R)}`.
    pub band: f64,
}

impl<const N: usize, const R: usize> SplitLinearisation<N, R> {
    /// The n − R residual eigenvalues.
    pub fn residual_eigenvalues(&self) -> &[Complex<f64>] {
        &self.residual[..N.saturating_sub(R)]
    }
    /// Whether every assigned value is matched within its tolerance.
    pub fn assigned_within(&self) -> bool {
        self.eigenvalues.is_ok() && self.assigned.iter().all(|m| m.within())
    }
}

/// Linearises the closed loop at `x_star` and splits its spectrum: `assigned` (R ≤ N values,
/// e.g. the diagonal of `manifold_matrix()`) are matched to computed eigenvalues by a
/// minimum-cost assignment with the Jordan-aware tolerance of [`crate::check::Certificate`]
/// (η = `eta`); the other N − R are the residual dynamics'. For Theorem 1 pass all N gains.
pub fn split_linearisation<const N: usize, const R: usize, T, P, C>(
    plant: &P,
    controller: &C,
    x_star: &[T; N],
    assigned: &[f64; R],
    eta: f64,
) -> SplitLinearisation<N, R>
where
    T: Scalar,
    P: Plant<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
    Const<N>: Spectrum<N>,
{
    let jacobian = linearize(plant, controller, x_star);
    let eigenvalues = jacobian.and_then(|j| eigenvalues(&j));
    let scale = matrix_scale(&jacobian);
    let (matched, used) = match_assigned(&eigenvalues, assigned, scale, eta);
    // The residual eigenvalues near 0 could form a Jordan block of up to n − R: as for the
    // assigned ones, a k-fold value scatters by scale·η^{1/k}.
    let left = if N > R { N - R } else { 1 };
    let band = scale * libm::pow(eta, 1.0 / left as f64);
    let mut residual = [Complex::new(f64::NAN, f64::NAN); N];
    let stability = match &eigenvalues {
        Err(_) => ResidualStability::Unknown,
        Ok(ev) => {
            let mut k = 0;
            for (j, e) in ev.iter().enumerate() {
                if !used[j] && k < N {
                    residual[k] = *e;
                    k += 1;
                }
            }
            let worst = residual[..k].iter().fold(f64::NEG_INFINITY, |m, e| m.max(e.re));
            if k == 0 || R >= N {
                ResidualStability::None
            } else if worst < -band {
                ResidualStability::Stable
            } else if worst <= band {
                ResidualStability::Marginal
            } else {
                ResidualStability::Unstable
            }
        }
    };
    SplitLinearisation {
        at: widen(x_star),
        jacobian,
        eigenvalues,
        assigned: matched,
        residual,
        stability,
        band,
    }
}
