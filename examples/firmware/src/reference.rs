//! Hand-derived P&I laws of E2 and E3 (method.md §1 worked out by hand, any gains), and the plants'
//! right-hand sides. The firmware cross-checks the `#[pi_system]`-generated laws against these at a
//! few states, and uses the f32 port for the single-precision loop until `scalar = f32` lands.
//! Plain arithmetic on arrays: no allocation, no panics (sqrt/sin come from `libm`).

/// E2 magnetic levitation, f64: x1 position, x2 momentum, x3 squared flux linkage.
pub mod maglev {
    /// `(x1', x2', x3')` at `x` under input `u`.
    #[inline]
    pub fn dynamics(p: &[f64; 4], x: &[f64; 3], u: f64) -> [f64; 3] {
        let [m_b, g, r_c, c_c] = *p;
        [
            x[1] / m_b,
            x[2] / (2.0 * c_c) - m_b * g,
            -2.0 * r_c / c_c * (1.0 - x[0]) * x[2] + 2.0 * libm::sqrt(x[2]) * u,
        ]
    }

    /// The Theorem 1 law, any α (for α = 2 it is examples.md's closed form).
    #[inline]
    pub fn control(p: &[f64; 4], alpha: &[f64; 3], x: &[f64; 3]) -> f64 {
        let [m_b, g, r_c, c_c] = *p;
        let (a1, a2, a3) = (alpha[0] / 2.0, alpha[1] / 2.0, alpha[2] / 2.0);
        let [x1, x2, x3] = *x;
        // φ1 = −m_b a1 x1;  b2 = a2 (x2 − φ1) − φ1' ;  φ2 = 2 c_c (m_b g − b2)
        let b2 = a2 * (x2 + m_b * a1 * x1) + a1 * x2;
        let phi2 = 2.0 * c_c * (m_b * g - b2);
        // b3 = a3 (x3 − φ2) − (∂φ2/∂x1 · x1' + ∂φ2/∂x2 · x2')
        let dphi2_dx1 = -2.0 * c_c * a2 * m_b * a1;
        let dphi2_dx2 = -2.0 * c_c * (a2 + a1);
        let b3 = a3 * (x3 - phi2) - (dphi2_dx1 * x2 / m_b + dphi2_dx2 * (x3 / (2.0 * c_c) - m_b * g));
        let gamma3 = -2.0 * r_c / c_c * (1.0 - x1) * x3;
        -(gamma3 + b3) / (2.0 * libm::sqrt(x3))
    }

    /// ζ = 0: (0, 0, 2 c_c m_b g).
    pub fn equilibrium(p: &[f64; 4]) -> [f64; 3] {
        [0.0, 0.0, 2.0 * p[3] * p[0] * p[1]]
    }
}

/// E2 in single precision: the same law with f32 arithmetic and libm's f32 functions.
pub mod maglev32 {
    /// `(x1', x2', x3')` at `x` under input `u`.
    #[inline]
    pub fn dynamics(p: &[f32; 4], x: &[f32; 3], u: f32) -> [f32; 3] {
        let [m_b, g, r_c, c_c] = *p;
        [
            x[1] / m_b,
            x[2] / (2.0 * c_c) - m_b * g,
            -2.0 * r_c / c_c * (1.0 - x[0]) * x[2] + 2.0 * libm::sqrtf(x[2]) * u,
        ]
    }

    /// The Theorem 1 law, any α.
    #[inline]
    pub fn control(p: &[f32; 4], alpha: &[f32; 3], x: &[f32; 3]) -> f32 {
        let [m_b, g, r_c, c_c] = *p;
        let (a1, a2, a3) = (alpha[0] / 2.0, alpha[1] / 2.0, alpha[2] / 2.0);
        let [x1, x2, x3] = *x;
        let b2 = a2 * (x2 + m_b * a1 * x1) + a1 * x2;
        let phi2 = 2.0 * c_c * (m_b * g - b2);
        let dphi2_dx1 = -2.0 * c_c * a2 * m_b * a1;
        let dphi2_dx2 = -2.0 * c_c * (a2 + a1);
        let b3 = a3 * (x3 - phi2) - (dphi2_dx1 * x2 / m_b + dphi2_dx2 * (x3 / (2.0 * c_c) - m_b * g));
        let gamma3 = -2.0 * r_c / c_c * (1.0 - x1) * x3;
        -(gamma3 + b3) / (2.0 * libm::sqrtf(x3))
    }

    /// ζ = 0: (0, 0, 2 c_c m_b g).
    pub fn equilibrium(p: &[f32; 4]) -> [f32; 3] {
        [0.0, 0.0, 2.0 * p[3] * p[0] * p[1]]
    }
}

/// E3 DC motor with arm and load: x1 angle, x2 rate, x3 current.
pub mod dc_motor {
    /// `(x1', x2', x3')` at `x` under input `u`; `p = (θ_a, θ_b, θ_c, θ_d)`.
    #[inline]
    pub fn dynamics(p: &[f64; 4], x: &[f64; 3], u: f64) -> [f64; 3] {
        let [ta, tb, tc, td] = *p;
        [x[1], x[2] - ta * libm::sin(x[0]) - tb * x[1], -tc * x[1] - td * x[2] + u]
    }

    /// The Theorem 1 law, any α (with examples.md's corrected b_2).
    #[inline]
    pub fn control(p: &[f64; 4], alpha: &[f64; 3], x: &[f64; 3]) -> f64 {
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
}
