//! The paper's Theorem 1 examples (examples.md E1–E3), declared with `#[pi_system]` exactly as a
//! user would, with constructors for the paper's parameters. `cargo doc` on this module shows the
//! laws the macro derived for them.

use pi_runtime::pi_system;

/// E1, the paper's "exa2" (from Jouffroy): an integrator-augmented cubic system.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [-x1.powi(3) + x2, x3, u],
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exa2 {
    /// α_1..α_3.
    pub alpha: [f64; 3],
}

impl Exa2 {
    /// The paper's figure gains α = (12, 12, 4).
    pub fn paper() -> Exa2 {
        Exa2 { alpha: [12.0, 12.0, 4.0] }
    }
}

/// E2, magnetic levitation: ball position x1, momentum x2, squared flux linkage x3 (> 0, since
/// λ = 2√x3). The equilibrium is not the origin: x* = (0, 0, 2 c_c m_b g).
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagLev {
    /// Ball mass.
    pub m_b: f64,
    /// Gravity.
    pub g: f64,
    /// Coil resistance.
    pub r_c: f64,
    /// Inductance constant.
    pub c_c: f64,
    /// α_1..α_3.
    pub alpha: [f64; 3],
}

impl MagLev {
    /// The paper's parameters m_b = 3, g = 9.81, R_c = 10, c_c = 2 and gains α = (2, 2, 2).
    pub fn paper() -> MagLev {
        MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] }
    }
}

/// E3, a DC motor driving a manipulator arm with a load (θ_d makes the open loop stiff).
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DcMotor {
    /// θ_a.
    pub theta_a: f64,
    /// θ_b.
    pub theta_b: f64,
    /// θ_c.
    pub theta_c: f64,
    /// θ_d.
    pub theta_d: f64,
    /// α_1..α_3.
    pub alpha: [f64; 3],
}

impl DcMotor {
    /// The paper's θ = (35.5391, 0.2821, 2.3112, 3.11e3) with gains `alpha`.
    pub fn paper(alpha: [f64; 3]) -> DcMotor {
        DcMotor { theta_a: 35.5391, theta_b: 0.2821, theta_c: 2.3112, theta_d: 3.11e3, alpha }
    }
}
