//! The two plants with their P&I controllers, in the shape `#[pi_system]` generates.
//!
//! TODO(pi_system): until the attribute lands these inherent methods forward to the hand-derived
//! laws in `reference`; then the structs get `#[pi_system(...)]` and these impls go.

use crate::reference;

/// E2 magnetic levitation (examples.md): m_b = 3, g = 9.81, R_c = 10, c_c = 2, α = (2, 2, 2).
pub struct MagLev {
    pub m_b: f64,
    pub g: f64,
    pub r_c: f64,
    pub c_c: f64,
    pub alpha: [f64; 3],
}

impl MagLev {
    pub const STATE_DIM: usize = 3;
    fn params(&self) -> [f64; 4] {
        [self.m_b, self.g, self.r_c, self.c_c]
    }
    #[inline]
    pub fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        reference::maglev::dynamics(&self.params(), x, u)
    }
    #[inline]
    pub fn control(&self, x: &[f64; 3]) -> f64 {
        reference::maglev::control(&self.params(), &self.alpha, x)
    }
    pub fn equilibrium(&self) -> [f64; 3] {
        reference::maglev::equilibrium(&self.params())
    }
}

/// E3 DC motor driving an arm with a load: θ = (35.5391, 0.2821, 2.3112, 3110).
pub struct DcMotor {
    pub theta_a: f64,
    pub theta_b: f64,
    pub theta_c: f64,
    pub theta_d: f64,
    pub alpha: [f64; 3],
}

impl DcMotor {
    pub const STATE_DIM: usize = 3;
    fn params(&self) -> [f64; 4] {
        [self.theta_a, self.theta_b, self.theta_c, self.theta_d]
    }
    #[inline]
    pub fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        reference::dc_motor::dynamics(&self.params(), x, u)
    }
    #[inline]
    pub fn control(&self, x: &[f64; 3]) -> f64 {
        reference::dc_motor::control(&self.params(), &self.alpha, x)
    }
    pub fn equilibrium(&self) -> [f64; 3] {
        [0.0; 3]
    }
}

/// E2 in single precision.
/// TODO(scalar = f32): becomes `#[pi_system(scalar = f32, ...)]` on the same struct with f32 fields.
pub struct MagLev32 {
    pub m_b: f32,
    pub g: f32,
    pub r_c: f32,
    pub c_c: f32,
    pub alpha: [f32; 3],
}

impl MagLev32 {
    fn params(&self) -> [f32; 4] {
        [self.m_b, self.g, self.r_c, self.c_c]
    }
    #[inline]
    pub fn dynamics(&self, x: &[f32; 3], u: f32) -> [f32; 3] {
        reference::maglev32::dynamics(&self.params(), x, u)
    }
    #[inline]
    pub fn control(&self, x: &[f32; 3]) -> f32 {
        reference::maglev32::control(&self.params(), &self.alpha, x)
    }
    pub fn equilibrium(&self) -> [f32; 3] {
        reference::maglev32::equilibrium(&self.params())
    }
}
