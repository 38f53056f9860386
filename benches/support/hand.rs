//! The paper's closed-form laws for E1–E3 (docs/examples.md), typed in by hand as printed,
//! with E3's b_2 typo fixed (b_2 is not needed by u, so the fix does not change u).
//! Parameters and gains are read from the struct, as the generated code does.

/// E1: x1' = −x1³ + x2, x2' = x3, x3' = u.  u = −b_3.
pub struct E1 {
    pub alpha: [f64; 3],
}

impl E1 {
    #[inline(never)]
    pub fn control(&self, x: &[f64; 3]) -> f64 {
        let [x1, x2, x3] = *x;
        let (a1, a2, a3) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0, self.alpha[2] / 2.0);
        let x1c = x1 * x1 * x1;
        let s = -x1c + x2; // x1'
        let p = a1 - 3.0 * x1 * x1; // ∂φ1/∂x1
        let b3 = a3 * (x3 + p * s + a2 * (x2 - x1c + a1 * x1))
            + p * (-3.0 * x1 * x1 * s + x3)
            + s * (-6.0 * x1 * s)
            + a2 * (x3 + p * s);
        -b3
    }
}

/// E2, magnetic levitation; the paper prints the law for α = (2, 2, 2), so `alpha` is unused.
pub struct E2 {
    pub m_b: f64,
    pub g: f64,
    pub r_c: f64,
    pub c_c: f64,
    pub alpha: [f64; 3],
}

impl E2 {
    #[inline(never)]
    pub fn control(&self, x: &[f64; 3]) -> f64 {
        let [x1, x2, x3] = *x;
        let (m_b, g, r_c, c_c) = (self.m_b, self.g, self.r_c, self.c_c);
        let b3 = 2.0 * c_c * x2
            + 4.0 * c_c * (x3 / (2.0 * c_c) - m_b * g)
            + (x3 - 2.0 * c_c * m_b * g + 2.0 * c_c * x2 + 2.0 * c_c * (x2 + m_b * x1));
        -1.0 / (2.0 * x3.sqrt()) * (-2.0 * r_c / c_c * (1.0 - x1) * x3 + b3)
    }
}

/// E3, DC motor driving an arm.  u = −(−θ_c x2 − θ_d x3 + b_3).
pub struct E3 {
    pub theta_a: f64,
    pub theta_b: f64,
    pub theta_c: f64,
    pub theta_d: f64,
    pub alpha: [f64; 3],
}

impl E3 {
    #[inline(never)]
    pub fn control(&self, x: &[f64; 3]) -> f64 {
        let [x1, x2, x3] = *x;
        let (ta, tb, tc, td) = (self.theta_a, self.theta_b, self.theta_c, self.theta_d);
        let (a1, a2, a3) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0, self.alpha[2] / 2.0);
        let x2dot = x3 - ta * x1.sin() - tb * x2;
        let b3 = a3 * (x2dot + a1 * x2 + a2 * (x2 + a1 * x1))
            + x2 * (-ta * x1.cos() + a1 * a2)
            + x2dot * (-tb + a1 + a2);
        -(-tc * x2 - td * x3 + b3)
    }
}
