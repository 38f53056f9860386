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
        let (m, used) = match_assigned(&computed, &[-1.0, -4.0, -2.0], 4.0, 1e-10);
        assert_eq!([m[0].computed.re, m[1].computed.re, m[2].computed.re], [-1.0, -4.0, -2.0]);
        assert!(used.iter().all(|u| *u) && m.iter().all(|e| e.error == 0.0 && e.multiplicity == 1));
        // A repeated value gets the Jordan tolerance scale·η^{1/k}.
        let (m, _) = match_assigned(&computed, &[-1.0, -1.0], 4.0, 1e-9);
        assert_eq!(m[0].multiplicity, 2);
        assert!((m[0].tolerance - 4.0 * 1e-9f64.sqrt()).abs() < 1e-15);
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

