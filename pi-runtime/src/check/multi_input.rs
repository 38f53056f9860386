//! The several-input certificate, [`MultiInputCertificate`] (docs/method.md §7, §8): Ψ' = AΨ
//! over the box and along the sweep's runs, the ΣR_i assigned eigenvalues matched and told
//! apart by output, the n − ΣR_i residual eigenvalues with their verdict, min |det D| over the
//! box and along the runs with a verdict when it comes near zero, and the sweep.

use core::fmt;

use nalgebra::Const;

use super::chain::slowest_decay;
use super::identity::{identity_at, over_states, Decision, IdentityResidual};
use super::equilibrium::{find_equilibrium, EquilibriumError};
use super::linalg::{lyapunov_certificate, mat_vec, widen_matrix, LyapunovCertificate, Spectrum};
use super::linearisation::{note_split, split_linearisation, SplitLinearisation};
use super::options::CertifyOptions;
use super::sweep::{run_sweep, SweepReport};
use super::table::{
    write_equilibrium, write_identity_failure, write_rate_identities_lyapunov, write_residual, write_split_failure, write_sweep,
    write_verdict, Details, Fixed, Sci, Vector, LABEL,
};
use super::{CheckError, Failures, Item, Verdict};
use crate::integrate::Integrator;
use crate::multi_input::MultiInputSystem;
use crate::scalar::widen;
use crate::{Controller, Scalar};

/// |det D(x)| relative to |det D(x*)| below which the decoupling matrix counts as near
/// singular: the law divides by det D, so there its inputs are 10³ times those at x* for the
/// same drift.
pub(crate) const NEAR_SINGULAR: f64 = 1e-3;

/// Every this many samples of a sweep run, Ψ' = AΨ and det D are evaluated along it.
const ALONG_RUN_EVERY: usize = 25;

/// Along a run, the identity is checked only while max |Ψ| is above this fraction of its value at
/// the run's start: once Ψ has decayed to rounding level, its rate is cancellation of much larger
/// terms that the rounding estimate does not see, so those states decide nothing (the box's states
/// decide there). The determinant is still tracked at every checked sample.
const ALONG_RUN_FLOOR: f64 = 1e-6;

/// The relative residual `|d − e| / (1 + |d| + |e|)` above which a state along a run violates
/// Ψ' = AΨ. Along a run the check is coarse on purpose: near x* the terms cancel to rounding level
/// and the per-state tolerance is too tight to be trusted there, so the runs catch gross errors
/// (a wrong rate or a dropped term leaves 1e-2 and more) and the box's states, each with its
/// resolution, decide the fine check.
pub(crate) const ALONG_RUN_GROSS: f64 = 1e-6;

/// The smallest |det D(x)| met, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecouplingAlongRuns<const N: usize> {
    /// min |det D(x)|.
    pub min_abs: f64,
    /// Where.
    pub at: [f64; N],
    /// States evaluated.
    pub samples: usize,
}

impl<const N: usize> DecouplingAlongRuns<N> {
    fn new(at: [f64; N]) -> Self {
        DecouplingAlongRuns { min_abs: f64::INFINITY, at, samples: 0 }
    }
    fn add(&mut self, det: f64, x: [f64; N]) {
        self.samples += 1;
        let size = libm::fabs(det);
        // NaN counts as singular: the law is undefined there.
        if !(size >= self.min_abs) {
            self.min_abs = if size.is_nan() { 0.0 } else { size };
            self.at = x;
        }
    }
}

/// What [`certify`](super::certify) found for a several-input design, in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiInputCertificate<const N: usize, const M: usize, const P: usize> {
    /// The system's scalar.
    pub scalar: &'static str,
    /// The vector relative degree (R_1, …, R_m).
    pub relative_degrees: [usize; M],
    /// x*, found by Newton's method from the options' guess.
    pub equilibrium: Result<[f64; N], EquilibriumError>,
    /// The rates α = −2·A_kk of `manifold_matrix()`, output 1's chain first.
    pub rates: [f64; P],
    /// For each rate, the output (0-based) whose chain it belongs to.
    pub output_of_rate: [usize; P],
    /// The first rate that is not > 0, as (0-based index, value).
    pub nonpositive_rate: Option<(usize, f64)>,
    /// A of Ψ' = AΨ.
    pub manifold_matrix: [[f64; P]; P],
    /// Ψ' = AΨ at the sweep starts and the identity's own states, with its tolerances.
    pub identity: IdentityResidual<N>,
    /// Ψ' = AΨ along the sweep's runs (states near x*, where Ψ ≈ 0, resolve nothing and do not
    /// count).
    pub identity_along_runs: IdentityResidual<N>,
    /// Lyapunov P for A (Q = I).
    pub lyapunov: Result<LyapunovCertificate<P>, CheckError>,
    /// The linearisation at x*: the P assigned eigenvalues and the n − P residual ones.
    pub linearisation: Option<SplitLinearisation<N, P>>,
    /// |det D(x*)|, the scale of the near-singular verdict.
    pub determinant_at_equilibrium: f64,
    /// min |det D| over the grid (and x*).
    pub determinant: DecouplingAlongRuns<N>,
    /// min |det D| along the sweep's runs.
    pub determinant_along_runs: DecouplingAlongRuns<N>,
    /// The sweep.
    pub sweep: SweepReport<N>,
}

impl<const N: usize, const M: usize, const P: usize> MultiInputCertificate<N, M, P> {
    /// The identity's decision: the box's states decide it, each with its resolution; a gross
    /// violation along the runs (ALONG_RUN_GROSS (relative 1e-6)) fails it too.
    pub(crate) fn identity_decision(&self) -> Decision {
        match (self.identity.decision(), self.identity_fails_along_runs()) {
            (Decision::Fail, _) | (_, true) => Decision::Fail,
            (box_decision, false) => box_decision,
        }
    }

    /// Whether some state along the runs left Ψ' = AΨ by more than ALONG_RUN_GROSS (relative 1e-6).
    pub(crate) fn identity_fails_along_runs(&self) -> bool {
        !(self.identity_along_runs.max <= ALONG_RUN_GROSS)
    }

    /// The smallest |det D| met anywhere, relative to |det D(x*)|.
    pub fn determinant_ratio(&self) -> f64 {
        let least = self.determinant.min_abs.min(self.determinant_along_runs.min_abs);
        least / self.determinant_at_equilibrium
    }
}

/// Certifies a several-input design: equilibrium (Newton from the options' guess, default the
/// box's centre), rates > 0, Ψ' = AΨ over the grid and along every sweep run (finite
/// differences along the closed loop), a Lyapunov P for A, the linearisation at x* split into
/// the ΣR_i assigned eigenvalues (each reported with its output) and the n − ΣR_i residual
/// ones with their verdict, min |det D| over the grid and along the runs, and the sweep.
pub fn multi_input<const N: usize, const M: usize, const P: usize, T, S, C, I>(
    system: &S,
    controller: &C,
    options: &CertifyOptions<N, I, T>,
) -> MultiInputCertificate<N, M, P>
where
    T: Scalar,
    S: MultiInputSystem<N, M, P, T> + ?Sized,
    C: Controller<N, T, [T; M]> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
    Const<P>: Spectrum<P>,
{
    let a = widen_matrix(&system.manifold_matrix());
    let diagonal: [f64; P] = core::array::from_fn(|k| a[k][k]);
    let rates = diagonal.map(|d| -2.0 * d);
    let degrees = S::RELATIVE_DEGREES;
    let output_of_rate: [usize; P] = core::array::from_fn(|k| {
        let mut end = 0;
        degrees.iter().position(|&d| {
            end += d;
            k < end
        })
        .unwrap_or(M)
    });
    let nonpositive_rate = (0..P).map(|k| (k, rates[k])).find(|(_, r)| !(*r > 0.0 && r.is_finite()));
    let q: [[f64; P]; P] = core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    let lyapunov = lyapunov_certificate(&a, &q);
    let equilibrium = find_equilibrium(system, controller, &options.guess());
    let x_ref = match equilibrium {
        Ok(x) => x,
        Err(_) => options.guess(),
    };
    let determinant_at_equilibrium = libm::fabs(system.decoupling_determinant(&x_ref).widen());
    let widths = options.widths();
    let mut determinant = DecouplingAlongRuns::new(widen(&x_ref));
    determinant.add(system.decoupling_determinant(&x_ref).widen(), widen(&x_ref));
    let a_psi = |y: &[T; N]| mat_vec(&a, &widen(&system.manifolds(y)));
    let psi_identity = |x: &[T; N]| identity_at(system, controller, |y: &[T; N]| system.manifolds(y), a_psi, x, &widths);
    let identity = over_states(options, widen(&x_ref), |x| {
        determinant.add(system.decoupling_determinant(x).widen(), widen(x));
        psi_identity(x)
    });
    let linearisation = equilibrium.ok().map(|x| split_linearisation(system, controller, &x, &diagonal, &widths));
    let slowest = slowest_decay(&diagonal, linearisation.as_ref());
    let mut identity_along_runs = IdentityResidual::new(widen(&x_ref));
    let mut determinant_along_runs = DecouplingAlongRuns::new(widen(&x_ref));
    let mut count = 0usize;
    let mut start_size = 0.0f64;
    let sweep = run_sweep(system, controller, &x_ref, options, slowest, |s| {
        let size = widen(&system.manifolds(&s.x)).iter().fold(0.0f64, |m, v| m.max(libm::fabs(*v)));
        if s.t == T::zero() {
            start_size = size;
            count = 0;
        }
        if count % ALONG_RUN_EVERY == 0 {
            if size > ALONG_RUN_FLOOR * start_size {
                identity_along_runs.add(psi_identity(&s.x), widen(&s.x));
            }
            determinant_along_runs.add(system.decoupling_determinant(&s.x).widen(), widen(&s.x));
        }
        count += 1;
    });
    MultiInputCertificate {
        scalar: T::NAME,
        relative_degrees: degrees,
        equilibrium: equilibrium.map(|x| widen(&x)),
        rates,
        output_of_rate,
        nonpositive_rate,
        manifold_matrix: a,
        identity,
        identity_along_runs,
        lyapunov,
        linearisation,
        determinant_at_equilibrium,
        determinant,
        determinant_along_runs,
        sweep,
    }
}

impl<const N: usize, const M: usize, const P: usize> fmt::Display for MultiInputCertificate<N, M, P> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = LABEL;
        write!(f, "P&I several-input certificate (N = {N}, M = {M} inputs, relative degrees (")?;
        for (i, d) in self.relative_degrees.iter().enumerate() {
            write!(f, "{}{d}", if i > 0 { ", " } else { "" })?;
        }
        writeln!(f, "), {} system, checked in f64)", self.scalar)?;
        writeln!(f, "{:-<78}", "")?;
        write_equilibrium(f, &self.equilibrium)?;
        let identities = [("identity Psi' = A Psi (box)", &self.identity), ("identity Psi' = A Psi (runs)", &self.identity_along_runs)];
        write_rate_identities_lyapunov(f, self.nonpositive_rate, &identities, &self.lyapunov)?;
        match &self.linearisation {
            Some(l) => {
                writeln!(f, "linearisation at x*: the sum(R_i) assigned eigenvalues, by output")?;
                match &l.eigenvalues {
                    Ok(_) => {
                        writeln!(f, "  {:>6}  {:>4}  {:>12}  {:>26}  {:>10}  {:>10}", "output", "k", "-alpha/2", "matched eigenvalue", "|error|", "tolerance")?;
                        let mut k_in_output = 0;
                        for (k, e) in l.assigned.iter().enumerate() {
                            if k > 0 && self.output_of_rate[k] != self.output_of_rate[k - 1] {
                                k_in_output = 0;
                            }
                            k_in_output += 1;
                            writeln!(
                                f,
                                "  {:>6}  {:>4}  {:>12}  {:>12} {:>+12.6}i  {:>10}  {:>10}{}",
                                self.output_of_rate[k] + 1,
                                k_in_output,
                                Fixed(e.assigned),
                                Fixed(e.computed.re),
                                e.computed.im + 0.0,
                                Sci(e.error, 2),
                                Sci(e.tolerance, 2),
                                if e.within() { "" } else { "  <- off" }
                            )?;
                        }
                    }
                    Err(e) => writeln!(f, "  eigenvalues: {e}")?,
                }
                write_residual(f, l)?;
            }
            None => writeln!(f, "linearisation: no equilibrium")?,
        }
        writeln!(f, "{:<w$}{}", "|det D(x*)|", Sci(self.determinant_at_equilibrium, 3))?;
        for (label, d) in [("min |det D| (box)", &self.determinant), ("min |det D| (runs)", &self.determinant_along_runs)] {
            writeln!(f, "{label:<w$}{} at {} ({} states)", Sci(d.min_abs, 3), Vector(&d.at), d.samples)?;
        }
        let ratio = self.determinant_ratio();
        if self.determinant_at_equilibrium == 0.0 {
            writeln!(f, "{:<w$}NEAR SINGULAR: det D = 0 at x* itself, no static law holds the set point", "decoupling")?;
        } else {
            let verdict = if ratio >= NEAR_SINGULAR { "regular" } else { "NEAR SINGULAR" };
            writeln!(f, "{:<w$}{} of |det D(x*)|: {verdict} (near singular below {})", "decoupling", Sci(ratio, 2), Sci(NEAR_SINGULAR, 0))?;
        }
        write_sweep(f, &self.sweep)?;
        let details = |f: &mut fmt::Formatter<'_>, item: Item| match item {
            Item::Identity if self.identity_fails_along_runs() => write!(
                f,
                "Psi' = A Psi along runs (relative residual {} > {} at {})",
                Sci(self.identity_along_runs.max, 2),
                Sci(ALONG_RUN_GROSS, 0),
                Vector(&self.identity_along_runs.at)
            ),
            Item::Identity => write_identity_failure(f, "Psi' = A Psi", &self.identity),
            Item::Decoupling if self.determinant_at_equilibrium == 0.0 => write!(f, "decoupling matrix (det D = 0 at x*)"),
            Item::Decoupling => write!(f, "decoupling matrix (min |det D| is {} of |det D(x*)|)", Sci(ratio, 2)),
            other => write_split_failure(f, other, self.nonpositive_rate, self.linearisation.as_ref(), &self.sweep),
        };
        write_verdict(f, &self.failures(), Details(self.failures(), &details))
    }
}

/// Certified: x* found, every rate > 0, Ψ' = AΨ within tolerance over the grid and along
/// the runs, a Lyapunov P for A, each −α/2 matched, the residual eigenvalues stable, det D
/// nowhere below 1e-3 times its value at x*, and every run converged.
impl<const N: usize, const M: usize, const P: usize> Verdict for MultiInputCertificate<N, M, P> {
    fn failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(Item::Equilibrium, self.equilibrium.is_err());
        f.note(Item::Gains, self.nonpositive_rate.is_some());
        f.decide(Item::Identity, self.identity_decision());
        f.note(Item::Lyapunov, self.lyapunov.is_err());
        note_split(&mut f, self.linearisation.as_ref());
        f.note(Item::Decoupling, !(self.determinant_ratio() >= NEAR_SINGULAR));
        f.note(Item::Sweep, !self.sweep.all_converged());
        f
    }
}
