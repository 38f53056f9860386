//! The traits `#[pi_system]` implements, so runtime code (simulation, checks) is generic.

use crate::ControlError;

/// A plant `x' = f(x, u)` with N states and one input.
pub trait Plant<const N: usize> {
    /// The right-hand side of the dynamics, as written in the model.
    fn dynamics(&self, x: &[f64; N], u: f64) -> [f64; N];
}

/// A static state-feedback law `u = k(x)`.
pub trait Controller<const N: usize> {
    /// The input at state `x`. May be non-finite where the law is singular; see `try_control`.
    fn control(&self, x: &[f64; N]) -> f64;
    /// The input at state `x`, or why there is none.
    fn try_control(&self, x: &[f64; N]) -> Result<f64, ControlError>;
}

/// A plant with its Theorem 1 (P&I, strict-feedback) controller and the objects that certify it.
pub trait PiSystem<const N: usize>: Plant<N> + Controller<N> {
    /// `[φ_0 = 0, φ_1(x), …, φ_{N−1}(x)]`: the virtual control laws.
    fn virtual_controls(&self, x: &[f64; N]) -> [f64; N];
    /// Error coordinates ζ_m = x_m − φ_{m−1}(x).
    fn zeta(&self, x: &[f64; N]) -> [f64; N];
    /// Storage function ½ Σ ζ_m².
    fn storage(&self, x: &[f64; N]) -> f64;
    /// The state where ζ = 0.
    fn equilibrium(&self) -> [f64; N];
    /// A(x) of the closed loop ζ' = A(x) ζ: diagonal −α_m/2, superdiagonal ϑ_m(x).
    fn zeta_matrix(&self, x: &[f64; N]) -> [[f64; N]; N];
}

/// A plant with a P&I controller on a chosen implicit manifold Φ(x) = 0 (docs/method.md §2).
pub trait ManifoldSystem<const N: usize>: Plant<N> + Controller<N> {
    /// Φ(x).
    fn manifold(&self, x: &[f64; N]) -> f64;
    /// ∇Φ(x).
    fn manifold_gradient(&self, x: &[f64; N]) -> [f64; N];
    /// The rank-one pseudo-Riemannian metric R(x) = ∇Φᵀ∇Φ.
    fn metric(&self, x: &[f64; N]) -> [[f64; N]; N];
    /// The passive output y = Φ(x).
    fn passive_output(&self, x: &[f64; N]) -> f64;
    /// The storage function ½ Φ(x)².
    fn storage(&self, x: &[f64; N]) -> f64;
}

/// A tracking law `u = k(x, r)`: the input that makes the plant follow a reference whose value
/// and first `K − 1` time derivatives `r = [r_0, r_1, …, r_{K−1}]` are known at run time.
/// `#[pi_system(reference = r, …)]` implements it; with `r = [0; K]` it is the regulation law.
pub trait Tracker<const N: usize, const K: usize> {
    /// The input at state `x` for reference values `r`. May be non-finite where the law is
    /// singular; see `try_track`.
    fn track(&self, x: &[f64; N], r: &[f64; K]) -> f64;
    /// The input at state `x` for reference values `r`, or why there is none.
    fn try_track(&self, x: &[f64; N], r: &[f64; K]) -> Result<f64, ControlError>;
}

/// A plant with a recursive P&I controller on a chosen manifold Ψ_1 of relative degree R
/// (`#[pi_system(manifold = Ψ_1, rate = alpha)]` with `alpha: [f64; R]`). Under the law the
/// manifolds obey `Ψ' = A Ψ` exactly, with A = `manifold_matrix()`.
pub trait ManifoldChain<const N: usize, const R: usize>: Plant<N> + Controller<N> {
    /// `[Ψ_1(x), …, Ψ_R(x)]`, with `Ψ_{k+1} = L_fΨ_k + (α_k/2)Ψ_k`.
    fn manifolds(&self, x: &[f64; N]) -> [f64; R];
    /// A of `Ψ' = A Ψ`: diagonal −α_k/2, superdiagonal 1.
    fn manifold_matrix(&self) -> [[f64; R]; R];
}

/// A plant with a damping (forwarding) controller `u = u_0(x) − L_gS(x)` for a storage S
/// (`#[pi_system(storage = S, nominal = u0)]`).
pub trait DampedSystem<const N: usize>: Plant<N> + Controller<N> {
    /// The storage function S(x).
    fn storage(&self, x: &[f64; N]) -> f64;
    /// S' along the closed loop: `L_fS + L_gS·u_0 − (L_gS)²`.
    fn storage_rate(&self, x: &[f64; N]) -> f64;
}
