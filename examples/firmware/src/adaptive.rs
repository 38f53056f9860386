//! An adaptive loop on the chip: E2 carrying a payload of unknown weight (docs/method.md §9), the
//! estimator θ̂ running on the chip next to the law, and the instructions per `control` and per
//! `update` call of the stateful `LevLoadAdaptive`, next to the fixed law's `control`.
//!
//! Loop: every T_s = 1 ms the firmware samples the state, calls `try_control` of the adaptive law
//! (θ̂ held inside it), holds u, and steps the estimate with `update(&x, T_s)`; the plant (the
//! generated `dynamics`, with the true load 5) is integrated with 10 RK4 steps of 1e-4 s per
//! period. α = (2, 2, 2), γ = 0.5, x0 = (0.1, 0, 110), θ̂(0) = 0, 30 s. The fixed law built for
//! the empty ball (load = 0) runs the same loop for comparison.
//!
//! Pass: every value finite, the law never refuses, |x1(30 s)| ≤ 1e-4 and |θ̂(30 s) − 5| ≤ 1e-2
//! (the host's continuous-time run reaches 1e-11 and 1e-8; the bounds leave room for the hold and
//! the estimator's Euler step), and the fixed law's offset is at least 1 (it settles at −5).

use core::hint::black_box;

use cortex_m_semihosting::hprintln;
use pi_control::paper::{LevLoad, LevLoadAdaptive, LevLoadLaw};
use pi_runtime::integrate::{Integrator, Rk4};

use crate::count::Counter;

/// `pi_control::paper::LevLoad::paper(5.0)`: E2 with α = (2, 2, 2), γ = 0.5, carrying the payload 5.
const PLANT: LevLoad = LevLoad { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, load: 5.0, alpha: [2.0; 3], gamma: [0.5] };
const EMPTY: LevLoad = LevLoad { load: 0.0, ..PLANT };

const T_S: f64 = 1e-3;
const SUBSTEPS: u32 = 10;
const PERIODS: u32 = 30_000;
const X0: [f64; 3] = [0.1, 0.0, 110.0];
const X1_BOUND: f64 = 1e-4;
const ESTIMATE_BOUND: f64 = 1e-2;

#[inline(never)]
fn adaptive_control_f64(law: &LevLoadAdaptive, x: &[f64; 3]) -> f64 {
    law.control(x)
}

#[inline(never)]
fn adaptive_update_f64(law: &mut LevLoadAdaptive, x: &[f64; 3]) -> f64 {
    law.update(x, T_S);
    law.estimate()[0]
}

#[inline(never)]
fn fixed_control_f64(law: &LevLoadLaw, x: &[f64; 3]) -> f64 {
    law.control(x)
}

/// Runs both loops, prints their rows and the instruction counts; true if they passed.
pub fn run(counter: &Counter) -> bool {
    let h = T_S / SUBSTEPS as f64;
    let mut law = PLANT.adaptive([0.0]);
    let mut x = X0;
    let (mut finite, mut refused) = (true, false);
    for _ in 0..PERIODS {
        let u = match law.try_control(&x) {
            Ok(u) => u,
            Err(_) => {
                refused = true;
                break;
            }
        };
        law.update(&x, T_S); // the estimator's step, on the chip
        for _ in 0..SUBSTEPS {
            x = Rk4.step(|x| PLANT.dynamics(x, u), &x, h);
        }
        if x.iter().any(|v| !v.is_finite()) {
            finite = false;
            break;
        }
    }
    let estimate = law.estimate()[0];
    let adaptive_ok = finite && !refused && x[0].abs() <= X1_BOUND && (estimate - PLANT.load).abs() <= ESTIMATE_BOUND;

    let fixed = EMPTY.law();
    let mut y = X0;
    for _ in 0..PERIODS {
        let u = fixed.control(&y);
        for _ in 0..SUBSTEPS {
            y = Rk4.step(|y| PLANT.dynamics(y, u), &y, h);
        }
    }
    let fixed_ok = y[0].is_finite() && y[0].abs() >= 1.0;
    hprintln!(
        "adaptive: E2 f64 with an unknown payload 5, 1 kHz hold, estimator on the chip, 30 s: adaptive x1(T) = {:.3e} (bound {:.0e}), theta_hat(T) = {:.6} (bound {:.0e}){}  {}; fixed law for the empty ball x1(T) = {:.4}  {}",
        x[0], X1_BOUND, estimate, ESTIMATE_BOUND,
        if refused { ", try_control refused" } else { "" },
        if adaptive_ok { "ok" } else { "FAILED" },
        y[0],
        if fixed_ok { "ok (offset)" } else { "FAILED" }
    );

    const K: u32 = 2000;
    let xs: [[f64; 3]; 4] = [[0.01, 0.0, 137.0], [-0.02, 0.05, 130.0], [0.03, -0.1, 145.0], [0.0, 0.02, 139.0]];
    let adaptive = PLANT.adaptive([1.0]);
    let n_control = counter.per_call(&xs, K, |x| adaptive_control_f64(black_box(&adaptive), x), |x| x[0]);
    let n_update = counter.per_call(
        &xs,
        K,
        |x| {
            let mut l = black_box(adaptive);
            adaptive_update_f64(&mut l, x)
        },
        |x| x[0],
    );
    let n_fixed = counter.per_call(&xs, K, |x| fixed_control_f64(black_box(&fixed), x), |x| x[0]);
    hprintln!(
        "instructions per call (E2 with payload, f64): adaptive control {:.1}, adaptive update {:.1}, fixed staged control {:.1}",
        n_control, n_update, n_fixed
    );
    adaptive_ok && fixed_ok
}
