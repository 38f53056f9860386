//! Finite differences: Richardson-extrapolated central differences, the Jacobian, and the rate
//! of a function along a vector field (the module documentation of [`crate::check`] gives the
//! scheme and its accuracy).

use super::CheckError;
use crate::scalar::{narrow, widen};
use crate::simulate::norm;
use crate::Scalar;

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
