//! The closed loop `x ↦ f(x, k(x))`, its linearisation, and the split of its spectrum into
//! what a design assigns and what it leaves to the residual dynamics (docs/method.md §7).

use nalgebra::{Complex, Const};

use nalgebra::SMatrix;

use super::diff::{jacobian_estimate, JacobianEstimate};
use super::identity::SAFETY;
use super::linalg::{balance, eigen_sensitivity, modulus, EIGEN_MARGIN, eigenvalues, frobenius, match_assigned, MatchedEigenvalue, Spectrum};
use super::{CheckError, Decision, Failures, Item};
use crate::scalar::{narrow, widen};
use crate::{Controller, Plant, Scalar};

/// The closed-loop vector field `x ↦ f(x, k(x))`, with the controller's error if it refuses x.
pub fn closed_loop<const N: usize, T, U, P, C>(plant: &P, controller: &C, x: &[T; N]) -> Result<[T; N], CheckError>
where
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
{
    let u = controller.try_control(x)?;
    Ok(plant.dynamics(x, u))
}

/// The closed loop of a system in scalar T, as an f64 function: the state rounded to T, the
/// result widened.
pub(crate) fn closed_loop_f64<const N: usize, T, U, P, C>(plant: &P, controller: &C, x: &[f64; N]) -> Result<[f64; N], CheckError>
where
    T: Scalar,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
{
    closed_loop(plant, controller, &narrow::<N, T>(x)).map(|f| widen(&f))
}

/// Jacobian at `x` of the closed loop `x ↦ f(x, k(x))` (error-controlled differences, first
/// steps a quarter of `max(1, |x_j|)`), in f64 whatever the system's scalar T.
pub fn linearize<const N: usize, T, U, P, C>(plant: &P, controller: &C, x: &[T; N]) -> Result<[[f64; N]; N], CheckError>
where
    T: Scalar,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
{
    linearisation_estimate(plant, controller, x, &[0.0; N]).map(|(j, _)| j)
}

/// The closed-loop Jacobian at `x` and the estimated error of each entry, first steps a quarter
/// of the box's `widths`.
pub(crate) fn linearisation_estimate<const N: usize, T, U, P, C>(
    plant: &P,
    controller: &C,
    x: &[T; N],
    widths: &[f64; N],
) -> Result<JacobianEstimate<N>, CheckError>
where
    T: Scalar,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
{
    let (j, e) = jacobian_estimate::<N, T, _>(|y: &[f64; N]| closed_loop_f64(plant, controller, y), &widen(x), widths)?;
    if j.iter().flatten().any(|v| !v.is_finite()) {
        return Err(CheckError::NonFinite);
    }
    Ok((j, e))
}

/// The entrywise bound on a Jacobian's error: [`SAFETY`] times the estimated errors `e`.
pub(crate) fn error_bound<const N: usize>(e: &[[f64; N]; N]) -> [[f64; N]; N] {
    e.map(|row| row.map(|v| SAFETY * v))
}

/// Eigenvalues of the closed-loop linearisation at `x`, sorted by real part.
/// For a Theorem 1 controller at the equilibrium they are the `−α_m/2`.
pub fn closed_loop_eigenvalues<const N: usize, T, U, P, C>(
    plant: &P,
    controller: &C,
    x: &[T; N],
) -> Result<[Complex<f64>; N], CheckError>
where
    T: Scalar,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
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
    /// The largest real part is within its tolerance of 0, on semisimple eigenvalues:
    /// linearisation decides nothing (e.g. a line of equilibria, or a slow nonlinear decay).
    Marginal,
    /// A residual eigenvalue has real part above its tolerance, or an eigenvalue on the imaginary
    /// axis is defective (a Jordan block: the state drifts polynomially): unstable.
    Unstable,
    /// The eigenvalues could not be computed.
    Unknown,
}

/// The closed-loop linearisation at an equilibrium, split into the R eigenvalues the design
/// assigns (each matched to its −α_k/2) and the n − R it leaves to the residual dynamics, with
/// tolerances from the estimated error δ of the finite-difference Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitLinearisation<const N: usize, const R: usize> {
    /// Where it was taken.
    pub at: [f64; N],
    /// The finite-difference Jacobian of x ↦ f(x, u(x)).
    pub jacobian: Result<[[f64; N]; N], CheckError>,
    /// δ, the bound on its error (‖·‖_F) the tolerances follow from.
    pub perturbation: f64,
    /// All its eigenvalues, sorted by real part.
    pub eigenvalues: Result<[Complex<f64>; N], CheckError>,
    /// Each assigned value with the eigenvalue matched to it.
    pub assigned: [MatchedEigenvalue; R],
    /// The unmatched eigenvalues (`residual[..N − R]`), sorted by real part.
    pub residual: [Complex<f64>; N],
    /// Their verdict.
    pub stability: ResidualStability,
    /// The largest tolerance of a residual eigenvalue near the imaginary axis (or of the
    /// rightmost one): |Re λ| within it decides nothing.
    pub band: f64,
    /// Whether an eigenvalue on the imaginary axis (within its tolerance) is defective: fewer
    /// independent eigenvectors than its multiplicity.
    pub defective: bool,
}

impl<const N: usize, const R: usize> SplitLinearisation<N, R> {
    /// The n − R residual eigenvalues.
    pub fn residual_eigenvalues(&self) -> &[Complex<f64>] {
        &self.residual[..N.saturating_sub(R)]
    }
    /// Fail if an assigned value is off, inconclusive if one is not resolved.
    pub fn assigned_decision(&self) -> Decision {
        if self.eigenvalues.is_err() {
            return Decision::Fail;
        }
        self.assigned.iter().fold(Decision::Pass, |d, m| worse(d, m.decision()))
    }
    /// Fail if unstable, inconclusive if marginal or unknown.
    pub(crate) fn residual_decision(&self) -> Decision {
        match self.stability {
            ResidualStability::None | ResidualStability::Stable => Decision::Pass,
            ResidualStability::Unstable => Decision::Fail,
            ResidualStability::Marginal | ResidualStability::Unknown => Decision::Inconclusive,
        }
    }
}

/// Notes the assigned and residual eigenvalue items of a split linearisation in `failures`;
/// both fail when there is none (x* not found, or the Jacobian not computed).
pub(crate) fn note_split<const N: usize, const R: usize>(failures: &mut Failures, linearisation: Option<&SplitLinearisation<N, R>>) {
    match linearisation {
        Some(l) => {
            failures.decide(Item::AssignedEigenvalues, l.assigned_decision());
            failures.decide(Item::ResidualEigenvalues, l.residual_decision());
        }
        None => {
            failures.note(Item::AssignedEigenvalues, true);
            failures.note(Item::ResidualEigenvalues, true);
        }
    }
}

/// The worse of two decisions (fail over inconclusive over pass).
pub(crate) fn worse(a: Decision, b: Decision) -> Decision {
    match (a, b) {
        (Decision::Fail, _) | (_, Decision::Fail) => Decision::Fail,
        (Decision::Inconclusive, _) | (_, Decision::Inconclusive) => Decision::Inconclusive,
        _ => Decision::Pass,
    }
}

/// Linearises the closed loop at `x_star` and splits its spectrum: `assigned` (R ≤ N values,
/// e.g. the diagonal of `manifold_matrix()`) are matched to computed eigenvalues by a
/// minimum-cost assignment with tolerances from the Jacobian's estimated error (see
/// [`MatchedEigenvalue`]); the other N − R are the residual dynamics'. Each residual eigenvalue
/// gets twice its componentwise first-order bound (the Jordan bound for a cluster of them within each other's
/// tolerance); on the imaginary axis a cluster with fewer independent eigenvectors than members
/// is defective, hence unstable. `widths` are the sampled box's (first difference steps a
/// quarter of them). For Theorem 1 pass all N gains.
pub fn split_linearisation<const N: usize, const R: usize, T, U, P, C>(
    plant: &P,
    controller: &C,
    x_star: &[T; N],
    assigned: &[f64; R],
    widths: &[f64; N],
) -> SplitLinearisation<N, R>
where
    T: Scalar,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
    Const<N>: Spectrum<N>,
{
    let estimate = linearisation_estimate(plant, controller, x_star, widths);
    let errors = estimate.as_ref().map_or([[f64::INFINITY; N]; N], |(_, e)| error_bound(e));
    let delta = frobenius(&errors);
    let jacobian = estimate.map(|(j, _)| j);
    let eigenvalues = jacobian.and_then(|j| eigenvalues(&j));
    let (matched, used) = match_assigned(&eigenvalues, assigned, &jacobian, &errors);
    let mut residual = [Complex::new(f64::NAN, f64::NAN); N];
    let mut band = 0.0f64;
    let mut defective = false;
    let stability = match (&eigenvalues, &jacobian) {
        (Ok(ev), Ok(j)) => {
            let mut k = 0;
            for (c, e) in ev.iter().enumerate() {
                if !used[c] && k < N {
                    residual[k] = *e;
                    k += 1;
                }
            }
            if k == 0 || R >= N {
                ResidualStability::None
            } else {
                let (verdict, b, d) = residual_verdict(j, &residual[..k], &errors);
                band = b;
                defective = d;
                verdict
            }
        }
        _ => ResidualStability::Unknown,
    };
    SplitLinearisation { at: widen(x_star), jacobian, perturbation: delta, eigenvalues, assigned: matched, residual, stability, band, defective }
}

/// Judges the residual eigenvalues `res` of `j` given the entrywise error bound `errors`: the verdict,
/// the tolerance band of the eigenvalues that decided it, and whether one on the axis is defective.
#[allow(clippy::needless_range_loop)] // clusters index several arrays by eigenvalue number
fn residual_verdict<const N: usize>(j: &[[f64; N]; N], res: &[Complex<f64>], errors: &[[f64; N]; N]) -> (ResidualStability, f64, bool)
where
    Const<N>: Spectrum<N>,
{
    let (jb, scaling) = balance(j);
    let eb: [[f64; N]; N] = core::array::from_fn(|r| core::array::from_fn(|q| errors[r][q] * scaling[q] / scaling[r]));
    let norm = frobenius(&jb);
    let d = frobenius(&eb) + (8 * N * N) as f64 * f64::EPSILON * norm;
    let mut tol = [0.0f64; N];
    for (i, e) in res.iter().enumerate() {
        let (kappa, first_order) = eigen_sensitivity(&jb, *e, &eb);
        tol[i] = EIGEN_MARGIN * (first_order + kappa * (8 * N * N) as f64 * f64::EPSILON * norm);
    }
    // Clusters: eigenvalues within each other's tolerance share the Jordan bound of their size.
    let mut cluster = [0usize; N];
    for i in 0..res.len() {
        cluster[i] = i;
        for k in 0..i {
            let gap = modulus(res[i] - res[k]);
            if gap <= tol[i].max(tol[k]) {
                cluster[i] = cluster[k];
                break;
            }
        }
    }
    let mut verdict = ResidualStability::Stable;
    let mut band = 0.0f64;
    let mut defective = false;
    for c in 0..res.len() {
        let members = (0..res.len()).filter(|i| cluster[*i] == c).count();
        if members == 0 {
            continue;
        }
        let centre = (0..res.len()).filter(|i| cluster[*i] == c).fold(Complex::new(0.0, 0.0), |s, i| s + res[i]) / members as f64;
        let t = if members == 1 {
            tol[c]
        } else {
            let s = norm + modulus(centre);
            2.0 * libm::pow(d * libm::pow(s, (members - 1) as f64), 1.0 / members as f64)
        };
        let t = if t.is_finite() { t } else { f64::INFINITY };
        if centre.re > t {
            verdict = ResidualStability::Unstable;
            band = band.max(t);
        } else if centre.re >= -t {
            band = band.max(t);
            if members > 1 && nullity(j, centre, d) < members {
                defective = true;
                verdict = ResidualStability::Unstable;
            } else if verdict != ResidualStability::Unstable {
                verdict = ResidualStability::Marginal;
            }
        } else if verdict == ResidualStability::Stable {
            band = band.max(t);
        }
    }
    (verdict, band, defective)
}

/// The number of independent eigenvectors of `j` for the eigenvalue `z` (and z̄): the singular
/// values of `j − zI` (of `(j − aI)² + b²I` for z = a + ib, counted half) below `√(δ·s)`, the
/// geometric mean of the perturbation and the matrix scale.
fn nullity<const N: usize>(j: &[[f64; N]; N], z: Complex<f64>, delta: f64) -> usize
where
    Const<N>: Spectrum<N>,
{
    let s = frobenius(j) + modulus(z);
    let real = libm::fabs(z.im) <= libm::sqrt(delta) * libm::sqrt(s.max(1.0));
    let m = SMatrix::<f64, N, N>::from_fn(|r, c| j[r][c] - if r == c { z.re } else { 0.0 });
    let (m, threshold, divide) = if real {
        (m, libm::sqrt(delta * s), 1)
    } else {
        let m2 = m * m + SMatrix::<f64, N, N>::identity() * (z.im * z.im);
        (m2, libm::sqrt(delta * s) * s, 2)
    };
    let mtm = m.transpose() * m;
    let a: [[f64; N]; N] = core::array::from_fn(|r| core::array::from_fn(|c| mtm[(r, c)]));
    match <Const<N> as Spectrum<N>>::symmetric_eigenvalues(&a) {
        Ok(ev) => ev.iter().filter(|l| libm::sqrt(libm::fabs(**l)) <= threshold).count() / divide,
        Err(_) => N,
    }
}
