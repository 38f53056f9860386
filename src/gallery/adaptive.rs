//! The adaptive gallery (docs/method.md §9): three of the paper's plants with parameters the law
//! is not told (`paper::{LevLoad, SlotineUnknown, MotorLoad}`), each run with the plant keeping its
//! true values and the adaptive law starting from a wrong estimate. The examples
//! `adaptive_maglev`, `adaptive_slotine` and `adaptive_motor` print and plot these studies;
//! `tests/adaptive_gallery.rs` checks their outcomes.

use std::prelude::rust_2021::*;

use pi_runtime::adaptive::{Adaptive, AdaptiveSystem};
use pi_runtime::law::Tracking;
pub use crate::paper::{LevLoad, MotorLoad, SlotineTrackingUnknown, SlotineUnknown};
use pi_runtime::reference::{Reference, RestToRest};
use pi_runtime::simulate::Simulation;

/// A time series.
pub type Series = Vec<(f64, f64)>;

/// The payload study: the fixed law built for the empty ball against the adaptive one.
pub struct MaglevStudy {
    /// The true payload weight.
    pub load: f64,
    /// x1(T) under the fixed law (its steady-state offset; the target is x1 = 0).
    pub fixed_offset: f64,
    /// x1(T) under the adaptive law.
    pub adaptive_offset: f64,
    /// θ̂(T).
    pub estimate: f64,
    /// max over the run of V(t) − V(t − dt), relative to V(0): ≤ 0 up to rounding.
    pub v_increase: f64,
    /// x1(t) under each law, and θ̂(t).
    pub fixed: Series,
    /// x1(t) under the adaptive law.
    pub adaptive: Series,
    /// θ̂(t).
    pub estimates: Series,
}

/// Where every maglev run starts: near the empty ball's equilibrium.
pub const MAGLEV_X0: [f64; 3] = [0.1, 0.0, 110.0];

/// Every `every`-th sample as (t, value).
fn keep<T>(samples: &mut Series, step: usize, every: usize, t: f64, value: T)
where
    T: Into<f64>,
{
    if step % every == 0 {
        samples.push((t, value.into()));
    }
}

/// Runs E2 with `load` for `duration` (RK4, dt = 1e-3).
pub fn maglev(load: f64, duration: f64) -> MaglevStudy {
    let plant = LevLoad::paper(load);
    let fixed_law = LevLoad::paper(0.0);
    let sim = Simulation::new().dt(1e-3).duration(duration);
    let mut fixed = Vec::new();
    let mut step = 0;
    let outcome = sim.run(&plant, &fixed_law, MAGLEV_X0, |s| {
        keep(&mut fixed, step, 20, s.t, s.x[0]);
        step += 1;
    });
    let fixed_offset = outcome.map(|o| o.last.x[0]).unwrap_or(f64::NAN);
    let (mut adaptive, mut estimates) = (Vec::new(), Vec::new());
    let (mut step, mut last_v, mut v_increase) = (0, f64::NAN, f64::NEG_INFINITY);
    let v0 = plant.lyapunov(&MAGLEV_X0, &[0.0], &[]);
    let law = Adaptive::new(&plant, [0.0]);
    let end = sim.run(&plant, &law, MAGLEV_X0, |s| {
        keep(&mut adaptive, step, 20, s.t, s.x[0]);
        keep(&mut estimates, step, 20, s.t, s.xi[0]);
        let v = plant.lyapunov(&s.x, &s.xi, &[]);
        if last_v.is_finite() {
            v_increase = v_increase.max((v - last_v) / v0);
        }
        last_v = v;
        step += 1;
    });
    let (adaptive_offset, estimate) = end.map(|e| (e.last.x[0], e.last.xi[0])).unwrap_or((f64::NAN, f64::NAN));
    MaglevStudy { load, fixed_offset, adaptive_offset, estimate, v_increase, fixed, adaptive, estimates }
}

/// The paper's M5 initial state.
pub const SLOTINE_X0: [f64; 3] = [0.5, -0.5, -0.2];

/// The estimates the Slotine runs start from: θ̂(0) = 0 and the paper's wrong θ of its
/// robustness study.
pub const SLOTINE_STARTS: [(&str, [f64; 4]); 2] = [("theta_hat(0) = 0", [0.0; 4]), ("theta_hat(0) = (-2,-3,-4,-6)", [-2.0, -3.0, -4.0, -6.0])];

/// One adaptive run of M5.
pub struct SlotineRun {
    /// Which start.
    pub label: &'static str,
    /// |Φ(T)| and |x1(T)|.
    pub final_phi: f64,
    /// |x1(T)| = |e_1(T)|.
    pub final_e1: f64,
    /// θ̂(T).
    pub estimate: [f64; 4],
    /// max relative increase of V between steps.
    pub v_increase: f64,
    /// |Φ(t)|, |x1(t)|, and θ̂_k(t).
    pub phi: Series,
    /// |x1(t)|.
    pub e1: Series,
    /// θ̂_k(t).
    pub estimates: [Series; 4],
}

/// Both M5 runs over `duration` (RK4, dt = 1e-3).
pub fn slotine(duration: f64) -> Vec<SlotineRun> {
    let plant = SlotineUnknown::paper();
    SLOTINE_STARTS
        .iter()
        .map(|&(label, start)| {
            let (mut phi, mut e1) = (Vec::new(), Vec::new());
            let mut estimates: [Series; 4] = Default::default();
            let (mut step, mut last_v, mut v_increase) = (0, f64::NAN, f64::NEG_INFINITY);
            let v0 = plant.lyapunov(&SLOTINE_X0, &start, &[]);
            let law = Adaptive::new(&plant, start);
            let end = Simulation::new().dt(1e-3).duration(duration).run(&plant, &law, SLOTINE_X0, |s| {
                keep(&mut phi, step, 10, s.t, plant.manifold(&s.x).abs());
                keep(&mut e1, step, 10, s.t, s.x[0].abs());
                for (k, series) in estimates.iter_mut().enumerate() {
                    keep(series, step, 10, s.t, s.xi[k]);
                }
                let v = plant.lyapunov(&s.x, &s.xi, &[]);
                if last_v.is_finite() {
                    v_increase = v_increase.max((v - last_v) / v0);
                }
                last_v = v;
                step += 1;
            });
            let (final_phi, final_e1, estimate) = match end.map(|o| o.last) {
                Ok(e) => (plant.manifold(&e.x).abs(), e.x[0].abs(), e.xi),
                Err(_) => (f64::NAN, f64::NAN, [f64::NAN; 4]),
            };
            SlotineRun { label, final_phi, final_e1, estimate, v_increase, phi, e1, estimates }
        })
        .collect()
}

/// One ST run tracking x1d = sin t: a fixed law (ST's, built with a θ) or the adaptive law on
/// the θ-free Φ of [`SlotineTrackingUnknown`] (from a θ̂(0)).
pub struct SlotineTrackingRun {
    /// Legend label.
    pub label: String,
    /// RMS of e = x1 − xd over t ∈ [10, T] (the paper's window).
    pub rms_error: f64,
    /// |Φ(T)|, of the law's own manifold.
    pub final_phi: f64,
    /// θ̂(T) (the fixed laws: their θ).
    pub estimate: [f64; 4],
    /// max step increase of V relative to V(0) (the fixed laws: NaN).
    pub v_increase: f64,
}

/// ST with α1 = `a1` tracking sin t from x0 = (0.5, −0.5, −0.2) over `duration` (RK4, dt =
/// 1e-3): ST's fixed law built with each θ of the paper's robustness study, and the adaptive law
/// on the θ-free manifold from θ̂(0) = each of those θ, the plant keeping the nominal θ.
pub fn slotine_tracking(a1: f64, duration: f64) -> Vec<SlotineTrackingRun> {
    use super::slotine_tracking::{reference, system, AFTER, ROBUST_THETA, THETA, X0};
    let sim = Simulation::new().dt(1e-3).duration(duration);
    let plant = system(THETA, a1);
    let xd = reference();
    let stats = |sq: f64, count: usize| if count > 0 { (sq / count as f64).sqrt() } else { f64::NAN };
    let mut runs = Vec::new();
    for (name, theta) in [("the true theta", THETA)].into_iter().chain(ROBUST_THETA) {
        let fixed = system(theta, a1);
        let (mut sq, mut count) = (0.0, 0usize);
        let end = sim.run(&plant, &Tracking::new(&fixed, &xd), X0, |s| {
            if s.t >= AFTER {
                sq += (s.x[0] - s.r[0]).powi(2);
                count += 1;
            }
        });
        let (rms_error, final_phi) = match end {
            Ok(o) => (stats(sq, count), fixed.tracking_manifold(&o.last.x, &o.last.r).abs()),
            Err(_) => (f64::NAN, f64::NAN),
        };
        runs.push(SlotineTrackingRun {
            label: format!("fixed ST law, {name}"),
            rms_error,
            final_phi,
            estimate: theta,
            v_increase: f64::NAN,
        });
    }
    let adaptive = SlotineTrackingUnknown::paper(a1);
    for (name, theta) in ROBUST_THETA {
        let law = Adaptive::tracking(&adaptive, theta, &xd);
        let (mut sq, mut count) = (0.0, 0usize);
        let v0 = adaptive.lyapunov(&X0, &theta, &xd.at(0.0));
        let (mut last_v, mut v_increase) = (v0, f64::NEG_INFINITY);
        let end = sim.run(&adaptive, &law, X0, |s| {
            let v = adaptive.lyapunov(&s.x, &s.xi, &s.r);
            v_increase = v_increase.max((v - last_v) / v0);
            last_v = v;
            if s.t >= AFTER {
                sq += (s.x[0] - s.r[0]).powi(2);
                count += 1;
            }
        });
        let (rms_error, final_phi, estimate) = match end {
            Ok(o) => (stats(sq, count), adaptive.tracking_manifold(&o.last.x, &o.last.r).abs(), o.last.xi),
            Err(_) => (f64::NAN, f64::NAN, [f64::NAN; 4]),
        };
        runs.push(SlotineTrackingRun { label: format!("adaptive, θ-free Φ, θ̂(0): {name}"), rms_error, final_phi, estimate, v_increase });
    }
    runs
}

/// The motor's move: 0 → π/2 rad in 2 s from t = 0.5, then rest.
pub fn motor_reference() -> RestToRest<4> {
    RestToRest::new(0.0, core::f64::consts::FRAC_PI_2, 0.5, 2.0)
}

/// The motor study.
pub struct MotorStudy {
    /// The true (θ_b, load).
    pub theta: [f64; 2],
    /// |x1(T) − r(T)| under the known-parameter law built with θ_b = load = 0.
    pub fixed_error: f64,
    /// |x1(T) − r(T)| under the adaptive law from θ̂(0) = 0.
    pub adaptive_error: f64,
    /// max |x1 − r| during the move, adaptive.
    pub adaptive_peak_error: f64,
    /// θ̂(T).
    pub estimate: [f64; 2],
    /// e(t) = x1 − r under each law.
    pub fixed: Series,
    /// e(t) adaptive.
    pub adaptive: Series,
    /// θ̂_k(t).
    pub estimates: [Series; 2],
}

/// Runs E3 tracking the move with friction θ_b and load torque `load` for `duration` (RK4,
/// dt = 1e-4: h·θ_d = 0.31).
pub fn motor(theta_b: f64, load: f64, duration: f64) -> MotorStudy {
    let plant = MotorLoad::paper(theta_b, load);
    let fixed_law = MotorLoad::paper(0.0, 0.0);
    let reference = motor_reference();
    let dt = 1e-4;
    // The fixed law: the known-parameter tracking law with θ_b = load = 0, the plant true.
    let mut fixed = Vec::new();
    let mut step = 0;
    let mut fixed_error = f64::NAN;
    let sim = Simulation::new().dt(dt).duration(duration);
    let end = sim.run(&plant, &Tracking::new(&fixed_law, &reference), [0.0; 3], |s| {
        keep(&mut fixed, step, 100, s.t, s.x[0] - s.r[0]);
        fixed_error = (s.x[0] - s.r[0]).abs();
        step += 1;
    });
    if end.is_err() {
        fixed_error = f64::NAN;
    }
    let (mut adaptive, mut estimates, mut peak) = (Vec::new(), <[Series; 2]>::default(), 0.0f64);
    let mut step = 0;
    let law = Adaptive::tracking(&plant, [0.0; 2], &reference);
    let end = sim.run(&plant, &law, [0.0; 3], |s| {
        keep(&mut adaptive, step, 100, s.t, s.x[0] - s.r[0]);
        for (k, series) in estimates.iter_mut().enumerate() {
            keep(series, step, 100, s.t, s.xi[k]);
        }
        peak = peak.max((s.x[0] - s.r[0]).abs());
        step += 1;
    });
    let (adaptive_error, estimate) = end.map(|e| ((e.last.x[0] - e.last.r[0]).abs(), e.last.xi)).unwrap_or((f64::NAN, [f64::NAN; 2]));
    MotorStudy { theta: [theta_b, load], fixed_error, adaptive_error, adaptive_peak_error: peak, estimate, fixed, adaptive, estimates }
}

/// The figures of the studies (`pi_runtime::plot`).
pub mod figures {
    use std::prelude::rust_2021::*;

    use pi_runtime::plot::{Axis, Curve, Figure, Panel};

    use super::{MaglevStudy, MotorStudy, Series, SlotineRun};

    /// The palette entries of the series, one each, so that no two series of a figure share a
    /// colour: the fixed law, the adaptive law (or the first start), θ̂ and the true θ.
    const FIXED: usize = 1;
    const ADAPTIVE: usize = 0;
    const ESTIMATE: usize = 3;
    const TRUE_VALUE: usize = 2;

    fn abs(series: &Series) -> Series {
        series.iter().map(|&(t, v)| (t, v.abs())).collect()
    }

    fn constant(series: &Series, value: f64) -> Series {
        match (series.first(), series.last()) {
            (Some(&(t0, _)), Some(&(t1, _))) => vec![(t0, value), (t1, value)],
            _ => Vec::new(),
        }
    }

    /// x1 under both laws, the offset on a log scale, and θ̂(t) against the true weight.
    pub fn maglev(s: &MaglevStudy) -> Figure {
        Figure::new("E2 with an unknown payload: fixed law (built for the empty ball) vs adaptive")
            .panel(
                Panel::new(Axis::new("x1: ball position", "model units"))
                    .curve(Curve::new("fixed law", s.fixed.clone()).color(FIXED))
                    .curve(Curve::new("adaptive law", s.adaptive.clone()).color(ADAPTIVE)),
            )
            .panel(
                Panel::log(Axis::new("|x1|: offset", "model units"))
                    .curve(Curve::new("fixed law", abs(&s.fixed)).color(FIXED))
                    .curve(Curve::new("adaptive law", abs(&s.adaptive)).color(ADAPTIVE))
                    .floor(1e-12),
            )
            .panel(
                Panel::new(Axis::new("payload weight", "model units"))
                    .curve(Curve::new("estimate θ̂(t)", s.estimates.clone()).color(ESTIMATE))
                    .curve(Curve::new("true weight θ", constant(&s.estimates, s.load)).dashed().color(TRUE_VALUE)),
            )
    }

    /// |Φ| and |e_1| on log scales, and each θ̂_k(t) against θ_k, for both starts.
    pub fn slotine(runs: &[SlotineRun], theta: [f64; 4]) -> Figure {
        let mut phi = Panel::log(Axis::new("|Φ|", "model units")).floor(1e-13);
        let mut e1 = Panel::log(Axis::new("|e1| = |x1|", "model units")).floor(1e-13);
        for (i, r) in runs.iter().enumerate() {
            phi = phi.curve(Curve::new(r.label, r.phi.clone()).color(i));
            e1 = e1.curve(Curve::new(r.label, r.e1.clone()).color(i));
        }
        let mut fig = Figure::new("M5 with all four θ unknown: adaptive law from two wrong estimates").panel(phi).panel(e1);
        for (k, name) in ["θ_a", "θ_b", "θ_c", "θ_d"].iter().enumerate() {
            let mut p = Panel::new(Axis::new(format!("{name}: estimate"), "model units"));
            for (i, r) in runs.iter().enumerate() {
                p = p.curve(Curve::new(r.label, r.estimates[k].clone()).color(i));
            }
            let true_line = constant(&runs[0].estimates[k], theta[k]);
            fig = fig.panel(p.curve(Curve::new("true θ", true_line).dashed().color(TRUE_VALUE)));
        }
        fig
    }

    /// The tracking error under both laws, and θ̂(t) against (θ_b, load).
    pub fn motor(s: &MotorStudy) -> Figure {
        let mut fig = Figure::new("E3 tracking a rest-to-rest move with unknown friction and load torque")
            .panel(
                Panel::log(Axis::new("|x1 − r|", "rad"))
                    .curve(Curve::new("fixed law", abs(&s.fixed)).color(FIXED))
                    .curve(Curve::new("adaptive law", abs(&s.adaptive)).color(ADAPTIVE))
                    .floor(1e-12),
            );
        for (k, name) in ["θ_b: viscous friction", "load torque"].iter().enumerate() {
            fig = fig.panel(
                Panel::new(Axis::new(*name, "model units"))
                    .curve(Curve::new("estimate θ̂(t)", s.estimates[k].clone()).color(ESTIMATE))
                    .curve(Curve::new("true θ", constant(&s.estimates[k], s.theta[k])).dashed().color(TRUE_VALUE)),
            );
        }
        fig
    }

}
