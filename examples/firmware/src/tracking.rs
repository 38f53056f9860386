//! A tracking loop on the chip: E2 (magnetic levitation) follows a position profile under the
//! generated tracking law (`reference = r`, docs/method.md §4), with the reference evaluated on the
//! chip at the control rate, and the instructions per `track` call.
//!
//! Loop: every T_s = 1 ms the firmware evaluates `r(t) = [r, r', r'', r''']` of the profile
//! (0 → 0.2 over [2, 6] s by the degree-7 rest-to-rest polynomial, plus 0.05 sin 2t), samples the
//! state, calls `try_track` and holds u; the plant (the generated `dynamics`) is integrated with
//! 10 RK4 steps of 1e-4 s per period. α = (6, 6, 6), x0 = (0.1, 0, 100), 20 s.
//!
//! Pass: every value finite, `try_track` never refuses, and max |x1 − r| over the samples in
//! t ∈ [10, 20] s is at most [`E_BOUND`] = 5e-4. Why that bound: in continuous time the law makes
//! ζ' = A ζ with a triple pole at −3, so the transient from x0 is ≈ t²e^{−3t}·|ζ(0)| ≈ 1e-11 by
//! t = 10 s; what remains is the sampling: the held u lags the law by up to one period while the
//! reference still moves at |r'| ≤ 0.1 (the sine), an error of order T_s·|r'| = 1e-4. The host's
//! f64 simulation of this same loop (`cargo run --example track_maglev`, the "1 kHz hold" row)
//! measures 1.2e-4; the bound leaves a factor 4 for that estimate and flags any law whose
//! reference terms are wrong (on the host, the same loop with r''' set to 0 in the law reaches 8.7e-3,
//! with r'' and r''' set to 0 3.9e-2).

use core::hint::black_box;

use cortex_m_semihosting::hprintln;
use pi_runtime::integrate::{Integrator, Rk4};
use pi_runtime::reference::{Reference, RestToRest, Sine, Sum};

use pi_control::paper::MagLev;

use crate::count::Counter;

/// E2 (`pi_control::paper::MagLev`, `reference = r`) with gains α = 6.
const PLANT: MagLev = MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [6.0; 3] };

/// Control period (1 kHz), RK4 steps per period, periods (20 s).
const T_S: f64 = 1e-3;
const SUBSTEPS: u32 = 10;
const PERIODS: u32 = 20_000;
/// The statistics window starts here (after the transient).
const T_AFTER: f64 = 10.0;
/// Pass bound on max |x1 − r| over t ∈ [T_AFTER, 20 s]: see the module documentation.
const E_BOUND: f64 = 5e-4;
const X0: [f64; 3] = [0.1, 0.0, 100.0];

type Profile = Sum<RestToRest<4>, Sine>;

fn profile() -> Profile {
    Sum(RestToRest::new(0.0, 0.2, 2.0, 4.0), Sine::new(0.05, 2.0, 0.0, 0.0))
}

#[inline(never)]
fn track_f64(p: &MagLev, x: &[f64; 3], r: &[f64; 4]) -> f64 {
    p.track(x, r)
}

#[inline(never)]
fn reference_f64(profile: &Profile, t: f64) -> [f64; 4] {
    profile.at(t)
}

/// Runs the loop, prints its row and the instruction counts; true if it passed.
pub fn run(counter: &Counter) -> bool {
    let profile = profile();
    let h = T_S / SUBSTEPS as f64;
    let mut x = X0;
    let (mut max_e, mut max_u, mut finite, mut refused) = (0.0f64, 0.0f64, true, false);
    for j in 0..PERIODS {
        let t = j as f64 * T_S;
        let r = reference_f64(&profile, t); // on the chip, at the control rate
        let e = x[0] - r[0];
        let u = match PLANT.try_track(&x, &r) {
            Ok(u) => u,
            Err(_) => {
                refused = true;
                break;
            }
        };
        if !u.is_finite() || !e.is_finite() {
            finite = false;
            break;
        }
        if t >= T_AFTER {
            max_e = max_e.max(e.abs());
        }
        max_u = max_u.max(u.abs());
        for _ in 0..SUBSTEPS {
            x = Rk4.step(|x| PLANT.dynamics(x, u), &x, h);
        }
    }
    finite &= x.iter().all(|v| v.is_finite());
    let ok = finite && !refused && max_e <= E_BOUND;
    hprintln!(
        "tracking: E2 f64, r = 0->0.2 on [2,6] s + 0.05 sin 2t evaluated on the chip, alpha = 6, 1 kHz hold, x0 = ({}, {}, {}), 20 s: max|x1 - r| on [10, 20] s = {:.3e} (bound {:.0e}), max|u| = {:.3e}{}  {}",
        X0[0], X0[1], X0[2], max_e, E_BOUND, max_u,
        if refused { ", try_track refused" } else { "" },
        if ok { "ok" } else { "FAILED" }
    );

    const K: u32 = 2000;
    let points: [([f64; 3], [f64; 4]); 4] = [0.5, 3.0, 4.5, 12.0].map(|t| {
        let r = profile.at(t);
        ([r[0] + 0.01, 3.0 * r[1], 117.0 + 0.5 * t], r)
    });
    let n_track = counter.per_call(&points, K, |(x, r)| track_f64(black_box(&PLANT), x, r), |(x, _)| x[0]);
    let times = [0.5f64, 3.0, 4.5, 12.0];
    let n_reference = counter.per_call(&times, K, |t| reference_f64(black_box(&profile), *t)[0], |t| *t);
    hprintln!(
        "instructions per track call (E2 f64, K = 4 reference values): {:.1}; per reference evaluation (move + sine, 4 values): {:.1}",
        n_track, n_reference
    );
    ok
}
