//! Where the unknowns enter: the split Ω_i = γ_i + w_iᵀθ + ϑ_i x_{i+1} (Theorem 1 form) or
//! f = f₀ + Wθ (manifold form), and the errors for θ outside the design: in a coupling ϑ_i, in λ
//! or the input field g, in Φ, or entering nonlinearly (θ², sin θ, θ in a denominator), each
//! spanned at the smallest sub-expression that breaks the rule.
//!
//! Decided exactly on the fully flattened DAG: θ_k enters e affinely when ∂e/∂θ_k is free of
//! every θ_j, and w = ∂e/∂θ, γ = e at θ = 0.

use syn::Expr;

use super::{Base, Declaration, Symbolic};
use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId, SymbolId};
use crate::designs::theorem1::structure::strict_feedback;
use crate::diff::{substitute, Derivative};
use crate::lower::{lower, Scope};
use crate::syntax::{occurrences, sub_expressions};
use crate::model::Model;
use crate::structure::input_affine;

/// The dynamics split around θ.
pub enum Structure {
    /// x_i' = γ_i + w_iᵀθ + ϑ_i x_{i+1}, x_n' = γ_n + w_nᵀθ + λu.
    StrictFeedback {
        /// Ω_i as written (with the true θ).
        omega: Vec<NodeId>,
        /// γ_i, θ-free.
        gamma: Vec<NodeId>,
        /// w_i[k] = ∂Ω_i/∂θ_k.
        w: Vec<Vec<NodeId>>,
        /// ϑ_1..ϑ_{n−1}.
        theta: Vec<NodeId>,
        lambda: NodeId,
    },
    /// x' = f₀(x) + W(x)θ + g(x)u on the designer's Φ (free of θ).
    Manifold {
        omega: Vec<NodeId>,
        /// Φ(x), or Φ(x, r) with a reference.
        phi: NodeId,
        /// f₀ = f at θ = 0.
        drift: Vec<NodeId>,
        /// W[i][k] = ∂f_i/∂θ_k.
        w: Vec<Vec<NodeId>>,
        /// g(x).
        input_field: Vec<NodeId>,
    },
}

/// Splits `omega` around the unknowns of `decl`, recording an error for each term outside the
/// design. `None` when the form's own structure check fails (the form reports that) or after
/// recording errors.
pub fn parametric(cx: &mut Ctxt, g: &mut Graph, model: &Model, decl: &Declaration, symbolic: &Symbolic, omega: &[Option<NodeId>]) -> Option<Structure> {
    let mut quiet = Ctxt::new();
    let scope = Scope { symbols: &model.symbols, allow_input: true, context: "the dynamics" };
    let unknowns = &symbolic.unknowns;
    let input = model.symbols.input();
    let n = model.n();
    let mut ok = true;
    for (k, &theta_k) in unknowns.iter().enumerate() {
        if !omega.iter().flatten().any(|&e| g.depends_on(e, theta_k)) && omega.iter().all(Option::is_some) {
            cx.error_spanned_by(
                &decl.unknowns[k],
                format!("the unknown `{}` does not appear in the dynamics: there is nothing to estimate; remove it from `unknown`", decl.unknowns[k]),
            );
            ok = false;
        }
    }
    match &decl.base {
        Base::StrictFeedback { .. } => {
            let sf = strict_feedback(&mut quiet, g, model, omega)?;
            let mut gamma = Vec::with_capacity(n);
            let mut w = Vec::with_capacity(n);
            for i in 0..n {
                let expr = &model.dynamics[i];
                let (next, coefficient, what) = if i + 1 < n {
                    (model.symbols.state(i + 1), sf.theta[i], format!("the coupling ϑ_{} (the coefficient of `{}`)", i + 1, model.states[i + 1]))
                } else {
                    (input, sf.lambda, format!("the input gain λ (the coefficient of `{}`)", model.input()))
                };
                ok &= unknowns_outside(cx, g, &scope, expr, coefficient, next, unknowns, &|k| {
                    format!(
                        "the unknown `{}` is in {what} of equation {} ({}'): the adaptive design needs every unknown out of the couplings ϑ_i and the input gain λ (x_i' = γ_i + w_iᵀθ + ϑ_i·x_(i+1)); make `{}` known there, or remove it from `unknown`",
                        decl.unknowns[k],
                        i + 1,
                        model.states[i],
                        decl.unknowns[k]
                    )
                });
                let (gamma_i, w_i) = split(cx, g, &scope, decl, unknowns, expr, sf.gamma[i], next, i, model, &mut ok);
                gamma.push(gamma_i);
                w.push(w_i);
            }
            ok.then_some(Structure::StrictFeedback { omega: sf.omega, gamma, w, theta: sf.theta, lambda: sf.lambda })
        }
        Base::Manifold { manifold, .. } => {
            let omega: Vec<NodeId> = omega.iter().copied().collect::<Option<Vec<_>>>()?;
            let affine = input_affine(&mut quiet, g, model, &omega, "the manifold design")?;
            let phi_scope = Scope { symbols: &model.symbols, allow_input: false, context: "the manifold Φ" };
            let phi = lower(&mut quiet, g, &phi_scope, manifold)?;
            for (k, &theta_k) in unknowns.iter().enumerate() {
                if g.depends_on(phi, theta_k) {
                    let mut found = Vec::new();
                    occurrences(manifold, &decl.unknowns[k].to_string(), &mut found);
                    let message = format!(
                        "the unknown `{0}` is in the manifold Φ: the adaptive law steers Φ to 0 without knowing θ, so Φ must be free of it; write Φ with known values (or the estimate's target) instead of `{0}`",
                        decl.unknowns[k]
                    );
                    match found.first() {
                        Some(ident) => cx.error_spanned_by(ident, message),
                        None => cx.error_spanned_by(manifold, message),
                    }
                    ok = false;
                }
            }
            let mut drift = Vec::with_capacity(n);
            let mut w = Vec::with_capacity(n);
            for i in 0..n {
                let expr = &model.dynamics[i];
                ok &= unknowns_outside(cx, g, &scope, expr, affine.input_field[i], input, unknowns, &|k| {
                    format!(
                        "the unknown `{}` multiplies the input `{}` in equation {} ({}'): the adaptive design needs the input field g(x) known (x' = f₀(x) + W(x)θ + g(x)·{}); make `{}` known there, or remove it from `unknown`",
                        decl.unknowns[k],
                        model.input(),
                        i + 1,
                        model.states[i],
                        model.input(),
                        decl.unknowns[k]
                    )
                });
                let (f0, w_i) = split(cx, g, &scope, decl, unknowns, expr, affine.drift[i], input, i, model, &mut ok);
                drift.push(f0);
                w.push(w_i);
            }
            ok.then_some(Structure::Manifold { omega, phi, drift, w, input_field: affine.input_field })
        }
    }
}

/// `rest` (equation `i` without its x_(i+1) or u term) as γ + wᵀθ: an error at the culprit for
/// each unknown that enters nonlinearly.
#[allow(clippy::too_many_arguments)]
fn split(
    cx: &mut Ctxt,
    g: &mut Graph,
    scope: &Scope,
    decl: &Declaration,
    unknowns: &[SymbolId],
    expr: &Expr,
    rest: NodeId,
    next: SymbolId,
    i: usize,
    model: &Model,
    ok: &mut bool,
) -> (NodeId, Vec<NodeId>) {
    let depends_on_theta = |g: &Graph, e: NodeId| unknowns.iter().any(|&t| g.depends_on(e, t));
    let mut w_i = Vec::with_capacity(unknowns.len());
    for (k, &theta_k) in unknowns.iter().enumerate() {
        let w = Derivative::partial(g, theta_k).of(g, rest);
        if depends_on_theta(g, w) {
            let zero = g.constant(0.0);
            let culprit = smallest(g, scope, expr, &mut |g, e| {
                let e = substitute(g, e, next, zero);
                let d = Derivative::partial(g, theta_k).of(g, e);
                unknowns.iter().any(|&t| g.depends_on(d, t))
            });
            cx.error_spanned_by(
                culprit.unwrap_or(expr),
                format!(
                    "the unknown `{0}` enters equation {1} ({2}') nonlinearly here: the adaptive design needs the dynamics affine in the unknowns, x_i' = γ_i(x) + w_i(x)ᵀθ + …, so θ², sin θ, θ in a denominator or a product of unknowns are outside it; declare the nonlinear combination itself as the unknown field (e.g. `{0}_inv` for 1/{0}), or make `{0}` known",
                    decl.unknowns[k],
                    i + 1,
                    model.states[i]
                ),
            );
            *ok = false;
        }
        w_i.push(w);
    }
    let zero = g.constant(0.0);
    let gamma = unknowns.iter().fold(rest, |e, &t| substitute(g, e, t, zero));
    (gamma, w_i)
}

/// Reports, for each unknown θ_k that `coefficient` (the coefficient of `variable` in `expr`)
/// depends on, `message(k)` at the smallest sub-expression of `expr` whose coefficient of
/// `variable` depends on θ_k; whether there was none.
#[allow(clippy::too_many_arguments)]
fn unknowns_outside(
    cx: &mut Ctxt,
    g: &mut Graph,
    scope: &Scope,
    expr: &Expr,
    coefficient: NodeId,
    variable: SymbolId,
    unknowns: &[SymbolId],
    message: &dyn Fn(usize) -> String,
) -> bool {
    let mut ok = true;
    for (k, &theta_k) in unknowns.iter().enumerate() {
        if g.depends_on(coefficient, theta_k) {
            let culprit = smallest(g, scope, expr, &mut |g, e| {
                let c = Derivative::partial(g, variable).of(g, e);
                g.depends_on(c, theta_k)
            });
            cx.error_spanned_by(culprit.unwrap_or(expr), message(k));
            ok = false;
        }
    }
    ok
}

/// The smallest sub-expression of `expr` for which `breaks` holds while it holds for none of its
/// parts: the term that breaks the rule.
fn smallest<'e>(g: &mut Graph, scope: &Scope, expr: &'e Expr, breaks: &mut dyn FnMut(&mut Graph, NodeId) -> bool) -> Option<&'e Expr> {
    let mut quiet = Ctxt::new();
    let node = lower(&mut quiet, g, scope, expr)?;
    if !breaks(g, node) {
        return None;
    }
    for sub in sub_expressions(expr) {
        if let Some(inner) = smallest(g, scope, sub, breaks) {
            return Some(inner);
        }
    }
    Some(expr)
}
