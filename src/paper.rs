//! The paper's examples declared with `#[pi_system]` exactly as a user would: the Theorem 1
//! systems E1–E3 and the manifold designs M1–M7 of docs/examples.md, with constructors for the
//! paper's parameters. `cargo doc` on this module shows the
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

// ---- The P&I design on a chosen manifold (docs/examples.md M1–M7; paper §3.2, §5, §7) ----------
// The paper's α1, α2 inside Φ are the fields `a1`, `a2`; `alpha` is the rate α of Φ' = −(α/2)Φ.

/// M1: `x1' = −x1 + θ_a x1³ x2`, `x2' = u` on Φ = x2 + x1².
#[pi_system(state = [x1, x2], input = u, manifold = x2 + x1 * x1, rate = alpha,
    dynamics = [-x1 + theta_a * x1.powi(3) * x2, u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M1 {
    /// θ_a.
    pub theta_a: f64,
    /// The rate α.
    pub alpha: f64,
}

/// M2: a chain with a quadratic first equation, on Φ = x1 + (1 + α2/2) x2 + x3.
#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + (1.0 + a2 / 2.0) * x2 + x3, rate = alpha,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M2 {
    /// The paper's α2 (20).
    pub a2: f64,
    /// The rate α (10).
    pub alpha: f64,
}

/// M3: on Φ = x1 + x2 + x3 (the paper's printed law has an extra `+x3`; this is the method's).
#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2 + x3, rate = alpha,
    dynamics = [-x1 + x1 * x1 + x1 * x2 + x1 * x3, x3, -x3 + u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M3 {
    /// The rate α.
    pub alpha: f64,
}

/// M4: Manchester's CCM example, on Φ = α1 x1 + x3 + x2 − α2 x3 (L_gΦ = 1 − α2).
#[pi_system(state = [x1, x2, x3], input = u, manifold = a1 * x1 + x3 + x2 - a2 * x3, rate = alpha,
    dynamics = [-x1 + x3, x1 * x1 - x2 - 2.0 * x1 * x3 + x3, -x2 + u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M4 {
    /// The paper's α1 (2).
    pub a1: f64,
    /// The paper's α2 (10).
    pub a2: f64,
    /// The rate α (20).
    pub alpha: f64,
}

/// M5: Slotine's contracting example, on Φ = α1 x1 + x3 + x1² − α2 x2.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    manifold = a1 * x1 + x3 + x1 * x1 - a2 * x2,
    rate = alpha,
    dynamics = [
        x3 - theta_a * x1,
        -theta_b * x1 * x1 - x2,
        x2.tanh() - theta_c * x3 - theta_d * x1 * x1 + u,
    ],
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slotine {
    /// θ_a.
    pub theta_a: f64,
    /// θ_b.
    pub theta_b: f64,
    /// θ_c.
    pub theta_c: f64,
    /// θ_d.
    pub theta_d: f64,
    /// The paper's α1 (10).
    pub a1: f64,
    /// The paper's α2 (0.1).
    pub a2: f64,
    /// The rate α (20).
    pub alpha: f64,
}

impl Slotine {
    /// The paper's θ = (−0.3, −0.8, −0.25, −0.75), α1 = 10, α2 = 0.1, α = 20.
    pub fn paper() -> Slotine {
        Slotine { theta_a: -0.3, theta_b: -0.8, theta_c: -0.25, theta_d: -0.75, a1: 10.0, a2: 0.1, alpha: 20.0 }
    }
}

/// M6: the inertia-wheel pendulum, on Φ = x2 − k x1 + x4 − k x3 (an attractive periodic orbit).
#[pi_system(state = [x1, x2, x3, x4], input = u, manifold = x2 - k * x1 + x4 - k * x3, rate = alpha,
    dynamics = [x3, x4, theta_m * x1.sin() - b * u, u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wheel {
    /// θ_m.
    pub theta_m: f64,
    /// b.
    pub b: f64,
    /// k.
    pub k: f64,
    /// The rate α.
    pub alpha: f64,
}

/// M7: a feedforward system, on Φ = x1 + x2 (L_gΦ = 1 + x2²).
#[pi_system(state = [x1, x2], input = u, manifold = x1 + x2, rate = alpha,
    dynamics = [x2.powi(3), -x2.powi(3) + (1.0 + x2 * x2) * u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M7 {
    /// The rate α.
    pub alpha: f64,
}
