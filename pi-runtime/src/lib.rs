//! The crate users depend on: the `#[pi_system]` attribute, the traits its generated code
//! implements, and what runtime code needs to simulate and check a controller.
//!
//! `#![no_std]` always; the default `std` feature only swaps the pure-Rust `libm` for the
//! platform's math library and adds printing helpers.
//!
//! # Example
//!
//! ```
//! use pi_runtime::{pi_system, Controller, PiSystem};
//!
//! #[pi_system(
//!     state = [x1, x2, x3],
//!     input = u,
//!     gains = alpha,
//!     dynamics = [
//!         x2 / m_b,
//!         x3 / (2.0 * c_c) - m_b * g,
//!         -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u,
//!     ],
//! )]
//! pub struct MagLev { pub m_b: f64, pub g: f64, pub r_c: f64, pub c_c: f64, pub alpha: [f64; 3] }
//!
//! let plant = MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
//! let x_star = plant.equilibrium();
//! assert!((x_star[2] - 2.0 * 2.0 * 3.0 * 9.81).abs() < 1e-12);
//! assert!(plant.try_control(&[0.01, 0.0, 100.0]).is_ok());
//! ```
#![no_std]
#![warn(missing_docs)]

#[cfg(feature = "std")]
extern crate std;

// Generated code names everything through `::pi_runtime`, including inside this crate's tests.
extern crate self as pi_runtime;

pub mod check;
mod error;
pub mod integrate;
pub mod invariance;
pub mod simulate;
mod traits;

pub use error::ControlError;
pub use traits::{Controller, DampedSystem, ManifoldChain, ManifoldSystem, PiSystem, Plant, Tracker};

/// Derives the P&I controller of a plant given in strict-feedback form.
///
/// ```text
/// #[pi_system(
///     state = [x1, .., xn],       // state names, in order
///     input = u,                  // the input's name
///     gains = alpha,              // a field `alpha: [f64; n]` holding α_1..α_n > 0
///     dynamics = [f1, .., fn],    // x_i' as expressions of states, u and f64 fields
/// )]
/// ```
///
/// Equation `i < n` must read `γ_i(x_1..x_i) + ϑ_i(x_1..x_i) · x_{i+1}`; the last one
/// `γ_n(x) + λ(x) · u`. The macro checks this symbolically and reports a spanned error
/// otherwise. Expressions may use float or integer literals, `+ - * /`, unary `-`,
/// parentheses, and the methods `sin cos tan tanh sinh cosh atan exp ln sqrt recip`,
/// `powi(<integer literal>)` and `powf(<expr>)`.
///
/// Generated (N = n): `STATE_DIM`, `dynamics`, `control`, `try_control`, `virtual_controls`,
/// `zeta`, `storage`, `equilibrium`, `zeta_matrix`, and impls of [`Plant`], [`Controller`]
/// and [`PiSystem`]. Their doc comments show the derived laws.
pub use pi_macros::pi_system;

/// Absolute tolerance under which `try_control` treats |λ(x)| or |ϑ_m(x)| as zero and
/// returns [`ControlError::SingularInputGain`] or [`ControlError::SingularCoupling`]:
/// the law divides by these values, so below it the input would be meaningless.
pub const SINGULARITY_TOLERANCE: f64 = 1e-9;

/// What generated code needs at run time. Not a public API: it may change at any time.
#[doc(hidden)]
pub mod __private {
    pub use crate::error::ControlError;
    pub use crate::SINGULARITY_TOLERANCE;
    pub use ::core::{array, result::Result};

    /// f64 elementary functions: the platform's with `std`, the `libm` crate without.
    pub mod math {
        macro_rules! unary {
            ($($name:ident => $std:ident, $libm:ident;)*) => {$(
                #[inline(always)]
                pub fn $name(x: f64) -> f64 {
                    #[cfg(feature = "std")]
                    { f64::$std(x) }
                    #[cfg(not(feature = "std"))]
                    { libm::$libm(x) }
                }
            )*};
        }
        unary! {
            sin => sin, sin; cos => cos, cos; tan => tan, tan;
            sinh => sinh, sinh; cosh => cosh, cosh; tanh => tanh, tanh;
            atan => atan, atan; exp => exp, exp; ln => ln, log; sqrt => sqrt, sqrt;
        }
        /// `(sin x, cos x)` in one call, for a law that needs both of one argument.
        #[inline(always)]
        pub fn sincos(x: f64) -> (f64, f64) {
            #[cfg(feature = "std")]
            { f64::sin_cos(x) }
            #[cfg(not(feature = "std"))]
            { libm::sincos(x) }
        }
        /// `x^y` for a real exponent.
        #[inline(always)]
        pub fn powf(x: f64, y: f64) -> f64 {
            #[cfg(feature = "std")]
            { f64::powf(x, y) }
            #[cfg(not(feature = "std"))]
            { libm::pow(x, y) }
        }
    }

    /// f32 elementary functions, for `scalar = f32`.
    pub mod math32 {
        macro_rules! unary {
            ($($name:ident => $std:ident, $libm:ident;)*) => {$(
                #[inline(always)]
                pub fn $name(x: f32) -> f32 {
                    #[cfg(feature = "std")]
                    { f32::$std(x) }
                    #[cfg(not(feature = "std"))]
                    { libm::$libm(x) }
                }
            )*};
        }
        unary! {
            sin => sin, sinf; cos => cos, cosf; tan => tan, tanf;
            sinh => sinh, sinhf; cosh => cosh, coshf; tanh => tanh, tanhf;
            atan => atan, atanf; exp => exp, expf; ln => ln, logf;
        }
        /// `√x`: the FPU's `vsqrt.f32` on hard-float Arm targets without `std` (every `eabihf`
        /// target has a VFP, whose square root is correctly rounded like libm's, in 14 cycles
        /// instead of a software routine), else the platform's or libm's.
        #[inline(always)]
        pub fn sqrt(x: f32) -> f32 {
            #[cfg(feature = "std")]
            { f32::sqrt(x) }
            #[cfg(all(not(feature = "std"), target_arch = "arm", target_abi = "eabihf"))]
            {
                let root: u32;
                // Stable Rust gives no register class for single-precision-only VFPs (`sreg`
                // needs `vfp2`), so the value goes through a core register and s0, saved around.
                // SAFETY: s0 is restored; only the stack slot pushed here is touched.
                unsafe {
                    ::core::arch::asm!(
                        "vpush {{s0}}",
                        "vmov s0, {x}",
                        "vsqrt.f32 s0, s0",
                        "vmov {root}, s0",
                        "vpop {{s0}}",
                        x = in(reg) x.to_bits(),
                        root = lateout(reg) root,
                        options(pure, readonly, preserves_flags),
                    );
                }
                f32::from_bits(root)
            }
            #[cfg(all(not(feature = "std"), not(all(target_arch = "arm", target_abi = "eabihf"))))]
            { libm::sqrtf(x) }
        }
        /// `(sin x, cos x)` in one call, for a law that needs both of one argument.
        #[inline(always)]
        pub fn sincos(x: f32) -> (f32, f32) {
            #[cfg(feature = "std")]
            { f32::sin_cos(x) }
            #[cfg(not(feature = "std"))]
            { libm::sincosf(x) }
        }
        /// `x^y` for a real exponent.
        #[inline(always)]
        pub fn powf(x: f32, y: f32) -> f32 {
            #[cfg(feature = "std")]
            { f32::powf(x, y) }
            #[cfg(not(feature = "std"))]
            { libm::powf(x, y) }
        }
    }
}
