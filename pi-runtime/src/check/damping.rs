//! The damping certificate, [`DampingCertificate`]: S' = `storage_rate` and S' ≤ 0
//! (docs/method.md §6).

use core::fmt;

use nalgebra::Const;

use super::chain::slowest_decay;
use super::diff::noise;
use super::identity::{identity_at, over_states, IdentityResidual, SAFETY};
use super::equilibrium::{find_equilibrium, EquilibriumError};
use super::linalg::Spectrum;
use super::linearisation::{split_linearisation, SplitLinearisation};
use super::options::CertifyOptions;
use super::sweep::{run_sweep, SweepReport};
use super::table::{
    write_equilibrium, write_identity, write_identity_failure, write_residual, write_split_failure, write_sweep,
    write_verdict, Details, Sci, Vector, LABEL,
};
use super::{Failures, Item, Verdict};
use crate::integrate::Integrator;
use crate::scalar::widen;
use crate::{Controller, DampedSystem, Scalar};

/// S' ≤ 0 along the sweep: how many samples violated it and the worst.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StorageAlongRuns<const N: usize> {
    /// Samples checked.
    pub samples: usize,
    /// Samples with `storage_rate` above its rounding allowance (SAFETY times its rounding noise).
    pub violations: usize,
    /// Largest `storage_rate / (1 + S)` seen, with its state.
    pub worst: (f64, [f64; N]),
}

/// What [`certify`](super::certify) found for a damping design, in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingCertificate<const N: usize> {
    /// The system's scalar.
    pub scalar: &'static str,
    /// x*, found by [`find_equilibrium`].
    pub equilibrium: Result<[f64; N], EquilibriumError>,
    /// `storage_rate(x)` against d/dt S(x(t)) by finite differences, at the sweep starts and the
    /// identity's own states, with its tolerances.
    pub identity: IdentityResidual<N>,
    /// Largest `storage_rate / (1 + S)` over those states, with its state.
    pub grid_storage_rate: (f64, [f64; N]),
    /// How many of those states have `storage_rate` above its rounding allowance.
    pub grid_violations: usize,
    /// S' along every sample of the sweep.
    pub along_runs: StorageAlongRuns<N>,
    /// The linearisation at x*: the design assigns nothing, every eigenvalue is residual.
    pub linearisation: Option<SplitLinearisation<N, 0>>,
    /// The sweep.
    pub sweep: SweepReport<N>,
}


/// Certifies a damping design: equilibrium (Newton), `storage_rate` = d/dt S along the closed
/// loop over the grid, S' ≤ 0 over the grid and at every sample of the sweep (up to rounding,
/// η·(1 + S)), the linearisation at x* (all of it residual: the design assigns no eigenvalue),
/// and the sweep, whose duration follows the slowest eigenvalue at x*.
pub fn damping<const N: usize, T, S, C, I>(
    system: &S,
    controller: &C,
    options: &CertifyOptions<N, I, T>,
) -> DampingCertificate<N>
where
    T: Scalar,
    S: DampedSystem<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
{
    let widths = options.widths();
    let equilibrium = find_equilibrium(system, controller, &options.guess());
    let x_ref = equilibrium.unwrap_or_else(|_| options.guess());
    let relative_rate = |x: &[T; N]| system.storage_rate(x).widen() / (1.0 + libm::fabs(system.storage(x).widen()));
    // S' > 0 counts only above SAFETY times the rounding noise of storage_rate.
    let violates = |x: &[T; N]| {
        let rate = system.storage_rate(x).widen();
        let allowance = noise(|y: &[T; N]| Ok([system.storage_rate(y).widen()]), x).map_or(0.0, |n| SAFETY * n[0]);
        !(rate <= allowance)
    };
    let mut grid_storage_rate = (f64::NEG_INFINITY, widen(&x_ref));
    let mut grid_violations = 0;
    let identity = over_states(options, widen(&x_ref), |x| {
        let rate = relative_rate(x);
        if !(rate <= grid_storage_rate.0) {
            grid_storage_rate = (rate, widen(x));
        }
        if violates(x) {
            grid_violations += 1;
        }
        identity_at(system, controller, |y: &[T; N]| [system.storage(y)], |y: &[T; N]| [system.storage_rate(y).widen()], x, &widths)
    });
    let linearisation = equilibrium.ok().map(|x| split_linearisation(system, controller, &x, &[], &widths));
    let slowest = linearisation.as_ref().map_or(f64::NAN, |l| slowest_decay(&[], Some(l)));
    let mut along_runs = StorageAlongRuns {
        samples: 0,
        violations: 0,
        worst: (f64::NEG_INFINITY, widen(&x_ref)),
    };
    let sweep = run_sweep(system, controller, &x_ref, options, slowest, |s| {
        let rate = relative_rate(&s.x);
        along_runs.samples += 1;
        if violates(&s.x) {
            along_runs.violations += 1;
        }
        if !(rate <= along_runs.worst.0) {
            along_runs.worst = (rate, widen(&s.x));
        }
    });
    DampingCertificate {
        scalar: T::NAME,
        equilibrium: equilibrium.map(|x| widen(&x)),
        identity,
        grid_storage_rate,
        grid_violations,
        along_runs,
        linearisation,
        sweep,
    }
}

impl<const N: usize> fmt::Display for DampingCertificate<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = LABEL;
        writeln!(
            f,
            "P&I damping certificate (N = {N}, {} system, checked in f64)",
            self.scalar
        )?;
        writeln!(f, "{:-<78}", "")?;
        write_equilibrium(f, &self.equilibrium)?;
        write_identity(f, "identity S' = storage_rate", &self.identity)?;
        writeln!(
            f,
            "{:<w$}{} at {} ({} states with S' > 0)",
            "max S'/(1+S) over the states",
            Sci(self.grid_storage_rate.0, 3),
            Vector(&self.grid_storage_rate.1),
            self.grid_violations
        )?;
        writeln!(
            f,
            "{:<w$}{} ({} samples, {} with S' > 0) at {}",
            "max S'/(1+S) along the runs",
            Sci(self.along_runs.worst.0, 3),
            self.along_runs.samples,
            self.along_runs.violations,
            Vector(&self.along_runs.worst.1)
        )?;
        match &self.linearisation {
            Some(l) => write_residual(f, l)?,
            None => writeln!(f, "linearisation: no equilibrium")?,
        }
        write_sweep(f, &self.sweep)?;
        let details = |f: &mut fmt::Formatter<'_>, item: Item| match item {
            Item::Identity => write_identity_failure(f, "S' = storage_rate", &self.identity),
            Item::StorageRate => write!(
                f,
                "S' <= 0 (max S'/(1+S) {} at {}; {} states and {} of {} run samples with S' > 0)",
                Sci(self.grid_storage_rate.0, 2),
                Vector(&self.grid_storage_rate.1),
                self.grid_violations,
                self.along_runs.violations,
                self.along_runs.samples
            ),
            Item::ResidualEigenvalues if self.linearisation.is_none() => write!(f, "eigenvalues at x* (no equilibrium)"),
            other => write_split_failure(f, other, None, self.linearisation.as_ref(), &self.sweep),
        };
        write_verdict(f, &self.failures(), Details(self.failures(), &details))
    }
}

/// Certified: x* found, `storage_rate` is S' (finite differences), S' ≤ 0 over the grid and
/// along every run, the linearisation at x* stable, every run converged.
impl<const N: usize> Verdict for DampingCertificate<N> {
    fn failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(Item::Equilibrium, self.equilibrium.is_err());
        f.decide(Item::Identity, self.identity.decision());
        f.note(Item::StorageRate, self.grid_violations > 0 || self.along_runs.violations > 0);
        match &self.linearisation {
            Some(l) => f.decide(Item::ResidualEigenvalues, l.residual_decision()),
            None => f.note(Item::ResidualEigenvalues, true),
        }
        f.note(Item::Sweep, !self.sweep.all_converged());
        f
    }
}
