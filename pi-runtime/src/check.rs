//! Stability checks: Lyapunov equation, closed-loop linearisation, and a one-call
//! [`certify`] for a [`PiSystem`] (docs/method.md §1, "Error coordinates and the closed loop").
//!
//! Everything works on fixed-size arrays (no allocation, `no_std`). Derivatives are taken by
//! finite differences: these are *checks* of the generated code, independent of it, not part
//! of the controller. Central differences at steps h and h/2 combined by Richardson
//! extrapolation, `(8(f(x+h/2) − f(x−h/2)) − (f(x+h) − f(x−h))) / (6h)`, have truncation
//! error O(h⁴) and rounding error ≈ 3ε|f|/h (ε = f64 machine epsilon); they balance at
//! h ≈ ε^{1/5} ≈ 7e-4 (relative to `max(1, |x_j|)`), which gives derivatives to about
//! `ε^{4/5} ≈ 3e-13` relative to the problem's scale. The step is rounded to a power of two
//! so that `x ± h` and `x ± h/2` are exact.
//!
//! # f32 systems
//!
//! Every check takes the system in its own scalar (`PiSystem<N, f32>` for a `scalar = f32`
//! design), evaluates the system's functions in that scalar, and computes with the results
//! widened to f64: finite differences, eigenvalues (nalgebra) and the Lyapunov equation are
//! f64. The finite-difference step follows the system's precision, `h ≈ ε^{1/5}` with ε the
//! *system's* machine epsilon (2^{-5} for f32), so an f32 law's derivatives are good to about
//! `ε_f32^{4/5} ≈ 3e-6`, and the tolerances below scale with ε accordingly. The sweep
//! simulates in the system's scalar: it runs the exact f32 law with f32 arithmetic.
//!
//! The eigenvalue functions need nalgebra's real Schur decomposition, which exists for every
//! dimension nalgebra can name at compile time; the bound `Const<N>: Spectrum<N>` says so
//! and holds for any concrete N from 1 to 127.
//!
//! ```
//! use pi_runtime::check::lyapunov;
//! // A = diag(-1, -2), Q = I: P = diag(1/2, 1/4).
//! let p = lyapunov(&[[-1.0, 0.0], [0.0, -2.0]], &[[1.0, 0.0], [0.0, 1.0]]).unwrap();
//! assert!((p[0][0] - 0.5).abs() < 1e-12 && (p[1][1] - 0.25).abs() < 1e-12);
//! assert!(p[0][1].abs() < 1e-12);
//! ```

// NaN must fail range checks, hence `!(a <= b)`; `%` rather than `is_multiple_of` and
// `map_or` rather than `is_none_or` for the crate's rust-version (1.80).
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::manual_is_multiple_of, clippy::unnecessary_map_or)]

use core::fmt;

use nalgebra::allocator::Allocator;
use nalgebra::{Cholesky, Complex, Const, DefaultAllocator, DimDiff, DimSub, SMatrix, Schur, SymmetricEigen, U1};

use crate::integrate::{Integrator, Rk4};
use crate::scalar::{narrow, widen};
use crate::simulate::{norm, Sample, Settling, SimError, SimErrorKind, Simulation};
use crate::{ControlError, Controller, PiSystem, Plant, Scalar};

/// Why a check could not be carried out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CheckError {
    /// An input matrix holds NaN or an infinity.
    NonFinite,
    /// Q is not symmetric (to 1e-12 relative) or not positive definite.
    QNotSymmetricPositiveDefinite,
    /// A is not Hurwitz: the Lyapunov equation has no positive definite solution.
    NotHurwitz,
    /// The computed P does not satisfy the equation to the required accuracy.
    NotConverged {
        /// ‖AᵀP + PA + Q‖_max / (‖Q‖_max + 2‖A‖_max‖P‖_max), max-abs entry norms.
        residual: f64,
    },
    /// nalgebra's eigenvalue iteration did not converge.
    EigenNotConverged,
    /// The controller refused a state the check needed.
    Control(ControlError),
}

impl fmt::Display for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckError::NonFinite => write!(f, "a matrix entry is not finite"),
            CheckError::QNotSymmetricPositiveDefinite => {
                write!(f, "Q is not symmetric positive definite")
            }
            CheckError::NotHurwitz => write!(f, "A is not Hurwitz (no P > 0 solves AᵀP + PA = -Q)"),
            CheckError::NotConverged { residual } => {
                write!(f, "the Lyapunov solution has relative residual {residual:e}")
            }
            CheckError::EigenNotConverged => write!(f, "the eigenvalue iteration did not converge"),
            CheckError::Control(e) => write!(f, "controller failed: {e}"),
        }
    }
}

impl core::error::Error for CheckError {}

impl From<ControlError> for CheckError {
    fn from(e: ControlError) -> Self {
        CheckError::Control(e)
    }
}

type Mat<const N: usize> = SMatrix<f64, N, N>;

pub(crate) fn to_mat<const N: usize>(a: &[[f64; N]; N]) -> Mat<N> {
    Mat::<N>::from_fn(|i, j| a[i][j])
}

fn to_array<const N: usize>(m: &Mat<N>) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

pub(crate) fn widen_matrix<const N: usize, const M: usize, T: Scalar>(a: &[[T; M]; N]) -> [[f64; M]; N] {
    core::array::from_fn(|i| widen(&a[i]))
}

/// Eigen-solvers for N×N real matrices; implemented by `Const<N>` for every N nalgebra
/// can decompose (1 to 127). Users only meet it as the bound `Const<N>: Spectrum<N>`.
pub trait Spectrum<const N: usize> {
    /// All eigenvalues of `a`, sorted by real part then imaginary part.
    fn eigenvalues(a: &[[f64; N]; N]) -> Result<[Complex<f64>; N], CheckError>;
    /// Eigenvalues of the symmetric part of `a`, ascending.
    fn symmetric_eigenvalues(a: &[[f64; N]; N]) -> Result<[f64; N], CheckError>;
}

/// Iteration cap for nalgebra's QR iterations (it converges in a few per eigenvalue).
const EIGEN_MAX_ITER: usize = 10_000;

impl<const N: usize> Spectrum<N> for Const<N>
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<Const<N>, DimDiff<Const<N>, U1>> + Allocator<DimDiff<Const<N>, U1>>,
{
    fn eigenvalues(a: &[[f64; N]; N]) -> Result<[Complex<f64>; N], CheckError> {
        if a.iter().flatten().any(|v| !v.is_finite()) {
            return Err(CheckError::NonFinite);
        }
        let schur = Schur::<f64, Const<N>>::try_new(to_mat(a), f64::EPSILON, EIGEN_MAX_ITER)
            .ok_or(CheckError::EigenNotConverged)?;
        let ev = schur.complex_eigenvalues();
        let mut out: [Complex<f64>; N] = core::array::from_fn(|i| ev[i]);
        sort_complex(&mut out);
        Ok(out)
    }

    fn symmetric_eigenvalues(a: &[[f64; N]; N]) -> Result<[f64; N], CheckError> {
        if a.iter().flatten().any(|v| !v.is_finite()) {
            return Err(CheckError::NonFinite);
        }
        let m = to_mat(a);
        let s = (m + m.transpose()) * 0.5;
        let e = SymmetricEigen::<f64, Const<N>>::try_new(s, f64::EPSILON, EIGEN_MAX_ITER)
            .ok_or(CheckError::EigenNotConverged)?;
        let mut out: [f64; N] = core::array::from_fn(|i| e.eigenvalues[i]);
        out.sort_unstable_by(|x, y| x.total_cmp(y));
        Ok(out)
    }
}

fn sort_complex<const N: usize>(v: &mut [Complex<f64>; N]) {
    v.sort_unstable_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
}

/// Eigenvalues of a real matrix, sorted by real part then imaginary part (nalgebra's Schur).
pub fn eigenvalues<const N: usize>(a: &[[f64; N]; N]) -> Result<[Complex<f64>; N], CheckError>
where
    Const<N>: Spectrum<N>,
{
    <Const<N> as Spectrum<N>>::eigenvalues(a)
}

/// Solves the Lyapunov equation `AᵀP + PA = −Q` for symmetric `P`.
///
/// Errors: [`CheckError::QNotSymmetricPositiveDefinite`] unless Q is symmetric (to 1e-12
/// relative) and positive definite; [`CheckError::NotHurwitz`] unless A is Hurwitz, decided
/// by Lyapunov's theorem (for Q ≻ 0 a solution P ≻ 0 exists iff A is Hurwitz).
///
/// Method (eigen-free, so it needs no bound on N): the Cayley transform
/// `A_d = (τI + A)(τI − A)⁻¹`, `Q_d = 2τ (τI − A)⁻ᵀ Q (τI − A)⁻¹` turns the equation into
/// the discrete one `P = A_dᵀ P A_d + Q_d`, whose series `P = Σ_k (A_dᵀ)^k Q_d A_d^k` converges
/// iff A is Hurwitz (the map s ↦ (τ+s)/(τ−s) sends the open left half plane into the unit
/// disc); the squared Smith iteration sums it by doubling. τ = ‖A‖_F/√N puts the spectrum's
/// scale near 1. The result is then checked: residual ≤ 1e-10 relative, and P ≻ 0 by Cholesky.
pub fn lyapunov<const N: usize>(a: &[[f64; N]; N], q: &[[f64; N]; N]) -> Result<[[f64; N]; N], CheckError> {
    if a.iter().chain(q.iter()).flatten().any(|v| !v.is_finite()) {
        return Err(CheckError::NonFinite);
    }
    let am = to_mat(a);
    let qm = to_mat(q);
    if N == 0 {
        return Ok(to_array(&qm));
    }
    let qn = qm.norm();
    if (qm - qm.transpose()).norm() > 1e-12 * qn || Cholesky::new(qm).is_none() {
        return Err(CheckError::QNotSymmetricPositiveDefinite);
    }
    let an = am.norm();
    if an == 0.0 {
        return Err(CheckError::NotHurwitz);
    }
    let tau = an / libm::sqrt(N as f64);
    let id = Mat::<N>::identity();
    let m = (id * tau - am).try_inverse().ok_or(CheckError::NotHurwitz)?;
    let mut ad = (id * tau + am) * m;
    let mut p = m.transpose() * qm * m * (2.0 * tau);
    let mut converged = false;
    // Each doubling squares A_d, so 64 of them cover spectral radii up to 1 − 1e-17.
    for _ in 0..64 {
        let inc = ad.transpose() * p * ad;
        p += inc;
        if p.iter().any(|v| !v.is_finite()) {
            return Err(CheckError::NotHurwitz);
        }
        // max-abs norms: Frobenius norms of diverging iterates overflow (∞ ≤ ∞ would pass)
        if inc.amax() <= f64::EPSILON * p.amax() {
            converged = true;
            break;
        }
        ad = ad * ad;
        if !(ad.amax() < 1e150) {
            return Err(CheckError::NotHurwitz);
        }
    }
    if !converged {
        return Err(CheckError::NotHurwitz);
    }
    let p = (p + p.transpose()) * 0.5;
    let residual = (am.transpose() * p + p * am + qm).amax() / (qm.amax() + 2.0 * am.amax() * p.amax());
    if !(residual <= 1e-10) {
        return Err(CheckError::NotConverged { residual });
    }
    if Cholesky::new(p).is_none() {
        return Err(CheckError::NotHurwitz);
    }
    Ok(to_array(&p))
}

/// Finite-difference step for a component of size `v` of a function computed with machine
/// epsilon `eps`: the power of two nearest above `b · max(1, |v|)`, b the power of two nearest
/// to ε^{1/5} (2^{-10} for f64, 2^{-5} for f32; see the module documentation).
pub(crate) fn fd_step(v: f64, eps: f64) -> f64 {
    let base = fd_base(eps);
    let scale = if libm::fabs(v) > 1.0 { libm::fabs(v) } else { 1.0 };
    let mut h = base;
    while h < scale * base && h.is_finite() {
        h *= 2.0;
    }
    h
}

/// The power of two nearest (geometrically) to ε^{1/5}.
fn fd_base(eps: f64) -> f64 {
    let target = libm::pow(eps, 0.2);
    let mut h = 1.0;
    while h > target * core::f64::consts::SQRT_2 {
        h *= 0.5;
    }
    h
}

/// `d/ds g(s)` at s = 0 by Richardson-extrapolated central differences with step `h`.
pub(crate) fn derivative<const N: usize>(g: impl Fn(f64) -> Result<[f64; N], CheckError>, h: f64) -> Result<[f64; N], CheckError> {
    let (p1, m1, p2, m2) = (g(h)?, g(-h)?, g(0.5 * h)?, g(-0.5 * h)?);
    Ok(core::array::from_fn(|i| {
        (8.0 * (p2[i] - m2[i]) - (p1[i] - m1[i])) / (6.0 * h)
    }))
}

/// Jacobian `∂f_i/∂x_j` of `f` at `x` by finite differences (rows i, columns j; see the
/// module documentation for the scheme and its accuracy).
pub fn jacobian<const N: usize, F>(f: F, x: &[f64; N]) -> Result<[[f64; N]; N], CheckError>
where
    F: Fn(&[f64; N]) -> Result<[f64; N], CheckError>,
{
    jacobian_with_precision(f, x, f64::EPSILON)
}

/// [`jacobian`] for a function whose values carry relative rounding `eps` (the step follows it).
pub(crate) fn jacobian_with_precision<const N: usize, F>(f: F, x: &[f64; N], eps: f64) -> Result<[[f64; N]; N], CheckError>
where
    F: Fn(&[f64; N]) -> Result<[f64; N], CheckError>,
{
    let mut jac = [[0.0; N]; N];
    for j in 0..N {
        let col = derivative(
            |s| {
                let mut y = *x;
                y[j] += s;
                f(&y)
            },
            fd_step(x[j], eps),
        )?;
        for i in 0..N {
            jac[i][j] = col[i];
        }
    }
    if jac.iter().flatten().any(|v| !v.is_finite()) {
        return Err(CheckError::NonFinite);
    }
    Ok(jac)
}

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

/// Coefficients `c_0..c_{N−1}` of the characteristic polynomial
/// `det(sI − A) = s^N + c_{N−1} s^{N−1} + … + c_0` (Faddeev–LeVerrier).
///
/// Unlike eigenvalues, the coefficients depend smoothly on A even at repeated eigenvalues
/// (Jordan blocks), so they are the well-conditioned way to compare spectra.
pub fn characteristic_polynomial<const N: usize>(a: &[[f64; N]; N]) -> [f64; N] {
    let am = to_mat(a);
    let mut c = [0.0; N];
    let mut mk = Mat::<N>::zeros();
    let mut ck = 1.0; // coefficient of s^{N−k+1}
    for k in 1..=N {
        mk = am * mk + Mat::<N>::identity() * ck;
        ck = -(am * mk).trace() / k as f64;
        c[N - k] = ck;
    }
    c
}

/// Coefficients of `Π (s − r_m)` for real roots, in the layout of [`characteristic_polynomial`].
pub fn polynomial_from_roots<const N: usize>(roots: &[f64; N]) -> [f64; N] {
    // c[k] = coefficient of s^k of the monic product so far, of degree d (s^d implicit).
    let mut c = [0.0; N];
    for (d, &r) in roots.iter().enumerate() {
        let old = |k: usize| {
            if k == d {
                1.0
            } else if k < d {
                c[k]
            } else {
                0.0
            }
        };
        let next: [f64; N] = core::array::from_fn(|k| {
            if k > d {
                0.0
            } else {
                let prev = if k == 0 { 0.0 } else { old(k - 1) };
                prev - r * old(k)
            }
        });
        c = next;
    }
    c
}

/// Lyapunov certificate for the ζ dynamics at the equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovCertificate<const N: usize> {
    /// The Q used (identity unless configured).
    pub q: [[f64; N]; N],
    /// P ≻ 0 with `A(x*)ᵀP + PA(x*) = −Q`.
    pub p: [[f64; N]; N],
    /// λ_min(Q).
    pub lambda_min_q: f64,
    /// λ_max(P).
    pub lambda_max_p: f64,
    /// `λ_min(Q)/λ_max(P)`: with constant A, `V = ζᵀPζ` obeys `V' ≤ −rate · V`.
    pub decay_rate: f64,
}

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

/// How one run of the sweep ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunVerdict {
    /// Inside the settling ball from its settling time to the end of the run.
    Converged,
    /// Ended outside the ball, but closer to x* than it started: a longer run may settle.
    NotSettledYet,
    /// Ended farther from x* than it started, or the state became non-finite.
    Diverged,
    /// The controller refused a state on the way (`try_control` failed or returned a
    /// non-finite input): the run left the domain where the law is defined.
    LeftDomain,
    /// The simulation settings are unusable.
    InvalidConfig,
}

impl RunVerdict {
    fn label(self) -> &'static str {
        match self {
            RunVerdict::Converged => "converged",
            RunVerdict::NotSettledYet => "not settled yet",
            RunVerdict::Diverged => "diverged",
            RunVerdict::LeftDomain => "left the domain",
            RunVerdict::InvalidConfig => "invalid settings",
        }
    }
}

/// One run of the sweep, in f64 whatever the system's scalar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunRecord<const N: usize> {
    /// Initial state.
    pub x0: [f64; N],
    /// How the run ended.
    pub verdict: RunVerdict,
    /// ‖x0 − x*‖.
    pub start_distance: f64,
    /// ‖x − x*‖ at the end of the run (at the last finite state for a failed run).
    pub final_distance: f64,
    /// Time at which the run ended.
    pub end_time: f64,
    /// Start of the final stay inside the settling ball, for a converged run.
    pub settling_time: Option<f64>,
}

/// How many runs a [`SweepReport`] lists one by one (the counts cover every run).
pub const LISTED_RUNS: usize = 32;

/// Closed-loop runs from a grid of initial states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepReport<const N: usize> {
    /// Lower corner of the box.
    pub lower: [f64; N],
    /// Upper corner of the box.
    pub upper: [f64; N],
    /// Grid points per axis.
    pub grid: usize,
    /// Runs made (grid^N).
    pub runs: usize,
    /// Runs that ended inside the settling ball.
    pub converged: usize,
    /// Runs that ended outside the ball but closer to x* than they started.
    pub not_settled: usize,
    /// Runs that ended farther from x* than they started, or whose state became non-finite.
    pub diverged: usize,
    /// Runs stopped because the controller refused a state (outside the law's domain).
    pub left_domain: usize,
    /// Runs that failed with a [`SimError`] (of any kind: a subset of the three above, plus
    /// invalid settings).
    pub failed: usize,
    /// The settling ball's radius `tol · (1 + ‖x*‖)`.
    pub radius: f64,
    /// Simulated time of each run.
    pub duration: f64,
    /// Whether `duration` was chosen from the slowest assigned rate (see [`CertifyOptions`]).
    pub duration_from_rates: bool,
    /// Whether that choice hit the cap of [`MAX_AUTO_STEPS`] integration steps.
    pub duration_capped: bool,
    /// Longest settling time among converged runs, with its initial state.
    pub worst_settling: Option<(f64, [f64; N])>,
    /// Largest final distance ‖x − x*‖ over all runs, with its initial state.
    pub worst_final_distance: (f64, [f64; N]),
    /// Largest |u| over all runs, with its initial state.
    pub peak_abs_u: (f64, [f64; N]),
    /// Initial states of a run that did not converge, if any (the first found).
    pub first_not_converged: Option<[f64; N]>,
    /// The error of the first failed run, if any.
    pub first_error: Option<SimError<N>>,
    /// The first [`LISTED_RUNS`] runs, in grid order (`records[..listed]` are valid).
    pub records: [RunRecord<N>; LISTED_RUNS],
    /// How many of `records` are valid: `min(runs, LISTED_RUNS)`.
    pub listed: usize,
}

impl<const N: usize> SweepReport<N> {
    /// Fraction of runs that converged.
    pub fn fraction_converged(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.converged as f64 / self.runs as f64
        }
    }
    /// Whether every run converged (and there was at least one).
    pub fn all_converged(&self) -> bool {
        self.runs > 0 && self.converged == self.runs
    }
    /// The runs listed one by one.
    pub fn listed_runs(&self) -> &[RunRecord<N>] {
        &self.records[..self.listed]
    }
}

/// An assigned eigenvalue −α_m/2 and the computed eigenvalue of the linearisation matched to
/// it (a minimum-cost assignment over all eigenvalues, not two independent sorts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchedEigenvalue {
    /// The value the design assigns (for Theorem 1, −α_m/2 in declaration order).
    pub assigned: f64,
    /// The eigenvalue of the finite-difference linearisation matched to it (NaN if none).
    pub computed: Complex<f64>,
    /// |computed − assigned|.
    pub error: f64,
    /// How many assigned values coincide with this one (to 1e-3 of the matrix scale): the
    /// size of the Jordan block a repeated gain gives.
    pub multiplicity: usize,
    /// The accepted error: `scale · η^{1/multiplicity}` (see [`Certificate::eigenvalue_precision`]).
    pub tolerance: f64,
}

impl MatchedEigenvalue {
    /// Whether the computed eigenvalue is within the tolerance of the assigned one.
    pub fn within(&self) -> bool {
        self.error <= self.tolerance
    }
}

/// One item a certificate checks; [`Failures`] holds those that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Item {
    /// x* is not an equilibrium of the closed loop (or the law refuses it).
    Equilibrium,
    /// A gain or rate is not > 0.
    Gains,
    /// The design's closed-loop identity (ζ' = A(x)ζ, Ψ' = AΨ, Φ' = −(α/2)Φ) is violated.
    Identity,
    /// An assigned eigenvalue is not matched within its tolerance.
    AssignedEigenvalues,
    /// A residual (unassigned) eigenvalue is not in the open left half plane.
    ResidualEigenvalues,
    /// No Lyapunov P ≻ 0 (the assigned matrix is not Hurwitz).
    Lyapunov,
    /// The storage function increases somewhere (S' > 0).
    StorageRate,
    /// A sweep run did not converge.
    Sweep,
}

impl Item {
    const ALL: [Item; 8] = [
        Item::Equilibrium,
        Item::Gains,
        Item::Identity,
        Item::AssignedEigenvalues,
        Item::ResidualEigenvalues,
        Item::Lyapunov,
        Item::StorageRate,
        Item::Sweep,
    ];
    /// Short name, for the verdict line.
    pub fn name(self) -> &'static str {
        match self {
            Item::Equilibrium => "equilibrium",
            Item::Gains => "gains",
            Item::Identity => "closed-loop identity",
            Item::AssignedEigenvalues => "assigned eigenvalues",
            Item::ResidualEigenvalues => "residual eigenvalues",
            Item::Lyapunov => "Lyapunov P",
            Item::StorageRate => "storage rate S' <= 0",
            Item::Sweep => "sweep",
        }
    }
}

/// The items of a certificate that failed (a set of [`Item`]s); empty means certified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Failures {
    bits: u16,
}

impl Failures {
    /// Adds `item` if `failed`.
    pub(crate) fn note(&mut self, item: Item, failed: bool) {
        if failed {
            self.bits |= 1 << item as u16;
        }
    }
    /// Whether `item` failed.
    pub fn contains(&self, item: Item) -> bool {
        self.bits & (1 << item as u16) != 0
    }
    /// Whether nothing failed.
    pub fn is_empty(&self) -> bool {
        self.bits == 0
    }
    /// The failed items, in a fixed order.
    pub fn iter(&self) -> impl Iterator<Item = Item> + '_ {
        Item::ALL.into_iter().filter(move |i| self.contains(*i))
    }
}

impl fmt::Display for Failures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, item) in self.iter().enumerate() {
            if k > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{}", item.name())?;
        }
        Ok(())
    }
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

/// `d/dt g(x(t))` at `x` along the vector field value `f` = x'(t), by Richardson differences
/// along f (step ≈ ε^{1/5}·max(1, ‖x‖) in state space, ε the scalar's), g evaluated in T.
pub(crate) fn rate_along<const N: usize, const M: usize, T: Scalar>(
    g: impl Fn(&[T; N]) -> [T; M],
    x: &[f64; N],
    f: &[f64; N],
) -> Result<[f64; M], CheckError> {
    let fnorm = norm(f);
    if fnorm == 0.0 {
        return Ok([0.0; M]);
    }
    let h = fd_step(norm(x), T::EPS) / fnorm;
    derivative(|s| Ok(widen(&g(&narrow(&core::array::from_fn(|i| x[i] + s * f[i]))))), h)
}

/// `max_i |d_i − e_i| / (1 + |d_i| + |e_i|)`: relative for large values, absolute near zero.
pub(crate) fn relative_residual<const M: usize>(d: &[f64; M], e: &[f64; M]) -> Result<f64, CheckError> {
    let mut worst = 0.0f64;
    for i in 0..M {
        let r = libm::fabs(d[i] - e[i]) / (1.0 + libm::fabs(d[i]) + libm::fabs(e[i]));
        if !r.is_finite() {
            return Err(CheckError::NonFinite);
        }
        worst = worst.max(r);
    }
    Ok(worst)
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

/// Cap on the integration steps of a run whose duration is chosen from the rates.
pub const MAX_AUTO_STEPS: f64 = 1e5;

/// Options of [`certify`] (and the other certificates): the box of initial states and how to
/// simulate from them, in the system's scalar T (f64 by default).
///
/// By default the duration of each run is chosen from the slowest assigned rate
/// σ = min_m α_m/2: long enough for `e^{−σt}` to shrink the largest start distance d₀ below
/// the settling radius r twice over, `t = 2 ln(max(d₀/r, e))/σ` (the factor 2 leaves room for
/// transients: Jordan blocks of equal gains, couplings), capped at [`MAX_AUTO_STEPS`] steps.
/// Setting a [`simulation`](Self::simulation) fixes its duration instead; call
/// [`duration_from_rates`](Self::duration_from_rates) afterwards to keep the choice automatic.
#[derive(Debug, Clone, Copy)]
pub struct CertifyOptions<const N: usize, I = Rk4, T = f64> {
    /// Lower corner of the box of initial states.
    pub lower: [T; N],
    /// Upper corner of the box of initial states.
    pub upper: [T; N],
    /// Grid points per axis (≥ 1; 1 means the box's centre): grid^N runs.
    pub grid: usize,
    /// How each run is simulated.
    pub simulation: Simulation<I, T>,
    /// Whether the run duration is chosen from the rates (see the type's documentation).
    pub auto_duration: bool,
    /// Settling ball `‖x − x*‖ ≤ tolerance · (1 + ‖x*‖)`.
    pub tolerance: f64,
    /// Accepted relative residual of the closed-loop identity, and the Jacobian accuracy η
    /// assumed for the eigenvalue tolerances: `1e3 · ε^{4/5}` by default (ε the scalar's
    /// machine epsilon; 3.1e-10 for f64, 2.9e-3 for f32), the finite differences' accuracy
    /// with a thousandfold margin.
    pub identity_tolerance: f64,
    /// Q of the Lyapunov equation (identity by default).
    pub q: [[f64; N]; N],
    /// Start of the equilibrium search for designs without `equilibrium()` (the box's centre
    /// by default).
    pub equilibrium_guess: Option<[T; N]>,
}

impl<const N: usize> CertifyOptions<N, Rk4> {
    /// A 3-point-per-axis grid over `[lower, upper]`, RK4 with dt = 1e-3 over a duration chosen
    /// from the rates, tolerance 1e-6, Q = I, for an f64 system ([`CertifyOptions::over`] for
    /// any scalar).
    pub fn new(lower: [f64; N], upper: [f64; N]) -> Self {
        Self::over(lower, upper)
    }
}

impl<const N: usize, T: Scalar> CertifyOptions<N, Rk4, T> {
    /// [`CertifyOptions::new`] in the scalar of the corners: `over([-1.0f32; 2], [1.0; 2])`
    /// certifies an f32 system. The settling tolerance is `max(1e-6, 1e4 · ε)` (1.2e-3 for
    /// f32, whose rounding alone moves an equilibrium by ~ε times the size of its terms).
    pub fn over(lower: [T; N], upper: [T; N]) -> Self {
        CertifyOptions {
            lower,
            upper,
            grid: 3,
            simulation: Simulation::<Rk4, T>::default().dt(T::narrow(1e-3)).duration(T::narrow(10.0)),
            auto_duration: true,
            tolerance: if 1e4 * T::EPS > 1e-6 { 1e4 * T::EPS } else { 1e-6 },
            identity_tolerance: 1e3 * libm::pow(T::EPS, 0.8),
            q: core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 })),
            equilibrium_guess: None,
        }
    }
}

impl<const N: usize, I: Integrator, T: Scalar> CertifyOptions<N, I, T> {
    /// Sets the grid points per axis.
    pub fn grid(mut self, k: usize) -> Self {
        self.grid = k;
        self
    }
    /// Sets the simulation used for the sweep, including its duration.
    pub fn simulation<J: Integrator>(self, simulation: Simulation<J, T>) -> CertifyOptions<N, J, T> {
        CertifyOptions {
            lower: self.lower,
            upper: self.upper,
            grid: self.grid,
            simulation,
            auto_duration: false,
            tolerance: self.tolerance,
            identity_tolerance: self.identity_tolerance,
            q: self.q,
            equilibrium_guess: self.equilibrium_guess,
        }
    }
    /// Chooses the run duration from the rates (the default; see the type's documentation).
    pub fn duration_from_rates(mut self) -> Self {
        self.auto_duration = true;
        self
    }
    /// Sets the relative settling tolerance.
    pub fn tolerance(mut self, tol: f64) -> Self {
        self.tolerance = tol;
        self
    }
    /// Sets the accepted identity residual and Jacobian accuracy η.
    pub fn identity_tolerance(mut self, tol: f64) -> Self {
        self.identity_tolerance = tol;
        self
    }
    /// Sets Q.
    pub fn q(mut self, q: [[f64; N]; N]) -> Self {
        self.q = q;
        self
    }
    /// Sets the start of the equilibrium search.
    pub fn equilibrium_guess(mut self, x: [T; N]) -> Self {
        self.equilibrium_guess = Some(x);
        self
    }

    /// Grid point number `idx` (0 ≤ idx < grid^N), first axis fastest.
    pub(crate) fn grid_point(&self, mut idx: usize) -> [T; N] {
        let k = self.grid.max(1);
        core::array::from_fn(|i| {
            let d = idx % k;
            idx /= k;
            let (lo, hi) = (self.lower[i].widen(), self.upper[i].widen());
            T::narrow(if k == 1 { 0.5 * (lo + hi) } else { lo + (hi - lo) * d as f64 / (k - 1) as f64 })
        })
    }

    /// grid^N.
    pub(crate) fn runs(&self) -> usize {
        self.grid.max(1).checked_pow(N as u32).unwrap_or(usize::MAX)
    }

    /// The box's centre, or the configured guess.
    pub(crate) fn guess(&self) -> [T; N] {
        self.equilibrium_guess
            .unwrap_or_else(|| core::array::from_fn(|i| T::narrow(0.5 * (self.lower[i].widen() + self.upper[i].widen()))))
    }

    /// Run duration and whether it was chosen from the rates and capped (type documentation).
    fn sweep_duration(&self, x_star: &[f64; N], slowest_rate: f64) -> (f64, bool, bool) {
        let fixed = self.simulation.get_duration().widen();
        if !(self.auto_duration && slowest_rate > 0.0 && slowest_rate.is_finite()) {
            return (fixed, false, false);
        }
        let radius = self.tolerance * (1.0 + norm(x_star));
        let d0 = (0..self.runs()).fold(0.0f64, |m, idx| m.max(crate::simulate::distance(&widen(&self.grid_point(idx)), x_star)));
        let ratio = d0 / radius;
        let ratio = if ratio > core::f64::consts::E { ratio } else { core::f64::consts::E };
        let t = 2.0 * libm::log(ratio) / slowest_rate;
        let cap = MAX_AUTO_STEPS * self.simulation.get_dt().widen();
        if t > cap {
            (cap, true, true)
        } else {
            (t, true, false)
        }
    }
}

/// Runs the closed loop from every grid point of `options` and classifies each run (the
/// sweep of every certificate). `observe` sees every sample of every run.
pub(crate) fn run_sweep<const N: usize, T, P, C, I, F>(
    plant: &P,
    controller: &C,
    x_star: &[T; N],
    options: &CertifyOptions<N, I, T>,
    slowest_rate: f64,
    mut observe: F,
) -> SweepReport<N>
where
    T: Scalar,
    P: Plant<N, T> + ?Sized,
    C: Controller<N, T> + ?Sized,
    I: Integrator,
    F: FnMut(&Sample<N, T>),
{
    let xs = widen(x_star);
    let (duration, duration_from_rates, duration_capped) = options.sweep_duration(&xs, slowest_rate);
    let runs = options.runs();
    let none = RunRecord { x0: xs, verdict: RunVerdict::InvalidConfig, start_distance: 0.0, final_distance: 0.0, end_time: 0.0, settling_time: None };
    let mut sweep = SweepReport {
        lower: widen(&options.lower),
        upper: widen(&options.upper),
        grid: options.grid.max(1),
        runs,
        converged: 0,
        not_settled: 0,
        diverged: 0,
        left_domain: 0,
        failed: 0,
        radius: options.tolerance * (1.0 + norm(&xs)),
        duration,
        duration_from_rates,
        duration_capped,
        worst_settling: None,
        worst_final_distance: (0.0, xs),
        peak_abs_u: (0.0, xs),
        first_not_converged: None,
        first_error: None,
        records: [none; LISTED_RUNS],
        listed: 0,
    };
    for idx in 0..runs {
        let x0_t = options.grid_point(idx);
        let x0 = widen(&x0_t);
        let mut settle = Settling::around_relative(*x_star, T::narrow(options.tolerance));
        sweep.radius = settle.radius().widen();
        let start_distance = crate::simulate::distance(&x0, &xs);
        let result = options.simulation.run_for(T::narrow(duration), plant, controller, x0_t, |s| {
            settle.observe(s);
            observe(s);
            core::ops::ControlFlow::Continue(())
        });
        let record = match result {
            Ok(out) => {
                if out.peak_abs_u.widen() > sweep.peak_abs_u.0 {
                    sweep.peak_abs_u = (out.peak_abs_u.widen(), x0);
                }
                let final_distance = settle.last_distance().widen();
                let settling_time = settle.settling_time().map(|t| t.widen());
                let verdict = match settling_time {
                    Some(_) => RunVerdict::Converged,
                    None if final_distance < start_distance => RunVerdict::NotSettledYet,
                    None => RunVerdict::Diverged,
                };
                RunRecord { x0, verdict, start_distance, final_distance, end_time: out.last.t.widen(), settling_time }
            }
            Err(e) => {
                sweep.failed += 1;
                let e = e.widen();
                if sweep.first_error.is_none() {
                    sweep.first_error = Some(e);
                }
                let verdict = match e.kind {
                    SimErrorKind::Control(_) | SimErrorKind::NonFiniteInput { .. } => RunVerdict::LeftDomain,
                    SimErrorKind::NonFiniteState { .. } | SimErrorKind::NonFiniteLawState { .. } => RunVerdict::Diverged,
                    SimErrorKind::InvalidConfig(_) | SimErrorKind::NonFiniteReference { .. } => RunVerdict::InvalidConfig,
                };
                let final_distance = crate::simulate::distance(&e.x, &xs);
                RunRecord { x0, verdict, start_distance, final_distance, end_time: e.t, settling_time: None }
            }
        };
        match record.verdict {
            RunVerdict::Converged => {
                sweep.converged += 1;
                let ts = record.settling_time.unwrap_or(0.0);
                if sweep.worst_settling.map_or(true, |(w, _)| ts > w) {
                    sweep.worst_settling = Some((ts, x0));
                }
            }
            RunVerdict::NotSettledYet => sweep.not_settled += 1,
            RunVerdict::Diverged => sweep.diverged += 1,
            RunVerdict::LeftDomain => sweep.left_domain += 1,
            RunVerdict::InvalidConfig => {}
        }
        if record.verdict != RunVerdict::Converged && sweep.first_not_converged.is_none() {
            sweep.first_not_converged = Some(x0);
        }
        if !(record.final_distance <= sweep.worst_final_distance.0) {
            sweep.worst_final_distance = (record.final_distance, x0);
        }
        if sweep.listed < LISTED_RUNS {
            sweep.records[sweep.listed] = record;
            sweep.listed += 1;
        }
    }
    sweep
}

/// Largest dimension [`assign`] handles with the Hungarian method (nalgebra's eigen-solvers
/// stop at 127 anyway).
const MAX_ASSIGN: usize = 128;

/// Minimum-cost assignment of K rows to distinct columns among N ≥ K (Hungarian method,
/// O(K²N)): `result[i]` is row i's column. Costs must be finite.
pub(crate) fn assign<const K: usize, const N: usize>(cost: impl Fn(usize, usize) -> f64) -> [usize; K] {
    let mut out = [0usize; K];
    if K == 0 || K > N || N >= MAX_ASSIGN {
        // Not reachable through the certificates (K ≤ N ≤ 127); greedy as a panic-free fallback.
        let mut taken = [false; MAX_ASSIGN];
        for (i, o) in out.iter_mut().enumerate() {
            let mut best = (f64::INFINITY, 0usize);
            for (j, t) in taken.iter().enumerate().take(N.min(MAX_ASSIGN)) {
                if !t && cost(i, j) < best.0 {
                    best = (cost(i, j), j);
                }
            }
            taken[best.1] = true;
            *o = best.1;
        }
        return out;
    }
    // Potentials u (rows) and v (columns), 1-based with a virtual column 0; p[j] = row on column j.
    let mut u = [0.0f64; MAX_ASSIGN + 1];
    let mut v = [0.0f64; MAX_ASSIGN + 1];
    let mut p = [0usize; MAX_ASSIGN + 1];
    let mut way = [0usize; MAX_ASSIGN + 1];
    for i in 1..=K {
        p[0] = i;
        let mut j0 = 0usize;
        let mut minv = [f64::INFINITY; MAX_ASSIGN + 1];
        let mut used = [false; MAX_ASSIGN + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0usize;
            for j in 1..=N {
                if !used[j] {
                    let cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=N {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if j0 == 0 || p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    for j in 1..=N {
        if p[j] != 0 {
            out[p[j] - 1] = j - 1;
        }
    }
    out
}

/// Matches each assigned value to a computed eigenvalue (minimum total distance) and sets
/// its Jordan-aware tolerance; also returns which computed eigenvalues were used.
pub(crate) fn match_assigned<const K: usize, const N: usize>(
    computed: &Result<[Complex<f64>; N], CheckError>,
    assigned: &[f64; K],
    scale: f64,
    eta: f64,
) -> ([MatchedEigenvalue; K], [bool; N]) {
    let mut used = [false; N];
    let multiplicity = |m: usize| assigned.iter().filter(|a| libm::fabs(**a - assigned[m]) <= 1e-3 * scale).count();
    let tolerance = |k: usize| scale * libm::pow(eta, 1.0 / k as f64);
    let nan = Complex::new(f64::NAN, f64::NAN);
    let mut out: [MatchedEigenvalue; K] = core::array::from_fn(|m| {
        let k = multiplicity(m);
        MatchedEigenvalue { assigned: assigned[m], computed: nan, error: f64::INFINITY, multiplicity: k, tolerance: tolerance(k) }
    });
    if let Ok(ev) = computed {
        let dist = |i: usize, j: usize| {
            let d = ev[j] - Complex::new(assigned[i], 0.0);
            let r = libm::sqrt(d.re * d.re + d.im * d.im);
            if r.is_finite() {
                r
            } else {
                f64::MAX
            }
        };
        let columns = assign::<K, N>(dist);
        for (m, &j) in columns.iter().enumerate() {
            used[j] = true;
            out[m].computed = ev[j];
            out[m].error = dist(m, j);
        }
    }
    (out, used)
}

/// max(1, max |a_ij|): the scale of a Jacobian, for absolute eigenvalue tolerances.
pub(crate) fn matrix_scale<const N: usize>(a: &Result<[[f64; N]; N], CheckError>) -> f64 {
    match a {
        Ok(a) => a.iter().flatten().fold(1.0f64, |m, v| m.max(libm::fabs(*v))),
        Err(_) => 1.0,
    }
}

/// Certifies a Theorem 1 closed loop: equilibrium, every gain > 0, ζ' = A(x)ζ over a grid,
/// each −α_m/2 matched to an eigenvalue of the linearisation, a Lyapunov P for A(x*) with its
/// decay rate, and a sweep of closed-loop runs from the grid with a duration chosen from the
/// slowest rate. [`Certificate::is_certified`] says whether everything passed; the printed
/// table ends with that verdict and the failing items.
///
/// The Lyapunov decay rate is exact for constant A (constant ϑ_m); when A depends on x it
/// certifies the linearisation at x* only. An f32 system is evaluated in f32, simulated in
/// f32, and checked in f64 (module documentation).
///
/// ```
/// use pi_runtime::check::{certify, CertifyOptions};
/// use pi_runtime::pi_system;
/// use pi_runtime::simulate::Simulation;
///
/// #[pi_system(state = [x1, x2], input = u, gains = alpha,
///     dynamics = [-x1.powi(3) + x2, (2.0 + x1.cos()) * u])]
/// pub struct Cubic { pub alpha: [f64; 2] }
///
/// let sys = Cubic { alpha: [2.0, 6.0] };
/// let cert = certify(
///     &sys,
///     &CertifyOptions::new([-1.0, -1.0], [1.0, 1.0])
///         .grid(3)
///         .simulation(Simulation::new().dt(1e-3).duration(15.0)),
/// );
/// assert_eq!(cert.equilibrium, [0.0, 0.0]);
/// assert!(cert.zeta.max < 1e-10);                      // ζ' = A(x)ζ holds
/// assert_eq!(cert.expected_eigenvalues, [-3.0, -1.0]); // −α_m/2
/// let ev = cert.eigenvalues.unwrap();
/// assert!((ev[0].re + 3.0).abs() < 1e-8 && (ev[1].re + 1.0).abs() < 1e-8);
/// assert!(cert.lyapunov.unwrap().decay_rate > 0.0);
/// assert_eq!(cert.sweep.converged, 9);
/// assert!(cert.is_certified(), "{cert}");
/// println!("{cert}"); // a table ending with the verdict
/// ```
pub fn certify<const N: usize, T, S, I>(system: &S, options: &CertifyOptions<N, I, T>) -> Certificate<N>
where
    T: Scalar,
    S: PiSystem<N, T> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
{
    certify_with(system, system, options)
}

/// [`certify`] with the input from a separate `controller`, e.g. the staged law
/// `system.law()`: `system` supplies the plant and the design's objects (x*, ζ, A(x)), and every
/// closed-loop quantity (u*, the linearisation, ζ' along the flow, the sweep) uses `controller`.
/// So the certificate says whether `controller` realises the system's design.
pub fn certify_with<const N: usize, T, S, C, I>(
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

/// P for `AᵀP + PA = −Q` with λ_min(Q), λ_max(P) and the decay rate of V = zᵀPz.
pub(crate) fn lyapunov_certificate<const N: usize>(
    a: &[[f64; N]; N],
    q: &[[f64; N]; N],
) -> Result<LyapunovCertificate<N>, CheckError>
where
    Const<N>: Spectrum<N>,
{
    lyapunov(a, q).and_then(|p| {
        let lq = <Const<N> as Spectrum<N>>::symmetric_eigenvalues(q)?;
        let lp = <Const<N> as Spectrum<N>>::symmetric_eigenvalues(&p)?;
        let (lambda_min_q, lambda_max_p) = (lq[0], lp[N - 1]);
        Ok(LyapunovCertificate { q: *q, p, lambda_min_q, lambda_max_p, decay_rate: lambda_min_q / lambda_max_p })
    })
}

/// A value printed with 6 decimals, without a sign when it rounds to zero (an exact −0 or a
/// −1e-16 of rounding is printed 0.000000).
pub(crate) struct Fixed(pub f64);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = if libm::fabs(self.0) < 5e-7 { 0.0 } else { self.0 };
        match f.width() {
            Some(w) => write!(f, "{v:>w$.6}"),
            None => write!(f, "{v:.6}"),
        }
    }
}

/// A value printed in scientific notation, 0 for an exact −0 or |v| < 1e-300.
pub(crate) struct Sci(pub f64, pub usize);

impl fmt::Display for Sci {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = if libm::fabs(self.0) < 1e-300 { 0.0 } else { self.0 };
        write!(f, "{v:.*e}", self.1)
    }
}

pub(crate) struct Vector<'a, const N: usize>(pub &'a [f64; N]);

impl<const N: usize> fmt::Display for Vector<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "(")?;
        for (i, v) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{}", Fixed(*v))?;
        }
        write!(f, ")")
    }
}

/// Width of the label column of the printed certificates.
pub(crate) const LABEL: usize = 34;

/// The matched-eigenvalue table (shared by the certificates).
pub(crate) fn write_matched(f: &mut fmt::Formatter<'_>, matched: &[MatchedEigenvalue], label: &str) -> fmt::Result {
    writeln!(f, "  {:>4}  {:>12}  {:>26}  {:>10}  {:>10}", "m", label, "matched eigenvalue", "|error|", "tolerance")?;
    for (m, e) in matched.iter().enumerate() {
        writeln!(
            f,
            "  {:>4}  {:>12}  {:>12} {:>+12.6}i  {:>10}  {:>10}{}",
            m + 1,
            Fixed(e.assigned),
            Fixed(e.computed.re),
            e.computed.im + 0.0,
            Pad(Sci(e.error, 2)),
            Pad(Sci(e.tolerance, 2)),
            if e.within() { "" } else { "  <- off" }
        )?;
    }
    Ok(())
}

/// The sweep section (shared by the certificates).
pub(crate) fn write_sweep<const N: usize>(f: &mut fmt::Formatter<'_>, s: &SweepReport<N>) -> fmt::Result {
    let w = LABEL;
    writeln!(f, "sweep over {} .. {}:", Vector(&s.lower), Vector(&s.upper))?;
    let how = match (s.duration_from_rates, s.duration_capped) {
        (true, false) => " (from the slowest rate)",
        (true, true) => " (from the slowest rate, capped)",
        _ => "",
    };
    writeln!(f, "{:<w$}{}^{N} = {} runs of {:.4} time units{how}", "  grid", s.grid, s.runs, s.duration)?;
    writeln!(
        f,
        "{:<w$}{}/{} ({:.1} %); {} not settled yet, {} diverged, {} left the domain",
        "  converged",
        s.converged,
        s.runs,
        100.0 * s.fraction_converged(),
        s.not_settled,
        s.diverged,
        s.left_domain
    )?;
    writeln!(f, "{:<w$}{}", "  settling radius |x - x*|", Sci(s.radius, 3))?;
    writeln!(f, "  {:>4}  {:<40} {:<16} {:>11} {:>11} {:>10}", "run", "x0", "verdict", "|x0 - x*|", "final dist", "settled at")?;
    for (k, r) in s.listed_runs().iter().enumerate() {
        let settled = match r.settling_time {
            Some(t) => Fixed(t).to_short(),
            None => ShortStr::dash(),
        };
        writeln!(
            f,
            "  {:>4}  {:<40} {:<16} {:>11} {:>11} {:>10}",
            k + 1,
            Pad(Vector(&r.x0)),
            r.verdict.label(),
            Pad(Sci(r.start_distance, 3)),
            Pad(Sci(r.final_distance, 3)),
            settled
        )?;
    }
    if s.runs > s.listed {
        writeln!(f, "  ... {} more runs (counted above)", s.runs - s.listed)?;
    }
    match s.worst_settling {
        Some((t, x0)) => writeln!(f, "{:<w$}{t:.4} from {}", "  worst settling time", Vector(&x0))?,
        None => writeln!(f, "{:<w$}-", "  worst settling time")?,
    }
    writeln!(f, "{:<w$}{} from {}", "  worst final distance", Sci(s.worst_final_distance.0, 3), Vector(&s.worst_final_distance.1))?;
    writeln!(f, "{:<w$}{} from {}", "  peak |u|", Sci(s.peak_abs_u.0, 4), Vector(&s.peak_abs_u.1))?;
    if let Some(e) = &s.first_error {
        writeln!(f, "{:<w$}{e}", "  first error")?;
    }
    Ok(())
}

/// Formats a value into a fixed stack buffer so it can be padded like a string (no allocation).
pub(crate) struct ShortStr {
    buf: [u8; 96],
    len: usize,
}

impl ShortStr {
    fn dash() -> Self {
        let mut s = ShortStr { buf: [0; 96], len: 1 };
        s.buf[0] = b'-';
        s
    }
    fn of(v: impl fmt::Display) -> Self {
        use fmt::Write;
        let mut s = ShortStr { buf: [0; 96], len: 0 };
        let _ = write!(s, "{v}");
        s
    }
    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.buf[..self.len]).unwrap_or("?")
    }
}

impl fmt::Write for ShortStr {
    fn write_str(&mut self, text: &str) -> fmt::Result {
        // Truncates at a character boundary rather than failing.
        for ch in text.chars() {
            let mut tmp = [0u8; 4];
            let bytes = ch.encode_utf8(&mut tmp).as_bytes();
            if self.len + bytes.len() > self.buf.len() {
                return Ok(());
            }
            self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
            self.len += bytes.len();
        }
        Ok(())
    }
}

impl fmt::Display for ShortStr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.as_str())
    }
}

impl Fixed {
    fn to_short(&self) -> ShortStr {
        ShortStr::of(Fixed(self.0))
    }
}

/// Pads a Display value (written through [`ShortStr`]).
pub(crate) struct Pad<D>(pub D);

impl<D: fmt::Display> fmt::Display for Pad<D> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        ShortStr::of(&self.0).fmt(f)
    }
}

/// The verdict line (shared by the certificates).
pub(crate) fn write_verdict(f: &mut fmt::Formatter<'_>, failures: &Failures, details: impl fmt::Display) -> fmt::Result {
    writeln!(f, "{:-<78}", "")?;
    if failures.is_empty() {
        writeln!(f, "verdict: CERTIFIED")
    } else {
        writeln!(f, "verdict: NOT certified: {details}")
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

/// "sweep (converged 3/9: 2 not settled yet, …)".
pub(crate) fn write_sweep_failure<const N: usize>(f: &mut fmt::Formatter<'_>, s: &SweepReport<N>) -> fmt::Result {
    write!(
        f,
        "sweep (converged {}/{}: {} not settled yet, {} diverged, {} left the domain)",
        s.converged, s.runs, s.not_settled, s.diverged, s.left_domain
    )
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_from_roots_expands_products() {
        // (s+1)(s+2)(s+3) = s³ + 6s² + 11s + 6
        assert_eq!(polynomial_from_roots(&[-1.0, -2.0, -3.0]), [6.0, 11.0, 6.0]);
        assert_eq!(polynomial_from_roots(&[2.0]), [-2.0]);
    }

    #[test]
    fn the_assignment_is_the_cheapest_of_all_permutations() {
        // Brute force over all 5! permutations of pseudo-random 5×5 costs, and a 3×5 case.
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..50 {
            let c: [[f64; 5]; 5] = core::array::from_fn(|_| core::array::from_fn(|_| rand()));
            let best = assign::<5, 5>(|i, j| c[i][j]);
            let total = |p: &[usize]| p.iter().enumerate().map(|(i, &j)| c[i][j]).sum::<f64>();
            let mut min = f64::INFINITY;
            permutations(&mut [0, 1, 2, 3, 4], 0, &mut |p| min = min.min(total(p)));
            assert!((total(&best) - min).abs() < 1e-12, "{best:?}");
            let mut seen = [false; 5];
            best.iter().for_each(|&j| seen[j] = true);
            assert!(seen.iter().all(|s| *s));
            let rect = assign::<3, 5>(|i, j| c[i][j]);
            let mut min3 = f64::INFINITY;
            permutations(&mut [0, 1, 2, 3, 4], 0, &mut |p| min3 = min3.min(total(&p[..3])));
            assert!((total(&rect) - min3).abs() < 1e-12);
        }
    }

    fn permutations(v: &mut [usize; 5], k: usize, f: &mut impl FnMut(&[usize])) {
        if k == v.len() {
            f(v);
            return;
        }
        for i in k..v.len() {
            v.swap(k, i);
            permutations(v, k + 1, f);
            v.swap(k, i);
        }
    }

    #[test]
    fn two_sorts_would_mismatch_but_the_assignment_does_not() {
        // Computed eigenvalues in any order are matched to −α_m/2 in declaration order.
        let computed = Ok([Complex::new(-4.0, 0.0), Complex::new(-1.0, 0.0), Complex::new(-2.0, 0.0)]);
        let (m, used) = match_assigned(&computed, &[-1.0, -4.0, -2.0], 4.0, 1e-10);
        assert_eq!([m[0].computed.re, m[1].computed.re, m[2].computed.re], [-1.0, -4.0, -2.0]);
        assert!(used.iter().all(|u| *u) && m.iter().all(|e| e.error == 0.0 && e.multiplicity == 1));
        // A repeated value gets the Jordan tolerance scale·η^{1/k}.
        let (m, _) = match_assigned(&computed, &[-1.0, -1.0], 4.0, 1e-9);
        assert_eq!(m[0].multiplicity, 2);
        assert!((m[0].tolerance - 4.0 * 1e-9f64.sqrt()).abs() < 1e-15);
    }

    #[cfg(feature = "std")]
    #[test]
    fn printed_zeros_are_clean() {
        use std::format;
        assert_eq!(format!("{}", Fixed(-0.0)), "0.000000");
        assert_eq!(format!("{}", Fixed(-1.3e-16)), "0.000000");
        assert_eq!(format!("{}", Fixed(-2.5)), "-2.500000");
        assert_eq!(format!("{}", Sci(-0.0, 2)), "0.00e0");
        assert_eq!(format!("{}", Sci(-1e-310, 2)), "0.00e0");
        assert_eq!(format!("{}", Sci(-1.3e-16, 2)), "-1.30e-16");
    }

    #[test]
    fn characteristic_polynomial_of_a_companion_matrix() {
        // companion of s³ + 6s² + 11s + 6
        let a = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-6.0, -11.0, -6.0]];
        let c = characteristic_polynomial(&a);
        for (x, y) in c.iter().zip([6.0, 11.0, 6.0]) {
            assert!((x - y).abs() < 1e-12, "{c:?}");
        }
    }
}
