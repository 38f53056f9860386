//! The Theorem 1 certificate ([`Certificate`]) and its identity, ζ' = A(x)ζ (docs/method.md §1).

use core::fmt;

use nalgebra::{Complex, Const};

use super::diff::{jacobian_estimate, noise, JacobianEstimate};
use super::identity::{identity_at, over_states, IdentityAt, IdentityResidual, RESOLVED, SAFETY};
use super::linalg::{
    characteristic_polynomial, eigenvalues, frobenius, lyapunov_certificate, match_assigned, matrix_scale, polynomial_from_roots,
    widen_matrix, LyapunovCertificate, MatchedEigenvalue, Spectrum,
};
use super::linearisation::{error_bound, linearisation_estimate, worse};
use super::options::CertifyOptions;
use super::sweep::{run_sweep, SweepReport};
use super::table::{
    write_assigned_failure, write_identity, write_identity_failure, write_matched, write_sweep, write_sweep_failure,
    write_verdict, Sci, Vector, LABEL,
};
use super::{CheckError, Decision, Failures, Item, Verdict};
use crate::integrate::Integrator;
use crate::scalar::{narrow, widen};
use crate::{ControlError, Controller, PiSystem, Scalar};

/// Everything [`certify`](super::certify) found, in one value, in f64 whatever the system's scalar.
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
    /// ζ' = A(x)ζ checked at the sweep starts and the identity's own states, with its
    /// tolerances and resolution.
    pub zeta: IdentityResidual<N>,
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
    /// δ, the bound on the finite-difference Jacobian's error (‖·‖_F, from the differences'
    /// error estimates) that every eigenvalue tolerance follows from.
    pub perturbation: f64,
    /// Largest |matched error| (infinite if the eigenvalues could not be computed).
    pub eigenvalue_error: f64,
    /// T'J = A(x*)T' at x*, the linearisation of ζ' = A(x)ζ: when it holds, J is similar to
    /// A(x*) and has its spectrum, however ill conditioned J's own eigenvalues are.
    pub similarity: Similarity,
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
        f.decide(Item::Identity, self.zeta.decision());
        f.decide(Item::AssignedEigenvalues, self.assigned_decision());
        f.note(Item::Lyapunov, self.lyapunov.is_err());
        f.note(Item::Sweep, !self.sweep.all_converged());
        f
    }
    /// The eigenvalues of J, computed directly, decide where their perturbation bounds are
    /// conclusive; the similarity T'J = A(x*)T' decides where J's eigenvalues are too ill
    /// conditioned (or, at equal gains, too defective) to be pinned down by differences. Either
    /// measured violation fails; either conclusive pass, without a violation, passes.
    pub(crate) fn assigned_decision(&self) -> Decision {
        let direct = if self.eigenvalues.is_err() {
            Decision::Fail
        } else {
            self.matched.iter().fold(Decision::Pass, |d, m| worse(d, m.decision()))
        };
        match (direct, self.similarity.decision()) {
            (Decision::Fail, _) | (_, Decision::Fail) => Decision::Fail,
            (Decision::Pass, _) | (_, Decision::Pass) => Decision::Pass,
            _ => Decision::Inconclusive,
        }
    }
    /// Certified: x* is an equilibrium, every gain > 0, the identity ζ' = A(x)ζ holds within
    /// its tolerance at every sampled state and is resolved at enough of them, every −α_m/2 is
    /// matched within a conclusive tolerance (or J is similar to A(x*) to a conclusive
    /// resolution), a Lyapunov P ≻ 0 exists for A(x*), and every
    /// sweep run converged.
    pub fn is_certified(&self) -> bool {
        self.failures().is_empty()
    }
}

/// Relative residual of ζ' = A(x)ζ at one state, `max_i |ζ'_i − (Aζ)_i| / (1 + |ζ'_i| + |(Aζ)_i|)`,
/// ζ' by an error-controlled difference of ζ along the closed-loop vector field.
pub fn zeta_residual<const N: usize, T, S>(system: &S, x: &[T; N]) -> Result<f64, CheckError>
where
    T: Scalar,
    S: PiSystem<N, T> + ?Sized,
{
    zeta_identity(system, system, x, &[0.0; N]).map(|p| p.relative)
}

/// ζ' = A(x)ζ at one state under `controller`, with its tolerance.
fn zeta_identity<const N: usize, T, S, C>(system: &S, controller: &C, x: &[T; N], widths: &[f64; N]) -> Result<IdentityAt, CheckError>
where
    T: Scalar,
    S: PiSystem<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
{
    let a_zeta = |y: &[T; N]| {
        let a = widen_matrix(&system.zeta_matrix(y));
        let z = widen(&system.zeta(y));
        core::array::from_fn(|i| (0..N).map(|j| a[i][j] * z[j]).sum())
    };
    identity_at(system, controller, |y: &[T; N]| system.zeta(y), a_zeta, x, widths)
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

    let widths = options.widths();
    let estimate = linearisation_estimate(system, controller, &x_star_t, &widths);
    let estimate_kept = estimate;
    let errors = estimate.as_ref().map_or([[f64::INFINITY; N]; N], |(_, e)| error_bound(e));
    let delta = frobenius(&errors);
    let jac = estimate.map(|(j, _)| j);
    let eigenvalues = jac.and_then(|j| eigenvalues(&j));
    let scale = matrix_scale(&jac);
    let (matched, _) = match_assigned(&eigenvalues, &diagonal, &jac, &errors);
    let eigenvalue_error = matched.iter().fold(0.0f64, |m, e| if e.error > m { e.error } else { m });
    let charpoly_error = match &jac {
        Ok(j) => {
            let c = characteristic_polynomial(j);
            let c_hat = polynomial_from_roots(&expected);
            (0..N).fold(0.0f64, |m, k| m.max(libm::fabs(c[k] - c_hat[k]) / (1.0 + libm::fabs(c_hat[k]))))
        }
        Err(_) => f64::INFINITY,
    };
    let similarity = match &estimate_kept {
        Ok(jacobian) => similarity(system, &x_star_t, jacobian, &widths),
        Err(_) => Similarity::failed(),
    };
    let lyap = lyapunov_certificate(&a_star, &options.q);
    let zeta = over_states(options, x_star, |x| zeta_identity(system, controller, x, &widths));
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
        a_star,
        jacobian: jac,
        eigenvalues,
        expected_eigenvalues: expected,
        matched,
        perturbation: delta,
        eigenvalue_error,
        similarity,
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
                Item::Identity => write_identity_failure(f, "zeta' = A(x) zeta", &c.zeta)?,
                Item::AssignedEigenvalues => match (&c.eigenvalues, c.similarity.decision()) {
                    (_, Decision::Fail) => {
                        let s = &c.similarity;
                        write!(
                            f,
                            "assigned eigenvalues (T'J - A(x*)T' at ({}, {}): {} > tolerance {})",
                            s.entry.0 + 1,
                            s.entry.1 + 1,
                            Sci(s.residual_at, 1),
                            Sci(s.tolerance_at, 1)
                        )?
                    }
                    (Err(e), _) => write!(f, "assigned eigenvalues ({e})")?,
                    (Ok(_), _) => write_assigned_failure(f, &c.matched)?,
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
        write_identity(f, "identity zeta' = A(x) zeta", &self.zeta)?;
        writeln!(
            f,
            "linearisation at x*: each -alpha_m/2 (declaration order) and its matched eigenvalue; |J error|_F <= {}",
            Sci(self.perturbation, 2)
        )?;
        match &self.eigenvalues {
            Ok(_) => write_matched(f, &self.matched, "-alpha_m/2")?,
            Err(e) => writeln!(f, "  eigenvalues: {e}")?,
        }
        writeln!(f, "{:<w$}{}", "  max |eigenvalue error|", Sci(self.eigenvalue_error, 3))?;
        writeln!(f, "{:<w$}{}", "  char. polynomial rel. error", Sci(self.charpoly_error, 3))?;
        let s = &self.similarity;
        let note = match s.decision() {
            Decision::Pass => "",
            Decision::Fail => "  <- violated",
            Decision::Inconclusive => "  <- inconclusive",
        };
        writeln!(
            f,
            "{:<w$}worst |R|/tolerance {} ({} / {} at ({}, {})); resolves {} of the terms{note}",
            "  similarity T'J = A(x*)T'",
            Sci(s.worst_ratio, 2),
            Sci(s.residual_at, 2),
            Sci(s.tolerance_at, 2),
            s.entry.0 + 1,
            s.entry.1 + 1,
            Sci(s.resolution, 1)
        )?;
        writeln!(
            f,
            "{:<w$}sigma_min(T') / |T' error| = {}; A(x*) {}",
            "",
            Sci(s.invertibility, 1),
            if s.triangular { "upper triangular: spec = its diagonal" } else { "not triangular: spectrum computed" }
        )?;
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

/// The linearisation of ζ' = A(x)ζ at x*: `T'J = A(x*)T'`, with T' = ∂ζ/∂x and J the closed
/// loop's Jacobian, both by error-controlled differences. Differentiating `T'(x)f(x) = A(x)ζ(x)`
/// at x*, where f and ζ vanish, gives it exactly for a right law; with T' invertible it makes J
/// similar to A(x*), so spec(J) = spec(A(x*)): the diagonal −α_m/2 when A(x*) is upper
/// triangular. Backstepping's J can have eigenvalues with condition numbers of 1e8 (no
/// difference Jacobian pins those down), while the residual R = T'J − A(x*)T' is an entrywise
/// comparison whose tolerance follows from the estimates' errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Largest `|R_ij| / τ_ij` (a violation when > 1).
    pub worst_ratio: f64,
    /// Its entry (row, column), `|R_ij|` and `τ_ij` there.
    pub entry: (usize, usize),
    /// `|R_ij|` at `entry`.
    pub residual_at: f64,
    /// `τ_ij` at `entry`: 8 (a safety factor) times the first-order effect of the estimated errors
    /// of T' and J, plus the measured rounding noise of A(x*) and the rounding of the products.
    pub tolerance_at: f64,
    /// Largest `max_j τ_ij / max_j s_ij` over rows i, s the size of the terms
    /// `|T'||J| + |A(x*)||T'|`: an error of the law's linearisation smaller than this fraction of
    /// its terms can pass.
    pub resolution: f64,
    /// σ_min(T') against the bound on its error: T' is invertible when the ratio exceeds 1.
    pub invertibility: f64,
    /// Whether A(x*) is upper triangular, so its eigenvalues are its diagonal exactly. Otherwise
    /// its eigenvalues are computed and matched to the diagonal with rounding-level tolerances.
    pub triangular: bool,
    /// Whether A(x*)'s eigenvalues match −α_m/2 (always, when triangular), and conclusively.
    pub spectrum: Decision,
}

impl Similarity {
    fn failed() -> Self {
        Similarity {
            worst_ratio: f64::INFINITY,
            entry: (0, 0),
            residual_at: f64::NAN,
            tolerance_at: f64::NAN,
            resolution: f64::INFINITY,
            invertibility: 0.0,
            triangular: false,
            spectrum: Decision::Inconclusive,
        }
    }
    /// Inconclusive when the resolution exceeds 1e-2 of its terms or T' may be
    /// singular: the tolerance propagates the estimated errors to first order, which bounds the
    /// residual's error only where those errors are small against the terms. Otherwise fail on a
    /// violation (or a spectrum of A(x*) off −α_m/2), else pass.
    pub fn decision(&self) -> Decision {
        if !(self.resolution <= RESOLVED) || !(self.invertibility > 1.0) {
            Decision::Inconclusive
        } else if !(self.worst_ratio <= 1.0) || self.spectrum == Decision::Fail {
            Decision::Fail
        } else if self.spectrum == Decision::Inconclusive {
            Decision::Inconclusive
        } else {
            Decision::Pass
        }
    }
}

/// [`Similarity`] at x* from the closed loop's Jacobian estimate `jacobian`.
#[allow(clippy::needless_range_loop)] // rows and columns of three matrices index together
fn similarity<const N: usize, T, S>(system: &S, x_star: &[T; N], jacobian: &JacobianEstimate<N>, widths: &[f64; N]) -> Similarity
where
    T: Scalar,
    S: PiSystem<N, T> + ?Sized,
    Const<N>: Spectrum<N>,
{
    let (j, ej) = jacobian;
    let x = widen(x_star);
    let zeta_f64 = |y: &[f64; N]| Ok(widen(&system.zeta(&narrow::<N, T>(y))));
    let Ok((t, et)) = jacobian_estimate::<N, T, _>(zeta_f64, &x, widths) else {
        return Similarity::failed();
    };
    let a = widen_matrix(&system.zeta_matrix(x_star));
    // The rounding noise of A(x*), row by row, measured as the identity measures its right-hand side.
    let mut a_noise = [[0.0f64; N]; N];
    for i in 0..N {
        match noise(|y: &[T; N]| Ok(widen(&system.zeta_matrix(y)[i])), x_star) {
            Ok(n) => a_noise[i] = n,
            Err(_) => return Similarity::failed(),
        }
    }
    let rounding = 4.0 * (N as f64 + 2.0) * f64::EPSILON;
    let mut out = Similarity {
        worst_ratio: 0.0,
        entry: (0, 0),
        residual_at: 0.0,
        tolerance_at: 0.0,
        resolution: 0.0,
        invertibility: 0.0,
        triangular: (0..N).all(|i| (0..i).all(|k| a[i][k] == 0.0)),
        spectrum: Decision::Pass,
    };
    for i in 0..N {
        let (mut tol_row, mut size_row) = (0.0f64, 0.0f64);
        for c in 0..N {
            let (mut r, mut size, mut err) = (0.0, 0.0, 0.0);
            for k in 0..N {
                r += t[i][k] * j[k][c] - a[i][k] * t[k][c];
                size += libm::fabs(t[i][k] * j[k][c]) + libm::fabs(a[i][k] * t[k][c]);
                err += libm::fabs(t[i][k]) * ej[k][c]
                    + et[i][k] * libm::fabs(j[k][c])
                    + libm::fabs(a[i][k]) * et[k][c]
                    + a_noise[i][k] * libm::fabs(t[k][c]);
            }
            let tau = SAFETY * err + rounding * size;
            let r = libm::fabs(r);
            if !(r.is_finite() && tau.is_finite()) {
                return Similarity::failed();
            }
            let ratio = if tau > 0.0 { r / tau } else if r > 0.0 { f64::INFINITY } else { 0.0 };
            if ratio > out.worst_ratio || (i, c) == (0, 0) {
                out.worst_ratio = ratio;
                out.entry = (i, c);
                out.residual_at = r;
                out.tolerance_at = tau;
            }
            tol_row = tol_row.max(tau);
            size_row = size_row.max(size);
        }
        if size_row > 0.0 {
            out.resolution = out.resolution.max(tol_row / size_row);
        } else if tol_row > 0.0 {
            out.resolution = f64::INFINITY;
        }
    }
    // σ_min(T') from the eigenvalues of T'ᵀT', against ‖error of T'‖_F: T' + E stays invertible.
    let tt: [[f64; N]; N] = core::array::from_fn(|r| core::array::from_fn(|c| (0..N).map(|k| t[k][r] * t[k][c]).sum()));
    let t_error = SAFETY * frobenius(&et);
    out.invertibility = match <Const<N> as Spectrum<N>>::symmetric_eigenvalues(&tt) {
        Ok(ev) => {
            let sigma = libm::sqrt(ev[0].max(0.0));
            if t_error > 0.0 { sigma / t_error } else if sigma > 0.0 { f64::INFINITY } else { 0.0 }
        }
        Err(_) => 0.0,
    };
    if !out.triangular {
        let diagonal: [f64; N] = core::array::from_fn(|m| a[m][m]);
        let noise_bound = a_noise.map(|row| row.map(|v| SAFETY * v));
        let (matched, _) = match_assigned(&eigenvalues(&a), &diagonal, &Ok(a), &noise_bound);
        out.spectrum = matched.iter().fold(Decision::Pass, |d, m| worse(d, m.decision()));
    }
    out
}
