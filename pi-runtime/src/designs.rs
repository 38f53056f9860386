//! Certificates for the designs that leave part of the state to itself: the manifold form
//! (R = 1, [`ManifoldSystem`]), the recursive manifold chain of relative degree R
//! ([`ManifoldChain`]) and the damping design ([`DampedSystem`]) — with the equilibrium search
//! they need (they have no `equilibrium()`) and the split of the closed-loop linearisation
//! into what the design assigns and what it leaves (docs/method.md §5–§7).
//!
//! A manifold design of relative degree R < n assigns R eigenvalues −α_k/2 and leaves n − R
//! to the residual (zero) dynamics on Ψ = 0, about which the formula says nothing: the design
//! is locally stable only if those have negative real part. Theorem 1 is the case R = n (no
//! residual dynamics; see [`crate::check::certify`]); the damping design assigns nothing
//! (R = 0) and guarantees S' ≤ 0 only where the designer's nominal law makes it so.
//!
//! As in [`crate::check`], everything is computed in f64 from the system's own scalar, by
//! finite differences independent of the generated code; nothing allocates.

// NaN must fail range checks, hence `!(a <= b)`; `map_or` for the crate's rust-version.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::unnecessary_map_or)]

use core::fmt;

use nalgebra::{Complex, Const, SMatrix, SVector};

use crate::check::{
    closed_loop_f64, eigenvalues, jacobian_with_precision, lyapunov_certificate, match_assigned, matrix_scale,
    rate_along, relative_residual, run_sweep, widen_matrix, write_matched, write_sweep, write_sweep_failure,
    write_verdict, CertifyOptions, CheckError, Failures, Fixed, Item, LyapunovCertificate, MatchedEigenvalue, Sci,
    Spectrum, SweepReport, Vector, LABEL,
};
use crate::integrate::Integrator;
use crate::scalar::{narrow, widen};
use crate::{ControlError, Controller, DampedSystem, ManifoldChain, ManifoldSystem, Plant, Scalar};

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
pub const NEWTON_MAX_ITER: usize = 50;

/// A closed-loop equilibrium, `f(x*, u(x*)) = 0`, by Newton's method from `guess`: the
/// Jacobian by Richardson finite differences ([`crate::check::jacobian`]), the step by
/// nalgebra's (LU-based) inverse, halved while it does not reduce ‖f‖ (damped Newton). Converged when
/// ‖f‖_∞ ≤ 1e3 · ε · (1 + ‖x‖_∞) · max(1, max |J_ij|) (ε the system's machine epsilon), i.e.
/// at rounding level for the size of the terms, or when a full step moves x by less than
/// 4ε(1 + ‖x‖_∞).
///
/// ```
/// use pi_runtime::designs::find_equilibrium;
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
/// # Ok::<(), pi_runtime::designs::EquilibriumError>(())
/// ```
pub fn find_equilibrium<const N: usize, T, P, C>(
    plant: &P,
    controller: &C,
    guess: &[T; N],
) -> Result<[T; N], EquilibriumError>
where
    T: Scalar,
    P: Plant<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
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
        let jac = jacobian_with_precision(field, &x, T::EPS)?;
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
    let jacobian = crate::check::linearize(plant, controller, x_star);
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

/// Worst case of a closed-loop identity (Ψ' = AΨ, or S' = `storage_rate`) over sampled states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentityResidual<const N: usize> {
    /// Largest relative residual `|d − e| / (1 + |d| + |e|)`, d by finite differences.
    pub max: f64,
    /// Where.
    pub at: [f64; N],
    /// States evaluated.
    pub samples: usize,
    /// States skipped because the controller refused them.
    pub skipped: usize,
}

impl<const N: usize> IdentityResidual<N> {
    fn new(at: [f64; N]) -> Self {
        IdentityResidual {
            max: 0.0,
            at,
            samples: 0,
            skipped: 0,
        }
    }
    fn add(&mut self, r: Result<f64, CheckError>, x: [f64; N]) {
        match r {
            Ok(r) => {
                self.samples += 1;
                if !(r <= self.max) || self.samples == 1 {
                    self.max = if r > self.max { r } else { self.max };
                    self.at = x;
                }
            }
            Err(_) => self.skipped += 1,
        }
    }
}

/// Residual of Ψ' = AΨ at one state: Ψ' by finite differences along the closed loop.
pub fn manifold_residual<const N: usize, const R: usize, T, S>(system: &S, x: &[T; N]) -> Result<f64, CheckError>
where
    T: Scalar,
    S: ManifoldChain<N, R, T> + ?Sized,
{
    let xw = widen(x);
    let f = closed_loop_f64(system, system, &xw)?;
    let a = widen_matrix(&system.manifold_matrix());
    let psi = widen(&system.manifolds(x));
    let a_psi: [f64; R] = core::array::from_fn(|i| (0..R).map(|j| a[i][j] * psi[j]).sum());
    let d_psi = rate_along(|y: &[T; N]| system.manifolds(y), &xw, &f)?;
    relative_residual(&d_psi, &a_psi)
}

/// What [`certify_chain`] (and [`certify_manifold`], R = 1) found, in f64.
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
    /// Ψ' = AΨ over the grid (and x*).
    pub identity: IdentityResidual<N>,
    /// The accepted identity residual.
    pub identity_tolerance: f64,
    /// Lyapunov P for A (Q = I): `V = ΨᵀPΨ` is an exact certificate for the Ψ-part.
    pub lyapunov: Result<LyapunovCertificate<R>, CheckError>,
    /// The linearisation at x*, split into assigned and residual eigenvalues (absent without x*).
    pub linearisation: Option<SplitLinearisation<N, R>>,
    /// The sweep.
    pub sweep: SweepReport<N>,
}

impl<const N: usize, const R: usize> ChainCertificate<N, R> {
    /// The items that failed; empty when certified.
    pub fn failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(Item::Equilibrium, self.equilibrium.is_err());
        f.note(Item::Gains, self.nonpositive_rate.is_some());
        f.note(
            Item::Identity,
            self.identity.samples == 0 || !(self.identity.max <= self.identity_tolerance),
        );
        f.note(Item::Lyapunov, self.lyapunov.is_err());
        match &self.linearisation {
            Some(l) => {
                f.note(Item::AssignedEigenvalues, !l.assigned_within());
                f.note(
                    Item::ResidualEigenvalues,
                    !matches!(l.stability, ResidualStability::Stable | ResidualStability::None),
                );
            }
            None => {
                f.note(Item::AssignedEigenvalues, true);
                f.note(Item::ResidualEigenvalues, true);
            }
        }
        f.note(Item::Sweep, !self.sweep.all_converged());
        f
    }
    /// Certified: x* found, every rate > 0, Ψ' = AΨ within tolerance over the grid, a
    /// Lyapunov P for A, each −α_k/2 matched, the residual eigenvalues stable, every run converged.
    pub fn is_certified(&self) -> bool {
        self.failures().is_empty()
    }
}

/// Certifies a recursive manifold design of relative degree R: equilibrium (Newton from
/// `options.equilibrium_guess`, default the box's centre), rates > 0, Ψ' = AΨ over the grid by
/// finite differences along the closed loop, a Lyapunov P for A, the linearisation at x* split
/// into the R assigned eigenvalues and the n − R residual ones with their verdict, and a sweep
/// whose duration follows the slowest of the assigned rates and the residual decay.
pub fn certify_chain<const N: usize, const R: usize, T, S, I>(
    system: &S,
    options: &CertifyOptions<N, I, T>,
) -> ChainCertificate<N, R>
where
    T: Scalar,
    S: ManifoldChain<N, R, T> + ?Sized,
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
    let equilibrium = find_equilibrium(system, system, &options.guess());
    let x_ref = match equilibrium {
        Ok(x) => x,
        Err(_) => options.guess(),
    };
    let runs = options.runs();
    let mut identity = IdentityResidual::new(widen(&x_ref));
    for idx in 0..=runs {
        let x = if idx == runs { x_ref } else { options.grid_point(idx) };
        identity.add(manifold_residual(system, &x), widen(&x));
    }
    let linearisation = equilibrium
        .ok()
        .map(|x| split_linearisation(system, system, &x, &diagonal, options.identity_tolerance));
    let slowest = slowest_decay(&diagonal, linearisation.as_ref());
    let sweep = run_sweep(system, system, &x_ref, options, slowest, |_| {});
    ChainCertificate {
        scalar: T::NAME,
        equilibrium: equilibrium.map(|x| widen(&x)),
        rates,
        nonpositive_rate,
        manifold_matrix: a,
        identity,
        identity_tolerance: options.identity_tolerance,
        lyapunov,
        linearisation,
        sweep,
    }
}

/// The slowest decay rate the sweep must wait for: min of the assigned −λ and of the residual
/// eigenvalues' −Re λ (when stable).
fn slowest_decay<const N: usize, const R: usize>(diagonal: &[f64; R], lin: Option<&SplitLinearisation<N, R>>) -> f64 {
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

/// Certifies a manifold design (R = 1, `rate = alpha` with `alpha: f64`) as the chain
/// `Ψ = (Φ)`, `A = (−α/2)`: pass the design's rate `alpha` (the trait does not expose it; a
/// wrong value shows as a Φ' = −(α/2)Φ residual).
pub fn certify_manifold<const N: usize, T, S, I>(
    system: &S,
    rate: f64,
    options: &CertifyOptions<N, I, T>,
) -> ChainCertificate<N, 1>
where
    T: Scalar,
    S: ManifoldSystem<N, T> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
{
    certify_chain::<N, 1, T, _, I>(&AsChain { system, rate }, options)
}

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

/// What [`certify_damped`] found, in f64.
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
pub fn certify_damped<const N: usize, T, S, I>(system: &S, options: &CertifyOptions<N, I, T>) -> DampingCertificate<N>
where
    T: Scalar,
    S: DampedSystem<N, T> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
{
    let eta = options.identity_tolerance;
    let equilibrium = find_equilibrium(system, system, &options.guess());
    let x_ref = equilibrium.unwrap_or_else(|_| options.guess());
    let relative_rate = |x: &[T; N]| system.storage_rate(x).widen() / (1.0 + libm::fabs(system.storage(x).widen()));
    let runs = options.runs();
    let mut identity = IdentityResidual::new(widen(&x_ref));
    let mut grid_storage_rate = (f64::NEG_INFINITY, widen(&x_ref));
    for idx in 0..=runs {
        let x = if idx == runs { x_ref } else { options.grid_point(idx) };
        let xw = widen(&x);
        let r = closed_loop_f64(system, system, &xw).and_then(|f| {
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
        .map(|x| split_linearisation(system, system, &x, &[], eta));
    let slowest = linearisation.as_ref().map_or(f64::NAN, |l| slowest_decay(&[], Some(l)));
    let mut along_runs = StorageAlongRuns {
        samples: 0,
        violations: 0,
        worst: (f64::NEG_INFINITY, widen(&x_ref)),
    };
    let sweep = run_sweep(system, system, &x_ref, options, slowest, |s| {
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

fn write_equilibrium<const N: usize>(
    f: &mut fmt::Formatter<'_>,
    x: &Result<[f64; N], EquilibriumError>,
) -> fmt::Result {
    let w = LABEL;
    match x {
        Ok(x) => writeln!(f, "{:<w$}{} (Newton)", "equilibrium x*", Vector(x)),
        Err(e) => writeln!(f, "{:<w$}not found: {e}", "equilibrium x*"),
    }
}

fn write_identity<const N: usize>(
    f: &mut fmt::Formatter<'_>,
    label: &str,
    r: &IdentityResidual<N>,
    tolerance: f64,
) -> fmt::Result {
    let w = LABEL;
    writeln!(
        f,
        "{label:<w$}{} at {} ({} states, {} skipped; tolerance {})",
        Sci(r.max, 3),
        Vector(&r.at),
        r.samples,
        r.skipped,
        Sci(tolerance, 2)
    )
}

fn write_residual<const N: usize, const R: usize>(
    f: &mut fmt::Formatter<'_>,
    l: &SplitLinearisation<N, R>,
) -> fmt::Result {
    let w = LABEL;
    let verdict = match l.stability {
        ResidualStability::None => "none (R = n)",
        ResidualStability::Stable => "stable",
        ResidualStability::Marginal => "marginal (linearisation decides nothing)",
        ResidualStability::Unstable => "UNSTABLE",
        ResidualStability::Unknown => "unknown (eigenvalues failed)",
    };
    writeln!(
        f,
        "{:<w$}{} ({} of them; marginal band |Re| <= {})",
        "residual dynamics",
        verdict,
        N.saturating_sub(R),
        Sci(l.band, 2)
    )?;
    for e in l.residual_eigenvalues() {
        writeln!(f, "  {:>12} {:>+12.6}i", Fixed(e.re), e.im + 0.0)?;
    }
    Ok(())
}

struct Details<'a, F: Fn(&mut fmt::Formatter<'_>, Item) -> fmt::Result>(Failures, &'a F);

impl<F: Fn(&mut fmt::Formatter<'_>, Item) -> fmt::Result> fmt::Display for Details<'_, F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, item) in self.0.iter().enumerate() {
            if k > 0 {
                write!(f, "; ")?;
            }
            (self.1)(f, item)?;
        }
        Ok(())
    }
}

impl<const N: usize, const R: usize> fmt::Display for ChainCertificate<N, R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = LABEL;
        writeln!(
            f,
            "P&I manifold certificate (N = {N}, relative degree R = {R}, {} system, checked in f64)",
            self.scalar
        )?;
        writeln!(f, "{:-<78}", "")?;
        write_equilibrium(f, &self.equilibrium)?;
        if let Some((k, r)) = self.nonpositive_rate {
            writeln!(f, "{:<w$}rate alpha[{k}] = {r} is not > 0", "rates")?;
        }
        write_identity(f, "max residual Psi' = A Psi", &self.identity, self.identity_tolerance)?;
        match &self.lyapunov {
            Ok(l) => writeln!(f, "{:<w$}{:.6}", "decay rate of V = Psi^T P Psi", l.decay_rate)?,
            Err(e) => writeln!(f, "Lyapunov: {e}")?,
        }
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
            Item::Gains => match self.nonpositive_rate {
                Some((k, r)) => write!(f, "rates (alpha[{k}] = {r} is not > 0)"),
                None => write!(f, "rates"),
            },
            Item::Identity => write!(
                f,
                "Psi' = A Psi (residual {} > {})",
                Sci(self.identity.max, 2),
                Sci(self.identity_tolerance, 2)
            ),
            Item::ResidualEigenvalues => match &self.linearisation {
                Some(l) => write!(f, "residual eigenvalues ({:?})", l.stability),
                None => write!(f, "residual eigenvalues (no equilibrium)"),
            },
            Item::Sweep => write_sweep_failure(f, &self.sweep),
            other => write!(f, "{}", other.name()),
        };
        write_verdict(f, &self.failures(), Details(self.failures(), &details))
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
