//! How well a run followed its reference: [`TrackingSummary`] (docs/method.md §4).
//!
//! A tracking run is a [`Simulation::run`](crate::simulate::Simulation::run) of the law
//! [`law::Tracking`](crate::law::Tracking); its samples carry the reference values, and
//! [`TrackingSummary`] reads the error `e = x_1 − r_0` from them, for any scalar.
//!
//! The identities that check a tracking law, `ζ' = A(x)ζ` and `Φ' = −(α/2)Φ` along the loop,
//! are [`crate::check::tracking_zeta_residual`] and [`crate::check::tracking_manifold_residual`].
//!
//! ```
//! use pi_runtime::{ControlError, Plant, Tracker};
//! use pi_runtime::law::Tracking;
//! use pi_runtime::reference::Sine;
//! use pi_runtime::simulate::Simulation;
//! use pi_runtime::tracking::TrackingSummary;
//!
//! // A double integrator x1' = x2, x2' = u following r = sin t: the Theorem 1 law with
//! // α = (2, 2) by hand (docs/method.md §4): ζ1 = x1 − r0, ζ2 = x2 − r1 + ζ1, u = r2 − (x2 − r1) − ζ2.
//! struct DoubleIntegrator;
//! impl Plant<2> for DoubleIntegrator {
//!     fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] { [x[1], u] }
//! }
//! struct Law;
//! impl Tracker<2, 3> for Law {
//!     fn track(&self, x: &[f64; 2], r: &[f64; 3]) -> f64 {
//!         let z1 = x[0] - r[0];
//!         let z2 = x[1] - (r[1] - z1);
//!         r[2] - (x[1] - r[1]) - z2
//!     }
//!     fn try_track(&self, x: &[f64; 2], r: &[f64; 3]) -> Result<f64, ControlError> { Ok(self.track(x, r)) }
//! }
//!
//! let sim = Simulation::new().dt(1e-3).duration(20.0);
//! let mut summary = TrackingSummary::new(10.0, 1e-6);
//! let reference = Sine::new(1.0, 1.0, 0.0, 0.0);
//! sim.run(&DoubleIntegrator, &Tracking::new(&Law, &reference), [1.0, 0.0], |s| summary.observe(s))?;
//! assert!(summary.max_abs_error() < 1e-3);      // |e| over t ≥ 10
//! assert!(summary.tube_entry_time().unwrap() < 20.0);
//! # Ok::<(), pi_runtime::simulate::SimError<2>>(())
//! ```

// NaN must fail range checks, hence `!(a <= b)`; `%` rather than `is_multiple_of` for the
// crate's rust-version (1.80).
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::manual_is_multiple_of)]

use crate::simulate::Sample;
use crate::Scalar;

/// How well a run tracked: `max |e|` and the RMS of `e = x_1 − r_0` over the samples with
/// `t ≥ after` (the transient excluded), and the time from which `|e| ≤ tube` holds to the end.
///
/// Feed it every sample ([`Self::observe`]). The RMS is the mean over samples, i.e. the time RMS
/// for the equally spaced samples of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingSummary {
    after: f64,
    tube: f64,
    max_abs_error: f64,
    max_abs_error_at: f64,
    sum_of_squares: f64,
    counted: usize,
    entered: Option<f64>,
}

impl TrackingSummary {
    /// Statistics over `t ≥ after`; the tube `|e| ≤ tube`.
    pub fn new(after: f64, tube: f64) -> Self {
        TrackingSummary {
            after,
            tube,
            max_abs_error: 0.0,
            max_abs_error_at: f64::NAN,
            sum_of_squares: 0.0,
            counted: 0,
            entered: None,
        }
    }
    /// Records one sample of a run with a reference: its error `x_1 − r_0`, widened to f64.
    pub fn observe<const N: usize, S: Scalar, U, const K: usize, X>(&mut self, s: &Sample<N, S, U, [S; K], X>) {
        let first = |v: &[S]| v.first().map_or(0.0, |v| v.widen());
        self.observe_error(s.t.widen(), first(&s.x) - first(&s.r));
    }
    /// Records the error `e` at time `t` (for errors not read from a [`Sample`]).
    pub(crate) fn observe_error(&mut self, t: f64, e: f64) {
        let a = libm::fabs(e);
        if a <= self.tube {
            if self.entered.is_none() {
                self.entered = Some(t);
            }
        } else {
            self.entered = None; // also for NaN
        }
        if t >= self.after {
            if !(a <= self.max_abs_error) {
                self.max_abs_error = a;
                self.max_abs_error_at = t;
            }
            self.sum_of_squares += e * e;
            self.counted += 1;
        }
    }
    /// `max |e|` over the samples with `t ≥ after` (0 before any).
    pub fn max_abs_error(&self) -> f64 {
        self.max_abs_error
    }
    /// When [`Self::max_abs_error`] occurred (NaN before any sample with `t ≥ after`).
    pub fn max_abs_error_at(&self) -> f64 {
        self.max_abs_error_at
    }
    /// `sqrt(mean e²)` over the samples with `t ≥ after` (NaN before any).
    pub fn rms_error(&self) -> f64 {
        if self.counted == 0 {
            f64::NAN
        } else {
            libm::sqrt(self.sum_of_squares / self.counted as f64)
        }
    }
    /// The time of the first sample of the final stretch with `|e| ≤ tube`; `None` if the last
    /// sample is outside the tube.
    pub fn tube_entry_time(&self) -> Option<f64> {
        self.entered
    }
    /// The `after` of [`Self::new`].
    pub fn after(&self) -> f64 {
        self.after
    }
    /// The tube radius.
    pub fn tube(&self) -> f64 {
        self.tube
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::{tracking_manifold_residual, tracking_zeta_residual};
    use crate::invariance::DecayMonitor;
    use crate::{Plant, Tracker};
    use crate::law::Tracking;
    use crate::reference::{Constant, Reference, RestToRest, Sine};
    use crate::simulate::{SimErrorKind, Simulation};
    use crate::ControlError;
    use core::ops::ControlFlow;

    /// `x1' = −x1³ + x2`, `x2' = u` (E1 shortened to n = 2).
    struct Cubic;
    impl Plant<2> for Cubic {
        fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
            [-x[0] * x[0] * x[0] + x[1], u]
        }
    }

    /// The Theorem 1 tracking law of [`Cubic`] by hand (docs/method.md §4), gains α:
    /// φ_0 = r0, ζ1 = x1 − r0, φ_1 = x1³ − (α1/2)ζ1 + r1, ζ2 = x2 − φ_1,
    /// b2 = (α2/2)ζ2 − (3x1² − α1/2)(−x1³ + x2) − (α1/2) r1 − r2, u = −b2.
    /// `drop_r2` removes the `− r2` term: a law with one reference term missing.
    struct CubicLaw {
        alpha: [f64; 2],
        drop_r2: bool,
    }
    impl CubicLaw {
        fn zeta(&self, x: &[f64; 2], r: &[f64; 3]) -> [f64; 2] {
            let z1 = x[0] - r[0];
            [z1, x[1] - (x[0].powi(3) - 0.5 * self.alpha[0] * z1 + r[1])]
        }
        fn a(&self) -> [[f64; 2]; 2] {
            [[-0.5 * self.alpha[0], 1.0], [0.0, -0.5 * self.alpha[1]]]
        }
    }
    impl Tracker<2, 3> for CubicLaw {
        fn track(&self, x: &[f64; 2], r: &[f64; 3]) -> f64 {
            let [a1, a2] = self.alpha;
            let z2 = self.zeta(x, r)[1];
            let r2 = if self.drop_r2 { 0.0 } else { r[2] };
            -(0.5 * a2 * z2 - (3.0 * x[0] * x[0] - 0.5 * a1) * (-x[0].powi(3) + x[1]) - 0.5 * a1 * r[1] - r2)
        }
        fn try_track(&self, x: &[f64; 2], r: &[f64; 3]) -> Result<f64, ControlError> {
            if let Some(index) = x.iter().position(|v| !v.is_finite()) {
                return Err(ControlError::NonFiniteState { index });
            }
            Ok(self.track(x, r))
        }
    }

    const LAW: CubicLaw = CubicLaw {
        alpha: [2.0, 6.0],
        drop_r2: false,
    };
    const WRONG: CubicLaw = CubicLaw {
        alpha: [2.0, 6.0],
        drop_r2: true,
    };

    /// Deterministic pseudo-random numbers in [−1, 1) (a 64-bit LCG; no dependency).
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn zeta_identity_holds_for_the_law_and_fails_without_a_reference_term() {
        // 200 random (x, r) in [−2, 2]²×[−2, 2]³: the correct law's residual is finite-difference
        // noise (ε^{4/5}-relative ≈ 1e-12 times a scale up to ~100, curvature O(h⁴) ≈ 1e-12):
        // 1e-8 is far above it. Dropping −r2 changes ζ2' by r2, so the residual is
        // |r2|/(1 + …) — at least 1e-3 whenever |r2| > 0.1.
        let mut seed = 7u64;
        let (mut worst, mut worst_wrong_min) = (0.0f64, f64::INFINITY);
        for _ in 0..200 {
            let x = [2.0 * uniform(&mut seed), 2.0 * uniform(&mut seed)];
            let r = [
                2.0 * uniform(&mut seed),
                2.0 * uniform(&mut seed),
                2.0 * uniform(&mut seed),
            ];
            let res = tracking_zeta_residual(&Cubic, &LAW, |x, r| LAW.zeta(x, r), &LAW.a(), &x, &r).unwrap();
            worst = worst.max(res);
            if r[2].abs() > 0.1 {
                let bad = tracking_zeta_residual(&Cubic, &WRONG, |x, r| LAW.zeta(x, r), &LAW.a(), &x, &r).unwrap();
                worst_wrong_min = worst_wrong_min.min(bad);
            }
        }
        assert!(worst < 1e-8, "correct law: {worst:e}");
        assert!(worst_wrong_min > 1e-3, "law without r2: {worst_wrong_min:e}");
    }

    /// `ζ(t) = e^{At} ζ(0)` for A = [[−1, 1], [0, −3]] (α = (2, 6)).
    fn zeta_exact(z0: [f64; 2], t: f64) -> [f64; 2] {
        let (e1, e3) = ((-t).exp(), (-3.0 * t).exp());
        [z0[0] * e1 + z0[1] * (e1 - e3) / 2.0, z0[1] * e3]
    }

    /// Largest |ζ(x(t), r(t)) − e^{At}ζ(0)| over an every-stage run with step `dt`.
    fn zeta_error_along_run(dt: f64) -> f64 {
        let reference = Sine::new(0.8, 2.0, 0.3, 0.1);
        let sim = Simulation::new().dt(dt).duration(4.0);
        let x0 = [1.0, -0.5];
        let z0 = LAW.zeta(&x0, &reference.at(0.0));
        let mut worst = 0.0f64;
        sim.run(&Cubic, &Tracking::new(&LAW, &reference), x0, |s| {
            let (z, exact) = (LAW.zeta(&s.x, &s.r), zeta_exact(z0, s.t));
            worst = worst.max((z[0] - exact[0]).abs().max((z[1] - exact[1]).abs()));
        })
        .unwrap();
        worst
    }

    #[test]
    fn every_stage_runs_integrate_the_time_varying_loop_at_full_order() {
        // The tracking error coordinates obey the linear ζ' = Aζ exactly, so ζ(t) is known in
        // closed form. RK4 with the reference at each stage's own time is fourth order: the
        // error falls ~16× per halving of dt (with the reference frozen over a step it would be
        // first order, about 1e-2 at dt = 1e-2).
        let (coarse, fine) = (zeta_error_along_run(2e-2), zeta_error_along_run(1e-2));
        assert!(fine < 1e-7, "{fine:e}");
        let ratio = coarse / fine;
        assert!(ratio > 12.0 && ratio < 20.0, "{coarse:e} / {fine:e} = {ratio}");
    }

    #[test]
    fn zero_order_hold_samples_state_and_reference_together() {
        // Period 0.05 over dt = 0.01: u changes only every fifth step, and equals the law at the
        // sampled state and reference; the recorded r is the true reference at every step.
        let reference = Sine::new(1.0, 1.0, 0.0, 0.0);
        let sim = Simulation::new().dt(0.01).duration(1.0).zero_order_hold(0.05);
        let mut held = (f64::NAN, 0usize);
        let mut k = 0usize;
        let out = sim
            .run(&Cubic, &Tracking::new(&LAW, &reference), [0.5, 0.0], |s| {
                let r: [f64; 3] = reference.at(s.t);
                assert_eq!(s.r, r);
                if k % 5 == 0 {
                    assert_eq!(s.u, LAW.track(&s.x, &r));
                    held = (s.u, k);
                } else {
                    assert_eq!(s.u, held.0, "step {k}: the input changed between samples");
                }
                k += 1;
            })
            .unwrap();
        assert_eq!((out.steps, k), (100, 101));
    }

    #[test]
    fn saturation_clamps_the_tracking_input() {
        let sim = Simulation::new().dt(1e-3).duration(2.0).saturation(-0.5, 0.5);
        let mut seen = 0.0f64;
        let out = sim
            .run(&Cubic, &Tracking::new(&LAW, &Constant::new(1.0)), [0.0, 0.0], |s| {
                seen = seen.max(s.u.abs())
            })
            .unwrap();
        assert!(out.saturated && out.peak_abs_u <= 0.5 && seen <= 0.5);
    }

    #[test]
    fn failures_are_typed_and_located() {
        let sim = Simulation::new().dt(0.01).duration(1.0);
        // A reference that breaks at t = 0.5.
        let broken = |t: f64| -> [f64; 3] { [if t < 0.5 { 0.0 } else { f64::NAN }, 0.0, 0.0] };
        let e = sim.run(&Cubic, &Tracking::new(&LAW, &broken), [0.1, 0.0], |_| {}).unwrap_err();
        assert_eq!(e.kind, SimErrorKind::NonFiniteReference { order: 0, at: 0.5 });
        assert!((e.t - 0.49).abs() < 1e-12, "{}", e.t); // the step whose last stage hit t = 0.5
                                                        // The tracker's own refusal, and a bad configuration.
        let e = sim
            .run(&Cubic, &Tracking::new(&LAW, &Constant::new(0.0)), [f64::NAN, 0.0], |_| {})
            .unwrap_err();
        assert_eq!(e.kind, SimErrorKind::NonFiniteState { index: 0 });
        struct Refuses;
        impl Tracker<2, 3> for Refuses {
            fn track(&self, _: &[f64; 2], _: &[f64; 3]) -> f64 {
                f64::NAN
            }
            fn try_track(&self, _: &[f64; 2], _: &[f64; 3]) -> Result<f64, ControlError> {
                Err(ControlError::SingularInputGain { value: 0.0 })
            }
        }
        let e = sim
            .run(&Cubic, &Tracking::new(&Refuses, &Constant::new(0.0)), [0.0, 0.0], |_| {})
            .unwrap_err();
        let refused = SimErrorKind::Control(ControlError::SingularInputGain { value: 0.0 });
        assert_eq!(e.kind, refused);
        let e = Simulation::new()
            .dt(-1.0)
            .run(&Cubic, &Tracking::new(&LAW, &Constant::new(0.0)), [0.0; 2], |_| {});
        assert!(matches!(e.unwrap_err().kind, SimErrorKind::InvalidConfig(_)));
    }

    #[test]
    fn the_callback_can_stop_the_run() {
        let sim = Simulation::new().dt(0.01).duration(10.0);
        let out = sim
            .run(&Cubic, &Tracking::new(&LAW, &Constant::new(0.0)), [0.1, 0.0], |s| {
                if s.t >= 1.0 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            })
            .unwrap();
        assert!(out.stopped_early && (out.last.t - 1.0).abs() < 1e-12);
    }

    #[test]
    fn summary_statistics_on_a_known_error_signal() {
        // e = 1, −1, 0.5, 0.1, 0.05, 0.2, 0.05 at t = 0..6, tube 0.1, after 2: max |e| over t ≥ 2
        // is 0.5 (t = 2), RMS = sqrt((0.25 + 0.01 + 0.0025 + 0.04 + 0.0025)/5), and the error
        // enters the tube for good at t = 6 (it left it at t = 5).
        let mut s = TrackingSummary::new(2.0, 0.1);
        for (t, e) in [1.0, -1.0, 0.5, 0.1, 0.05, 0.2, 0.05].into_iter().enumerate() {
            s.observe_error(t as f64, e);
        }
        assert_eq!((s.max_abs_error(), s.max_abs_error_at()), (0.5, 2.0));
        let rms = ((0.25 + 0.01 + 0.0025 + 0.04 + 0.0025) / 5.0f64).sqrt();
        assert!((s.rms_error() - rms).abs() < 1e-15);
        assert_eq!(s.tube_entry_time(), Some(6.0));
        // A NaN error is outside every tube and is the worst error.
        s.observe_error(7.0, f64::NAN);
        assert_eq!(s.tube_entry_time(), None);
        assert!(s.max_abs_error().is_nan());
    }

    /// `x1' = x2`, `x2' = u` on the tracking manifold Φ = x2 − r1 + c(x1 − r0) (uses r0, r1, so
    /// K = 3): u = −(L_fΦ + ∂_tΦ + (α/2)Φ)/L_gΦ = −(c x2 − r2 − c r1 + (α/2)Φ) (docs/method.md §4).
    struct DoubleIntegrator;
    impl Plant<2> for DoubleIntegrator {
        fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
            [x[1], u]
        }
    }
    struct ManifoldLaw {
        c: f64,
        alpha: f64,
        drop_r2: bool,
    }
    impl ManifoldLaw {
        fn phi(&self, x: &[f64; 2], r: &[f64; 3]) -> f64 {
            x[1] - r[1] + self.c * (x[0] - r[0])
        }
    }
    impl Tracker<2, 3> for ManifoldLaw {
        fn track(&self, x: &[f64; 2], r: &[f64; 3]) -> f64 {
            let r2 = if self.drop_r2 { 0.0 } else { r[2] };
            -(self.c * x[1] - r2 - self.c * r[1] + 0.5 * self.alpha * self.phi(x, r))
        }
        fn try_track(&self, x: &[f64; 2], r: &[f64; 3]) -> Result<f64, ControlError> {
            Ok(self.track(x, r))
        }
    }

    #[test]
    fn manifold_identity_and_decay_along_a_run() {
        let law = ManifoldLaw {
            c: 3.0,
            alpha: 4.0,
            drop_r2: false,
        };
        let wrong = ManifoldLaw { drop_r2: true, ..law };
        let reference = Sine::new(1.0, 1.5, 0.0, 0.0);
        // Pointwise, at states of a run (r2 = −2.25 sin 1.5t is rarely small): the correct law's
        // residual is finite-difference noise (< 1e-9: Φ is affine here, only rounding remains);
        // without r2 it is |r2|/(1 + …).
        let sim = Simulation::new().dt(1e-3).duration(4.0);
        let (mut good, mut bad) = (0.0f64, 0.0f64);
        let mut decay = DecayMonitor::new(law.alpha, 1e-3).unwrap();
        sim.run(&DoubleIntegrator, &Tracking::new(&law, &reference), [1.0, 1.0], |s| {
            let phi = |x: &[f64; 2], r: &[f64; 3]| law.phi(x, r);
            good = good.max(tracking_manifold_residual(&DoubleIntegrator, &law, phi, law.alpha, &s.x, &s.r).unwrap());
            bad = bad.max(tracking_manifold_residual(&DoubleIntegrator, &wrong, phi, law.alpha, &s.x, &s.r).unwrap());
            decay.observe_value(s.t, law.phi(&s.x, &s.r), 1e-12).unwrap();
        })
        .unwrap();
        assert!(good < 1e-9, "{good:e}");
        assert!(bad > 0.1, "{bad:e}");
        // Along the run Φ(t) = Φ(0) e^{−αt/2}: for affine Φ RK4 maps Φ like the scalar ODE, so
        // the deviation is RK4's per-step error (z = αh/2 = 2e-3: n z⁵/120 ≈ 1e-12 relative) —
        // here the stages see r at their own times, and Φ's reference part is smooth.
        let report = decay.report();
        assert!(report.max_relative_residual < 1e-8, "{:e}", report.max_relative_residual);
        let mut wrong_decay = DecayMonitor::new(law.alpha, 1e-3).unwrap();
        sim.run(&DoubleIntegrator, &Tracking::new(&wrong, &reference), [1.0, 1.0], |s| {
            wrong_decay.observe_value(s.t, law.phi(&s.x, &s.r), 1e-12).unwrap()
        })
        .unwrap();
        let wrong_report = wrong_decay.report();
        assert!(wrong_report.max_residual_vs_phi0 > 0.1, "{:e}", wrong_report.max_residual_vs_phi0);
    }

    #[test]
    fn rest_to_rest_is_followed_exactly_once_on_the_reference_state() {
        // Starting on the desired trajectory (ζ(0) = 0), ζ stays 0: x1 follows the move to the
        // integrator's accuracy (RK4, dt = 1e-3: ~1e-12).
        let mv = RestToRest::<3>::new(0.0, 1.0, 0.5, 2.0);
        let r0: [f64; 3] = mv.at(0.0);
        let x0 = [r0[0], r0[0].powi(3) + r0[1]];
        let mut summary = TrackingSummary::new(0.0, 1e-9);
        Simulation::new()
            .dt(1e-3)
            .duration(4.0)
            .run(&Cubic, &Tracking::new(&LAW, &mv), x0, |s| summary.observe(s))
            .unwrap();
        assert!(summary.max_abs_error() < 1e-10, "{:e}", summary.max_abs_error());
        assert_eq!(summary.tube_entry_time(), Some(0.0));
    }

    #[cfg(feature = "std")]
    #[test]
    fn trajectory_csv_has_reference_and_error_columns() {
        use std::string::String;
        use std::vec::Vec;
        let sim = Simulation::new().dt(0.1).duration(0.2);
        let (traj, result) = sim.record(&Cubic, &Tracking::new(&LAW, &Constant::new(0.25)), [1.0, 0.0]);
        result.unwrap();
        assert_eq!(traj.len(), 3);
        let mut csv = Vec::new();
        traj.write_csv(&mut csv, None).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("t,x1,x2,u,r0,r1,r2,e"));
        let first: Vec<f64> = lines.next().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
        let u = LAW.track(&[1.0, 0.0], &[0.25, 0.0, 0.0]);
        assert_eq!(first, [0.0, 1.0, 0.0, u, 0.25, 0.0, 0.0, 0.75]);
    }
}
