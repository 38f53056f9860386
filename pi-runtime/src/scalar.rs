//! The floating-point types the runtime computes in: `f64` (the default of every generic
//! parameter) and `f32` (what firmware runs), behind one trait.
//!
//! Elementary functions come from `num-traits`: the platform's with the `std` feature, the
//! pure-Rust `libm` crate without, as for the generated code.

use core::fmt;

/// A real scalar the plant, the law, the integrators and the simulation can use: `f64` or `f32`.
///
/// Conversions to and from `f64` are explicit: checks that need more precision than an `f32`
/// system offers (eigenvalues, Lyapunov equations) widen its values to `f64`, exactly.
pub trait Scalar:
    num_traits::Float + Default + fmt::Debug + fmt::Display + fmt::LowerExp + Send + Sync + 'static
{
    /// The type's name, for tables.
    const NAME: &'static str;
    /// Machine epsilon, as f64.
    const EPS: f64;
    /// `v` rounded to the nearest value of this type.
    fn narrow(v: f64) -> Self;
    /// The value as f64 (exact for both types).
    fn widen(self) -> f64;
}

impl Scalar for f64 {
    const NAME: &'static str = "f64";
    const EPS: f64 = f64::EPSILON;
    #[inline(always)]
    fn narrow(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn widen(self) -> f64 {
        self
    }
}

impl Scalar for f32 {
    const NAME: &'static str = "f32";
    const EPS: f64 = f32::EPSILON as f64;
    #[inline(always)]
    fn narrow(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn widen(self) -> f64 {
        self as f64
    }
}

/// Every component widened to f64.
#[inline]
pub(crate) fn widen<const N: usize, S: Scalar>(x: &[S; N]) -> [f64; N] {
    core::array::from_fn(|i| x[i].widen())
}

/// Every component rounded to `S`.
#[inline]
pub(crate) fn narrow<const N: usize, S: Scalar>(x: &[f64; N]) -> [S; N] {
    core::array::from_fn(|i| S::narrow(x[i]))
}
