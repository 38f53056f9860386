//! The Theorem 1 certificate ([`Certificate`]) and its identity, ζ' = A(x)ζ (docs/method.md §1).

use core::fmt;

use nalgebra::{Complex, Const};

use super::diff::{rate_along, relative_residual};
use super::linalg::{
    characteristic_polynomial, eigenvalues, lyapunov_certificate, match_assigned, matrix_scale, polynomial_from_roots,
    widen_matrix, LyapunovCertificate, MatchedEigenvalue, Spectrum,
};
use super::linearisation::{closed_loop_f64, linearize};
use super::options::CertifyOptions;
use super::sweep::{run_sweep, SweepReport};
use super::table::{write_matched, write_sweep, write_sweep_failure, write_verdict, Fixed, Sci, Vector, LABEL};
use super::{CheckError, Failures, Item, Verdict};
use crate::integrate::Integrator;
use crate::scalar::widen;
use crate::{ControlError, Controller, PiSystem, Scalar};

/// Worst case of ζ' = A(x)ζ over the sampled states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZetaResidual<const N: usize> {
    /// Largest residual (see [`zeta_residual`]).
    pub max: f64,
    /// The state where it occurred.
    pub at: [f64; N],
    /// States evaluated.
    pub samples: usize,
    /// Grid states skipped because the controller refused them (e.g. outside its domain).
    pub skipped: usize,
}

/// Everything [`certify`] found, in one value, in f64 whatever the system's scalar.
/// `Display` prints it as a table ending with one verdict line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate<const N: usize> {
    /// The system's scalar ("f64" or "f32").
    pub scalar: &'static str,
    /// x*, where ζ = 0.
    pub equilibrium: [f64; N],
    /// u(x*).
    pub u_at_equilibrium: Result<f64, ControlError>,
    /// ‖f(x*, u(x*))‖_∞: zero when x* really is an equilibrium of the closed loop.
    pub equilibrium_residual: f64,
    /// The accepted `equilibrium_residual`: `1e3 · ε · (1 + ‖x*‖_∞) · scale`, ε the system's
    /// machine epsilon and scale = max(1, max |J_ij|) of the linearisation.
    pub equilibrium_tolerance: f64,
    /// The first gain that is not > 0, as (0-based index, α_m), read from the diagonal of A(x*).
    pub nonpositive_gain: Option<(usize, f64)>,
    /// ζ' = A(x)ζ checked over the grid.
    pub zeta: ZetaResidual<N>,
    /// The accepted ζ residual ([`CertifyOptions::identity_tolerance`]).
    pub zeta_tolerance: f64,
    /// A(x*).
    pub a_star: [[f64; N]; N],
    /// Closed-loop linearisation at x*.
    pub jacobian: Result<[[f64; N]; N], CheckError>,
    /// Its eigenvalues, sorted by real part.
    pub eigenvalues: Result<[Complex<f64>; N], CheckError>,
    /// The theory's eigenvalues −α_m/2 (the diagonal of A(x*)), ascending.
    pub expected_eigenvalues: [f64; N],
    /// Each −α_m/2, in declaration order (m = 1..N), with the computed eigenvalue matched to it.
    pub matched: [MatchedEigenvalue; N],
    /// η, the relative accuracy assumed for the finite-difference Jacobian (the identity
    /// tolerance): simple eigenvalues are accepted within `scale · η`, a k-fold repeated one
    /// within `scale · η^{1/k}` (a k×k Jordan block turns a perturbation δ into ~δ^{1/k}).
    pub eigenvalue_precision: f64,
    /// Largest |matched error| (infinite if the eigenvalues could not be computed).
    pub eigenvalue_error: f64,
    /// Largest `|c_k − ĉ_k| / (1 + |ĉ_k|)` between the characteristic polynomial of the
    /// linearisation and `Π (s + α_m/2)`.
    pub charpoly_error: f64,
    /// Lyapunov certificate for A(x*).
    pub lyapunov: Result<LyapunovCertificate<N>, CheckError>,
    /// Initial-state sweep.
    pub sweep: SweepReport<N>,
}

impl<const N: usize> Certificate<N> {
    /// The items that failed; empty when certified.
    pub fn failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(
            Item::Equilibrium,
            self.u_at_equilibrium.is_err() || !(self.equilibrium_residual <= self.equilibrium_tolerance),
        );
        f.note(Item::Gains, self.nonpositive_gain.is_some());
        f.note(Item::Identity, self.zeta.samples == 0 || !(self.zeta.max <= self.zeta_tolerance));
        f.note(Item::AssignedEigenvalues, self.eigenvalues.is_err() || !self.matched.iter().all(|m| m.within()));
        f.note(Item::Lyapunov, self.lyapunov.is_err());
        f.note(Item::Sweep, !self.sweep.all_converged());
        f
    }
    /// Certified: x* is an equilibrium, every gain > 0, the identity ζ' = A(x)ζ holds within
    /// its tolerance over the grid, every −α_m/2 is matched within its tolerance, a Lyapunov
    /// P ≻ 0 exists for A(x*), and every sweep run converged.
    pub fn is_certified(&self) -> bool {
        self.failures().is_empty()
    }
}

/// Residual of ζ' = A(x)ζ at one state.
///
/// `ζ'` is obtained by the chain rule, `(∂ζ/∂x) · f(x, u(x))`, as a finite-difference
/// derivative of ζ along the closed-loop vector field (module documentation). Returned: `max_i |ζ'_i − (Aζ)_i| / s_i` with the
/// scale `s_i = 1 + |ζ'_i| + |(Aζ)_i|`: relative for large values, absolute near zero.
pub fn zeta_residual<const N: usize, T, S>(system: &S, x: &[T; N]) -> Result<f64, CheckError>
where
    T: Scalar,
    S: PiSystem<N, T> + ?Sized,
{
    zeta_residual_under(system, system, x)
}

/// [`zeta_residual`] with the input from `controller` instead of the system's own law.
fn zeta_residual_under<const N: usize, T, S, C>(system: &S, controller: &C, x: &[T; N]) -> Result<f64, CheckError>
where
    T: Scalar,
    S: PiSystem<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
{
    let xw = widen(x);
    let f = closed_loop_f64(system, controller, &xw)?;
    let a = widen_matrix(&system.zeta_matrix(x));
    let z = widen(&system.zeta(x));
    let az: [f64; N] = core::array::from_fn(|i| (0..N).map(|j| a[i][j] * z[j]).sum());
    let dz = rate_along(|y: &[T; N]| system.zeta(y), &xw, &f)?;
    relative_residual(&dz, &az)
}

/// Certifies a Theorem 1 closed loop: equilibrium, every gain > 0, ζ' = A(x)ζ over a grid,
/// each −α_m/2 matched to an eigenvalue of the linearisation, a Lyapunov P for A(x*) with its
/// decay rate, and a sweep of closed-loop runs from the grid with a duration chosen from the
/// slowest rate. [`Certificate::is_certified`] says whether everything passed; the printed
/// table ends with that verdict and the failing items.
///
/// The Lyapunov decay rate is exact for constant A (constant ϑ_m); when A depends on x it
/// certifies the linearisation at x* only. An f32 system is evaluated in f32, simulated in
/// f32, and checked in f64 (module documentation). The system supplies x*, ζ and A(x);
/// `controller` every closed-loop quantity.
pub fn theorem1<const N: usize, T, S, C, I>(
    system: &S,
    controller: &C,
    options: &CertifyOptions<N, I, T>,
) -> Certificate<N>
where
    T: Scalar,
    S: PiSystem<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
{
    let x_star_t = system.equilibrium();
    let x_star = widen(&x_star_t);
    let u_star_t = controller.try_control(&x_star_t);
    let u_star = u_star_t.map(|u| u.widen());
    let equilibrium_residual = match u_star_t {
        Ok(u) => system.dynamics(&x_star_t, u).iter().fold(0.0f64, |m, v| m.max(libm::fabs(v.widen()))),
        Err(_) => f64::INFINITY,
    };
    let a_star = widen_matrix(&system.zeta_matrix(&x_star_t));
    let diagonal: [f64; N] = core::array::from_fn(|m| a_star[m][m]);
    let nonpositive_gain = (0..N).map(|m| (m, -2.0 * diagonal[m])).find(|(_, a)| !(*a > 0.0 && a.is_finite()));
    let mut expected = diagonal;
    expected.sort_unstable_by(|x, y| x.total_cmp(y));

    let jac = linearize(system, controller, &x_star_t);
    let eigenvalues = jac.and_then(|j| eigenvalues(&j));
    let scale = matrix_scale(&jac);
    let (matched, _) = match_assigned(&eigenvalues, &diagonal, scale, options.identity_tolerance);
    let eigenvalue_error = matched.iter().fold(0.0f64, |m, e| if e.error > m { e.error } else { m });
    let charpoly_error = match &jac {
        Ok(j) => {
            let c = characteristic_polynomial(j);
            let c_hat = polynomial_from_roots(&expected);
            (0..N).fold(0.0f64, |m, k| m.max(libm::fabs(c[k] - c_hat[k]) / (1.0 + libm::fabs(c_hat[k]))))
        }
        Err(_) => f64::INFINITY,
    };
    let lyap = lyapunov_certificate(&a_star, &options.q);

    // ζ' = A(x)ζ over the grid and at x* itself (ζ = 0 there, a corner case worth checking).
    let runs = options.runs();
    let mut zeta = ZetaResidual { max: 0.0, at: x_star, samples: 0, skipped: 0 };
    for idx in 0..=runs {
        let x0_t = if idx == runs { x_star_t } else { options.grid_point(idx) };
        match zeta_residual_under(system, controller, &x0_t) {
            Ok(r) => {
                zeta.samples += 1;
                if r > zeta.max || zeta.samples == 1 {
                    zeta.max = zeta.max.max(r);
                    zeta.at = widen(&x0_t);
                }
            }
            Err(_) => zeta.skipped += 1,
        }
    }
    let slowest = diagonal.iter().fold(f64::INFINITY, |m, d| m.min(-d));
    let sweep = run_sweep(system, controller, &x_star_t, options, slowest, |_| {});
    Certificate {
        scalar: T::NAME,
        equilibrium: x_star,
        u_at_equilibrium: u_star,
        equilibrium_residual,
        equilibrium_tolerance: 1e3 * T::EPS * (1.0 + x_star.iter().fold(0.0f64, |m, v| m.max(libm::fabs(*v)))) * scale,
        nonpositive_gain,
        zeta,
        zeta_tolerance: options.identity_tolerance,
        a_star,
        jacobian: jac,
        eigenvalues,
        expected_eigenvalues: expected,
        matched,
        eigenvalue_precision: options.identity_tolerance,
        eigenvalue_error,
        charpoly_error,
        lyapunov: lyap,
        sweep,
    }
}

impl<const N: usize> Certificate<N> {
    /// The failing items with their numbers, for the verdict line.
    fn failure_details(&self) -> impl fmt::Display + '_ {
        FailureDetails(self)
    }
}

struct FailureDetails<'a, const N: usize>(&'a Certificate<N>);

impl<const N: usize> fmt::Display for FailureDetails<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = self.0;
        let mut first = true;
        for item in c.failures().iter() {
            if !first {
                write!(f, "; ")?;
            }
            first = false;
            match item {
                Item::Equilibrium => match c.u_at_equilibrium {
                    Err(e) => write!(f, "equilibrium (u(x*) refused: {e})")?,
                    Ok(_) => write!(
                        f,
                        "equilibrium (|f(x*, u(x*))| = {} > {})",
                        Sci(c.equilibrium_residual, 2),
                        Sci(c.equilibrium_tolerance, 2)
                    )?,
                },
                Item::Gains => match c.nonpositive_gain {
                    Some((m, a)) => write!(f, "gains (alpha[{m}] = {a} is not > 0)")?,
                    None => write!(f, "gains")?,
                },
                Item::Identity => write!(
                    f,
                    "zeta' = A(x) zeta (residual {} > {}, {} states)",
                    Sci(c.zeta.max, 2),
                    Sci(c.zeta_tolerance, 2),
                    c.zeta.samples
                )?,
                Item::AssignedEigenvalues => match &c.eigenvalues {
                    Err(e) => write!(f, "assigned eigenvalues ({e})")?,
                    Ok(_) => {
                        write!(f, "assigned eigenvalues (off for m =")?;
                        for (m, e) in c.matched.iter().enumerate().filter(|(_, e)| !e.within()) {
                            write!(f, " {}: {} vs {}", m + 1, Fixed(e.computed.re), Fixed(e.assigned))?;
                        }
                        write!(f, ")")?
                    }
                },
                Item::Lyapunov => match &c.lyapunov {
                    Err(e) => write!(f, "Lyapunov P ({e})")?,
                    Ok(_) => write!(f, "Lyapunov P")?,
                },
                Item::Sweep => write_sweep_failure(f, &c.sweep)?,
                other => write!(f, "{}", other.name())?,
            }
        }
        Ok(())
    }
}

impl<const N: usize> fmt::Display for Certificate<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = LABEL;
        writeln!(f, "P&I closed-loop certificate (N = {N}, {} system, checked in f64)", self.scalar)?;
        writeln!(f, "{:-<78}", "")?;
        writeln!(f, "{:<w$}{}", "equilibrium x*", Vector(&self.equilibrium))?;
        match self.u_at_equilibrium {
            Ok(u) => writeln!(f, "{:<w$}{}", "u(x*)", Sci(u, 6))?,
            Err(e) => writeln!(f, "{:<w$}error: {e}", "u(x*)")?,
        }
        writeln!(f, "{:<w$}{} (tolerance {})", "|f(x*, u(x*))|_inf", Sci(self.equilibrium_residual, 3), Sci(self.equilibrium_tolerance, 2))?;
        if let Some((m, a)) = self.nonpositive_gain {
            writeln!(f, "{:<w$}alpha[{m}] = {a} is not > 0", "gains")?;
        }
        writeln!(
            f,
            "{:<w$}{} at {} ({} states, {} skipped; tolerance {})",
            "max residual zeta' = A(x) zeta",
            Sci(self.zeta.max, 3),
            Vector(&self.zeta.at),
            self.zeta.samples,
            self.zeta.skipped,
            Sci(self.zeta_tolerance, 2)
        )?;
        writeln!(f, "linearisation at x*: each -alpha_m/2 (declaration order) and its matched eigenvalue")?;
        match &self.eigenvalues {
            Ok(_) => write_matched(f, &self.matched, "-alpha_m/2")?,
            Err(e) => writeln!(f, "  eigenvalues: {e}")?,
        }
        writeln!(f, "{:<w$}{}", "  max |eigenvalue error|", Sci(self.eigenvalue_error, 3))?;
        writeln!(f, "{:<w$}{}", "  char. polynomial rel. error", Sci(self.charpoly_error, 3))?;
        match &self.lyapunov {
            Ok(l) => {
                writeln!(f, "Lyapunov A(x*)^T P + P A(x*) = -Q:")?;
                for i in 0..N {
                    writeln!(f, "  P[{i}] = {}", Vector(&l.p[i]))?;
                }
                writeln!(f, "{:<w$}{:.6}", "  lambda_min(Q)", l.lambda_min_q)?;
                writeln!(f, "{:<w$}{:.6}", "  lambda_max(P)", l.lambda_max_p)?;
                writeln!(f, "{:<w$}{:.6}", "  decay rate of V = zeta^T P zeta", l.decay_rate)?;
            }
            Err(e) => writeln!(f, "Lyapunov: {e}")?,
        }
        write_sweep(f, &self.sweep)?;
        write_verdict(f, &self.failures(), self.failure_details())
    }
}

impl<const N: usize> Verdict for Certificate<N> {
    fn failures(&self) -> Failures {
        Certificate::failures(self)
    }
}
