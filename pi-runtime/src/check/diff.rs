//! Finite differences with error control: central differences at steps h₀, h₀/2, h₀/4, …,
//! extrapolated by Richardson's tableau, each component taking the entry whose estimated error
//! is smallest (Ridders' method), with the rounding error of the evaluations added. Steps start
//! from a quarter of the sampled box along the direction, so a derivative is never taken with a
//! step that is large next to the function's own scale without the estimate saying so.

use super::CheckError;
use crate::scalar::{narrow, widen};
use crate::Scalar;

/// Levels of the tableau: steps h₀ down to h₀·2^{−(LEVELS−1)}.
const LEVELS: usize = 32;

/// A derivative with its estimated error, component by component (absolute values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Estimate<const M: usize> {
    /// The derivative.
    pub(crate) value: [f64; M],
    /// Its estimated error: the larger difference to the two neighbouring tableau entries of the
    /// chosen one, plus the rounding of the evaluations amplified by the step.
    pub(crate) error: [f64; M],
}

/// `d/ds g(s)` at s = 0 with its error estimate. `g` returns the actual step it took (the state
/// it was evaluated at may be rounded to the system's scalar) and its value; `h0` is the first
/// step, `eps` the relative rounding of g's values and `noise` the absolute rounding noise of each
/// component (the terms of g may be much larger than its value). A step at which g fails (outside the law's
/// domain) is halved before the tableau starts; a failure after that ends the tableau.
///
/// Steps below `h_min` (after the first three levels) are not taken: below √ε of the state's
/// scale the evaluations' rounding, ≥ ε|g|/h, exceeds what any smooth function's truncation error
/// is at larger steps, and the measured noise can miss rounding that scales with the step (see
/// `done` below).
///
/// `jitter(s)` is the rounding noise of g at step s (the terms of g at the stepped state may
/// cancel to a value far smaller than themselves: at x* every term vanishes, but not at x* + h),
/// added to the rounding of each level.
///
/// Two tableaux are run, from h₀ and from ¾h₀ (so that no step of one is a power-of-two multiple
/// of a step of the other), and the error is at least their disagreement. Below some step a law's
/// arithmetic becomes exactly linear: every halving reproduces the same rounded quotient, the
/// tableau's spread drops to zero at a value off by that frozen rounding (1e-8 relative for a
/// 10-state law), and no perturbation of a few ulps shows it. The second sequence freezes at a
/// different value.
pub(crate) fn derivative_with_jitter<const M: usize>(
    g: impl Fn(f64) -> Result<(f64, [f64; M]), CheckError>,
    jitter: impl Fn(f64) -> Result<[f64; M], CheckError>,
    h0: f64,
    h_min: f64,
    eps: f64,
    noise: &[f64; M],
) -> Result<Estimate<M>, CheckError> {
    let a = tableau(&g, &jitter, h0, h_min, eps, noise)?;
    let b = tableau(&g, &jitter, 0.75 * h0, h_min, eps, noise)?;
    let mut out = a;
    for c in 0..M {
        let (best, other) = if a.error[c] <= b.error[c] { (a, b) } else { (b, a) };
        out.value[c] = best.value[c];
        out.error[c] = best.error[c].max(libm::fabs(best.value[c] - other.value[c]));
    }
    Ok(out)
}

/// One Ridders tableau from `h0` (see [`derivative_with_jitter`]).
fn tableau<const M: usize>(
    g: &impl Fn(f64) -> Result<(f64, [f64; M]), CheckError>,
    jitter: &impl Fn(f64) -> Result<[f64; M], CheckError>,
    h0: f64,
    h_min: f64,
    eps: f64,
    noise: &[f64; M],
) -> Result<Estimate<M>, CheckError> {
    let mut prev = [[0.0f64; M]; LEVELS];
    let mut cur = [[0.0f64; M]; LEVELS];
    let mut best = Estimate { value: [f64::NAN; M], error: [f64::INFINITY; M] };
    let mut h = h0;
    let mut level = 0usize;
    let mut first_error = None;
    // Components whose tableau is done: once the rounding of a level exceeds the best error,
    // smaller steps only add rounding (which grows as 1/h). Going on would invite a worse failure:
    // at tiny steps a law's arithmetic becomes exactly linear, every halving reproduces the same
    // rounded quotient, and the tableau's spread drops to zero at a value off by that rounding.
    let mut done = [false; M];
    while level < LEVELS && h.is_finite() && h > 0.0 && (level < 3 || h >= h_min) {
        let pair = g(h).and_then(|p| g(-h).map(|m| (p, m)));
        let ((hp, p), (hm, m)) = match pair {
            Ok(v) => v,
            Err(e) if level == 0 => {
                first_error.get_or_insert(e);
                h *= 0.5;
                if h < h0 * 1e-12 {
                    break;
                }
                continue;
            }
            Err(_) => break,
        };
        let span = hp - hm;
        if !(span > 0.0) {
            break;
        }
        let jp = jitter(h).unwrap_or([0.0; M]);
        let jm = jitter(-h).unwrap_or([0.0; M]);
        let mut all_rounding_bound = true;
        for c in 0..M {
            if !(p[c].is_finite() && m[c].is_finite()) {
                return Err(CheckError::NonFinite);
            }
            cur[0][c] = (p[c] - m[c]) / span;
            // Rounding of the two values, amplified by 1/span and by at most ~2 in the tableau.
            let rounding = 8.0 * (eps * (libm::fabs(p[c]) + libm::fabs(m[c])) + 2.0 * noise[c] + jp[c] + jm[c]) / span;
            if done[c] {
                continue;
            }
            let mut factor = 1.0;
            for k in 1..=level {
                factor *= 4.0;
                cur[k][c] = (factor * cur[k - 1][c] - prev[k - 1][c]) / (factor - 1.0);
                // The entry's distance to its two parents, and to the same order one step coarser:
                // three values agreeing by accident is much rarer than two (a tableau of 32
                // levels offers many chances for two).
                let mut spread = libm::fabs(cur[k][c] - cur[k - 1][c]).max(libm::fabs(cur[k][c] - prev[k - 1][c]));
                if k < level {
                    spread = spread.max(libm::fabs(cur[k][c] - prev[k][c]));
                }
                let err = spread + rounding;
                if err < best.error[c] {
                    best.error[c] = err;
                    best.value[c] = cur[k][c];
                }
            }
            if rounding < best.error[c] {
                all_rounding_bound = false;
            } else if level >= 2 {
                done[c] = true;
            }
        }
        core::mem::swap(&mut prev, &mut cur);
        level += 1;
        // Smaller steps only add rounding once it exceeds the best error of every component.
        if level >= 3 && all_rounding_bound {
            break;
        }
        h *= 0.5;
    }
    if best.value.iter().any(|v| !v.is_finite()) {
        return Err(first_error.unwrap_or(CheckError::NonFinite));
    }
    Ok(best)
}

/// The first step along `v` from `x`: a quarter of the box along the direction (the largest s with
/// `|s·v_j| ≤ w_j/4` for every j), `w` the box's widths (a zero width counts as `max(1, |x_j|)`).
pub(crate) fn first_step<const N: usize>(x: &[f64; N], v: &[f64; N], widths: &[f64; N]) -> f64 {
    let mut h = f64::INFINITY;
    for j in 0..N {
        let w = if widths[j] > 0.0 { widths[j] } else { libm::fabs(x[j]).max(1.0) };
        let a = libm::fabs(v[j]);
        if a > 0.0 {
            h = h.min(0.25 * w / a);
        }
    }
    h
}

/// `d/dt g(x(t))` at `x` along the vector field value `v` = x'(t), g evaluated in T at the state
/// rounded to T, with its error estimate.
pub(crate) fn rate_along<const N: usize, const M: usize, T: Scalar>(
    g: impl Fn(&[T; N]) -> [T; M],
    x: &[f64; N],
    v: &[f64; N],
    widths: &[f64; N],
) -> Result<Estimate<M>, CheckError> {
    if v.iter().all(|c| *c == 0.0) {
        return Ok(Estimate { value: [0.0; M], error: [0.0; M] });
    }
    let h0 = first_step(x, v, widths);
    let h_min = libm::sqrt(T::EPS) * (0..N).filter(|j| v[*j] != 0.0).fold(f64::INFINITY, |m, j| m.min(libm::fabs(x[j]).max(1.0) / libm::fabs(v[j])));
    let level = noise(|y: &[T; N]| Ok(widen(&g(y))), &narrow(x))?;
    let at = |s: f64| -> [T; N] { narrow(&core::array::from_fn(|i| x[i] + s * v[i])) };
    derivative_with_jitter(
        |s| Ok((s, widen(&g(&at(s))))),
        |s| noise_of(|y: &[T; N]| Ok(widen(&g(y))), &at(s), 4),
        h0,
        h_min,
        T::EPS,
        &level,
    )
}

/// A Jacobian and the estimated error of each of its entries.
pub(crate) type JacobianEstimate<const N: usize> = ([[f64; N]; N], [[f64; N]; N]);

/// Jacobian `∂f_i/∂x_j` of `f` (computed in scalar T: the stepped state is rounded to T and the
/// step actually taken is used) at `x`, with the estimated error of every entry. Column j starts
/// from a quarter of the box's width `widths[j]`.
pub(crate) fn jacobian_estimate<const N: usize, T: Scalar, F>(
    f: F,
    x: &[f64; N],
    widths: &[f64; N],
) -> Result<JacobianEstimate<N>, CheckError>
where
    F: Fn(&[f64; N]) -> Result<[f64; N], CheckError>,
{
    let mut jac = [[0.0; N]; N];
    let mut err = [[0.0; N]; N];
    let level = noise(|y: &[T; N]| f(&widen(y)), &narrow::<N, T>(x))?;
    for j in 0..N {
        let mut e = [0.0; N];
        e[j] = 1.0;
        let h0 = first_step(x, &e, widths);
        let stepped = |s: f64| {
            let mut y = *x;
            y[j] = T::narrow(x[j] + s).widen();
            y
        };
        let col = derivative_with_jitter(
            |s| {
                let y = stepped(s);
                Ok((y[j] - x[j], f(&y)?))
            },
            |s| noise_of(|y: &[T; N]| f(&widen(y)), &narrow::<N, T>(&stepped(s)), 4),
            h0,
            libm::sqrt(T::EPS) * libm::fabs(x[j]).max(1.0),
            T::EPS,
            &level,
        )?;
        for i in 0..N {
            jac[i][j] = col.value[i];
            err[i][j] = col.error[i];
        }
    }
    Ok((jac, err))
}

/// The rounding noise of a function of the state computed in T: the largest change of its
/// value under pairs of perturbations x ± δ_k of a few units in the last place (each component by
/// `2k·ε·max(|x_j|, 1)`, k = 1, 2, 3, with alternating signs), measured by the second difference
/// `|g(x + δ) + g(x − δ) − 2g(x)|/2` so that the function's own change under δ cancels; at least
/// `ε` times its size.
pub(crate) fn noise<const N: usize, const M: usize, T: Scalar>(
    g: impl Fn(&[T; N]) -> Result<[f64; M], CheckError>,
    x: &[T; N],
) -> Result<[f64; M], CheckError> {
    noise_of(g, x, 6)
}

/// [`noise`] from `count` perturbations.
pub(crate) fn noise_of<const N: usize, const M: usize, T: Scalar>(
    g: impl Fn(&[T; N]) -> Result<[f64; M], CheckError>,
    x: &[T; N],
    count: usize,
) -> Result<[f64; M], CheckError> {
    let base = g(x)?;
    let mut out: [f64; M] = core::array::from_fn(|i| T::EPS * libm::fabs(base[i]));
    let xw = widen(x);
    // Pairs x ± δ: the second difference cancels the function's own (linear) change under δ and
    // leaves the rounding.
    for k in 1..=count.div_ceil(2) {
        let shifted = |sign: f64| -> [T; N] {
            core::array::from_fn(|j| {
                let pattern = if (j + k) % 2 == 0 { 1.0 } else { -1.0 };
                // At least one ulp of 1 for a component at or near zero: terms like `exp(x) − 1`
                // carry an absolute rounding of ε whatever the state's size, which ulps of a
                // tiny component never expose.
                let size = libm::fabs(xw[j]).max(1.0);
                T::narrow(xw[j] + sign * pattern * 2.0 * k as f64 * T::EPS * size)
            })
        };
        let (p, m) = (g(&shifted(1.0))?, g(&shifted(-1.0))?);
        for i in 0..M {
            let d = 0.5 * libm::fabs(p[i] + m[i] - 2.0 * base[i]);
            if d.is_finite() && d > out[i] {
                out[i] = d;
            }
        }
    }
    Ok(out)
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
