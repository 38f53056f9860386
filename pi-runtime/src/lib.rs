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

pub mod adaptive;
pub mod check;
pub mod derivation;
mod error;
pub mod integrate;
pub mod invariance;
pub mod law;
pub mod multi_input;
#[cfg(feature = "plot")]
pub mod plot;
pub mod reference;
pub mod scalar;
pub mod simulate;
pub mod tracking;
mod traits;

pub use error::ControlError;
pub use scalar::Scalar;
pub use multi_input::MultiInputSystem;
pub use traits::{Controller, DampedSystem, ManifoldChain, ManifoldSystem, PiSystem, Plant, Signal, Tracker};

/// The nalgebra this crate is built on. Generic code that calls [`check::certify`] or the
/// eigenvalue functions needs the bound `Const<N>: check::Spectrum<N>`, with nalgebra's `Const`
/// of exactly this version: name it as `pi_runtime::nalgebra::Const`.
pub use nalgebra;

/// Derives a Passivity-and-Immersion (P&I) feedback controller for the plant declared on the
/// struct, symbolically, when the crate compiles.
///
/// The attribute takes `key = value` pairs. `state`, `input` and `dynamics` declare the model;
/// one design key picks the controller: `gains` (Theorem 1, for strict-feedback plants),
/// `manifold` with `rate` (a manifold chosen by the designer) or `storage` with `nominal`
/// (damping). `reference` adds tracking, `scalar` chooses the number type. The struct's fields hold
/// the plant's parameters and the gains; the generated methods read them at run time, so one
/// derived law serves every parameter value. The method behind each design is written up in the
/// repository's `docs/method.md`, cited below by section (§N).
///
/// | key | value | meaning |
/// |---|---|---|
/// | `state` | `[x1, …, xn]` | the state's names, in order |
/// | `input` | `u` | the input's name |
/// | `dynamics` | `[f1, …, fn]` | x_i' = f_i: expressions of the states, the input and the scalar fields |
/// | `gains` | a field `[f64; n]` | Theorem 1 with gains α_1..α_n > 0 (§1) |
/// | `manifold` | an expression Φ(x) | the manifold design (§2; §5 for relative degree R) |
/// | `rate` | a field `f64`, or `[f64; R]` | the manifold's rate α (§2), or rates α_1..α_R for relative degree R (§5) |
/// | `reference` | `r` | tracking: x_1 follows r(t), or Φ uses `r`, `r.dot()`, … (§4) |
/// | `storage`, `nominal` | expressions S(x), u_0(x) | damping: u = u_0 − L_gS (§6) |
/// | `unknown` | `[θ1, …]`, scalar fields | the adaptive design on top of `gains` or `manifold`: the law estimates these fields' values itself (§9) |
/// | `adaptation` | a field `[f64; P]` | Γ = diag(γ) > 0 of the estimator θ̂' = Γτ, one γ_k per unknown (§9) |
/// | `scalar` | `f32` | single precision throughout (default: `f64`) |
///
/// Every rule is checked at compile time. A broken one is a compile error spanned at the offending
/// token that says which rule it is and how to fix it, and all problems of one attribute are
/// reported at once.
///
/// # The model: `state`, `input`, `dynamics`
///
/// `dynamics` lists x_1', …, x_n' in the order of `state`. An expression may use float and integer
/// literals, `+ - * /`, unary `-`, parentheses, the methods `sin cos tan tanh sinh cosh atan exp ln
/// sqrt recip`, `powi(<integer literal>)` and `powf(<expr>)`, and the names of the states, the
/// input and the struct's scalar fields (its `f64` fields, or `f32` with `scalar = f32`), which are
/// the plant's parameters: constants for differentiation. Non-smooth functions (`abs`, `signum`,
/// `max`, …) are refused, because the derivation differentiates the dynamics. Every design needs
/// the dynamics affine in the input, x' = f(x) + g(x)·u.
///
/// Generated for every design (N = n): `STATE_DIM`; `dynamics(&x, u)`; `control(&x)`, the law;
/// `try_control(&x)`, the law or a [`ControlError`] where it would divide by a value below
/// [`SINGULARITY_TOLERANCE`] or meets a non-finite number; and impls of [`Plant`] and
/// [`Controller`] (at the system's scalar, f64 or f32), which [`simulate`] and [`check`] work with;
/// `try_control` also refuses a gain or rate that is not > 0 ([`ControlError::NonPositiveGain`]).
/// `cargo doc` on the user's crate shows the derived formulas on each generated method, and
/// `Name::derivation()` / `Name::derivation_latex()` return the whole derivation untruncated, as
/// text and as LaTeX (a [`derivation::Latex`], written out by `{}`), with shared sub-expressions
/// named once.
///
/// For firmware loops, `law(&self) -> NameLaw` computes once every value that depends only on the
/// struct's fields (α/2, products, quotients and reciprocals of parameters) and returns a `Copy`
/// struct whose `control` and `try_control` do only the state-dependent work (the repository's
/// BENCHMARKS.md measures what that saves on a Cortex-M4F). It equals `control` up to rounding and refuses
/// exactly where `try_control` does; build it again after changing a field. With a reference it
/// also has `track`/`try_track` and implements [`Tracker`]; [`check::certify_with`] certifies it
/// against the plant's design.
///
/// # `gains`: Theorem 1 for strict-feedback plants (§1)
///
/// `gains = alpha` names a field `alpha: [f64; n]` holding α_1..α_n > 0. The dynamics must be in
/// strict-feedback form, x_i' = γ_i(x_1..x_i) + ϑ_i(x_1..x_i)·x_{i+1} for i < n and
/// x_n' = γ_n(x) + λ(x)·u; the macro finds γ_i, ϑ_i and λ itself.
///
/// ```
/// use pi_runtime::pi_system;
///
/// #[pi_system(
///     state = [x1, x2, x3],
///     input = u,
///     gains = alpha,
///     dynamics = [
///         x2 / m_b,
///         x3 / (2.0 * c_c) - m_b * g,
///         -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u,
///     ],
/// )]
/// pub struct MagLev { pub m_b: f64, pub g: f64, pub r_c: f64, pub c_c: f64, pub alpha: [f64; 3] }
///
/// let plant = MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
/// // The law regulates to x*, where the error coordinates ζ vanish: here (0, 0, 2 c_c m_b g).
/// let x_star = plant.equilibrium();
/// assert!((x_star[2] - 2.0 * 2.0 * 3.0 * 9.81).abs() < 1e-12);
/// assert!(plant.zeta(&x_star).iter().all(|z| z.abs() < 1e-12));
/// // The law divides by λ = 2√x3, which vanishes at x3 = 0.
/// assert!(plant.try_control(&x_star).is_ok());
/// assert!(plant.try_control(&[0.0, 0.0, 0.0]).is_err());
/// ```
///
/// Generated besides the common items: `virtual_controls` (φ_0..φ_{n−1}), `zeta`
/// (ζ_m = x_m − φ_{m−1}), `storage` (½ Σ ζ_m²), `equilibrium` (x*), `zeta_matrix` (A(x) of the
/// exact closed loop ζ' = A(x)ζ) and an impl of [`PiSystem`], which [`check::certify`] takes.
///
/// # Where the law regulates to, and set points
///
/// A Theorem 1 law drives the state to x* = `equilibrium()`, the state where ζ = 0: x*_1 = 0 and
/// x*_{m+1} = φ_m(x*). The other coordinates follow from the model (above, x*_3 is the flux that
/// balances gravity). To hold x_1 at a set point c instead, either write the model in the shifted
/// coordinate e = x_1 − c, with c a field, so that the law drives e to 0:
///
/// ```
/// use pi_runtime::pi_system;
///
/// // An arm driven by a motor: angle e + c, angular velocity w, current i.
/// #[pi_system(
///     state = [e, w, i],
///     input = u,
///     gains = alpha,
///     dynamics = [w, i - k * (e + c).sin() - b * w, -w - i + u],
/// )]
/// pub struct Arm { pub k: f64, pub b: f64, pub c: f64, pub alpha: [f64; 3] }
///
/// let arm = Arm { k: 9.81, b: 0.1, c: 0.5, alpha: [2.0, 4.0, 8.0] };
/// let [e, w, i] = arm.equilibrium();
/// assert_eq!([e, w], [0.0, 0.0]); // the angle settles at c, at rest,
/// assert!((i - 9.81 * 0.5f64.sin()).abs() < 1e-12); // with the current that holds it there
/// ```
///
/// or declare `reference = r` and pass the constant reference r ≡ c, whose derivatives are 0
/// (below). A manifold or damping law has no such point of its own: it drives the state onto
/// Φ = 0 (or makes S decrease), and where the motion on the manifold goes is decided by the
/// designer's Φ (§7); simulate to see it.
///
/// # `manifold` and `rate`: the four steps on a chosen manifold (§2)
///
/// `manifold = Φ` is an expression of the state (not of the input), and `rate = alpha` names a
/// field `alpha: f64` holding α > 0. The law u = −(L_fΦ + (α/2)Φ)/L_gΦ makes
/// Φ(x(t)) = Φ(x(0))e^{−αt/2} exactly; it needs only the dynamics affine in u and L_gΦ ≠ 0 where it
/// is used.
///
/// ```
/// use pi_runtime::pi_system;
///
/// #[pi_system(
///     state = [x1, x2],
///     input = u,
///     manifold = x2 + x1.powi(2),
///     rate = alpha,
///     dynamics = [-x1 + theta * x1.powi(3) * x2, u],
/// )]
/// pub struct M1 { pub theta: f64, pub alpha: f64 }
///
/// let sys = M1 { theta: 1.0, alpha: 6.0 };
/// let x = [0.4, -0.3];
/// // Under the law, Φ' = ∇Φ·f(x, u(x)) = −(α/2)Φ.
/// let f = sys.dynamics(&x, sys.control(&x));
/// let grad = sys.manifold_gradient(&x);
/// let phi_dot = grad[0] * f[0] + grad[1] * f[1];
/// assert!((phi_dot + sys.alpha / 2.0 * sys.manifold(&x)).abs() < 1e-12);
/// ```
///
/// Generated besides the common items: `manifold` (Φ), `manifold_gradient` (∇Φ), `metric`
/// (∇Φᵀ∇Φ), `passive_output` (y = Φ), `storage` (½Φ²) and an impl of [`ManifoldSystem`], which
/// [`invariance`] monitors along simulations.
///
/// **Relative degree R (§5).** When the input does not act on Φ directly (L_gΦ ≡ 0), `rate` names
/// a field `[f64; R]`: the macro builds Ψ_1 = Φ and Ψ_{k+1} = L_fΨ_k + (α_k/2)Ψ_k, checks that the
/// input appears first in Ψ_R, and the law makes Ψ' = AΨ hold exactly, with A constant (diagonal
/// −α_k/2, superdiagonal 1). Generated besides the common items: `manifolds` (Ψ_1..Ψ_R),
/// `manifold_matrix` (A) and an impl of [`ManifoldChain`].
///
/// ```
/// use pi_runtime::pi_system;
///
/// #[pi_system(
///     state = [x1, x2, x3],
///     input = u,
///     manifold = x1 + x2,
///     rate = alpha,
///     dynamics = [-x1 + x1.powi(2) + x1 * x2, x3, u],
/// )]
/// pub struct W2a { pub alpha: [f64; 2] }
///
/// let sys = W2a { alpha: [8.0, 12.0] };
/// let [psi1, psi2] = sys.manifolds(&[0.1, 0.2, 0.3]);
/// assert!((psi1 - 0.3).abs() < 1e-12);
/// assert_eq!(sys.manifold_matrix(), [[-4.0, 1.0], [0.0, -6.0]]);
/// # let _ = psi2;
/// ```
///
/// # `reference`: tracking (§4)
///
/// `reference = r` declares a reference signal r(t), whose value and derivatives are given at run
/// time. With `gains`, the law makes x_1 follow r: it needs r_0 = r and the first n derivatives
/// r_1..r_n, and the tracking error obeys the same exact closed loop ζ' = A(x)ζ, now with
/// ζ_1 = x_1 − r_0. With `manifold`, Φ may use `r`, `r.dot()`, `r.dot().dot()`, … (r, r', r'', …);
/// if its highest is the j-th derivative, the law needs r_0..r_{j+1}. The dynamics may not use the
/// reference. Generated: `track(&x, &r)` and `try_track(&x, &r)` with `r = [r_0, …, r_{K−1}]`, and
/// an impl of [`Tracker`]; the module `pi_runtime::reference` gives signals whose derivatives are
/// exact. The constant reference `[c, 0.0, …]` is a set point for x_1; `r = [0.0; K]` gives the
/// regulation law.
///
/// ```
/// use pi_runtime::pi_system;
///
/// #[pi_system(
///     state = [x1, x2],
///     input = u,
///     gains = alpha,
///     reference = r,
///     dynamics = [x2, -k * x1.sin() + u],
/// )]
/// pub struct Pendulum { pub k: f64, pub alpha: [f64; 2] }
///
/// let p = Pendulum { k: 9.81, alpha: [4.0, 8.0] };
/// // Hold x1 at 0.3: r = 0.3, r' = r'' = 0. At rest there, u balances gravity.
/// let u = p.track(&[0.3, 0.0], &[0.3, 0.0, 0.0]);
/// assert!((u - 9.81 * 0.3f64.sin()).abs() < 1e-12);
/// ```
///
/// # `storage` and `nominal`: damping (§6)
///
/// For strict-feedforward plants: `storage = S` and `nominal = u0`, expressions of the state, give
/// u = u_0(x) − L_gS(x), so that S' = L_fS + L_gS·u_0 − (L_gS)² along the closed loop. S decreases
/// wherever L_fS + L_gS·u_0 ≤ 0, which the choice of S and u_0 must ensure. Generated besides the
/// common items: `storage` (S), `storage_rate` (S' under the law) and an impl of [`DampedSystem`].
///
/// ```
/// use pi_runtime::pi_system;
///
/// #[pi_system(
///     state = [x1, x2],
///     input = u,
///     storage = 0.5 * x2.powi(2) + 0.5 * (x1 + x2 + x2.powi(3) / 3.0).powi(2),
///     nominal = -x2,
///     dynamics = [x2 - x2.powi(2) * u, u],
/// )]
/// pub struct Ff2 {}
///
/// let sys = Ff2 {};
/// let x = [0.5f64, -0.2];
/// let w = x[0] + x[1] + x[1].powi(3) / 3.0;
/// assert!((sys.control(&x) - (-2.0 * x[1] - w)).abs() < 1e-12); // u_0 − L_gS = −x2 − (x2 + w)
/// assert!(sys.storage_rate(&x) <= 0.0);
/// ```
///
/// # `scalar = f32`
///
/// Makes the state, the input, every field and all generated arithmetic single precision, for FPUs
/// such as the Cortex-M4F's: the parameters are then `f32` fields and the gains `[f32; n]`. The
/// default is `f64`.
///
/// ```
/// use pi_runtime::pi_system;
///
/// #[pi_system(
///     state = [x1, x2],
///     input = u,
///     gains = alpha,
///     scalar = f32,
///     dynamics = [x2, -k * x1.sin() + u],
/// )]
/// pub struct Pendulum32 { pub k: f32, pub alpha: [f32; 2] }
///
/// let p = Pendulum32 { k: 9.81, alpha: [2.0, 4.0] };
/// let u: f32 = p.control(&[0.1, 0.0]);
/// assert!(u.is_finite());
/// ```
pub use pi_macros::pi_system;

/// Absolute tolerance under which `try_control` treats |λ(x)| or |ϑ_m(x)| as zero and
/// returns [`ControlError::SingularInputGain`] or [`ControlError::SingularCoupling`]:
/// the law divides by these values, so below it the input would be meaningless.
pub const SINGULARITY_TOLERANCE: f64 = 1e-9;

/// What generated code needs at run time. Not a public API: it may change at any time.
#[doc(hidden)]
pub mod __private {
    pub use crate::SINGULARITY_TOLERANCE;

    /// One module of elementary functions on the float type `$t`: the platform's with `std`,
    /// the `libm` crate's (the names after each `=>`) without; `sqrt` without `std` is `$sqrt`.
    macro_rules! elementary {
        (
            $(#[$doc:meta])* $module:ident: $t:ident,
            { $($name:ident => $libm:ident;)* },
            sincos => $sincos:ident, powf => $powf:ident, sqrt => $sqrt:path $(,)?
        ) => {
            $(#[$doc])*
            pub mod $module {
                $(
                    #[inline(always)]
                    pub fn $name(x: $t) -> $t {
                        #[cfg(feature = "std")]
                        { $t::$name(x) }
                        #[cfg(not(feature = "std"))]
                        { libm::$libm(x) }
                    }
                )*
                /// `√x`.
                #[inline(always)]
                pub fn sqrt(x: $t) -> $t {
                    #[cfg(feature = "std")]
                    { $t::sqrt(x) }
                    #[cfg(not(feature = "std"))]
                    { $sqrt(x) }
                }
                /// `(sin x, cos x)` in one call, for a law that needs both of one argument.
                #[inline(always)]
                pub fn sincos(x: $t) -> ($t, $t) {
                    #[cfg(feature = "std")]
                    { $t::sin_cos(x) }
                    #[cfg(not(feature = "std"))]
                    { libm::$sincos(x) }
                }
                /// `x^y` for a real exponent.
                #[inline(always)]
                pub fn powf(x: $t, y: $t) -> $t {
                    #[cfg(feature = "std")]
                    { $t::powf(x, y) }
                    #[cfg(not(feature = "std"))]
                    { libm::$powf(x, y) }
                }
            }
        };
    }

    elementary! {
        /// f64 elementary functions: the platform's with `std`, the `libm` crate without.
        math: f64,
        { sin => sin; cos => cos; tan => tan; sinh => sinh; cosh => cosh; tanh => tanh; atan => atan; exp => exp; ln => log; },
        sincos => sincos, powf => pow, sqrt => libm::sqrt,
    }

    elementary! {
        /// f32 elementary functions, for `scalar = f32`.
        math32: f32,
        { sin => sinf; cos => cosf; tan => tanf; sinh => sinhf; cosh => coshf; tanh => tanhf; atan => atanf; exp => expf; ln => logf; },
        sincos => sincosf, powf => powf, sqrt => super::sqrt_f32,
    }

    /// `√x` in f32 without `std`: the FPU's `vsqrt.f32` on hard-float Arm targets (every
    /// `eabihf` target has a VFP, whose square root is correctly rounded like libm's, in 14
    /// cycles instead of a software routine), else libm's.
    #[cfg(not(feature = "std"))]
    #[inline(always)]
    fn sqrt_f32(x: f32) -> f32 {
        #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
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
        #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
        {
            libm::sqrtf(x)
        }
    }
}
