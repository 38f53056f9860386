//! Systems with several inputs (docs/method.md §8): the trait `#[pi_system(input = [u1, …],
//! manifold = [Φ_1, …], …)]` implements, a simulation with per-input saturation, and the
//! certificate of the design (Ψ' = AΨ, the assigned and residual eigenvalues, det D).

use crate::ControlError;

/// A plant with m inputs and the several-input P&I law: m chains of manifolds, P = ΣR_i in
/// all, with `Ψ' = AΨ` exactly under the law, A = `manifold_matrix()`.
pub trait MultiInputSystem<const N: usize, const M: usize, const P: usize, S = f64> {
    /// The vector relative degree (R_1, …, R_m).
    const RELATIVE_DEGREES: [usize; M];
    /// The right-hand side of the dynamics, as written, at input `u`.
    fn dynamics(&self, x: &[S; N], u: &[S; M]) -> [S; N];
    /// The inputs at state `x`; not finite where D(x) is singular (see `try_control`).
    fn control(&self, x: &[S; N]) -> [S; M];
    /// The inputs at state `x`, or why there are none.
    fn try_control(&self, x: &[S; N]) -> Result<[S; M], ControlError>;
    /// Every Ψ_(i,k), output by output.
    fn manifolds(&self, x: &[S; N]) -> [S; P];
    /// A of Ψ' = AΨ: block diagonal, −α/2 on the diagonal, 1 above it within each block.
    fn manifold_matrix(&self) -> [[S; P]; P];
    /// D(x): row i is output i, column j input j.
    fn decoupling_matrix(&self, x: &[S; N]) -> [[S; M]; M];
    /// det D(x).
    fn decoupling_determinant(&self, x: &[S; N]) -> S;
}
