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
use crate::simulate::{norm, Settling, SimError, Simulation};
use crate::{ControlError, Controller, PiSystem, Plant};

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

fn to_mat<const N: usize>(a: &[[f64; N]; N]) -> Mat<N> {
    Mat::<N>::from_fn(|i, j| a[i][j])
}

fn to_array<const N: usize>(m: &Mat<N>) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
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

/// Finite-difference step for a component of size `v`: the power of two nearest above
/// `2^{-10} · max(1, |v|)` (2^{-10} ≈ ε^{1/5}; see the module documentation).
fn fd_step(v: f64) -> f64 {
    let scale = if libm::fabs(v) > 1.0 { libm::fabs(v) } else { 1.0 };
    let mut h = 1.0 / 1024.0;
    while h < scale / 1024.0 && h.is_finite() {
        h *= 2.0;
    }
    h
}

/// `d/ds g(s)` at s = 0 by Richardson-extrapolated central differences with step `h`.
fn derivative<const N: usize>(g: impl Fn(f64) -> Result<[f64; N], CheckError>, h: f64) -> Result<[f64; N], CheckError> {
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
    let mut jac = [[0.0; N]; N];
    for j in 0..N {
        let col = derivative(
            |s| {
                let mut y = *x;
                y[j] += s;
                f(&y)
            },
            fd_step(x[j]),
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
pub fn closed_loop<const N: usize, P, C>(plant: &P, controller: &C, x: &[f64; N]) -> Result<[f64; N], CheckError>
where
    P: Plant<N> + ?Sized,
    C: Controller<N> + ?Sized,
{
    let u = controller.try_control(x)?;
    Ok(plant.dynamics(x, u))
}

/// Jacobian at `x` of the closed loop `x ↦ f(x, k(x))` (central differences).
pub fn linearize<const N: usize, P, C>(plant: &P, controller: &C, x: &[f64; N]) -> Result<[[f64; N]; N], CheckError>
where
    P: Plant<N> + ?Sized,
    C: Controller<N> + ?Sized,
{
    jacobian(|y: &[f64; N]| closed_loop(plant, controller, y), x)
}

/// Eigenvalues of the closed-loop linearisation at `x`, sorted by real part.
/// For a Theorem 1 controller at the equilibrium they are the `−α_m/2`.
pub fn closed_loop_eigenvalues<const N: usize, P, C>(
    plant: &P,
    controller: &C,
    x: &[f64; N],
) -> Result<[Complex<f64>; N], CheckError>
where
    P: Plant<N> + ?Sized,
    C: Controller<N> + ?Sized,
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
    /// Runs that failed with a [`SimError`].
    pub failed: usize,
    /// The settling ball's radius `tol · (1 + ‖x*‖)`.
    pub radius: f64,
    /// Simulated time of each run.
    pub duration: f64,
    /// Longest settling time among converged runs, with its initial state.
    pub worst_settling: Option<(f64, [f64; N])>,
    /// Largest |u| over all runs, with its initial state.
    pub peak_abs_u: (f64, [f64; N]),
    /// Initial states of a run that did not converge, if any (the first found).
    pub first_not_converged: Option<[f64; N]>,
    /// The error of the first failed run, if any.
    pub first_error: Option<SimError<N>>,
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
}

/// Everything [`certify`] found, in one value. `Display` prints it as a table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate<const N: usize> {
    /// x*, where ζ = 0.
    pub equilibrium: [f64; N],
    /// u(x*).
    pub u_at_equilibrium: Result<f64, ControlError>,
    /// ‖f(x*, u(x*))‖_∞: zero when x* really is an equilibrium of the closed loop.
    pub equilibrium_residual: f64,
    /// ζ' = A(x)ζ checked over the grid.
    pub zeta: ZetaResidual<N>,
    /// A(x*).
    pub a_star: [[f64; N]; N],
    /// Closed-loop linearisation at x*.
    pub jacobian: Result<[[f64; N]; N], CheckError>,
    /// Its eigenvalues, sorted by real part.
    pub eigenvalues: Result<[Complex<f64>; N], CheckError>,
    /// The theory's eigenvalues −α_m/2 (the diagonal of A(x*)), ascending.
    pub expected_eigenvalues: [f64; N],
    /// Largest |λ_i − expected_i| after sorting. A repeated eigenvalue of a k×k Jordan block
    /// moves like (perturbation)^{1/k}, so with equal gains this is ≈1e-5..1e-4 even when
    /// all is right; `charpoly_error` is the well-conditioned comparison.
    pub eigenvalue_error: f64,
    /// Largest `|c_k − ĉ_k| / (1 + |ĉ_k|)` between the characteristic polynomial of the
    /// linearisation and `Π (s + α_m/2)`.
    pub charpoly_error: f64,
    /// Lyapunov certificate for A(x*).
    pub lyapunov: Result<LyapunovCertificate<N>, CheckError>,
    /// Initial-state sweep.
    pub sweep: SweepReport<N>,
}

/// Residual of ζ' = A(x)ζ at one state.
///
/// `ζ'` is obtained by the chain rule, `(∂ζ/∂x) · f(x, u(x))`, as a finite-difference
/// derivative of ζ along the closed-loop vector field (module documentation). Returned: `max_i |ζ'_i − (Aζ)_i| / s_i` with the
/// scale `s_i = 1 + |ζ'_i| + |(Aζ)_i|`: relative for large values, absolute near zero.
pub fn zeta_residual<const N: usize, S>(system: &S, x: &[f64; N]) -> Result<f64, CheckError>
where
    S: PiSystem<N> + ?Sized,
{
    let f = closed_loop(system, system, x)?;
    let fnorm = norm(&f);
    let a = system.zeta_matrix(x);
    let z = system.zeta(x);
    let az: [f64; N] = core::array::from_fn(|i| (0..N).map(|j| a[i][j] * z[j]).sum());
    let dz: [f64; N] = if fnorm == 0.0 {
        [0.0; N]
    } else {
        // Step along f of length ≈ 2^{-10}·max(1, ‖x‖) in state space.
        let h = fd_step(norm(x)) / fnorm;
        derivative(|s| Ok(system.zeta(&core::array::from_fn(|i| x[i] + s * f[i]))), h)?
    };
    let mut worst = 0.0f64;
    for i in 0..N {
        let r = libm::fabs(dz[i] - az[i]) / (1.0 + libm::fabs(dz[i]) + libm::fabs(az[i]));
        if !r.is_finite() {
            return Err(CheckError::NonFinite);
        }
        worst = worst.max(r);
    }
    Ok(worst)
}

/// Options of [`certify`]: the box of initial states and how to simulate from them.
#[derive(Debug, Clone, Copy)]
pub struct CertifyOptions<const N: usize, I = Rk4> {
    /// Lower corner of the box of initial states.
    pub lower: [f64; N],
    /// Upper corner of the box of initial states.
    pub upper: [f64; N],
    /// Grid points per axis (≥ 1; 1 means the box's centre): grid^N runs.
    pub grid: usize,
    /// How each run is simulated.
    pub simulation: Simulation<I>,
    /// Settling ball `‖x − x*‖ ≤ tolerance · (1 + ‖x*‖)`.
    pub tolerance: f64,
    /// Q of the Lyapunov equation (identity by default).
    pub q: [[f64; N]; N],
}

impl<const N: usize> CertifyOptions<N, Rk4> {
    /// A 3-point-per-axis grid over `[lower, upper]`, RK4 with dt = 1e-3 over 10 time units,
    /// tolerance 1e-6, Q = I.
    pub fn new(lower: [f64; N], upper: [f64; N]) -> Self {
        CertifyOptions {
            lower,
            upper,
            grid: 3,
            simulation: Simulation::new().dt(1e-3).duration(10.0),
            tolerance: 1e-6,
            q: core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 })),
        }
    }
}

impl<const N: usize, I: Integrator> CertifyOptions<N, I> {
    /// Sets the grid points per axis.
    pub fn grid(mut self, k: usize) -> Self {
        self.grid = k;
        self
    }
    /// Sets the simulation used for the sweep.
    pub fn simulation<J: Integrator>(self, simulation: Simulation<J>) -> CertifyOptions<N, J> {
        CertifyOptions {
            lower: self.lower,
            upper: self.upper,
            grid: self.grid,
            simulation,
            tolerance: self.tolerance,
            q: self.q,
        }
    }
    /// Sets the relative settling tolerance.
    pub fn tolerance(mut self, tol: f64) -> Self {
        self.tolerance = tol;
        self
    }
    /// Sets Q.
    pub fn q(mut self, q: [[f64; N]; N]) -> Self {
        self.q = q;
        self
    }

    /// Grid point number `idx` (0 ≤ idx < grid^N), first axis fastest.
    fn grid_point(&self, mut idx: usize) -> [f64; N] {
        let k = self.grid.max(1);
        core::array::from_fn(|i| {
            let d = idx % k;
            idx /= k;
            if k == 1 {
                0.5 * (self.lower[i] + self.upper[i])
            } else {
                self.lower[i] + (self.upper[i] - self.lower[i]) * d as f64 / (k - 1) as f64
            }
        })
    }
}

/// Certifies a Theorem 1 closed loop: equilibrium, ζ' = A(x)ζ over a grid, linearisation
/// eigenvalues against −α_m/2, a Lyapunov P for A(x*) with its decay rate, and a sweep of
/// closed-loop runs from the grid.
///
/// The Lyapunov decay rate is exact for constant A (constant ϑ_m); when A depends on x it
/// certifies the linearisation at x* only.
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
/// println!("{cert}"); // a table
/// ```
pub fn certify<const N: usize, S, I>(system: &S, options: &CertifyOptions<N, I>) -> Certificate<N>
where
    S: PiSystem<N> + ?Sized,
    I: Integrator,
    Const<N>: Spectrum<N>,
{
    let x_star = system.equilibrium();
    let u_star = system.try_control(&x_star);
    let equilibrium_residual = match u_star {
        Ok(u) => system
            .dynamics(&x_star, u)
            .iter()
            .fold(0.0f64, |m, v| m.max(libm::fabs(*v))),
        Err(_) => f64::INFINITY,
    };
    let a_star = system.zeta_matrix(&x_star);
    let mut expected: [f64; N] = core::array::from_fn(|i| a_star[i][i]);
    expected.sort_unstable_by(|x, y| x.total_cmp(y));

    let jac = linearize(system, system, &x_star);
    let eigenvalues = jac.and_then(|j| eigenvalues(&j));
    let eigenvalue_error = match &eigenvalues {
        Ok(ev) => (0..N).fold(0.0f64, |m, i| {
            let d = ev[i] - Complex::new(expected[i], 0.0);
            m.max(libm::sqrt(d.re * d.re + d.im * d.im))
        }),
        Err(_) => f64::INFINITY,
    };
    let charpoly_error = match &jac {
        Ok(j) => {
            let c = characteristic_polynomial(j);
            let c_hat = polynomial_from_roots(&expected);
            (0..N).fold(0.0f64, |m, k| {
                m.max(libm::fabs(c[k] - c_hat[k]) / (1.0 + libm::fabs(c_hat[k])))
            })
        }
        Err(_) => f64::INFINITY,
    };

    let lyap = lyapunov(&a_star, &options.q).and_then(|p| {
        let lq = <Const<N> as Spectrum<N>>::symmetric_eigenvalues(&options.q)?;
        let lp = <Const<N> as Spectrum<N>>::symmetric_eigenvalues(&p)?;
        let (lambda_min_q, lambda_max_p) = (lq[0], lp[N - 1]);
        Ok(LyapunovCertificate {
            q: options.q,
            p,
            lambda_min_q,
            lambda_max_p,
            decay_rate: lambda_min_q / lambda_max_p,
        })
    });

    let k = options.grid.max(1);
    let runs = k.checked_pow(N as u32).unwrap_or(usize::MAX);
    let mut zeta = ZetaResidual {
        max: 0.0,
        at: x_star,
        samples: 0,
        skipped: 0,
    };
    let mut sweep = SweepReport {
        lower: options.lower,
        upper: options.upper,
        grid: k,
        runs,
        converged: 0,
        failed: 0,
        radius: 0.0,
        duration: options.simulation.get_duration(),
        worst_settling: None,
        peak_abs_u: (0.0, x_star),
        first_not_converged: None,
        first_error: None,
    };
    // x* itself is part of the residual sample (ζ = 0 there, a corner case worth checking).
    for idx in 0..=runs {
        let x0 = if idx == runs { x_star } else { options.grid_point(idx) };
        match zeta_residual(system, &x0) {
            Ok(r) => {
                zeta.samples += 1;
                if r > zeta.max || (zeta.samples == 1) {
                    zeta.max = zeta.max.max(r);
                    zeta.at = x0;
                }
            }
            Err(_) => zeta.skipped += 1,
        }
        if idx == runs {
            break;
        }
        let mut settle = Settling::relative(x_star, options.tolerance);
        sweep.radius = settle.radius();
        match options.simulation.run(system, system, x0, |s| settle.observe(s)) {
            Ok(out) => {
                if out.peak_abs_u > sweep.peak_abs_u.0 {
                    sweep.peak_abs_u = (out.peak_abs_u, x0);
                }
                match settle.settling_time() {
                    Some(ts) => {
                        sweep.converged += 1;
                        if sweep.worst_settling.map_or(true, |(w, _)| ts > w) {
                            sweep.worst_settling = Some((ts, x0));
                        }
                    }
                    None => {
                        if sweep.first_not_converged.is_none() {
                            sweep.first_not_converged = Some(x0);
                        }
                    }
                }
            }
            Err(e) => {
                sweep.failed += 1;
                if sweep.first_error.is_none() {
                    sweep.first_error = Some(e);
                }
                if sweep.first_not_converged.is_none() {
                    sweep.first_not_converged = Some(x0);
                }
            }
        }
    }
    Certificate {
        equilibrium: x_star,
        u_at_equilibrium: u_star,
        equilibrium_residual,
        zeta,
        a_star,
        jacobian: jac,
        eigenvalues,
        expected_eigenvalues: expected,
        eigenvalue_error,
        charpoly_error,
        lyapunov: lyap,
        sweep,
    }
}

struct Vector<'a, const N: usize>(&'a [f64; N]);

impl<const N: usize> fmt::Display for Vector<'_, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "(")?;
        for (i, v) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{:.6}", v + 0.0)?; // + 0.0 turns −0 into 0
        }
        write!(f, ")")
    }
}

impl<const N: usize> fmt::Display for Certificate<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = 34;
        writeln!(f, "P&I closed-loop certificate (N = {N})")?;
        writeln!(f, "{:-<78}", "")?;
        writeln!(f, "{:<w$}{}", "equilibrium x*", Vector(&self.equilibrium))?;
        match self.u_at_equilibrium {
            Ok(u) => writeln!(f, "{:<w$}{:.6e}", "u(x*)", u + 0.0)?,
            Err(e) => writeln!(f, "{:<w$}error: {e}", "u(x*)")?,
        }
        writeln!(f, "{:<w$}{:.3e}", "|f(x*, u(x*))|_inf", self.equilibrium_residual)?;
        writeln!(
            f,
            "{:<w$}{:.3e} at {} ({} states, {} skipped)",
            "max residual zeta' = A(x) zeta",
            self.zeta.max,
            Vector(&self.zeta.at),
            self.zeta.samples,
            self.zeta.skipped
        )?;
        writeln!(f, "linearisation at x*:")?;
        writeln!(
            f,
            "  {:>4}  {:>26}  {:>14}",
            "m", "eigenvalue (finite diff.)", "-alpha_m/2"
        )?;
        for m in 0..N {
            match &self.eigenvalues {
                Ok(ev) => {
                    let e = ev[m];
                    writeln!(
                        f,
                        "  {:>4}  {:>12.6} {:>+12.6}i  {:>14.6}",
                        m + 1,
                        e.re,
                        e.im,
                        self.expected_eigenvalues[m]
                    )?
                }
                Err(err) => writeln!(f, "  {:>4}  {:>26}  {:>14.6}", m + 1, err, self.expected_eigenvalues[m])?,
            }
        }
        writeln!(f, "{:<w$}{:.3e}", "  max |eigenvalue error|", self.eigenvalue_error)?;
        writeln!(f, "{:<w$}{:.3e}", "  char. polynomial rel. error", self.charpoly_error)?;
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
        let s = &self.sweep;
        writeln!(f, "sweep over {} .. {}:", Vector(&s.lower), Vector(&s.upper))?;
        writeln!(
            f,
            "{:<w$}{}^{N} = {} runs of {} time units",
            "  grid", s.grid, s.runs, s.duration
        )?;
        writeln!(
            f,
            "{:<w$}{}/{} ({:.1} %), {} failed",
            "  converged",
            s.converged,
            s.runs,
            100.0 * s.fraction_converged(),
            s.failed
        )?;
        writeln!(f, "{:<w$}{:.3e}", "  settling radius |x - x*|", s.radius)?;
        match s.worst_settling {
            Some((t, x0)) => writeln!(f, "{:<w$}{t:.4} from {}", "  worst settling time", Vector(&x0))?,
            None => writeln!(f, "{:<w$}-", "  worst settling time")?,
        }
        writeln!(
            f,
            "{:<w$}{:.4e} from {}",
            "  peak |u|",
            s.peak_abs_u.0,
            Vector(&s.peak_abs_u.1)
        )?;
        if let Some(x0) = s.first_not_converged {
            writeln!(f, "{:<w$}{}", "  first non-converged start", Vector(&x0))?;
        }
        if let Some(e) = &s.first_error {
            writeln!(f, "{:<w$}{e}", "  first error")?;
        }
        Ok(())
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
    fn characteristic_polynomial_of_a_companion_matrix() {
        // companion of s³ + 6s² + 11s + 6
        let a = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-6.0, -11.0, -6.0]];
        let c = characteristic_polynomial(&a);
        for (x, y) in c.iter().zip([6.0, 11.0, 6.0]) {
            assert!((x - y).abs() < 1e-12, "{c:?}");
        }
    }
}
