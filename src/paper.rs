//! The paper's examples declared with `#[pi_system]` exactly as a user would: the Theorem 1
//! systems E1–E3 (each also a tracker of `reference = r`), the manifold designs M1–M7, the
//! tracking manifold ST, the relative-degree-2 designs W2a, W2b and NT, the damped FF2 and the
//! interlaced IL of docs/examples.md, with constructors for the paper's parameters; and `Chain7`,
//! a 7-state test system whose couplings and input gain all depend on the state. E1–E3, M1, W2a
//! and FF2 also come in single precision (`Exa2F32`, `MagLevF32`, …: `scalar = f32`, the same
//! declaration), as a firmware runs them. `cargo doc` on this module shows the laws the macro
//! derived for them.
//!
//! This module is `no_std` (it needs neither the `gallery` feature nor `std`): the gallery, the
//! tests, the benchmarks, examples/no_panic_check and examples/firmware all use these declarations.

use pi_runtime::pi_system;

/// Declares a system twice from one declaration: `$name` in f64 and `$name32` with
/// `scalar = f32` (fields, state, input and every operation of the law in f32), so that the
/// single-precision law a firmware runs is derived from the same text as the gallery's.
macro_rules! in_f64_and_f32 {
    (
        #[pi_system($($keys:tt)*)]
        $(#[$doc:meta])*
        pub struct $name:ident / $name32:ident { $($fields:tt)* }
    ) => {
        in_f64_and_f32!(@fields [$(#[$doc])*] [$($keys)*] $name $name32 [] [] $($fields)*);
    };
    // A field of gains or rates, `pub alpha: [3],`: an array of the scalar.
    (@fields $doc:tt $keys:tt $name:ident $name32:ident [$($f64:tt)*] [$($f32:tt)*]
        $(#[$m:meta])* pub $field:ident: [$n:literal], $($rest:tt)*) => {
        in_f64_and_f32!(@fields $doc $keys $name $name32
            [$($f64)* $(#[$m])* pub $field: [f64; $n],] [$($f32)* $(#[$m])* pub $field: [f32; $n],] $($rest)*);
    };
    // A parameter, `pub m_b,`: one scalar.
    (@fields $doc:tt $keys:tt $name:ident $name32:ident [$($f64:tt)*] [$($f32:tt)*]
        $(#[$m:meta])* pub $field:ident, $($rest:tt)*) => {
        in_f64_and_f32!(@fields $doc $keys $name $name32
            [$($f64)* $(#[$m])* pub $field: f64,] [$($f32)* $(#[$m])* pub $field: f32,] $($rest)*);
    };
    (@fields [$($doc:tt)*] [$($keys:tt)*] $name:ident $name32:ident [$($f64:tt)*] [$($f32:tt)*]) => {
        $($doc)*
        #[pi_system($($keys)*)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name {
            $($f64)*
        }

        #[doc = concat!("[`", stringify!($name), "`] in single precision (`scalar = f32`).")]
        #[pi_system(scalar = f32, $($keys)*)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name32 {
            $($f32)*
        }
    };
}

in_f64_and_f32! {
    #[pi_system(
        state = [x1, x2, x3],
        input = u,
        gains = alpha,
        reference = r,
        dynamics = [-x1.powi(3) + x2, x3, u],
    )]
    /// E1, the paper's "exa2" (from Jouffroy): an integrator-augmented cubic system. With
    /// `reference = r`, `track` makes x1 follow r (docs/method.md §4); `control` regulates to 0.
    pub struct Exa2 / Exa2F32 {
        /// α_1..α_3.
        pub alpha: [3],
    }
}

impl Exa2 {
    /// The paper's figure gains α = (12, 12, 4).
    pub fn paper() -> Exa2 {
        Exa2 { alpha: [12.0, 12.0, 4.0] }
    }
}

in_f64_and_f32! {
    #[pi_system(
        state = [x1, x2, x3],
        input = u,
        gains = alpha,
        reference = r,
        dynamics = [
            x2 / m_b,
            x3 / (2.0 * c_c) - m_b * g,
            -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u,
        ],
    )]
    /// E2, magnetic levitation: ball position x1, momentum x2, squared flux linkage x3 (> 0, since
    /// λ = 2√x3). The equilibrium is not the origin: x* = (0, 0, 2 c_c m_b g). `track` makes the
    /// ball position x1 follow r.
    pub struct MagLev / MagLevF32 {
        /// Ball mass.
        pub m_b,
        /// Gravity.
        pub g,
        /// Coil resistance.
        pub r_c,
        /// Inductance constant.
        pub c_c,
        /// α_1..α_3.
        pub alpha: [3],
    }
}

impl MagLev {
    /// The paper's parameters m_b = 3, g = 9.81, R_c = 10, c_c = 2 and gains α = (2, 2, 2).
    pub fn paper() -> MagLev {
        MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] }
    }
}

impl MagLevF32 {
    /// [`MagLev::paper`] in f32.
    pub fn paper() -> MagLevF32 {
        MagLevF32 { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] }
    }
}

in_f64_and_f32! {
    #[pi_system(
        state = [x1, x2, x3],
        input = u,
        gains = alpha,
        reference = r,
        dynamics = [
            x2,
            x3 - theta_a * x1.sin() - theta_b * x2,
            -theta_c * x2 - theta_d * x3 + u,
        ],
    )]
    /// E3, a DC motor driving a manipulator arm with a load (θ_d makes the open loop stiff).
    /// `track` makes the arm angle x1 follow r.
    pub struct DcMotor / DcMotorF32 {
        /// θ_a.
        pub theta_a,
        /// θ_b.
        pub theta_b,
        /// θ_c.
        pub theta_c,
        /// θ_d.
        pub theta_d,
        /// α_1..α_3.
        pub alpha: [3],
    }
}

impl DcMotor {
    /// The paper's θ = (35.5391, 0.2821, 2.3112, 3.11e3) with gains `alpha`.
    pub fn paper(alpha: [f64; 3]) -> DcMotor {
        DcMotor { theta_a: 35.5391, theta_b: 0.2821, theta_c: 2.3112, theta_d: 3.11e3, alpha }
    }
}

// ---- The P&I design on a chosen manifold (docs/examples.md M1–M7; paper §3.2, §5, §7) ----------
// The paper's α1, α2 inside Φ are the fields `a1`, `a2`; `alpha` is the rate α of Φ' = −(α/2)Φ.

in_f64_and_f32! {
    #[pi_system(state = [x1, x2], input = u, manifold = x2 + x1 * x1, rate = alpha,
        dynamics = [-x1 + theta_a * x1.powi(3) * x2, u])]
    /// M1: `x1' = −x1 + θ_a x1³ x2`, `x2' = u` on Φ = x2 + x1².
    pub struct M1 / M1F32 {
        /// θ_a.
        pub theta_a,
        /// The rate α.
        pub alpha,
    }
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

/// ST: M5's plant tracking x1d(t) (Slotine's tracking example, docs/method.md §4) on the tracking
/// manifold Φ = x3 − θ_a·xd − xd' + α1 (x1 − xd) + x1² − α2 x2; the error is O(1/α1) on Φ = 0.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    reference = xd,
    manifold = x3 - theta_a * xd - xd.dot() + a1 * (x1 - xd) + x1 * x1 - a2 * x2,
    rate = alpha,
    dynamics = [x3 - theta_a * x1, -theta_b * x1 * x1 - x2, x2.tanh() - theta_c * x3 - theta_d * x1 * x1 + u],
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotineTracking {
    /// θ_a.
    pub theta_a: f64,
    /// θ_b.
    pub theta_b: f64,
    /// θ_c.
    pub theta_c: f64,
    /// θ_d.
    pub theta_d: f64,
    /// The paper's α1 (the tracking error is O(1/α1)).
    pub a1: f64,
    /// The paper's α2.
    pub a2: f64,
    /// The rate α.
    pub alpha: f64,
}

impl SlotineTracking {
    /// The nominal θ = (−0.3, −0.8, −0.25, −0.75) with α2 = 0.1, α = 2 and the given α1
    /// (docs/examples.md ST uses α1 ∈ {10, 100, 200}).
    pub fn paper(a1: f64) -> SlotineTracking {
        SlotineTracking { theta_a: -0.3, theta_b: -0.8, theta_c: -0.25, theta_d: -0.75, a1, a2: 0.1, alpha: 2.0 }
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

// ---- Recursive designs of relative degree R, damping, interlaced (docs/examples.md W2, NT, FF2, IL) --
// `alpha: [f64; R]` holds the rates α_1..α_R of the chain Ψ_1..Ψ_R (docs/method.md §5).

in_f64_and_f32! {
    #[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2, rate = alpha,
        dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
    /// W2a, the paper's W2 Case 1: relative degree 2 on Ψ_1 = x1 + x2 (F1 = −x1 + x1² + x1x2).
    pub struct W2a / W2aF32 {
        /// The rates `[α2, α]` of Ψ_1 and Ψ_2 (the paper's figure: 8, 12).
        pub alpha: [2],
    }
}

impl W2a {
    /// The paper's figure gains α2 = 8, α = 12.
    pub fn paper() -> W2a {
        W2a { alpha: [8.0, 12.0] }
    }
}

/// W2b, the paper's W2 Case 2: relative degree 2 on Ψ_1 = x1(x2 + x1); L_gΨ_2 = x1, so the law
/// is singular at x1 = 0 (`try_control` reports it).
#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 * (x2 + x1), rate = alpha,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct W2b {
    /// The rates `[α2, α]` of Ψ_1 and Ψ_2.
    pub alpha: [f64; 2],
}

/// NT, the paper's nontriangular (Olfati-Saber) normal form `z' = f(z) + g1(z)x1 + g2(z)x2`,
/// `x1' = x2`, `x2' = u` with f = z², g1 = 1, g2 = z, on Ψ_1 = x1 − σ1(z), σ1 = −z − z²
/// (relative degree 2, L_gΨ_2 = M = 1 + z + 2z² > 0). Zero dynamics z' = (f + g1σ1)/M.
#[pi_system(state = [z, x1, x2], input = u, manifold = x1 + z + z * z, rate = alpha,
    dynamics = [z * z + x1 + z * x2, x2, u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalForm {
    /// The rates `[α1, α2]` (docs/examples.md: 4, 6).
    pub alpha: [f64; 2],
}

impl NormalForm {
    /// Rates (4, 6).
    pub fn paper() -> NormalForm {
        NormalForm { alpha: [4.0, 6.0] }
    }
}

in_f64_and_f32! {
    #[pi_system(state = [x1, x2], input = u,
        storage = 0.5 * x2 * x2 + 0.5 * (x1 + x2 + x2.powi(3) / 3.0).powi(2), nominal = -x2,
        dynamics = [x2 - x2 * x2 * u, u])]
    /// FF2, Sepulchre's strict-feedforward example, damped (docs/method.md §6): storage
    /// S = ½x2² + ½W², W = x1 + x2 + x2³/3, nominal u0 = −x2; u = u0 − L_gS = −2x2 − W.
    pub struct Sepulchre / SepulchreF32 {}
}

/// IL, Sepulchre's interlaced system, on the manifold Φ = x3 + x2 + x2² + (1 − x2²)W with
/// W = x1 + x2 − x2²/2 − x2³/3 (relative degree 1).
#[pi_system(state = [x1, x2, x3], input = u,
    manifold = x3 + x2 + x2 * x2 + (1.0 - x2 * x2) * (x1 + x2 - x2 * x2 / 2.0 - x2.powi(3) / 3.0), rate = alpha,
    dynamics = [x2 + x2 * x3, x3 + x2 * x2, x1 * x2 * x3 + u])]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interlaced {
    /// The rate α.
    pub alpha: f64,
}

// ---- A 7-state strict-feedback test system shared by the Theorem 1 and staged-law tests ------

/// n = 7, every ϑ_i state dependent (2 + cos x_i ≥ 1), λ state dependent, a parameter in the
/// couplings (`c`, also a divisor: `x7 / c`), and most supported functions.
#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + (2.0 + x1.cos()) * x2,
        x1 * x2.sin() + (1.5 + x1.tanh()) * x3,
        x2.atan() * x3 + c * (1 + x3.powi(2)) * x4,
        x3 * x4.cos() + (x4.exp() + 1.0).recip() * 4 * x5,
        (1.0 + x5 * x5).ln() + (1.0 + x4.powi(2)).sqrt() * x6,
        x5.sinh() / (1.0 + x6.cosh()) + x7 / c,
        x6 * x7.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain7 {
    /// A coupling parameter (must be ≠ 0: the law divides by it).
    pub c: f64,
    /// The gains α_1..α_7.
    pub alpha: [f64; 7],
}

// ---- Unknown parameters: the adaptive design (docs/method.md §9) -------------------------------

/// E2 carrying a payload whose weight `load` (a force, in the model's units) the law does not
/// know: it enters γ_2 linearly.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    unknown = [load],
    adaptation = gamma,
    dynamics = [
        x2 / m_b,
        x3 / (2.0 * c_c) - m_b * g - load,
        -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u,
    ],
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevLoad {
    /// Ball mass.
    pub m_b: f64,
    /// Gravity.
    pub g: f64,
    /// Coil resistance.
    pub r_c: f64,
    /// Inductance constant.
    pub c_c: f64,
    /// The payload's weight: the plant's true value (unknown to the adaptive law).
    pub load: f64,
    /// α_1..α_3.
    pub alpha: [f64; 3],
    /// γ of the estimator.
    pub gamma: [f64; 1],
}

impl LevLoad {
    /// The paper's E2 (m_b = 3, g = 9.81, R_c = 10, c_c = 2, α = (2, 2, 2)) carrying `load`.
    pub fn paper(load: f64) -> LevLoad {
        LevLoad { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, load, alpha: [2.0; 3], gamma: [0.5] }
    }
}

/// M5 (Slotine's example) on Φ = α1 x1 + x3 + x1² − α2 x2 with all four θ unknown.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    manifold = a1 * x1 + x3 + x1 * x1 - a2 * x2,
    rate = alpha,
    unknown = [theta_a, theta_b, theta_c, theta_d],
    adaptation = gamma,
    dynamics = [
        x3 - theta_a * x1,
        -theta_b * x1 * x1 - x2,
        x2.tanh() - theta_c * x3 - theta_d * x1 * x1 + u,
    ],
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotineUnknown {
    /// θ_a (true value).
    pub theta_a: f64,
    /// θ_b (true value).
    pub theta_b: f64,
    /// θ_c (true value).
    pub theta_c: f64,
    /// θ_d (true value).
    pub theta_d: f64,
    /// α1 of Φ.
    pub a1: f64,
    /// α2 of Φ.
    pub a2: f64,
    /// The rate α.
    pub alpha: f64,
    /// γ_1..γ_4.
    pub gamma: [f64; 4],
}

impl SlotineUnknown {
    /// The paper's plant θ = (−0.3, −0.8, −0.25, −0.75), α1 = 10, α2 = 0.1, α = 20, Γ = I.
    pub fn paper() -> SlotineUnknown {
        SlotineUnknown { theta_a: -0.3, theta_b: -0.8, theta_c: -0.25, theta_d: -0.75, a1: 10.0, a2: 0.1, alpha: 20.0, gamma: [1.0; 4] }
    }
}

/// ST with all four θ unknown. ST's Φ holds θ_a (the feedforward θ_a·xd), and the adaptive
/// design refuses θ in Φ, so this Φ leaves it out: Φ = x3 − xd' + α1 (x1 − xd) + x1² − α2 x2. On
/// Φ = 0 the error e = x1 − xd obeys e' = −(α1 + θ_a) e − θ_a xd − x1² + α2 x2: the dropped term
/// joins the forcing that α1 divides, which ST's own law leaves too (its error is O(1/α1)).
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    reference = xd,
    manifold = x3 - xd.dot() + a1 * (x1 - xd) + x1 * x1 - a2 * x2,
    rate = alpha,
    unknown = [theta_a, theta_b, theta_c, theta_d],
    adaptation = gamma,
    dynamics = [x3 - theta_a * x1, -theta_b * x1 * x1 - x2, x2.tanh() - theta_c * x3 - theta_d * x1 * x1 + u],
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotineTrackingUnknown {
    /// θ_a (true value).
    pub theta_a: f64,
    /// θ_b (true value).
    pub theta_b: f64,
    /// θ_c (true value).
    pub theta_c: f64,
    /// θ_d (true value).
    pub theta_d: f64,
    /// α1 of Φ.
    pub a1: f64,
    /// α2 of Φ.
    pub a2: f64,
    /// The rate α.
    pub alpha: f64,
    /// γ_1..γ_4.
    pub gamma: [f64; 4],
}

impl SlotineTrackingUnknown {
    /// ST's plant θ = (−0.3, −0.8, −0.25, −0.75), α2 = 0.1, α = 2, Γ = I and the given α1.
    pub fn paper(a1: f64) -> SlotineTrackingUnknown {
        SlotineTrackingUnknown { theta_a: -0.3, theta_b: -0.8, theta_c: -0.25, theta_d: -0.75, a1, a2: 0.1, alpha: 2.0, gamma: [1.0; 4] }
    }
}

/// E3 (DC motor and arm) with an unknown load torque `load` on the arm and unknown viscous
/// friction `theta_b`; x1 tracks r.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    reference = r,
    unknown = [theta_b, load],
    adaptation = gamma,
    dynamics = [
        x2,
        x3 - theta_a * x1.sin() - theta_b * x2 - load,
        -theta_c * x2 - theta_d * x3 + u,
    ],
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorLoad {
    /// θ_a.
    pub theta_a: f64,
    /// θ_b, viscous friction: the true value.
    pub theta_b: f64,
    /// θ_c.
    pub theta_c: f64,
    /// θ_d.
    pub theta_d: f64,
    /// The load torque: the true value.
    pub load: f64,
    /// α_1..α_3.
    pub alpha: [f64; 3],
    /// γ_1, γ_2.
    pub gamma: [f64; 2],
}

impl MotorLoad {
    /// The paper's E3 θ with friction `theta_b` and load torque `load`, α = (10, 10, 10).
    pub fn paper(theta_b: f64, load: f64) -> MotorLoad {
        MotorLoad { theta_a: 35.5391, theta_b, theta_c: 2.3112, theta_d: 3.11e3, load, alpha: [10.0; 3], gamma: [50.0, 50.0] }
    }
}
