//! Linear algebra of the certificates: eigenvalues (nalgebra's Schur decomposition), the
//! Lyapunov equation, characteristic polynomials, and the matching of computed eigenvalues to
//! the values a design assigns.

use nalgebra::allocator::Allocator;
use nalgebra::{Cholesky, Complex, Const, DefaultAllocator, DimDiff, DimSub, SMatrix, Schur, SymmetricEigen, U1};

use super::CheckError;
use crate::scalar::widen;
use crate::Scalar;

type Mat<const N: usize> = SMatrix<f64, N, N>;

pub(crate) fn to_mat<const N: usize>(a: &[[f64; N]; N]) -> Mat<N> {
    Mat::<N>::from_fn(|i, j| a[i][j])
}

fn to_array<const N: usize>(m: &Mat<N>) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

/// `A v`.
pub(crate) fn mat_vec<const N: usize, const M: usize>(a: &[[f64; M]; N], v: &[f64; M]) -> [f64; N] {
    core::array::from_fn(|i| (0..M).map(|j| a[i][j] * v[j]).sum())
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

/// Eigenvalues of a real matrix, sorted by real part then imaginary part (nalgebra's Schur of
/// the balanced matrix, see `balance`).
pub fn eigenvalues<const N: usize>(a: &[[f64; N]; N]) -> Result<[Complex<f64>; N], CheckError>
where
    Const<N>: Spectrum<N>,
{
    <Const<N> as Spectrum<N>>::eigenvalues(&balance(a).0)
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
pub(crate) fn polynomial_from_roots<const N: usize>(roots: &[f64; N]) -> [f64; N] {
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

/// An assigned eigenvalue −α_m/2 and the computed eigenvalue of the linearisation matched to
/// it (a minimum-cost assignment over all eigenvalues, not two independent sorts), with the
/// tolerance that follows from the Jacobian's estimated error δ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchedEigenvalue {
    /// The value the design assigns (for Theorem 1, −α_m/2 in declaration order).
    pub assigned: f64,
    /// The eigenvalue of the finite-difference linearisation matched to it (NaN if none).
    pub computed: Complex<f64>,
    /// |computed − assigned|.
    pub error: f64,
    /// How many assigned values equal this one: the size of the Jordan block equal gains give.
    pub multiplicity: usize,
    /// The condition number `‖x‖‖y‖/|yᴴx|` of the computed eigenvalue (right and left
    /// eigenvectors), for a simple one.
    pub condition: f64,
    /// The accepted error: 8.0 (a safety factor) times the first-order change `|y|ᵀE|x|/|yᴴx|` the Jacobian's entry
    /// errors E can cause plus a bound on the second-order one (`Σ_j κκ_j δ²/|λ − λ_j|`), for a simple value; `2(δ·s^{k−1})^{1/k}` for a k-fold one (δ = ‖E‖_F,
    /// s = ‖J − λI‖_F: a k×k Jordan block turns a perturbation δ into ~δ^{1/k}).
    pub tolerance: f64,
    /// Whether the tolerance is clearly below what the check must tell apart: at most a tenth of
    /// |assigned| and a quarter of the distance to the nearest other assigned value.
    pub conclusive: bool,
}

impl MatchedEigenvalue {
    /// Whether the computed eigenvalue is within the tolerance of the assigned one.
    pub(crate) fn within(&self) -> bool {
        self.error <= self.tolerance
    }
    /// Fail outside the tolerance, else inconclusive unless the tolerance is conclusive.
    pub fn decision(&self) -> super::Decision {
        if !self.within() {
            super::Decision::Fail
        } else if !self.conclusive {
            super::Decision::Inconclusive
        } else {
            super::Decision::Pass
        }
    }
}

/// The sensitivity of the eigenvalue `mu` of `a` to an error bounded entrywise by `e`: with its
/// right and left eigenvectors x, y (three steps of inverse iteration each), the condition number
/// `κ = ‖x‖‖y‖/|yᴴx|` and the componentwise bound `|y|ᵀ e |x| / |yᴴx|` on the first-order change
/// (both infinite where the vectors cannot be found).
pub(crate) fn eigen_sensitivity<const N: usize>(a: &[[f64; N]; N], mu: Complex<f64>, e: &[[f64; N]; N]) -> (f64, f64) {
    type C = Complex<f64>;
    let scale = a.iter().flatten().fold(1.0f64, |m, v| m.max(libm::fabs(*v)));
    // A shift just off mu keeps the systems solvable and the iteration on mu's vector.
    let shift = mu + C::new(1e-10 * scale, 1e-10 * scale);
    let m = SMatrix::<C, N, N>::from_fn(|i, j| C::new(a[i][j], 0.0) - if i == j { shift } else { C::new(0.0, 0.0) });
    let mt = SMatrix::<C, N, N>::from_fn(|i, j| C::new(a[j][i], 0.0) - if i == j { shift.conj() } else { C::new(0.0, 0.0) });
    let iterate = |m: &SMatrix<C, N, N>| -> Option<nalgebra::SVector<C, N>> {
        let inv = m.try_inverse()?;
        let mut v = nalgebra::SVector::<C, N>::from_fn(|i, _| C::new(1.0 + 0.1 * i as f64, 0.3 * (i % 3) as f64));
        for _ in 0..3 {
            v = inv * v;
            let n = v.norm();
            if !(n > 0.0 && n.is_finite()) {
                return None;
            }
            v /= C::new(n, 0.0);
        }
        Some(v)
    };
    match (iterate(&m), iterate(&mt)) {
        (Some(x), Some(y)) => {
            let d = modulus(y.dotc(&x));
            if !(d > 0.0) {
                return (f64::INFINITY, f64::INFINITY);
            }
            let mut componentwise = 0.0;
            for i in 0..N {
                for j in 0..N {
                    componentwise += modulus(y[i]) * e[i][j] * modulus(x[j]);
                }
            }
            (1.0 / d, componentwise / d)
        }
        _ => (f64::INFINITY, f64::INFINITY),
    }
}

/// The condition number `‖x‖‖y‖/|yᴴx|` of the eigenvalue `mu` of `a`.
#[cfg(test)]
pub(crate) fn eigen_condition<const N: usize>(a: &[[f64; N]; N], mu: Complex<f64>) -> f64 {
    eigen_sensitivity(a, mu, &[[0.0; N]; N]).0
}

/// A diagonal similarity `D⁻¹ a D` (powers of two, so exact) that makes each row and column of
/// comparable size (Parlett–Reinsch balancing): eigenvalues are unchanged and the eigensolver's
/// rounding, proportional to the norm, shrinks for graded matrices like backstepping's. Returns
/// the balanced matrix and D.
#[allow(clippy::needless_range_loop)] // row i and column i are scaled together
pub(crate) fn balance<const N: usize>(a: &[[f64; N]; N]) -> ([[f64; N]; N], [f64; N]) {
    let mut b = *a;
    let mut d = [1.0f64; N];
    for _ in 0..64 {
        let mut changed = false;
        for i in 0..N {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for k in 0..N {
                if k != i {
                    c += libm::fabs(b[k][i]);
                    r += libm::fabs(b[i][k]);
                }
            }
            if c == 0.0 || r == 0.0 || !(c.is_finite() && r.is_finite()) {
                continue;
            }
            let (mut f, s) = (1.0f64, c + r);
            let (mut c2, mut r2) = (c, r);
            while c2 < r2 * 0.5 {
                f *= 2.0;
                c2 *= 2.0;
                r2 *= 0.5;
            }
            while c2 >= r2 * 2.0 {
                f *= 0.5;
                c2 *= 0.5;
                r2 *= 2.0;
            }
            if (c2 + r2) < 0.95 * s {
                changed = true;
                d[i] *= f;
                for k in 0..N {
                    b[i][k] /= f;
                    b[k][i] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    (b, d)
}

/// Multiple of the first-order eigenvalue bound accepted: the bound is first order and the
/// Jacobian's errors are estimates (on the 8-state test system the staged law's eigenvalue errors
/// reach 2.1 times the bound of the estimated errors).
pub(crate) const EIGEN_MARGIN: f64 = 8.0;

/// |z| (num-complex's `norm` needs `std`).
pub(crate) fn modulus(z: Complex<f64>) -> f64 {
    libm::hypot(z.re, z.im)
}

/// `‖a‖_F`.
pub(crate) fn frobenius<const N: usize, const M: usize>(a: &[[f64; M]; N]) -> f64 {
    libm::sqrt(a.iter().flatten().map(|v| v * v).sum::<f64>())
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

/// Matches each assigned value to a computed eigenvalue of `jacobian` (minimum total distance)
/// and sets its tolerance from the bound `errors` on the Jacobian's entries (δ = ‖errors‖_F):
/// [`EIGEN_MARGIN`] times the componentwise first-order bound `|y|ᵀ errors |x| / |yᴴx|`, the
/// second-order bound `Σ_j κκ_j δ²/|λ − λ_j|` and the eigensolver's
/// rounding `κ·8N²ε‖J‖_F` (of the balanced J) for a simple assigned value, the Jordan bound for a k-fold one. Also
/// returns which computed eigenvalues were used.
pub(crate) fn match_assigned<const K: usize, const N: usize>(
    computed: &Result<[Complex<f64>; N], CheckError>,
    assigned: &[f64; K],
    jacobian: &Result<[[f64; N]; N], CheckError>,
    errors: &[[f64; N]; N],
) -> ([MatchedEigenvalue; K], [bool; N]) {
    let mut used = [false; N];
    let coincide = |a: f64, b: f64| libm::fabs(a - b) <= 1e-12 * (1.0 + libm::fabs(a));
    let multiplicity = |m: usize| assigned.iter().filter(|a| coincide(**a, assigned[m])).count();
    let nan = Complex::new(f64::NAN, f64::NAN);
    let mut out: [MatchedEigenvalue; K] = core::array::from_fn(|m| MatchedEigenvalue {
        assigned: assigned[m],
        computed: nan,
        error: f64::INFINITY,
        multiplicity: multiplicity(m),
        condition: f64::INFINITY,
        tolerance: f64::INFINITY,
        conclusive: false,
    });
    if let (Ok(ev), Ok(j0)) = (computed, jacobian) {
        // Sensitivities on the balanced matrix: the componentwise bound is the same, the
        // eigensolver's rounding (∝ ‖J‖) is that of the balanced matrix it is computed on.
        let (jb, d) = balance(j0);
        let errors: [[f64; N]; N] = core::array::from_fn(|r| core::array::from_fn(|q| errors[r][q] * d[q] / d[r]));
        let (j, errors) = (&jb, &errors);
        let delta = frobenius(errors);
        let dist = |i: usize, jj: usize| {
            let d = ev[jj] - Complex::new(assigned[i], 0.0);
            let r = libm::sqrt(d.re * d.re + d.im * d.im);
            if r.is_finite() {
                r
            } else {
                f64::MAX
            }
        };
        let norm = frobenius(j);
        let columns = assign::<K, N>(dist);
        // Condition numbers of every computed eigenvalue: the second-order term couples them.
        let kappas: [f64; N] = core::array::from_fn(|c| eigen_sensitivity(j, ev[c], errors).0);
        for (m, &c) in columns.iter().enumerate() {
            used[c] = true;
            let e = &mut out[m];
            e.computed = ev[c];
            e.error = dist(m, c);
            let k = e.multiplicity;
            if k == 1 {
                let (kappa, first_order) = eigen_sensitivity(j, ev[c], errors);
                e.condition = kappa;
                e.tolerance = EIGEN_MARGIN
                    * (first_order + second_order(ev, &kappas, c, delta) + kappa * (8 * N * N) as f64 * f64::EPSILON * norm);
            } else {
                let s = libm::sqrt(
                    (0..N)
                        .flat_map(|r| (0..N).map(move |q| (r, q)))
                        .map(|(r, q)| {
                            let v = j[r][q] - if r == q { assigned[m] } else { 0.0 };
                            v * v
                        })
                        .sum::<f64>(),
                );
                e.tolerance = 2.0 * libm::pow((delta + 8.0 * f64::EPSILON * norm) * libm::pow(s.max(delta), (k - 1) as f64), 1.0 / k as f64);
            }
            let gap = assigned
                .iter()
                .filter(|a| !coincide(**a, assigned[m]))
                .fold(f64::INFINITY, |g, a| g.min(libm::fabs(a - assigned[m])));
            e.conclusive = e.tolerance <= 0.1 * libm::fabs(assigned[m]) && e.tolerance <= 0.25 * gap;
        }
    }
    (out, used)
}

/// A bound on the second-order change of the simple eigenvalue `ev[c]` under a perturbation of
/// norm `delta`: `Σ_{j≠c} κ_c κ_j δ² / |λ_c − λ_j|` (each term of the second-order expansion is
/// `(y_cᴴEx_j)(y_jᴴEx_c) / ((λ_c − λ_j)(y_cᴴx_c)(y_jᴴx_j))`). Where eigenvalues are ill conditioned
/// and close, it exceeds the first-order bound and the tolerance grows with it: an eigenvalue the
/// measurement cannot pin down is then inconclusive, not off.
fn second_order<const N: usize>(ev: &[Complex<f64>; N], kappas: &[f64; N], c: usize, delta: f64) -> f64 {
    (0..N).filter(|j| *j != c).fold(0.0, |s, j| {
        let term = kappas[c] * kappas[j] * delta * delta / modulus(ev[c] - ev[j]);
        s + if term.is_nan() { f64::INFINITY } else { term }
    })
}

/// max(1, max |a_ij|): the scale of a Jacobian, for absolute eigenvalue tolerances.
pub(crate) fn matrix_scale<const N: usize>(a: &Result<[[f64; N]; N], CheckError>) -> f64 {
    match a {
        Ok(a) => a.iter().flatten().fold(1.0f64, |m, v| m.max(libm::fabs(*v))),
        Err(_) => 1.0,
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
        let j = Ok([[-4.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -2.0]]);
        let e = [[1e-10 / 3.0; 3]; 3];
        let (m, used) = match_assigned(&computed, &[-1.0, -4.0, -2.0], &j, &e);
        assert_eq!([m[0].computed.re, m[1].computed.re, m[2].computed.re], [-1.0, -4.0, -2.0]);
        assert!(used.iter().all(|u| *u) && m.iter().all(|e| e.error == 0.0 && e.multiplicity == 1));
        // A normal matrix: κ = 1, the tolerance twice the diagonal entry's error (plus rounding).
        assert!(m.iter().all(|e| (e.condition - 1.0).abs() < 1e-6 && e.tolerance < 1e-9 && e.conclusive), "{m:?}");
        // A repeated value gets the Jordan tolerance 2(δ·s)^{1/2} with s = ‖J − λI‖_F = 1.
        let jordan = Ok([[-1.0, 1.0], [0.0, -1.0]]);
        let computed = Ok([Complex::new(-1.0 - 3e-5, 0.0), Complex::new(-1.0 + 3e-5, 0.0)]);
        let (m, _) = match_assigned(&computed, &[-1.0, -1.0], &jordan, &[[0.5e-9; 2]; 2]);
        assert_eq!(m[0].multiplicity, 2);
        assert!((m[0].tolerance - 2.0 * 1e-9f64.sqrt()).abs() < 1e-9, "{m:?}");
    }

    #[test]
    fn the_condition_number_is_that_of_the_eigenvectors() {
        // [[a, b], [0, d]]: x = (1, 0), y = (1, b/(a − d)) for a; κ = √(1 + (b/(a − d))²).
        let a = [[-1.0, 100.0], [0.0, -2.0]];
        let k = eigen_condition(&a, Complex::new(-1.0, 0.0));
        assert!((k - (1.0f64 + 1e4).sqrt()).abs() < 1e-6 * k, "{k}");
        let k = eigen_condition(&[[-1.0, 0.0], [0.0, -2.0]], Complex::new(-2.0, 0.0));
        assert!((k - 1.0).abs() < 1e-9, "{k}");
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

