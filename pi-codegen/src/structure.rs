//! Shared structure checks: exact affinity of a lowered expression in a symbol, the split of
//! dynamics into f(x) + g(x)·u that every input-affine design starts from, and the error that
//! points at the sub-expression breaking affinity.
//!
//! Affinity in a symbol s is decided exactly on the canonical DAG: `e` is affine in s when
//! ∂e/∂s does not depend on s. Then the coefficient is ∂e/∂s and the rest is e with s = 0.

use syn::Expr;

use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId, SymbolId};
use crate::diff::{substitute, Derivative};
use crate::lower::{lower, Scope};
use crate::model::Model;
use crate::syntax::sub_expressions;

/// The coefficient and rest of `e` in `symbol`, if `e` is affine in it.
pub fn affine_split(g: &mut Graph, e: NodeId, symbol: SymbolId) -> Option<(NodeId, NodeId)> {
    let coefficient = Derivative::partial(g, symbol).of(g, e);
    if g.depends_on(coefficient, symbol) {
        return None;
    }
    let zero = g.constant(0.0);
    let rest = substitute(g, e, symbol, zero);
    Some((coefficient, rest))
}

/// `x' = f(x) + g(x)·u`: the drift f and the input field g of `omega` (lowered from
/// `model.dynamics`), or `None` after an error at each equation that is not affine in u.
/// `design` names the design in the message ("the manifold design").
pub fn input_affine(cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: &[NodeId], design: &str) -> Option<InputAffine> {
    let symbols = &model.symbols;
    let input = symbols.input();
    let u_name = model.input().to_string();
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
                    "equation {} ({}') is not affine in the input `{u_name}`: {design} needs x' = f(x) + g(x)·{u_name}, with g free of `{u_name}`",
                    i + 1,
                    model.states[i]
                );
                at_culprit(cx, g, &scope, expr, input, message);
                ok = false;
            }
        }
    }
    ok.then_some(InputAffine { drift, input_field })
}

/// The dynamics split as `x' = f(x) + g(x)·u`.
pub struct InputAffine {
    /// f(x).
    pub drift: Vec<NodeId>,
    /// g(x).
    pub input_field: Vec<NodeId>,
}

/// Errors at the smallest sub-expression of `expr` that is not affine in `symbol` while all its
/// parts are: that is the operation that broke affinity (`u * u`, `x3.sin()`).
pub fn at_culprit(cx: &mut Ctxt, g: &mut Graph, scope: &Scope, expr: &Expr, symbol: SymbolId, message: String) {
    let culprit = culprit(g, scope, expr, symbol).unwrap_or(expr);
    cx.error_spanned_by(culprit, message);
}

fn culprit<'e>(g: &mut Graph, scope: &Scope, expr: &'e Expr, symbol: SymbolId) -> Option<&'e Expr> {
    let mut quiet = Ctxt::new();
    let node = lower(&mut quiet, g, scope, expr)?;
    if affine_split(g, node, symbol).is_some() {
        return None;
    }
    for sub in sub_expressions(expr) {
        if let Some(inner) = culprit(g, scope, sub, symbol) {
            return Some(inner);
        }
    }
    Some(expr)
}
