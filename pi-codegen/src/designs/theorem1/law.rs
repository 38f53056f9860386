//! Theorem 1's recursion (method.md §1) on the DAG.
//!
//! ```text
//! b_m = (α_m/2)(x_m − φ_{m−1}) − L_Ω φ_{m−1}      φ_m = −(γ_m + b_m)/ϑ_m      u = −(γ_n + b_n)/λ
//! ```
//! With `reference = r` the same recursion runs a second time from φ_0 = r_0 (method.md §4),
//! the Lie derivative then also running over the reference: `L φ = Σ_j ∂φ/∂x_j Ω_j +
//! Σ_k ∂φ/∂r_k r_{k+1}`.
//! One [`Derivative`] along the open-loop field `{x_j: Ω_j, j < n}` serves every level, so the
//! Lie derivative of φ_{m−1} reuses all derivatives already taken for φ_{m−2}, …: this memo and
//! the hash-consing, and building with [`Flattening::Shared`], are what keep the result
//! polynomial in n.

use crate::dag::{Flattening, Graph, NodeId};
use crate::diff::Derivative;
use crate::model::Model;
use super::structure::StrictFeedback;

/// Everything the emitted items need, as DAG roots.
pub struct Theorem1 {
    /// φ_0 (0, or r_0 when tracking), φ_1, …, φ_{n−1}.
    pub virtual_controls: Vec<NodeId>,
    /// ζ_m = x_m − φ_{m−1}.
    pub zeta: Vec<NodeId>,
    /// u(x), or u(x, r) when tracking.
    pub control: NodeId,
    /// ½ Σ ζ_m².
    pub storage: NodeId,
    /// −α_m/2, the diagonal of A.
    pub diagonal: Vec<NodeId>,
}

/// The regulation law, and with `reference = r` also the tracking law (method.md §4).
pub struct Laws {
    pub regulation: Theorem1,
    /// φ_0 = r_0; the Lie derivative also runs over the reference.
    pub tracking: Option<Theorem1>,
}

pub fn theorem1(g: &mut Graph, model: &Model, sf: &StrictFeedback) -> Laws {
    let n = model.n();
    let symbols = &model.symbols;
    // The time derivative for the Lie derivatives: the open-loop field plus, with a reference,
    // r_k ↦ r_{k+1}. x_n is not seeded: φ_{m−1}, m ≤ n, never depends on it, and Ω_n would
    // bring u in. One memo serves both laws; regulation expressions do not depend on r, so
    // their derivatives are what they were without a reference.
    let field: Vec<_> = (0..n.saturating_sub(1)).map(|j| (symbols.state(j), sf.omega[j])).collect();
    let mut lie = Derivative::in_time(g, symbols, field);
    g.set_flattening(Flattening::Shared);
    // Regulation first, so its nodes (and so its emitted code) are what they are without a
    // reference.
    let zero = g.constant(0.0);
    let regulation = recursion(g, model, sf, &mut lie, zero);
    let tracking = symbols.reference(0).map(|r_0| {
        let r_0 = g.symbol(r_0);
        recursion(g, model, sf, &mut lie, r_0)
    });
    Laws { regulation, tracking }
}

/// The recursion from `phi_0` (0 to regulate, r_0 to track).
fn recursion(g: &mut Graph, model: &Model, sf: &StrictFeedback, lie: &mut Derivative, phi_0: NodeId) -> Theorem1 {
    let n = model.n();
    let symbols = &model.symbols;
    let mut phi = phi_0;
    let mut virtual_controls = vec![phi];
    let mut zeta = Vec::with_capacity(n);
    let mut diagonal = Vec::with_capacity(n);
    let mut control = phi;
    for m in 0..n {
        let x_m = g.symbol(symbols.state(m));
        // The gain symbol stands for α_m/2 (see `model::SymbolKind::Gain`), which is what the
        // recursion uses: no factor ½ is carried through every derivative.
        let half_alpha = g.symbol(symbols.gain(m));
        diagonal.push(g.neg(half_alpha));
        let zeta_m = g.sub(x_m, phi);
        zeta.push(zeta_m);
        let damping = g.mul(half_alpha, zeta_m);
        let phi_dot = lie.of(g, phi);
        let b_m = g.sub(damping, phi_dot);
        let numerator = g.sum(&[(-1.0, sf.gamma[m]), (-1.0, b_m)]);
        if m + 1 < n {
            phi = g.div(numerator, sf.theta[m]);
            virtual_controls.push(phi);
        } else {
            control = g.div(numerator, sf.lambda);
        }
    }
    let squares: Vec<(f64, NodeId)> = zeta.iter().map(|&z| (0.5, g.powi(z, 2))).collect();
    let storage = g.sum(&squares);
    Theorem1 { virtual_controls, zeta, control, storage, diagonal }
}
