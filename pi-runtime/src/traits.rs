//! The traits of plants and laws that `#[pi_system]` implements and runtime code (simulation,
//! checks) is generic over, and [`Signal`], the component access to inputs and states.
//!
//! Every trait takes the scalar `S = f64` after the dimensions, then the input `U = S`: `Plant<2>`
//! is `Plant<2, f64, f64>`, a `scalar = f32` system implements `Plant<2, f32>` (see
//! [`Scalar`](crate::Scalar)), and a plant with M inputs implements `Plant<N, S, [S; M]>`.
//! Errors carry f64 values in every case (an f32 widens exactly).

use crate::{ControlError, Scalar};

/// A vector of scalars the runtime handles component by component: an input (`S` for one,
/// `[S; M]` for M), a state `[S; N]`, reference values `[S; K]`, and the pair `(A, B)` of a
/// plant's and a law's state, which the integrators advance together.
pub trait Signal<S>: Copy {
    /// The number of components.
    const LEN: usize;
    /// Component `i`, for `i < LEN`.
    fn component(&self, i: usize) -> S;
    /// The vector whose component `i` is `f(i)`, called for `i = 0, 1, …, LEN − 1` in order.
    fn from_fn(f: impl FnMut(usize) -> S) -> Self;
    /// The index of the first component that is NaN or infinite.
    fn non_finite(&self) -> Option<usize>
    where
        S: Scalar,
    {
        (0..Self::LEN).find(|&i| !self.component(i).is_finite())
    }
}

impl<S: Scalar> Signal<S> for S {
    const LEN: usize = 1;
    #[inline(always)]
    fn component(&self, _: usize) -> S {
        *self
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> S) -> Self {
        f(0)
    }
}

impl<S: Scalar, const M: usize> Signal<S> for [S; M] {
    const LEN: usize = M;
    #[inline(always)]
    fn component(&self, i: usize) -> S {
        self[i]
    }
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> S) -> Self {
        core::array::from_fn(f)
    }
    #[inline]
    fn non_finite(&self) -> Option<usize> {
        self.iter().position(|v| !v.is_finite())
    }
}

/// The components of `A`, then those of `B`.
impl<S, A: Signal<S>, B: Signal<S>> Signal<S> for (A, B) {
    const LEN: usize = A::LEN + B::LEN;
    #[inline(always)]
    fn component(&self, i: usize) -> S {
        if i < A::LEN {
            self.0.component(i)
        } else {
            self.1.component(i - A::LEN)
        }
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> S) -> Self {
        let a = A::from_fn(&mut f);
        (a, B::from_fn(|j| f(A::LEN + j)))
    }
}

/// A plant `x' = f(x, u)` with N states and the input `U`: one (`S`, the default) or M (`[S; M]`).
pub trait Plant<const N: usize, S = f64, U = S> {
    /// The right-hand side of the dynamics, as written in the model.
    fn dynamics(&self, x: &[S; N], u: U) -> [S; N];
}

/// A static state-feedback law `u = k(x)`, for one input (`U = S`) or M (`U = [S; M]`).
///
/// Every controller is a [`Law`](crate::law::Law) without state or reference, so
/// [`Simulation::run`](crate::simulate::Simulation::run) takes it as it is.
pub trait Controller<const N: usize, S = f64, U = S> {
    /// The input at state `x`. May be non-finite where the law is singular; see `try_control`.
    fn control(&self, x: &[S; N]) -> U;
    /// The input at state `x`, or why there is none.
    fn try_control(&self, x: &[S; N]) -> Result<U, ControlError>;
}

/// A plant with its Theorem 1 (P&I, strict-feedback) controller and the objects that certify it.
pub trait PiSystem<const N: usize, S = f64>: Plant<N, S> + Controller<N, S> {
    /// `[φ_0 = 0, φ_1(x), …, φ_{N−1}(x)]`: the virtual control laws.
    fn virtual_controls(&self, x: &[S; N]) -> [S; N];
    /// Error coordinates ζ_m = x_m − φ_{m−1}(x).
    fn zeta(&self, x: &[S; N]) -> [S; N];
    /// Storage function ½ Σ ζ_m².
    fn storage(&self, x: &[S; N]) -> S;
    /// The state where ζ = 0.
    fn equilibrium(&self) -> [S; N];
    /// A(x) of the closed loop ζ' = A(x) ζ: diagonal −α_m/2, superdiagonal ϑ_m(x).
    fn zeta_matrix(&self, x: &[S; N]) -> [[S; N]; N];
}

/// A plant with a P&I controller on a chosen implicit manifold Φ(x) = 0 (docs/method.md §2).
pub trait ManifoldSystem<const N: usize, S = f64>: Plant<N, S> + Controller<N, S> {
    /// Φ(x).
    fn manifold(&self, x: &[S; N]) -> S;
    /// ∇Φ(x).
    fn manifold_gradient(&self, x: &[S; N]) -> [S; N];
    /// The rank-one pseudo-Riemannian metric R(x) = ∇Φᵀ∇Φ.
    fn metric(&self, x: &[S; N]) -> [[S; N]; N];
    /// The passive output y = Φ(x).
    fn passive_output(&self, x: &[S; N]) -> S;
    /// The storage function ½ Φ(x)².
    fn storage(&self, x: &[S; N]) -> S;
}

/// A tracking law `u = k(x, r)`: the input that makes the plant follow a reference whose value
/// and first `K − 1` time derivatives `r = [r_0, r_1, …, r_{K−1}]` are known at run time.
/// `#[pi_system(reference = r, …)]` implements it; with `r = [0; K]` it is the regulation law.
/// [`law::Tracking`](crate::law::Tracking) pairs it with a reference signal for a run.
pub trait Tracker<const N: usize, const K: usize, S = f64, U = S> {
    /// The input at state `x` for reference values `r`. May be non-finite where the law is
    /// singular; see `try_track`.
    fn track(&self, x: &[S; N], r: &[S; K]) -> U;
    /// The input at state `x` for reference values `r`, or why there is none.
    fn try_track(&self, x: &[S; N], r: &[S; K]) -> Result<U, ControlError>;
}

/// A plant with a recursive P&I controller on a chosen manifold Ψ_1 of relative degree R
/// (`#[pi_system(manifold = Ψ_1, rate = alpha)]` with `alpha: [S; R]`). Under the law the
/// manifolds obey `Ψ' = A Ψ` exactly, with A = `manifold_matrix()`.
pub trait ManifoldChain<const N: usize, const R: usize, S = f64>: Plant<N, S> + Controller<N, S> {
    /// `[Ψ_1(x), …, Ψ_R(x)]`, with `Ψ_{k+1} = L_fΨ_k + (α_k/2)Ψ_k`.
    fn manifolds(&self, x: &[S; N]) -> [S; R];
    /// A of `Ψ' = A Ψ`: diagonal −α_k/2, superdiagonal 1.
    fn manifold_matrix(&self) -> [[S; R]; R];
}

/// A plant with a damping (forwarding) controller `u = u_0(x) − L_gS(x)` for a storage S
/// (`#[pi_system(storage = S, nominal = u0)]`).
pub trait DampedSystem<const N: usize, S = f64>: Plant<N, S> + Controller<N, S> {
    /// The storage function S(x).
    fn storage(&self, x: &[S; N]) -> S;
    /// S' along the closed loop: `L_fS + L_gS·u_0 − (L_gS)²`.
    fn storage_rate(&self, x: &[S; N]) -> S;
}
