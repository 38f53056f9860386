//! The manifold (R = 1) and chain (relative degree R) certificate, [`ChainCertificate`], and its
//! identity Ψ' = AΨ (docs/method.md §2, §5, §7).

use core::fmt;

use nalgebra::Const;

use super::equilibrium::{find_equilibrium, EquilibriumError};
use super::identity::{identity_at, over_states, IdentityResidual};
use super::linalg::{lyapunov_certificate, mat_vec, widen_matrix, LyapunovCertificate, Spectrum};
use super::linearisation::{note_split, split_linearisation, ResidualStability, SplitLinearisation};
use super::options::CertifyOptions;
use super::sweep::{run_sweep, SweepReport};
use super::table::{
    write_equilibrium, write_identity_failure, write_matched, write_rate_identities_lyapunov, write_residual,
    write_split_failure, write_sweep, write_verdict, Details,
};
use super::{CheckError, Failures, Item, Verdict};
use crate::integrate::Integrator;
use crate::scalar::widen;
use crate::{ControlError, Controller, ManifoldChain, ManifoldSystem, Plant, Scalar};

/// Relative residual of Ψ' = AΨ at one state, Ψ' by an error-controlled difference along the
/// closed loop.
pub fn manifold_residual<const N: usize, const R: usize, T, S>(system: &S, x: &[T; N]) -> Result<f64, CheckError>
where
    T: Scalar,
    S: ManifoldChain<N, R, T> + ?Sized,
{
    let a = widen_matrix(&system.manifold_matrix());
    let a_psi = |y: &[T; N]| mat_vec(&a, &widen(&system.manifolds(y)));
    identity_at(system, system, |y: &[T; N]| system.manifolds(y), a_psi, x, &[0.0; N]).map(|p| p.relative)
}

/// What [`certify`](super::certify) found for a manifold design (R = 1) or a chain, in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainCertificate<const N: usize, const R: usize> {
    /// The system's scalar.
    pub scalar: &'static str,
    /// x*, found by [`find_equilibrium`] from the options' guess.
    pub equilibrium: Result<[f64; N], EquilibriumError>,
    /// The rates α_k = −2·A_kk of `manifold_matrix()`.
    pub rates: [f64; R],
    /// The first rate that is not > 0, as (0-based index, value).
    pub nonpositive_rate: Option<(usize, f64)>,
    /// A of Ψ' = AΨ.
    pub manifold_matrix: [[f64; R]; R],
    /// Ψ' = AΨ at the sweep starts and the identity's own states, with its tolerances.
    pub identity: IdentityResidual<N>,
    /// Lyapunov P for A (Q = I): `V = ΨᵀPΨ` is an exact certificate for the Ψ-part.
    pub lyapunov: Result<LyapunovCertificate<R>, CheckError>,
    /// The linearisation at x*, split into assigned and residual eigenvalues (absent without x*).
    pub linearisation: Option<SplitLinearisation<N, R>>,
    /// The sweep.
    pub sweep: SweepReport<N>,
}


/// Certifies a recursive manifold design of relative degree R: equilibrium (Newton from
/// `options.equilibrium_guess`, default the box's centre), rates > 0, Ψ' = AΨ over the grid by
/// finite differences along the closed loop, a Lyapunov P for A, the linearisation at x* split
/// into the R assigned eigenvalues and the n − R residual ones with their verdict, and a sweep
/// whose duration follows the slowest of the assigned rates and the residual decay.
pub fn chain<const N: usize, const R: usize, T, S, C, I>(
    system: &S,
    controller: &C,
    options: &CertifyOptions<N, I, T>,
) -> ChainCertificate<N, R>
where
    T: Scalar,
    S: ManifoldChain<N, R, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
    Const<R>: Spectrum<R>,
{
    let a = widen_matrix(&system.manifold_matrix());
    let diagonal: [f64; R] = core::array::from_fn(|k| a[k][k]);
    let rates = diagonal.map(|d| -2.0 * d);
    let nonpositive_rate = (0..R)
        .map(|k| (k, rates[k]))
        .find(|(_, r)| !(*r > 0.0 && r.is_finite()));
    let q: [[f64; R]; R] = core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    let lyapunov = lyapunov_certificate(&a, &q);
    let equilibrium = find_equilibrium(system, controller, &options.guess());
    let x_ref = match equilibrium {
        Ok(x) => x,
        Err(_) => options.guess(),
    };
    let widths = options.widths();
    let a_psi = |y: &[T; N]| mat_vec(&a, &widen(&system.manifolds(y)));
    let identity = over_states(options, widen(&x_ref), |x| identity_at(system, controller, |y: &[T; N]| system.manifolds(y), a_psi, x, &widths));
    let linearisation = equilibrium.ok().map(|x| split_linearisation(system, controller, &x, &diagonal, &widths));
    let slowest = slowest_decay(&diagonal, linearisation.as_ref());
    let sweep = run_sweep(system, controller, &x_ref, options, slowest, |_| {});
    ChainCertificate {
        scalar: T::NAME,
        equilibrium: equilibrium.map(|x| widen(&x)),
        rates,
        nonpositive_rate,
        manifold_matrix: a,
        identity,
        lyapunov,
        linearisation,
        sweep,
    }
}

/// The slowest decay rate the sweep must wait for: min of the assigned −λ and of the residual
/// eigenvalues' −Re λ (when stable).
pub(super) fn slowest_decay<const N: usize, const R: usize>(diagonal: &[f64; R], lin: Option<&SplitLinearisation<N, R>>) -> f64 {
    let mut slowest = diagonal.iter().fold(f64::INFINITY, |m, d| m.min(-d));
    if let Some(l) = lin {
        if l.stability == ResidualStability::Stable {
            for e in l.residual_eigenvalues() {
                slowest = slowest.min(-e.re);
            }
        }
    }
    slowest
}

/// A [`ManifoldSystem`] with rate α seen as the chain of relative degree 1: Ψ = [Φ], A = [−α/2].
struct AsChain<'a, S: ?Sized> {
    system: &'a S,
    rate: f64,
}

impl<const N: usize, T, S: ManifoldSystem<N, T> + ?Sized> Plant<N, T> for AsChain<'_, S> {
    fn dynamics(&self, x: &[T; N], u: T) -> [T; N] {
        self.system.dynamics(x, u)
    }
}

impl<const N: usize, T, S: ManifoldSystem<N, T> + ?Sized> Controller<N, T> for AsChain<'_, S> {
    fn control(&self, x: &[T; N]) -> T {
        self.system.control(x)
    }
    fn try_control(&self, x: &[T; N]) -> Result<T, ControlError> {
        self.system.try_control(x)
    }
}

impl<const N: usize, T: Scalar, S: ManifoldSystem<N, T> + ?Sized> ManifoldChain<N, 1, T> for AsChain<'_, S> {
    fn manifolds(&self, x: &[T; N]) -> [T; 1] {
        [self.system.manifold(x)]
    }
    fn manifold_matrix(&self) -> [[T; 1]; 1] {
        [[T::narrow(-0.5 * self.rate)]]
    }
}

/// Certifies a manifold design (R = 1) as the chain `Ψ = (Φ)`, `A = (−α/2)`, with the design's
/// rate α (the generated [`Certify`](super::Certify) impl passes its `rate` field; a wrong value
/// shows as a Φ' = −(α/2)Φ residual).
pub fn manifold<const N: usize, T, S, C, I>(
    system: &S,
    controller: &C,
    rate: f64,
    options: &CertifyOptions<N, I, T>,
) -> ChainCertificate<N, 1>
where
    T: Scalar,
    S: ManifoldSystem<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
{
    chain::<N, 1, T, _, C, I>(&AsChain { system, rate }, controller, options)
}

impl<const N: usize, const R: usize> fmt::Display for ChainCertificate<N, R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "P&I manifold certificate (N = {N}, relative degree R = {R}, {} system, checked in f64)",
            self.scalar
        )?;
        writeln!(f, "{:-<78}", "")?;
        write_equilibrium(f, &self.equilibrium)?;
        write_rate_identities_lyapunov(f, self.nonpositive_rate, &[("identity Psi' = A Psi", &self.identity)], &self.lyapunov)?;
        match &self.linearisation {
            Some(l) => {
                writeln!(f, "linearisation at x*: the R assigned eigenvalues")?;
                match &l.eigenvalues {
                    Ok(_) => write_matched(f, &l.assigned, "-alpha_k/2")?,
                    Err(e) => writeln!(f, "  eigenvalues: {e}")?,
                }
                write_residual(f, l)?;
            }
            None => writeln!(f, "linearisation: no equilibrium")?,
        }
        write_sweep(f, &self.sweep)?;
        let details = |f: &mut fmt::Formatter<'_>, item: Item| match item {
            Item::Identity => write_identity_failure(f, "Psi' = A Psi", &self.identity),
            other => write_split_failure(f, other, self.nonpositive_rate, self.linearisation.as_ref(), &self.sweep),
        };
        write_verdict(f, &self.failures(), Details(self.failures(), &details))
    }
}

/// Certified: x* found, every rate > 0, Ψ' = AΨ within tolerance over the grid, a
/// Lyapunov P for A, each −α_k/2 matched, the residual eigenvalues stable, every run converged.
impl<const N: usize, const R: usize> Verdict for ChainCertificate<N, R> {
    fn failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(Item::Equilibrium, self.equilibrium.is_err());
        f.note(Item::Gains, self.nonpositive_rate.is_some());
        f.decide(Item::Identity, self.identity.decision());
        f.note(Item::Lyapunov, self.lyapunov.is_err());
        note_split(&mut f, self.linearisation.as_ref());
        f.note(Item::Sweep, !self.sweep.all_converged());
        f
    }
}
