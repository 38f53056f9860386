//! The two plants, with controllers derived at compile time by `#[pi_system]`.
//!
//! The attribute generates, as inherent methods, `dynamics`, `control`, `try_control`,
//! `equilibrium`, `zeta`, `storage`, `virtual_controls`, `zeta_matrix` and `STATE_DIM`
//! (in f32 for `scalar = f32`). The firmware uses `dynamics` as the simulated plant and `control`
//! as the sampled controller, and cross-checks `control` against the hand-derived laws of
//! `crate::reference` before the runs.

use pi_runtime::pi_system;

/// E2 magnetic levitation (docs/examples.md): m_b = 3, g = 9.81, R_c = 10, c_c = 2, α = (2, 2, 2).
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [
        x2 / m_b,
        x3 / (2.0 * c_c) - m_b * g,
        -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u,
    ],
)]
pub struct MagLev {
    pub m_b: f64,
    pub g: f64,
    pub r_c: f64,
    pub c_c: f64,
    pub alpha: [f64; 3],
}

/// E3 DC motor driving an arm with a load: θ = (35.5391, 0.2821, 2.3112, 3110).
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [
        x2,
        x3 - theta_a * x1.sin() - theta_b * x2,
        -theta_c * x2 - theta_d * x3 + u,
    ],
)]
pub struct DcMotor {
    pub theta_a: f64,
    pub theta_b: f64,
    pub theta_c: f64,
    pub theta_d: f64,
    pub alpha: [f64; 3],
}

/// E2 in single precision: state, input, fields and all generated math in f32 (libm's f32
/// functions), as suits the Cortex-M4F's single-precision FPU.
#[pi_system(
    scalar = f32,
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [
        x2 / m_b,
        x3 / (2.0 * c_c) - m_b * g,
        -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u,
    ],
)]
pub struct MagLev32 {
    pub m_b: f32,
    pub g: f32,
    pub r_c: f32,
    pub c_c: f32,
    pub alpha: [f32; 3],
}
