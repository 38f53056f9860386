//! The two-link arm's f32 computed-torque law on the chip (docs/method.md §8): `#[pi_system]`
//! with `input = [t1, t2]` and `scalar = f32`, cross-checked against the hand-written computed
//! torque, run in a 1 kHz loop along rest-to-rest joint moves, and counted: instructions per call
//! of the generated, staged and hand-written laws, side by side.
//!
//! Loop: every T_s = 1 ms the firmware evaluates both joints' references `[r, r', r'']` (0 → π/2
//! and 0 → −π/2 over [0.5, 2.5] s, rest to rest, in f64, narrowed), samples the state, calls the
//! staged law's `try_track` and holds the torques; the plant (the generated f32 `dynamics`) is
//! integrated with 10 RK4 steps of 1e-4 s per period; 4 s from 0.05 rad off the reference.
//!
//! Pass: finite, never refused, and max |q − r| over t ∈ [3, 4] s ≤ [`E_BOUND`]. Why that bound:
//! the rates (6, 10) leave the 0.05 rad start at e^(−3·3)·(1 + 3t) ≈ 1e-4·… ≈ 6e-5 rad by 3 s,
//! after which the references rest; the f32 rounding of the law and the hold add well under
//! 1e-4 rad. The host's f64 run of the same loop reaches 3e-5.

use core::f64::consts::FRAC_PI_2;
use core::hint::black_box;

use cortex_m_semihosting::hprintln;
use pi_runtime::integrate::{Integrator, Rk4};
use pi_runtime::reference::{Reference, RestToRest};

use crate::count::Counter;

/// The arm of the gallery and the tests, declared once in `pi_control::multi_input`, in single
/// precision.
use pi_control::multi_input::{Arm2F32 as Arm, Arm2F32Law as ArmLaw};

const ARM: Arm = Arm { m1: 1.3, m2: 0.8, l1: 0.9, l2: 0.7, g: 9.81, alpha: [6.0, 10.0, 6.0, 10.0] };

const T_S: f64 = 1e-3;
const SUBSTEPS: u32 = 10;
const PERIODS: u32 = 4_000;
const T_AFTER: f64 = 3.0;
/// Pass bound on max |q_i − r_i| over t ∈ [T_AFTER, 4 s] (rad): see the module documentation.
const E_BOUND: f32 = 1e-3;

/// The computed-torque law `τ = M(q)(r'' − K_d e' − K_p e) + C(q, q')q' + G(q)` by hand, in
/// f32, with K_d = a1 + a2, K_p = a1·a2, a_k = α_(i,k)/2.
#[inline(never)]
fn computed_torque(p: &Arm, x: &[f32; 4], r: &[[f32; 3]; 2]) -> [f32; 2] {
    let [q1, q2, w1, w2] = *x;
    let (m1, m2, l1, l2, g) = (p.m1, p.m2, p.l1, p.l2, p.g);
    let (s2, c2) = (libm::sinf(q2), libm::cosf(q2));
    let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
    let m12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
    let m22 = m2 * l2 * l2;
    let h = m2 * l1 * l2 * s2;
    let c12 = libm::cosf(q1 + q2);
    let n = [
        -h * (2.0 * w1 * w2 + w2 * w2) + (m1 + m2) * g * l1 * libm::cosf(q1) + m2 * g * l2 * c12,
        h * w1 * w1 + m2 * g * l2 * c12,
    ];
    let acc = |i: usize| {
        let (a1, a2) = (0.5 * p.alpha[2 * i], 0.5 * p.alpha[2 * i + 1]);
        r[i][2] - (a1 + a2) * (x[2 + i] - r[i][1]) - a1 * a2 * (x[i] - r[i][0])
    };
    let (a, b) = (acc(0), acc(1));
    [m11 * a + m12 * b + n[0], m12 * a + m22 * b + n[1]]
}

#[inline(never)]
fn generated(p: &Arm, x: &[f32; 4], r: &[[f32; 3]; 2]) -> [f32; 2] {
    p.track(x, r)
}

#[inline(never)]
fn staged(l: &ArmLaw, x: &[f32; 4], r: &[[f32; 3]; 2]) -> [f32; 2] {
    l.track(x, r)
}

fn references(t: f64) -> [[f32; 3]; 2] {
    let (a, b) = (RestToRest::<3>::new(0.0, FRAC_PI_2, 0.5, 2.0), RestToRest::<3>::new(0.0, -FRAC_PI_2, 0.5, 2.0));
    [a.at(t), b.at(t)].map(|r| r.map(|v| v as f32))
}

/// Cross-check, loop, instruction counts; true if all passed.
pub fn run(counter: &Counter) -> bool {
    // Generated (plant and staged) against the hand-written law, f32 against f32.
    let mut worst = 0.0f32;
    for i in 0..64 {
        let s = i as f32 / 64.0;
        let x = [2.0 * s - 1.0, 1.5 - 3.0 * s, 0.7 * (s - 0.3), -0.4 + s];
        let r = references(4.0 * s as f64);
        let want = computed_torque(&ARM, &x, &r);
        let scale = 1.0 + want[0].abs().max(want[1].abs());
        for got in [ARM.track(&x, &r), ARM.law().track(&x, &r)] {
            worst = worst.max((got[0] - want[0]).abs().max((got[1] - want[1]).abs()) / scale);
        }
    }
    let cross_ok = worst <= 1e-5;
    hprintln!("arm f32: generated and staged track vs hand-written computed torque on 64 states: max relative gap {:.2e} (bound 1e-5)  {}", worst, if cross_ok { "ok" } else { "FAILED" });

    let law = ARM.law();
    let h = (T_S / SUBSTEPS as f64) as f32;
    let mut x = [0.05f32, -0.05, 0.0, 0.0];
    let (mut max_e, mut max_u, mut finite, mut refused) = (0.0f32, 0.0f32, true, false);
    for j in 0..PERIODS {
        let t = j as f64 * T_S;
        let r = references(t);
        let u = match law.try_track(&x, &r) {
            Ok(u) => u,
            Err(_) => {
                refused = true;
                break;
            }
        };
        if !(u[0].is_finite() && u[1].is_finite()) {
            finite = false;
            break;
        }
        if t >= T_AFTER {
            max_e = max_e.max((x[0] - r[0][0]).abs()).max((x[1] - r[1][0]).abs());
        }
        max_u = max_u.max(u[0].abs()).max(u[1].abs());
        for _ in 0..SUBSTEPS {
            x = Rk4.step(|x| ARM.dynamics(x, &u), &x, h);
        }
    }
    finite &= x.iter().all(|v| v.is_finite());
    let loop_ok = finite && !refused && max_e <= E_BOUND;
    hprintln!(
        "arm f32 loop: rest-to-rest moves, 1 kHz hold, staged try_track, 4 s from 0.05 rad off: max|q - r| on [3, 4] s = {:.3e} rad (bound {:.0e}), max|t| = {:.2} N m{}  {}",
        max_e, E_BOUND, max_u, if refused { ", try_track refused" } else { "" }, if loop_ok { "ok" } else { "FAILED" }
    );

    const K: u32 = 2000;
    let points: [([f32; 4], [[f32; 3]; 2]); 4] = [0.3, 1.0, 1.5, 3.0].map(|t| {
        let r = references(t);
        ([r[0][0] + 0.01, r[1][0] - 0.02, r[0][1], r[1][1]], r)
    });
    let sum = |u: [f32; 2]| u[0] + u[1];
    let n_generated = counter.per_call(&points, K, |(x, r)| sum(generated(black_box(&ARM), x, r)), |(x, _)| x[0]);
    let n_staged = counter.per_call(&points, K, |(x, r)| sum(staged(black_box(&law), x, r)), |(x, _)| x[0]);
    let n_hand = counter.per_call(&points, K, |(x, r)| sum(computed_torque(black_box(&ARM), x, r)), |(x, _)| x[0]);
    hprintln!("instructions per arm f32 track call: generated {:.1}, staged {:.1}, hand-written computed torque {:.1}", n_generated, n_staged, n_hand);
    cross_ok && loop_ok
}
