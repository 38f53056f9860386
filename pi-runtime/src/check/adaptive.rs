//! The adaptive design's certificate (docs/method.md §9): the known-parameter design's
//! certificate of the controller, and, along runs of the plant with its true θ under the
//! adaptive law from θ̂(0) = 0 and at states of the box, V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃ must obey
//! V' = −Σc_m z_m² (by stencil), never increase, z must reach 0, and θ̂ must stay in the bound
//! V ≤ V(0) gives; whether θ̂ → θ (persistent excitation) is reported, not required.

use core::fmt;
use core::ops::ControlFlow;

use super::identity::Decision;
use super::options::{CertifyOptions, IDENTITY_STATES};
use super::sweep::MAX_AUTO_STEPS;
use super::{Failures, Item, Verdict};
use crate::adaptive::{Adaptive, AdaptiveSystem};
use crate::integrate::Integrator;
use crate::law::Law;
use crate::scalar::{narrow, widen};
use crate::Scalar;

/// What [`certify`](super::certify) finds on a system with unknowns (`unknown = [..]`): the
/// certificate of the known-parameter design for the controller (the law with the fields'
/// values, or the controller given to [`certify_with`](super::certify_with)), and the checks
/// of the system's adaptive law, in f64 whatever the system's scalar. Certified when both are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveCertificate<B> {
    /// The known-parameter design's certificate of the controller.
    pub known: B,
    /// The system's scalar ("f64" or "f32").
    pub scalar: &'static str,
    /// Runs of the adaptive law made (the sweep's starts, θ̂(0) = 0).
    pub runs: usize,
    /// How long each run lasted; when `until_settled`, the longest it could last
    /// (1e5 steps).
    pub duration: f64,
    /// Whether each run stopped once |z| ≤ `settle`·max(1, |z(0)|) (the options chose no
    /// duration: how fast z settles depends on Γ and the excitation, not on the gains alone).
    pub until_settled: bool,
    /// The longest time a run took to bring |z| within `settle`·max(1, |z(0)|) (infinite if one
    /// never did).
    pub settling: f64,
    /// The time of the first run that failed (the law refused, or the state left the domain).
    pub refused: Option<f64>,
    /// max |V' + Σc z²| / (the sum of the terms' magnitudes) over samples of the runs and over
    /// states of the box at pseudo-random θ̂ (stencil of V along the closed-loop field).
    pub identity: f64,
    /// Samples where the stencil decided / where its own error estimate was too large to.
    pub identity_samples: (usize, usize),
    /// The accepted `identity`: `max(1e-6, 1e4·ε)`, ε the system's machine epsilon.
    pub identity_tolerance: f64,
    /// The largest increase of V between two steps, relative to V(0) of the run.
    pub v_increase: f64,
    /// The accepted `v_increase`: `max(1e-8, 1e3·ε)` (the integrator's local error, and for
    /// f32 the rounding of V).
    pub v_tolerance: f64,
    /// The largest |z(T)| / max(1, |z(0)|), T the end of the run.
    pub final_error: f64,
    /// The accepted `final_error`: the options' settling tolerance.
    pub settle: f64,
    /// The largest |θ_k − θ̂_k(t)| / √(2γ_k V(0)) along the runs: ≤ 1 is the bound V ≤ V(0) gives.
    pub estimate_bound: f64,
    /// Runs that ended with θ̂ within 1 % of θ (persistent excitation): reported, not required.
    pub estimates_converged: usize,
    /// The largest final |θ̂_k − θ_k| / max(1, |θ_k|).
    pub estimate_error: f64,
}

/// Slack of the bound |θ_k − θ̂_k| ≤ √(2γ_k V(0)) for the integrator's error.
const BOUND_SLACK: f64 = 1e-6;

impl<B: Verdict> AdaptiveCertificate<B> {
    /// The adaptive law's items that failed: the runs (`Sweep`: a run failed or z did not reach
    /// 0), V' = −Σc z² (`Identity`; inconclusive where no sample decided), V non-increasing
    /// (`StorageRate`), θ̂ in its bound (`EstimateBound`).
    pub(crate) fn adaptive_failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(Item::Sweep, self.refused.is_some() || !(self.final_error <= self.settle));
        if self.identity_samples.0 == 0 {
            f.decide(Item::Identity, Decision::Inconclusive);
        } else {
            f.note(Item::Identity, !(self.identity <= self.identity_tolerance));
        }
        f.note(Item::StorageRate, !(self.v_increase <= self.v_tolerance));
        f.note(Item::EstimateBound, !(self.estimate_bound <= 1.0 + BOUND_SLACK));
        f
    }
}

impl<B: Verdict> Verdict for AdaptiveCertificate<B> {
    fn failures(&self) -> Failures {
        let (known, adaptive) = (self.known.failures(), self.adaptive_failures());
        Failures { failed: known.failed | adaptive.failed, inconclusive: known.inconclusive | adaptive.inconclusive }
    }
}

/// Writes through to `inner` with every line indented, so that the known-parameter table (and
/// its own verdict line) reads as a section of the adaptive one.
struct Indented<'a, 'b> {
    inner: &'a mut fmt::Formatter<'b>,
    line_start: bool,
}

impl fmt::Write for Indented<'_, '_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for piece in s.split_inclusive('\n') {
            if self.line_start {
                self.inner.write_str("  | ")?;
            }
            self.inner.write_str(piece)?;
            self.line_start = piece.ends_with('\n');
        }
        Ok(())
    }
}

impl<B: Verdict> fmt::Display for AdaptiveCertificate<B> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use fmt::Write as _;
        let mark = |item: Item, failures: &Failures| if failures.contains(item) { "FAIL" } else { "ok" };
        let adaptive = self.adaptive_failures();
        writeln!(f, "known-parameter design (the fields' values), for the controller:")?;
        write!(Indented { inner: f, line_start: true }, "{}", self.known)?;
        writeln!(
            f,
            "adaptive design (V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃), {}, {} runs from θ̂(0) = 0, the plant with its true θ,",
            self.scalar, self.runs
        )?;
        if self.until_settled {
            writeln!(f, "  each until |z| settles (at most {:.4} time units): the slowest took {:.4}", self.duration, self.settling)?;
        } else {
            writeln!(f, "  each of {:.4} time units; the slowest to settle took {:.4}", self.duration, self.settling)?;
        }
        if let Some(t) = self.refused {
            writeln!(f, "  a run failed at t = {t} (the law refused or the state left its domain)  FAIL")?;
        }
        let identity = if self.identity_samples.0 == 0 { "INCONCLUSIVE" } else { mark(Item::Identity, &adaptive) };
        writeln!(
            f,
            "  V' + Σc z² = 0      {:>9.2e} (≤ {:.1e}; {} samples decided, {} could not)  {identity}",
            self.identity, self.identity_tolerance, self.identity_samples.0, self.identity_samples.1
        )?;
        writeln!(
            f,
            "  V non-increasing    {:>9.2e} (≤ {:.1e} of V(0))  {}",
            self.v_increase,
            self.v_tolerance,
            mark(Item::StorageRate, &adaptive)
        )?;
        writeln!(f, "  z → 0               {:>9.2e} (≤ {:.1e} of max(1, |z(0)|))  {}", self.final_error, self.settle, mark(Item::Sweep, &adaptive))?;
        writeln!(
            f,
            "  θ̂ bounded           {:>9.2e} (≤ 1 of √(2γV(0)))  {}",
            self.estimate_bound,
            mark(Item::EstimateBound, &adaptive)
        )?;
        writeln!(
            f,
            "  θ̂ → θ (reported)    {} of {} runs within 1 %; worst final error {:.2e}",
            self.estimates_converged, self.runs, self.estimate_error
        )?;
        super::table::write_verdict(f, &self.failures(), AdaptiveDetails(self))
    }
}

/// The failed items with their figures, for the verdict line.
struct AdaptiveDetails<'a, B>(&'a AdaptiveCertificate<B>);

impl<B: Verdict> fmt::Display for AdaptiveDetails<'_, B> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = self.0;
        let mut parts = 0usize;
        let mut sep = |f: &mut fmt::Formatter<'_>| {
            parts += 1;
            if parts > 1 {
                f.write_str("; ")
            } else {
                Ok(())
            }
        };
        let known = c.known.failures();
        if !known.is_empty() {
            sep(f)?;
            write!(f, "known-parameter design: {known}")?;
        }
        let a = c.adaptive_failures();
        if a.contains(Item::Identity) {
            sep(f)?;
            if c.identity_samples.0 == 0 {
                write!(f, "adaptive V' + Σc z² = 0 (inconclusive: no sample decided)")?;
            } else {
                write!(f, "adaptive V' + Σc z² = 0 ({:.2e} > {:.1e})", c.identity, c.identity_tolerance)?;
            }
        }
        if a.contains(Item::StorageRate) {
            sep(f)?;
            write!(f, "adaptive V non-increasing (rose {:.2e} of V(0) > {:.1e})", c.v_increase, c.v_tolerance)?;
        }
        if a.contains(Item::Sweep) {
            sep(f)?;
            match c.refused {
                Some(t) => write!(f, "adaptive runs (one failed at t = {t})")?,
                None => write!(f, "adaptive z → 0 ({:.2e} > {:.1e})", c.final_error, c.settle)?,
            }
        }
        if a.contains(Item::EstimateBound) {
            sep(f)?;
            write!(f, "θ̂ bounded ({:.2e} > 1)", c.estimate_bound)?;
        }
        Ok(())
    }
}

/// The identity at (x, θ̂): V' = Σ z_m ż_m − Σ θ̃_k θ̂'_k/γ_k with ż by Richardson of
/// five-point central differences (steps h and h/2 along the closed-loop flow, h ≈ ε^{1/5} of
/// the state's size over its speed, ε the system's machine epsilon), against −Σc z². Returns
/// the residual relative to the sum of the terms' magnitudes, and whether the stencil's error
/// estimate is below a tenth of `tolerance` there. That estimate is the difference of its two
/// steps plus the rounding of ż, ε·(the largest of the state, θ̂, u and the speed)·1.5/h: near
/// x*, where the flow moves the state by less than its rounding over the stencil, ż cannot be
/// resolved and the state decides nothing (the steps' difference alone would read 0 there).
fn identity_at<const N: usize, const P: usize, const K: usize, S: Scalar, A: AdaptiveSystem<N, P, K, S> + ?Sized>(
    system: &A,
    x: &[S; N],
    estimate: &[S; P],
    r: &[S; K],
    tolerance: f64,
) -> Option<(f64, bool)> {
    let u = system.try_control_with(x, estimate, r).ok()?;
    let dx = widen(&system.dynamics(x, u));
    let de = widen(&system.estimate_rate(x, estimate, r));
    let (xw, ew) = (widen(x), widen(estimate));
    let size = xw.iter().chain(&ew).fold(1.0f64, |m, v| m.max(v.abs()));
    let speed = dx.iter().chain(&de).fold(1.0f64, |m, v| m.max(v.abs()));
    let h = libm::pow(S::EPS, 0.2) * size / speed;
    let z_at = |s: f64| {
        let x: [f64; N] = core::array::from_fn(|i| xw[i] + s * dx[i]);
        let e: [f64; P] = core::array::from_fn(|k| ew[k] + s * de[k]);
        widen(&system.errors(&narrow(&x), &narrow(&e), r))
    };
    let central = |h: f64| {
        let (p2, p1, m1, m2) = (z_at(2.0 * h), z_at(h), z_at(-h), z_at(-2.0 * h));
        let d: [f64; N] = core::array::from_fn(|m| (-p2[m] + 8.0 * p1[m] - 8.0 * m1[m] + m2[m]) / (12.0 * h));
        d
    };
    let (coarse, fine) = (central(h), central(h / 2.0));
    // 1.5 = (1 + 8 + 8 + 1)/12, the stencil's weights on the rounding of each z evaluation.
    let magnitude = size.max(speed).max(u.widen().abs());
    let rounding = 1.5 * S::EPS * magnitude / (h / 2.0);
    let z = widen(&system.errors(x, estimate, r));
    let (theta, gains) = (widen(&system.unknowns()), widen(&system.adaptation_gains()));
    let (mut vdot, mut scale, mut uncertainty) = (0.0, 0.0, 0.0);
    for m in 0..N {
        let zdot = (16.0 * fine[m] - coarse[m]) / 15.0;
        vdot += z[m] * zdot;
        scale += (z[m] * zdot).abs();
        uncertainty += (z[m] * (fine[m] - coarse[m])).abs() + (z[m] * rounding).abs();
    }
    for k in 0..P {
        let term = (theta[k] - ew[k]) * de[k] / gains[k];
        vdot -= term;
        scale += term.abs();
    }
    let decay = system.dissipation(x, estimate, r).widen();
    let scale = scale + decay.abs() + 1e-300;
    let residual = (vdot + decay).abs() / scale;
    Some((residual, uncertainty <= 0.1 * tolerance * scale && residual.is_finite()))
}

/// The adaptive design's certificate, as a [`Certify`](super::Certify) implementation calls it
/// with the known-parameter design's certificate `known` of its controller: runs the system's
/// adaptive law (with a reference, its law at r ≡ 0) from the sweep's starts of `options` with
/// θ̂(0) = 0 and the plant with its true θ, each for the duration of the options' simulation
/// when one is set, else until |z| settles (at most 1e5 steps), and checks V' = −Σc z² at samples of
/// the runs and at the starts and the identity's states of the box with θ̂ ∈ θ ± 1, V
/// non-increasing, |z(T)| within the options' settling tolerance of max(1, |z(0)|), θ̂ bounded,
/// and reports whether θ̂ → θ. The system is evaluated and simulated in its scalar, the checks
/// computed in f64.
pub fn adaptive<'s, const N: usize, const P: usize, const K: usize, S, A, B, I>(
    system: &'s A,
    known: B,
    options: &CertifyOptions<N, I, S>,
) -> AdaptiveCertificate<B>
where
    S: Scalar,
    A: AdaptiveSystem<N, P, K, S> + ?Sized,
    B: Verdict,
    I: Integrator,
    Adaptive<'s, A, P, K, S>: Law<N, S, S, State = [S; P], Reference = [S; K]>,
{
    let r = [S::zero(); K];
    let theta = widen(&system.unknowns());
    let gains = widen(&system.adaptation_gains());
    let until_settled = options.auto_duration;
    let duration = if until_settled {
        MAX_AUTO_STEPS * options.simulation.step().widen()
    } else {
        options.simulation.configured_duration().widen()
    };
    let identity_tolerance = (1e4 * S::EPS).max(1e-6);
    let settle = options.tolerance;
    let mut cert = AdaptiveCertificate {
        known,
        scalar: S::NAME,
        runs: 0,
        duration,
        until_settled,
        settling: 0.0,
        refused: None,
        identity: 0.0,
        identity_samples: (0, 0),
        identity_tolerance,
        v_increase: 0.0,
        v_tolerance: (1e3 * S::EPS).max(1e-8),
        final_error: 0.0,
        settle,
        estimate_bound: 0.0,
        estimates_converged: 0,
        estimate_error: 0.0,
    };
    let norm = |z: &[S; N]| libm::sqrt(z.iter().map(|v| v.widen() * v.widen()).sum::<f64>());
    let note = |cert: &mut AdaptiveCertificate<B>, x: &[S; N], e: &[S; P]| match identity_at(system, x, e, &r, identity_tolerance) {
        Some((residual, true)) => {
            cert.identity_samples.0 += 1;
            cert.identity = cert.identity.max(residual);
        }
        _ => cert.identity_samples.1 += 1,
    };
    // θ̂ at pseudo-random values in θ ± 1 for the states of the box: the identity holds for any θ̂.
    let scattered = |i: usize| -> [S; P] { narrow(&core::array::from_fn(|k| theta[k] + libm::sin(1.7 * (i + k) as f64 + 0.3))) };
    for i in 0..IDENTITY_STATES {
        note(&mut cert, &options.halton_point(options.runs() + i), &scattered(options.runs() + i));
    }
    for i in 0..options.runs() {
        let x0 = options.grid_point(i);
        note(&mut cert, &x0, &scattered(i));
        let e0 = [S::zero(); P];
        let v0 = system.lyapunov(&x0, &e0, &r).widen();
        let z0 = norm(&system.errors(&x0, &e0, &r)).max(1.0);
        let mut last_v = v0;
        let mut step = 0usize;
        let mut settled_at = None;
        // The stencil costs 9 evaluations of z: every 97th sample keeps it a small part of a run.
        let steps_between_checks = 97;
        let law = Adaptive::<A, P, K, S>::new(system, e0);
        let result = options.simulation.run_for(S::narrow(duration), system, &law, x0, |s| {
            let v = system.lyapunov(&s.x, &s.xi, &r).widen();
            cert.v_increase = cert.v_increase.max((v - last_v) / v0.max(1e-300));
            last_v = v;
            for k in 0..P {
                let bound = libm::sqrt(2.0 * gains[k] * v0);
                cert.estimate_bound = cert.estimate_bound.max((theta[k] - s.xi[k].widen()).abs() / bound.max(1e-300));
            }
            if step % steps_between_checks == 0 {
                let (x, e) = (s.x, s.xi);
                note(&mut cert, &x, &e);
            }
            step += 1;
            if settled_at.is_none() && norm(&system.errors(&s.x, &s.xi, &r)) <= settle * z0 {
                settled_at = Some(s.t.widen());
            }
            if until_settled && settled_at.is_some() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        cert.settling = cert.settling.max(settled_at.unwrap_or(f64::INFINITY));
        cert.runs += 1;
        match result {
            Err(e) => {
                cert.refused.get_or_insert(e.t.widen());
            }
            Ok(outcome) => {
                let end = outcome.last;
                cert.final_error = cert.final_error.max(norm(&system.errors(&end.x, &end.xi, &r)) / z0);
                let error = (0..P).fold(0.0f64, |m, k| m.max((end.xi[k].widen() - theta[k]).abs() / theta[k].abs().max(1.0)));
                cert.estimate_error = cert.estimate_error.max(error);
                if error <= 1e-2 {
                    cert.estimates_converged += 1;
                }
            }
        }
    }
    cert
}
