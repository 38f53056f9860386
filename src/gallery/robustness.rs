//! What `examples/robustness.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::check::closed_loop_eigenvalues;
use pi_runtime::simulate::{distance, Simulation};

use crate::gallery;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use crate::paper::MagLev;

/// The true plant: the paper's parameters.
pub fn plant() -> MagLev {
    MagLev::paper()
}

/// (label, factor on m_b, factor on c_c) used to build each controller.
pub const CASES: [(&str, f64, f64); 9] = [
    ("nominal", 1.0, 1.0),
    ("m_b -30%", 0.7, 1.0),
    ("m_b -10%", 0.9, 1.0),
    ("m_b +10%", 1.1, 1.0),
    ("m_b +30%", 1.3, 1.0),
    ("c_c -30%", 1.0, 0.7),
    ("c_c -10%", 1.0, 0.9),
    ("c_c +10%", 1.0, 1.1),
    ("c_c +30%", 1.0, 1.3),
];

/// Initial state of every case: near x*, with a position and flux error.
pub const X0: [f64; 3] = [0.1, 0.0, 110.0];

/// Relative tolerance of "settled" and of "reaches x*".
pub const TOL: f64 = 1e-6;

/// The controller of case `(m_factor, c_factor)`.
pub fn controller(m_factor: f64, c_factor: f64) -> MagLev {
    let p = plant();
    MagLev {
        m_b: p.m_b * m_factor,
        c_c: p.c_c * c_factor,
        ..p
    }
}

/// The equilibrium of the true plant under a mismatched controller. x1' = 0 and x2' = 0 force
/// x2 = 0 and x3 = 2 c_c m_b g (true values); x3' = 0 is then one equation in x1, affine for
/// this law, solved by the secant method. `None` if it has no finite root.
pub fn mismatched_equilibrium(ctrl: &MagLev) -> Option<[f64; 3]> {
    let p = plant();
    let x3 = 2.0 * p.c_c * p.m_b * p.g;
    let h = |x1: f64| {
        let x = [x1, 0.0, x3];
        ctrl.try_control(&x).ok().map(|u| p.dynamics(&x, u)[2])
    };
    let (mut a, mut b) = (0.0, 1.0);
    let (mut ha, mut hb) = (h(a)?, h(b)?);
    for _ in 0..20 {
        if hb == 0.0 || (b - a).abs() < 1e-14 * (1.0 + b.abs()) {
            break;
        }
        let c = b - hb * (b - a) / (hb - ha);
        if !c.is_finite() {
            return None;
        }
        (a, ha) = (b, hb);
        b = c;
        hb = h(b)?;
    }
    (hb.abs() < 1e-8 * (1.0 + x3)).then_some([b, 0.0, x3])
}

/// What one case did.
pub struct Case {
    /// The run, measured against the true x*.
    pub run: gallery::Run<3>,
    /// ‖x(T) − x(T − 1)‖: small when the loop has come to rest (wherever that is).
    pub drift_last_second: f64,
    /// x(T) − x*(true).
    pub offset: [f64; 3],
    /// The mismatched loop's own equilibrium, and the largest real part of its linearisation's
    /// eigenvalues (negative: locally attractive).
    pub predicted: Option<([f64; 3], f64)>,
}

/// All cases over `duration` (RK4 dt = 1e-4, u at every stage).
pub fn cases(duration: f64) -> Vec<Case> {
    let p = plant();
    let x_star = p.equilibrium();
    let sim = Simulation::new().dt(1e-4).duration(duration);
    CASES
        .iter()
        .map(|&(label, fm, fc)| {
            let ctrl = controller(fm, fc);
            let run = gallery::run(label, &sim, &p, &ctrl, X0, x_star, TOL, 20);
            let predicted = mismatched_equilibrium(&ctrl).and_then(|xe| {
                let ev = closed_loop_eigenvalues(&p, &ctrl, &xe).ok()?;
                Some((xe, ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)))
            });
            let s = &run.trajectory.samples;
            let last = s.last().unwrap();
            let before = s.iter().rev().find(|q| q.t <= last.t - 1.0).unwrap_or(&s[0]);
            let drift_last_second = distance(&last.x, &before.x);
            let offset = core::array::from_fn(|i| last.x[i] - x_star[i]);
            Case {
                run,
                drift_last_second,
                offset,
                predicted,
            }
        })
        .collect()
}
