//! The tracking identities (docs/method.md §4): `ζ' = A(x)ζ` (Theorem 1 form) and
//! `Φ' = −(α/2)Φ` (manifold form) at any state and reference values, differentiating along the
//! closed loop with `r_k' = r_{k+1}` by finite differences, independent of the derivation. They
//! take the generated `tracking_zeta`/`zeta_matrix` or `tracking_manifold` as closures.

use super::diff::{derivative_with_jitter, relative_residual};
use super::CheckError;
use crate::{Plant, Tracker};

/// `d/dt q(x, r)` along the tracking closed loop at `(x, r)`: the derivative in the direction
/// `(f(x, k(x, r)), [r_1, …, r_{K−1}, 0])`, i.e. with `r_k' = r_{k+1}`. `q` must not depend on
/// `r_{K−1}`, whose rate the K values do not give (true of ζ and of Φ: the law uses one more
/// derivative of r than they do). Error-controlled differences (the scheme of [`crate::check`])
/// from a first step of a quarter of `max(1, ‖(x, r)‖)` in `(x, r)`-space.
fn rate_along_loop<const N: usize, const K: usize, const M: usize, P, T>(
    plant: &P,
    tracker: &T,
    q: impl Fn(&[f64; N], &[f64; K]) -> [f64; M],
    x: &[f64; N],
    r: &[f64; K],
) -> Result<[f64; M], CheckError>
where
    P: Plant<N> + ?Sized,
    T: Tracker<N, K> + ?Sized,
{
    if x.iter().chain(r).any(|v| !v.is_finite()) {
        return Err(CheckError::NonFinite);
    }
    let u = tracker.try_track(x, r)?;
    let dx = plant.dynamics(x, u);
    let dr: [f64; K] = core::array::from_fn(|k| if k + 1 < K { r[k + 1] } else { 0.0 });
    let sq = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>();
    let speed = libm::sqrt(sq(&dx) + sq(&dr));
    if !speed.is_finite() {
        return Err(CheckError::NonFinite);
    }
    if speed == 0.0 {
        return Ok([0.0; M]);
    }
    let h0 = 0.25 * libm::sqrt(sq(x) + sq(r)).max(1.0) / speed;
    let at = |s: f64| -> ([f64; N], [f64; K]) {
        (core::array::from_fn(|i| x[i] + s * dx[i]), core::array::from_fn(|k| r[k] + s * dr[k]))
    };
    // The rounding noise of q at a stepped point: its change under perturbations of a few ulps.
    let jitter = |s: f64| -> Result<[f64; M], CheckError> {
        let (xs, rs) = at(s);
        let base = q(&xs, &rs);
        let mut out = [0.0f64; M];
        for k in 1..=4u32 {
            let f = libm::pow(2.0, k as f64) * f64::EPSILON * if k % 2 == 0 { 1.0 } else { -1.0 };
            let xp: [f64; N] = core::array::from_fn(|i| xs[i] * (1.0 + f));
            let rp: [f64; K] = core::array::from_fn(|i| rs[i] * (1.0 - f));
            let v = q(&xp, &rp);
            for c in 0..M {
                let d = libm::fabs(v[c] - base[c]);
                if d.is_finite() && d > out[c] {
                    out[c] = d;
                }
            }
        }
        Ok(out)
    };
    let level = jitter(0.0)?;
    derivative_with_jitter(
        |s| {
            let (xs, rs) = at(s);
            Ok((s, q(&xs, &rs)))
        },
        jitter,
        h0,
        0.0,
        f64::EPSILON,
        &level,
    )
    .map(|d| d.value)
}

/// Residual of the Theorem 1 tracking identity `ζ' = A(x)ζ` at state `x` and reference values
/// `r` (docs/method.md §4): `max_i |ζ'_i − (Aζ)_i| / (1 + |ζ'_i| + |(Aζ)_i|)`.
///
/// `zeta` is the generated `tracking_zeta` (ζ_1 = x_1 − r_0), `a` the generated `zeta_matrix(x)`;
/// ζ' is the finite-difference rate of `zeta` along the closed loop under `tracker` with
/// `r_k' = r_{k+1}`, so the check is independent of the derivation. Its accuracy is about
/// `ε^{4/5} ≈ 3e-13` times the problem's scale, plus the O(h⁴) curvature term: well below 1e-6
/// for a correct law, while a missing reference term leaves a residual of the size of that term.
///
/// ```
/// # use pi_runtime::{ControlError, Plant, Tracker};
/// use pi_runtime::check::tracking_zeta_residual;
/// # struct DoubleIntegrator;
/// # impl Plant<2> for DoubleIntegrator {
/// #     fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] { [x[1], u] }
/// # }
/// # struct Law;
/// # impl Tracker<2, 3> for Law {
/// #     fn track(&self, x: &[f64; 2], r: &[f64; 3]) -> f64 {
/// #         let z1 = x[0] - r[0];
/// #         r[2] - (x[1] - r[1]) - (x[1] - r[1] + z1)
/// #     }
/// #     fn try_track(&self, x: &[f64; 2], r: &[f64; 3]) -> Result<f64, ControlError> { Ok(self.track(x, r)) }
/// # }
/// // x1' = x2, x2' = u with α = (2, 2): ζ1 = x1 − r0, ζ2 = x2 − (r1 − ζ1), A = [[−1, 1], [0, −1]].
/// let zeta = |x: &[f64; 2], r: &[f64; 3]| [x[0] - r[0], x[1] - r[1] + x[0] - r[0]];
/// let a = [[-1.0, 1.0], [0.0, -1.0]];
/// let res = tracking_zeta_residual(&DoubleIntegrator, &Law, zeta, &a, &[0.3, -1.2], &[1.0, 0.5, -2.0])?;
/// assert!(res < 1e-9);
/// # Ok::<(), pi_runtime::check::CheckError>(())
/// ```
pub fn tracking_zeta_residual<const N: usize, const K: usize, P, T, Z>(
    plant: &P,
    tracker: &T,
    zeta: Z,
    a: &[[f64; N]; N],
    x: &[f64; N],
    r: &[f64; K],
) -> Result<f64, CheckError>
where
    P: Plant<N> + ?Sized,
    T: Tracker<N, K> + ?Sized,
    Z: Fn(&[f64; N], &[f64; K]) -> [f64; N],
{
    let dz = rate_along_loop(plant, tracker, &zeta, x, r)?;
    let z = zeta(x, r);
    let az: [f64; N] = core::array::from_fn(|i| (0..N).map(|j| a[i][j] * z[j]).sum());
    relative_residual(&dz, &az)
}

/// Residual of the manifold-form tracking identity `Φ' = −(α/2)Φ` at `(x, r)`
/// (docs/method.md §4): `|Φ' + (α/2)Φ| / (1 + |Φ'| + (α/2)|Φ|)`, Φ' being the finite-difference
/// rate of `phi` (the generated `tracking_manifold`) along the closed loop with `r_k' = r_{k+1}`.
/// Accuracy as for [`tracking_zeta_residual`].
pub fn tracking_manifold_residual<const N: usize, const K: usize, P, T, F>(
    plant: &P,
    tracker: &T,
    phi: F,
    alpha: f64,
    x: &[f64; N],
    r: &[f64; K],
) -> Result<f64, CheckError>
where
    P: Plant<N> + ?Sized,
    T: Tracker<N, K> + ?Sized,
    F: Fn(&[f64; N], &[f64; K]) -> f64,
{
    let dphi = rate_along_loop(plant, tracker, |x, r| [phi(x, r)], x, r)?;
    relative_residual(&dphi, &[-0.5 * alpha * phi(x, r)])
}

