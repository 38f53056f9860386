//! Phases 4–5 for the manifold design (docs/method.md §2): checks that the dynamics are affine in u,
//! splits them into f(x) + g(x)·u, and derives u = −(L_fΦ + (α/2)Φ)/L_gΦ for the designer's Φ.

use syn::Expr;

use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::diff::Derivative;
use crate::lower::Scope;
use crate::model::Model;
use crate::structure::{affine_split, at_culprit};

/// The manifold design as DAG roots.
pub struct ManifoldLaw {
    /// Ω_i, the dynamics as written.
    pub omega: Vec<NodeId>,
    /// Φ(x).
    pub phi: NodeId,
    /// ∇Φ(x).
    pub gradient: Vec<NodeId>,
    /// L_fΦ = ∇Φ·f.
    pub lie_f: NodeId,
    /// L_gΦ = ∇Φ·g.
    pub lie_g: NodeId,
    /// u(x).
    pub control: NodeId,
    /// ½Φ².
    pub storage: NodeId,
}

/// Checks and derives; `None` when errors were recorded.
pub fn derive(
    cx: &mut Ctxt,
    g: &mut Graph,
    model: &Model,
    omega: Vec<NodeId>,
    phi: NodeId,
    manifold: &Expr,
) -> Option<ManifoldLaw> {
    let symbols = &model.symbols;
    let input = symbols.input();
    let u_name = model.input.to_string();
    let scope = Scope { symbols, allow_input: true, context: "the dynamics" };
    let mut drift = Vec::new();
    let mut input_field = Vec::new();
    let mut ok = true;
    for (i, (&e, expr)) in omega.iter().zip(&model.dynamics).enumerate() {
        match affine_split(g, e, input) {
            Some((coefficient, rest)) => {
                input_field.push(coefficient);
                drift.push(rest);
            }
            None => {
                let message = format!(
                    "equation {} ({}') is not affine in the input `{u_name}`: the manifold design needs x' = f(x) + g(x)·{u_name}, with g free of `{u_name}`",
                    i + 1,
                    model.states[i]
                );
                at_culprit(cx, g, &scope, expr, input, message);
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    let gradient: Vec<NodeId> =
        (0..model.n()).map(|i| Derivative::partial(g, symbols.state(i)).of(g, phi)).collect();
    let dot = |g: &mut Graph, field: &[NodeId]| {
        let products: Vec<(f64, NodeId)> = gradient.iter().zip(field).map(|(&d, &f)| (1.0, g.mul(d, f))).collect();
        g.sum(&products)
    };
    let lie_f = dot(g, &drift);
    let lie_g = dot(g, &input_field);
    if g.as_const(lie_g) == Some(0.0) {
        cx.error_spanned_by(
            manifold,
            format!(
                "the input does not act on Φ: L_gΦ = ∇Φ·g ≡ 0 for these dynamics, so Φ' cannot be assigned; choose Φ with ∇Φ·g ≠ 0 (Φ must involve a state that `{u_name}` drives)"
            ),
        );
        return None;
    }
    let alpha = g.symbol(symbols.rate());
    let damping = g.product(&[(alpha, 1), (phi, 1)]);
    let numerator = g.sum(&[(-1.0, lie_f), (-0.5, damping)]);
    let control = g.div(numerator, lie_g);
    let square = g.powi(phi, 2);
    let storage = g.scale(0.5, square);
    Some(ManifoldLaw { omega, phi, gradient, lie_f, lie_g, control, storage })
}
