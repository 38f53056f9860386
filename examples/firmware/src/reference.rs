//! Hand-derived P&I laws of E2 and E3 (docs/method.md §1 worked out by hand for any gains). The firmware
//! checks the `#[pi_system]`-generated `control` against these on the chip before the runs.

/// E2 magnetic levitation, p = (m_b, g, R_c, c_c). For α = 2 this is docs/examples.md's closed form.
pub fn maglev_control(p: &[f64; 4], alpha: &[f64; 3], x: &[f64; 3]) -> f64 {
    let [m_b, g, r_c, c_c] = *p;
    let (a1, a2, a3) = (alpha[0] / 2.0, alpha[1] / 2.0, alpha[2] / 2.0);
    let [x1, x2, x3] = *x;
    // φ1 = −m_b a1 x1;  b2 = a2 (x2 − φ1) − φ1';  φ2 = 2 c_c (m_b g − b2)
    let b2 = a2 * (x2 + m_b * a1 * x1) + a1 * x2;
    let phi2 = 2.0 * c_c * (m_b * g - b2);
    // b3 = a3 (x3 − φ2) − (∂φ2/∂x1 · x1' + ∂φ2/∂x2 · x2');  u = −(γ3 + b3) / λ
    let dphi2_dx1 = -2.0 * c_c * a2 * m_b * a1;
    let dphi2_dx2 = -2.0 * c_c * (a2 + a1);
    let b3 = a3 * (x3 - phi2) - (dphi2_dx1 * x2 / m_b + dphi2_dx2 * (x3 / (2.0 * c_c) - m_b * g));
    let gamma3 = -2.0 * r_c / c_c * (1.0 - x1) * x3;
    -(gamma3 + b3) / (2.0 * libm::sqrt(x3))
}

/// E3 DC motor, p = (θ_a, θ_b, θ_c, θ_d), with docs/examples.md's corrected b_2.
pub fn dc_motor_control(p: &[f64; 4], alpha: &[f64; 3], x: &[f64; 3]) -> f64 {
    let [ta, tb, tc, td] = *p;
    let (a1, a2, a3) = (alpha[0] / 2.0, alpha[1] / 2.0, alpha[2] / 2.0);
    let [x1, x2, x3] = *x;
    let (s, c) = (libm::sin(x1), libm::cos(x1));
    // φ1 = −a1 x1;  b2 = a2 (x2 + a1 x1) + a1 x2;  φ2 = θ_a sin x1 + θ_b x2 − b2
    let b2 = a2 * (x2 + a1 * x1) + a1 * x2;
    let phi2 = ta * s + tb * x2 - b2;
    let dphi2_dx1 = ta * c - a2 * a1;
    let dphi2_dx2 = tb - a2 - a1;
    let b3 = a3 * (x3 - phi2) - (dphi2_dx1 * x2 + dphi2_dx2 * (x3 - ta * s - tb * x2));
    -(-tc * x2 - td * x3 + b3)
}
