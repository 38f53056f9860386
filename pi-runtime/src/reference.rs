//! Reference signals for tracking: a value and its first `K − 1` time derivatives at any time.
//!
//! A tracking law `u = k(x, r)` (`#[pi_system(reference = r, …)]`, docs/method.md §4) needs
//! `r = [r_0, r_1, …, r_{K−1}]` with `r_k = d^k r/dt^k`, exactly: the law cancels the
//! reference's motion term by term, so derivatives obtained by differencing samples would put
//! their error straight into the tracking error. Every signal here therefore evaluates its
//! derivatives in closed form. `no_std`, no allocation.
//!
//! For the closed loop to be the one of the theory, `r_k` must be the derivative of `r_{k−1}`
//! for `k ≤ K − 1`, i.e. `r_0` must be `K − 1` times continuously differentiable; `r_{K−1}` only
//! enters the law and may have kinks. [`RestToRest`] and [`FilteredStep`] are built to be
//! exactly that smooth; [`Constant`] and [`Sine`] are smooth everywhere.
//!
//! ```
//! use pi_runtime::reference::{Reference, RestToRest, Sine, Sum};
//!
//! // 0 → 1 in 2 s starting at t = 1, plus a small wobble: r_0, r_1, r_2 for a law with K = 3.
//! let r = Sum(RestToRest::<3>::new(0.0, 1.0, 1.0, 2.0), Sine::new(0.1, 3.0, 0.0, 0.0));
//! let [r0, r1, r2] = r.at(2.0); // halfway through the move: position 0.5, peak velocity
//! assert!((r0 - (0.5 + 0.1 * (6.0f64).sin())).abs() < 1e-12);
//! assert!((r1 - (15.0 / 16.0 + 0.3 * (6.0f64).cos())).abs() < 1e-12);
//! assert!((r2 + 0.9 * (6.0f64).sin()).abs() < 1e-12);
//! ```

// NaN must take the "before the start" branch, hence `!(s > 0.0)`.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// A reference signal: `[r_0(t), r_1(t), …, r_{K−1}(t)]`, its value and first `K − 1` time
/// derivatives, in closed form.
///
/// Any `Fn(f64) -> [f64; K]` is a reference, for signals not provided here.
pub trait Reference<const K: usize> {
    /// `[r(t), r'(t), …, r^{(K−1)}(t)]`.
    fn at(&self, t: f64) -> [f64; K];
}

impl<const K: usize, F: Fn(f64) -> [f64; K]> Reference<K> for F {
    fn at(&self, t: f64) -> [f64; K] {
        self(t)
    }
}

/// `x^n` by repeated multiplication (exact for the small integer powers used here).
fn powu(x: f64, n: usize) -> f64 {
    let mut p = 1.0;
    for _ in 0..n {
        p *= x;
    }
    p
}

/// The falling factorial `n (n − 1) ⋯ (n − k + 1)`: the k-th derivative of `s^n` is
/// `falling(n, k) s^{n−k}` (zero for `k > n`).
fn falling(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    (n - k + 1..=n).fold(1.0, |p, j| p * j as f64)
}

/// The binomial coefficient `C(n, k)`, exact in f64 for every n used here (n < 60).
fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    (0..k).fold(1.0, |c, j| c * (n - j) as f64 / (j + 1) as f64)
}

/// A constant reference: `r_0 = value`, every derivative zero (regulation to `value`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant {
    /// The value.
    pub value: f64,
}

impl Constant {
    /// The constant `value`.
    pub fn new(value: f64) -> Self {
        Constant { value }
    }
}

impl<const K: usize> Reference<K> for Constant {
    fn at(&self, _t: f64) -> [f64; K] {
        core::array::from_fn(|k| if k == 0 { self.value } else { 0.0 })
    }
}

/// `r(t) = offset + amplitude · sin(omega · t + phase)`.
///
/// `r_k = amplitude · ω^k · sin(ωt + φ + kπ/2)`: the derivatives cycle through
/// sin, cos, −sin, −cos, so only one sine and one cosine are evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Amplitude.
    pub amplitude: f64,
    /// Angular frequency ω (rad per time unit).
    pub omega: f64,
    /// Phase φ (rad).
    pub phase: f64,
    /// Offset added to r_0.
    pub offset: f64,
}

impl Sine {
    /// `offset + amplitude · sin(omega · t + phase)`.
    pub fn new(amplitude: f64, omega: f64, phase: f64, offset: f64) -> Self {
        Sine {
            amplitude,
            omega,
            phase,
            offset,
        }
    }
}

impl<const K: usize> Reference<K> for Sine {
    fn at(&self, t: f64) -> [f64; K] {
        let angle = self.omega * t + self.phase;
        let (s, c) = (libm::sin(angle), libm::cos(angle));
        let mut scale = self.amplitude;
        core::array::from_fn(|k| {
            let v = scale * [s, c, -s, -c][k % 4];
            scale *= self.omega;
            if k == 0 {
                v + self.offset
            } else {
                v
            }
        })
    }
}

/// A rest-to-rest move from `from` (until `start`) to `to` (from `start + duration` on) along the
/// polynomial of degree `2K − 1` whose derivatives of orders `1..K−1` vanish at both ends.
///
/// With `s = (t − start)/duration ∈ [0, 1]` and `M = K − 1`, `r_0 = from + (to − from) p(s)` where
/// `p(s) = s^{M+1} Σ_{j=0}^{M} C(M+j, j) (1 − s)^j` (all terms ≥ 0 on [0, 1], so no cancellation)
/// and `p'(s) = c s^M (1 − s)^M`, `c = (2M+1)!/(M!)²`; the higher derivatives differentiate
/// `p'` by the Leibniz rule. So `r_0..r_{K−1}` are continuous everywhere (r_{K−1} has kinks at
/// the ends), as a tracking law with K reference values needs. K = 1 is a linear ramp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestToRest<const K: usize> {
    /// Value before the move.
    pub from: f64,
    /// Value after the move.
    pub to: f64,
    /// Time at which the move starts.
    pub start: f64,
    /// Duration of the move (> 0).
    pub duration: f64,
}

impl<const K: usize> RestToRest<K> {
    /// From `from` to `to` over `[start, start + duration]`.
    pub fn new(from: f64, to: f64, start: f64, duration: f64) -> Self {
        RestToRest {
            from,
            to,
            start,
            duration,
        }
    }

    /// The largest |r_1| of the move, reached at mid-time: `c |to − from| / (4^M duration)`.
    pub fn peak_rate(&self) -> f64 {
        let m = K.saturating_sub(1);
        let c = falling(2 * m + 1, m + 1) / falling(m, m);
        c * libm::fabs(self.to - self.from) / (powu(4.0, m) * self.duration)
    }
}

impl<const K: usize> Reference<K> for RestToRest<K> {
    fn at(&self, t: f64) -> [f64; K] {
        let mut out = [0.0; K];
        if K == 0 {
            return out;
        }
        let s = (t - self.start) / self.duration;
        if !(s > 0.0) {
            out[0] = self.from;
            return out;
        }
        if s >= 1.0 {
            out[0] = self.to;
            return out;
        }
        let m = K - 1;
        let q = 1.0 - s;
        let delta = self.to - self.from;
        let p = powu(s, m + 1) * (0..=m).map(|j| binomial(m + j, j) * powu(q, j)).sum::<f64>();
        out[0] = self.from + delta * p;
        // r_k = delta / T^k · c · d^{k−1}/ds^{k−1} [s^M (1 − s)^M], by Leibniz:
        // Σ_l C(k−1, l) falling(M, l) s^{M−l} · (−1)^{k−1−l} falling(M, k−1−l) (1 − s)^{M−k+1+l}.
        let c = falling(2 * m + 1, m + 1) / falling(m, m);
        let mut scale = delta * c / self.duration;
        for (k, slot) in out.iter_mut().enumerate().skip(1) {
            let d = k - 1;
            let mut sum = 0.0;
            for l in 0..=d.min(m) {
                let j = d - l;
                if j > m {
                    continue;
                }
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                sum += binomial(d, l) * falling(m, l) * powu(s, m - l) * sign * falling(m, j) * powu(q, m - j);
            }
            *slot = scale * sum;
            scale /= self.duration;
        }
        out
    }
}

/// A step from `from` to `to` at time `at`, shaped by the critically damped filter
/// `1/(τs + 1)^K`: `r_0` is the filter's exact step response, `r_1..r_{K−1}` its exact
/// derivatives.
///
/// With `σ = (t − at)/τ ≥ 0`: `r_0 = from + (to − from)(1 − e^{−σ} Σ_{j<K} σ^j/j!)`, and
/// `r_1 = (to − from)/τ · e^{−σ} σ^{K−1}/(K−1)!` (the filter's impulse response); higher
/// derivatives differentiate that by the Leibniz rule. Derivatives `1..K−1` start from 0 at
/// the step, so `r_0..r_{K−1}` are continuous (r_K jumps: that is the order-K filter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredStep<const K: usize> {
    /// Value before the step.
    pub from: f64,
    /// Value the filtered step tends to.
    pub to: f64,
    /// Time of the (unfiltered) step.
    pub at: f64,
    /// Time constant τ of each of the K first-order stages (> 0).
    pub tau: f64,
}

impl<const K: usize> FilteredStep<K> {
    /// A step `from → to` at time `at`, filtered by `1/(tau·s + 1)^K`.
    pub fn new(from: f64, to: f64, at: f64, tau: f64) -> Self {
        FilteredStep { from, to, at, tau }
    }
}

impl<const K: usize> Reference<K> for FilteredStep<K> {
    fn at(&self, t: f64) -> [f64; K] {
        let mut out = [0.0; K];
        if K == 0 {
            return out;
        }
        let sigma = (t - self.at) / self.tau;
        if !(sigma > 0.0) {
            out[0] = self.from;
            return out;
        }
        let n = K - 1;
        let decay = libm::exp(-sigma);
        let delta = self.to - self.from;
        // Σ_{j<K} σ^j/j!, accumulated term by term.
        let (mut term, mut partial) = (1.0, 0.0);
        for j in 0..K {
            partial += term;
            term *= sigma / (j + 1) as f64;
        }
        out[0] = self.from + delta * (1.0 - decay * partial);
        // r_k = delta / τ^k · d^{k−1}/dσ^{k−1} [e^{−σ} σ^n / n!]
        //     = delta / τ^k · e^{−σ} Σ_l C(k−1, l) (−1)^{k−1−l} falling(n, l) σ^{n−l} / n!.
        let n_factorial = falling(n, n);
        let mut scale = delta / self.tau;
        for (k, slot) in out.iter_mut().enumerate().skip(1) {
            let d = k - 1;
            let mut sum = 0.0;
            for l in 0..=d.min(n) {
                let sign = if (d - l) % 2 == 0 { 1.0 } else { -1.0 };
                sum += binomial(d, l) * sign * falling(n, l) * powu(sigma, n - l);
            }
            *slot = scale * decay * sum / n_factorial;
            scale /= self.tau;
        }
        out
    }
}

/// The sum of two references, derivative by derivative (e.g. a move and back as two
/// [`RestToRest`] moves, or a move plus a sine).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sum<A, B>(pub A, pub B);

impl<const K: usize, A: Reference<K>, B: Reference<K>> Reference<K> for Sum<A, B> {
    fn at(&self, t: f64) -> [f64; K] {
        let (a, b) = (self.0.at(t), self.1.at(t));
        core::array::from_fn(|k| a[k] + b[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `d/dt r_k` at t by Richardson-extrapolated central differences with step h: truncation
    /// error `h⁴ |r_k^{(5)}| / 480` (the leading terms of the two stencils cancel), rounding
    /// about `3 ε max|r_k| / h`.
    fn stencil<const K: usize>(r: &impl Reference<K>, t: f64, h: f64) -> [f64; K] {
        let (p1, m1, p2, m2) = (r.at(t + h), r.at(t - h), r.at(t + 0.5 * h), r.at(t - 0.5 * h));
        core::array::from_fn(|k| (8.0 * (p2[k] - m2[k]) - (p1[k] - m1[k])) / (6.0 * h))
    }

    /// Largest `|r_{k+1}(t) − d/dt r_k(t)| / scale_{k+1}` over k < K − 1 and the given times,
    /// `scale_{k+1}` being the size of r_{k+1} (so the tolerance is relative per derivative order).
    fn worst_derivative_error<const K: usize>(
        r: &impl Reference<K>,
        times: impl Iterator<Item = f64>,
        h: f64,
        scale: &[f64; K],
    ) -> f64 {
        let mut worst = 0.0f64;
        for t in times {
            let (exact, fd) = (r.at(t), stencil(r, t, h));
            for k in 0..K - 1 {
                worst = worst.max((exact[k + 1] - fd[k]).abs() / scale[k + 1]);
            }
        }
        worst
    }

    #[test]
    fn constant_has_zero_derivatives() {
        let r: [f64; 4] = Constant::new(2.5).at(7.0);
        assert_eq!(r, [2.5, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn sine_matches_its_closed_form_and_finite_differences() {
        let sine = Sine::new(1.5, 2.0, 0.3, -0.7);
        let t = 0.9f64;
        let r: [f64; 5] = sine.at(t);
        let a = 2.0 * t + 0.3;
        assert!((r[0] - (-0.7 + 1.5 * a.sin())).abs() < 1e-15);
        assert!((r[1] - 3.0 * a.cos()).abs() < 1e-15);
        assert!((r[2] + 6.0 * a.sin()).abs() < 1e-14);
        assert!((r[3] + 12.0 * a.cos()).abs() < 1e-14);
        assert!((r[4] - 24.0 * a.sin()).abs() < 1e-14);
        // |r_k| ≤ 1.5·2^k; with h = 1e-2 the truncation error h⁴·1.5·2^{k+5}/480 ≈ 1e-8·2^k
        // dominates rounding (≈ 3ε·1.5·2^k/h ≈ 1e-13·2^k): 1e-7 relative to 1.5·2^k.
        let scale: [f64; 6] = core::array::from_fn(|k| 1.5 * 2f64.powi(k as i32));
        let times = (0..200).map(|i| -3.0 + 0.037 * i as f64);
        let err = worst_derivative_error::<6>(&sine, times, 1e-2, &scale);
        assert!(err < 1e-7, "{err:e}");
    }

    #[test]
    fn rest_to_rest_hits_both_ends_at_rest() {
        fn ends<const K: usize>() {
            let mv = RestToRest::<K>::new(-1.0, 3.0, 0.5, 2.0);
            let before = mv.at(0.5);
            let after = mv.at(2.5);
            assert_eq!(before[0], -1.0);
            assert_eq!(after[0], 3.0);
            // Just inside either end r_k (k ≥ 1) must vanish like s^{K−k}, the order that makes
            // the pieces join C^{K−1}: its leading Leibniz term is Δ/T^k · c · falling(M, k−1)
            // · s^{K−k} (the others carry higher powers of s, so at s = 1e-6 they change it by
            // ≲ K²s ≈ 5e-5 relative). By symmetry p(1 − s) = 1 − p(s), the same magnitude at the end.
            let (m, s) = (K - 1, 1e-6);
            let c = falling(2 * m + 1, m + 1) / falling(m, m);
            let (near_start, near_end) = (mv.at(0.5 + 2.0 * s), mv.at(2.5 - 2.0 * s));
            for k in 1..K {
                let leading = 4.0 / 2f64.powi(k as i32) * c * falling(m, k - 1) * s.powi((K - k) as i32);
                for v in [near_start[k], near_end[k]] {
                    assert!(
                        (v.abs() / leading - 1.0).abs() < 1e-3,
                        "K={K} k={k}: {v:e} vs {leading:e}"
                    );
                }
            }
            for k in 1..K {
                assert_eq!(before[k], 0.0);
                assert_eq!(after[k], 0.0);
            }
            // Mid-time: p(1/2) = 1/2 by symmetry, and r_1 is the peak rate.
            let mid = mv.at(1.5);
            assert!((mid[0] - 1.0).abs() < 1e-14, "{}", mid[0]);
            if K > 1 {
                assert!(
                    (mid[1] - mv.peak_rate()).abs() < 1e-13 * mv.peak_rate(),
                    "{} {}",
                    mid[1],
                    mv.peak_rate()
                );
            }
        }
        ends::<1>();
        ends::<2>();
        ends::<3>();
        ends::<4>();
        ends::<7>();
    }

    #[test]
    fn rest_to_rest_derivatives_match_finite_differences() {
        // K = 7: degree 13. Derivatives of order k scale like c·|Δ|/T^k ≈ 3·4·k!-ish; use
        // T = 1 and |Δ| = 1 and compare relative to max |r_k| over the move (measured on a
        // fine grid, an upper-bound scale). Step h = 1e-3: truncation h⁴ |r^{(k+5)}|/480 with
        // |r^{(k+5)}| ≲ 1e6·scale_k → 2e-9 relative; rounding 3ε·scale_{k}/h ≈ 1e-12 relative
        // to scale_{k+1} ≥ scale_k. Tolerance 1e-6. Only interior times: r_{K−1} has kinks at
        // the ends, where the stencil is not a derivative.
        let mv = RestToRest::<7>::new(0.0, 1.0, 0.0, 1.0);
        let mut scale = [0.0f64; 7];
        for i in 0..=2000 {
            let r = mv.at(i as f64 / 2000.0);
            for k in 0..7 {
                scale[k] = scale[k].max(r[k].abs());
            }
        }
        let times = (1..100).map(|i| 0.01 * i as f64);
        let err = worst_derivative_error(&mv, times, 1e-3, &scale);
        assert!(err < 1e-6, "{err:e}");
        // K = 3 on a scaled, shifted move.
        let mv = RestToRest::<3>::new(2.0, -1.0, 1.0, 4.0);
        let scale = [3.0, 3.0 / 4.0 * 1.875, 3.0 / 16.0 * 6.0];
        let times = (1..100).map(|i| 1.0 + 0.04 * i as f64);
        let err = worst_derivative_error(&mv, times, 1e-2, &scale);
        assert!(err < 1e-7, "{err:e}");
    }

    #[test]
    fn filtered_step_is_the_filters_step_response() {
        // K = 1: 1 − e^{−σ}; K = 2: 1 − e^{−σ}(1 + σ), with r_1 = σ e^{−σ}/τ.
        let (tau, t) = (0.5, 1.3);
        let sigma: f64 = (t - 0.2) / tau;
        let r1: [f64; 1] = FilteredStep::new(1.0, 3.0, 0.2, tau).at(t);
        assert!((r1[0] - (1.0 + 2.0 * (1.0 - (-sigma).exp()))).abs() < 1e-15);
        let r2: [f64; 2] = FilteredStep::new(1.0, 3.0, 0.2, tau).at(t);
        assert!((r2[0] - (1.0 + 2.0 * (1.0 - (-sigma).exp() * (1.0 + sigma)))).abs() < 1e-15);
        assert!((r2[1] - 2.0 * sigma * (-sigma).exp() / tau).abs() < 1e-15);
        // Before the step: the starting value, at rest.
        let before: [f64; 4] = FilteredStep::new(1.0, 3.0, 0.2, tau).at(0.1);
        assert_eq!(before, [1.0, 0.0, 0.0, 0.0]);
        // Long after: the final value, at rest.
        let after: [f64; 4] = FilteredStep::new(1.0, 3.0, 0.2, tau).at(100.0);
        assert!((after[0] - 3.0).abs() < 1e-12 && after[1..].iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn filtered_step_derivatives_match_finite_differences() {
        // K = 5, τ = 0.4: r_k scales like |Δ|/τ^k (the Erlang density's derivatives are O(1) in
        // σ). h = 1e-3 = τ/400: truncation h⁴|r^{(k+5)}|/480 ≈ 2.5e-3^4·scale_k/480 ≈ 1e-13;
        // rounding 3ε·scale_k/h ≈ 7e-13·scale_k, i.e. ≈ 3e-13 of scale_{k+1} = scale_k/τ.
        // Tolerance 1e-8. Times after the step only (r_{K−1} has a kink at the step).
        let step = FilteredStep::<5>::new(-1.0, 2.0, 0.3, 0.4);
        let scale: [f64; 5] = core::array::from_fn(|k| 3.0 / 0.4f64.powi(k as i32));
        let times = (1..200).map(|i| 0.31 + 0.03 * i as f64);
        let err = worst_derivative_error(&step, times, 1e-3, &scale);
        assert!(err < 1e-8, "{err:e}");
    }

    #[test]
    fn a_wrong_derivative_is_caught_by_the_finite_difference_check() {
        // The check must be able to fail: a "sine" whose r_1 is off by 1 %.
        let sine = Sine::new(1.0, 1.0, 0.0, 0.0);
        let wrong = |t: f64| -> [f64; 2] {
            let r: [f64; 2] = sine.at(t);
            [r[0], 1.01 * r[1]]
        };
        let times = (0..50).map(|i| 0.1 * i as f64);
        let err = worst_derivative_error(&wrong, times, 1e-2, &[1.0, 1.0]);
        assert!(err > 5e-3, "{err:e}");
    }

    #[test]
    fn sums_add_derivative_by_derivative() {
        let (a, b) = (RestToRest::<3>::new(0.0, 1.0, 0.0, 1.0), Sine::new(0.5, 2.0, 0.1, 0.0));
        let s = Sum(a, b);
        for t in [-1.0, 0.25, 0.5, 0.9, 2.0] {
            let (ra, rb, rs): ([f64; 3], [f64; 3], [f64; 3]) = (a.at(t), b.at(t), s.at(t));
            for k in 0..3 {
                assert_eq!(rs[k], ra[k] + rb[k]);
            }
        }
        // a move and back: 0 → 1 → 0 returns to rest at 0.
        let back = Sum(
            RestToRest::<4>::new(0.0, 1.0, 0.0, 1.0),
            RestToRest::<4>::new(0.0, -1.0, 2.0, 1.0),
        );
        assert_eq!(back.at(5.0), [0.0; 4]);
        assert_eq!(back.at(1.5), [1.0, 0.0, 0.0, 0.0]);
    }
}
