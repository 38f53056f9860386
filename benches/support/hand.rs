//! The paper's closed-form laws for E1–E3 (docs/examples.md), typed in by hand as printed,
//! with E3's b_2 typo fixed (b_2 is not needed by u, so the fix does not change u).
//! Parameters and gains are read from the system's struct (`pi_control::paper`), as the
//! generated code reads them.
use super::systems::{E1, E2, E3};

/// E1: x1' = −x1³ + x2, x2' = x3, x3' = u.  u = −b_3.
#[inline(never)]
pub fn e1(sys: &E1, x: &[f64; 3]) -> f64 {
    let [x1, x2, x3] = *x;
    let (a1, a2, a3) = (sys.alpha[0] / 2.0, sys.alpha[1] / 2.0, sys.alpha[2] / 2.0);
    let x1c = x1 * x1 * x1;
    let s = -x1c + x2; // x1'
    let p = a1 - 3.0 * x1 * x1; // ∂φ1/∂x1
    let b3 = a3 * (x3 + p * s + a2 * (x2 - x1c + a1 * x1))
        + p * (-3.0 * x1 * x1 * s + x3)
        + s * (-6.0 * x1 * s)
        + a2 * (x3 + p * s);
    -b3
}

/// E2, magnetic levitation; the paper prints the law for α = (2, 2, 2), so `alpha` is unused.
#[inline(never)]
pub fn e2(sys: &E2, x: &[f64; 3]) -> f64 {
    let [x1, x2, x3] = *x;
    let (m_b, g, r_c, c_c) = (sys.m_b, sys.g, sys.r_c, sys.c_c);
    let b3 = 2.0 * c_c * x2
        + 4.0 * c_c * (x3 / (2.0 * c_c) - m_b * g)
        + (x3 - 2.0 * c_c * m_b * g + 2.0 * c_c * x2 + 2.0 * c_c * (x2 + m_b * x1));
    -1.0 / (2.0 * x3.sqrt()) * (-2.0 * r_c / c_c * (1.0 - x1) * x3 + b3)
}

/// E3, DC motor driving an arm.  u = −(−θ_c x2 − θ_d x3 + b_3).
#[inline(never)]
pub fn e3(sys: &E3, x: &[f64; 3]) -> f64 {
    let [x1, x2, x3] = *x;
    let (ta, tb, tc, td) = (sys.theta_a, sys.theta_b, sys.theta_c, sys.theta_d);
    let (a1, a2, a3) = (sys.alpha[0] / 2.0, sys.alpha[1] / 2.0, sys.alpha[2] / 2.0);
    let x2dot = x3 - ta * x1.sin() - tb * x2;
    let b3 = a3 * (x2dot + a1 * x2 + a2 * (x2 + a1 * x1))
        + x2 * (-ta * x1.cos() + a1 * a2)
        + x2dot * (-tb + a1 + a2);
    -(-tc * x2 - td * x3 + b3)
}
