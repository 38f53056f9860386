//! The manifold design's derivation (docs/method.md §2): splits the dynamics into f(x) + g(x)·u and
//! derives u = −(L_fΦ + (α/2)Φ)/L_gΦ for the designer's Φ; with a reference, also the tracking
//! law u = −(L_fΦ + ∂_tΦ + (α/2)Φ)/L_gΦ on Φ(x, r) (docs/method.md §4).

use syn::Expr;

use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::diff::{at_zero_reference, Derivative};
use crate::model::Model;
use crate::structure::{input_affine, InputAffine};

/// The manifold design as DAG roots.
pub struct ManifoldLaw {
    /// Ω_i, the dynamics as written.
    pub omega: Vec<NodeId>,
    /// Φ(x), or Φ(x, r) when tracking.
    pub phi: NodeId,
    /// ∇Φ(x) (∇_x when tracking).
    pub gradient: Vec<NodeId>,
    /// L_fΦ = ∇Φ·f.
    pub lie_f: NodeId,
    /// ∂_tΦ = Σ_k (∂Φ/∂r_k) r_{k+1}, 0 without a reference.
    pub partial_t: NodeId,
    /// L_gΦ = ∇Φ·g.
    pub lie_g: NodeId,
    /// u = −(L_fΦ + ∂_tΦ + (α/2)Φ)/L_gΦ.
    pub control: NodeId,
    /// ½Φ².
    pub storage: NodeId,
}

/// The regulation law on Φ at r = 0, and with `reference = r` the tracking law on Φ(x, r).
pub struct Laws {
    pub regulation: ManifoldLaw,
    pub tracking: Option<ManifoldLaw>,
}

/// Checks and derives; `None` when errors were recorded.
pub fn derive(cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<NodeId>, phi: NodeId, manifold: &Expr) -> Option<Laws> {
    let symbols = &model.symbols;
    let u_name = model.input().to_string();
    let InputAffine { drift, input_field } = input_affine(cx, g, model, &omega, "the manifold design")?;
    // The regulation items keep their meaning: Φ at r = 0 (Φ itself without a reference),
    // derived first so its nodes are what they are without a reference.
    let phi_at_rest = at_zero_reference(g, symbols, phi);
    let regulation = law_on(g, model, &omega, &drift, &input_field, phi_at_rest);
    let tracking = symbols.reference(0).map(|_| law_on(g, model, &omega, &drift, &input_field, phi));
    let does_not_act = |law: &ManifoldLaw| g.as_const(law.lie_g) == Some(0.0);
    if does_not_act(&regulation) || tracking.as_ref().is_some_and(does_not_act) {
        let at_rest = if does_not_act(&regulation) && tracking.is_some() { " (at r = 0)" } else { "" };
        cx.error_spanned_by(
            manifold,
            format!(
                "the input does not act on Φ{at_rest}: L_gΦ = ∇Φ·g ≡ 0 for these dynamics, so Φ' cannot be assigned; choose Φ with ∇Φ·g ≠ 0 (Φ must involve a state that `{u_name}` drives)"
            ),
        );
        return None;
    }
    Some(Laws { regulation, tracking })
}

/// u = −(L_fΦ + ∂_tΦ + (α/2)Φ)/L_gΦ (docs/method.md §2, §4) for one Φ.
fn law_on(g: &mut Graph, model: &Model, omega: &[NodeId], drift: &[NodeId], input_field: &[NodeId], phi: NodeId) -> ManifoldLaw {
    let symbols = &model.symbols;
    let gradient: Vec<NodeId> =
        (0..model.n()).map(|i| Derivative::partial(g, symbols.state(i)).of(g, phi)).collect();
    let dot = |g: &mut Graph, field: &[NodeId]| {
        let products: Vec<(f64, NodeId)> = gradient.iter().zip(field).map(|(&d, &f)| (1.0, g.mul(d, f))).collect();
        g.sum(&products)
    };
    let lie_f = dot(g, drift);
    let lie_g = dot(g, input_field);
    // The time derivative with no state seeded: the reference's part only.
    let partial_t = Derivative::in_time(g, symbols, []).of(g, phi);
    let alpha = g.symbol(symbols.rate());
    let damping = g.product(&[(alpha, 1), (phi, 1)]);
    let numerator = g.sum(&[(-1.0, lie_f), (-1.0, partial_t), (-0.5, damping)]);
    let control = g.div(numerator, lie_g);
    let square = g.powi(phi, 2);
    let storage = g.scale(0.5, square);
    ManifoldLaw { omega: omega.to_vec(), phi, gradient, lie_f, partial_t, lie_g, control, storage }
}
