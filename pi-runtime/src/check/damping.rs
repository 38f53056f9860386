//! The damping certificate, [`DampingCertificate`]: S' = `storage_rate` and S' ≤ 0
//! (docs/method.md §6).

use core::fmt;

use nalgebra::Const;

use super::chain::{slowest_decay, IdentityResidual};
use super::diff::{rate_along, relative_residual};
use super::equilibrium::{find_equilibrium, EquilibriumError};
use super::linalg::Spectrum;
use super::linearisation::{closed_loop_f64, split_linearisation, ResidualStability, SplitLinearisation};
use super::options::CertifyOptions;
use super::sweep::{run_sweep, SweepReport};
use super::table::{write_equilibrium, write_identity, write_residual, write_sweep, write_sweep_failure, write_verdict, Details, Sci, Vector, LABEL};
use super::{Failures, Item, Verdict};
use crate::integrate::Integrator;
use crate::scalar::widen;
use crate::{Controller, DampedSystem, Scalar};

/// S' ≤ 0 along the sweep: how many samples violated it and the worst.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StorageAlongRuns<const N: usize> {
    /// Samples checked.
    pub samples: usize,
    /// Samples with `storage_rate > tolerance`.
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
    /// `storage_rate(x)` against d/dt S(x(t)) by finite differences, over the grid.
    pub identity: IdentityResidual<N>,
    /// The accepted identity residual, and the allowance η·(1 + S) for S' > 0 from rounding.
    pub identity_tolerance: f64,
    /// Largest `storage_rate / (1 + S)` over the grid, with its state.
    pub grid_storage_rate: (f64, [f64; N]),
    /// S' along every sample of the sweep.
    pub along_runs: StorageAlongRuns<N>,
    /// The linearisation at x*: the design assigns nothing, every eigenvalue is residual.
    pub linearisation: Option<SplitLinearisation<N, 0>>,
    /// The sweep.
    pub sweep: SweepReport<N>,
}

impl<const N: usize> DampingCertificate<N> {
    /// The items that failed; empty when certified.
    pub fn failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(Item::Equilibrium, self.equilibrium.is_err());
        f.note(
            Item::Identity,
            self.identity.samples == 0 || !(self.identity.max <= self.identity_tolerance),
        );
        f.note(
            Item::StorageRate,
            !(self.grid_storage_rate.0 <= self.identity_tolerance) || self.along_runs.violations > 0,
        );
        f.note(
            Item::ResidualEigenvalues,
            self.linearisation
                .map_or(true, |l| l.stability != ResidualStability::Stable),
        );
        f.note(Item::Sweep, !self.sweep.all_converged());
        f
    }
    /// Certified: x* found, `storage_rate` is S' (finite differences), S' ≤ 0 over the grid and
    /// along every run, the linearisation at x* stable, every run converged.
    pub fn is_certified(&self) -> bool {
        self.failures().is_empty()
    }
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
    let eta = options.identity_tolerance;
    let equilibrium = find_equilibrium(system, controller, &options.guess());
    let x_ref = equilibrium.unwrap_or_else(|_| options.guess());
    let relative_rate = |x: &[T; N]| system.storage_rate(x).widen() / (1.0 + libm::fabs(system.storage(x).widen()));
    let runs = options.runs();
    let mut identity = IdentityResidual::new(widen(&x_ref));
    let mut grid_storage_rate = (f64::NEG_INFINITY, widen(&x_ref));
    for idx in 0..=runs {
        let x = if idx == runs { x_ref } else { options.grid_point(idx) };
        let xw = widen(&x);
        let r = closed_loop_f64(system, controller, &xw).and_then(|f| {
            let d = rate_along(|y: &[T; N]| [system.storage(y)], &xw, &f)?;
            relative_residual(&d, &[system.storage_rate(&x).widen()])
        });
        identity.add(r, xw);
        let rate = relative_rate(&x);
        if !(rate <= grid_storage_rate.0) {
            grid_storage_rate = (rate, xw);
        }
    }
    let linearisation = equilibrium
        .ok()
        .map(|x| split_linearisation(system, controller, &x, &[], eta));
    let slowest = linearisation.as_ref().map_or(f64::NAN, |l| slowest_decay(&[], Some(l)));
    let mut along_runs = StorageAlongRuns {
        samples: 0,
        violations: 0,
        worst: (f64::NEG_INFINITY, widen(&x_ref)),
    };
    let sweep = run_sweep(system, controller, &x_ref, options, slowest, |s| {
        let rate = relative_rate(&s.x);
        along_runs.samples += 1;
        if !(rate <= eta) {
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
        identity_tolerance: eta,
        grid_storage_rate,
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
        write_identity(
            f,
            "max residual S' = storage_rate",
            &self.identity,
            self.identity_tolerance,
        )?;
        writeln!(
            f,
            "{:<w$}{} at {}",
            "max S'/(1+S) over the grid",
            Sci(self.grid_storage_rate.0, 3),
            Vector(&self.grid_storage_rate.1)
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
            Item::Identity => write!(
                f,
                "S' = storage_rate (residual {} > {})",
                Sci(self.identity.max, 2),
                Sci(self.identity_tolerance, 2)
            ),
            Item::StorageRate => write!(
                f,
                "S' <= 0 (max S'/(1+S) {} on the grid, {} of {} run samples with S' > 0)",
                Sci(self.grid_storage_rate.0, 2),
                self.along_runs.violations,
                self.along_runs.samples
            ),
            Item::ResidualEigenvalues => match &self.linearisation {
                Some(l) => write!(f, "eigenvalues at x* ({:?})", l.stability),
                None => write!(f, "eigenvalues at x* (no equilibrium)"),
            },
            Item::Sweep => write_sweep_failure(f, &self.sweep),
            other => write!(f, "{}", other.name()),
        };
        write_verdict(f, &self.failures(), Details(self.failures(), &details))
    }
}

impl<const N: usize> Verdict for DampingCertificate<N> {
    fn failures(&self) -> Failures {
        DampingCertificate::failures(self)
    }
}
