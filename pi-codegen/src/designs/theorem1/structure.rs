//! Theorem 1's structure check: decides whether the lowered dynamics are in strict-feedback form
//! and extracts γ_i, ϑ_i and λ (docs/method.md §1), or reports which sub-expression breaks which rule.

use syn::Expr;

use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::lower::Scope;
use crate::model::Model;
use crate::structure::{affine_split, at_culprit};
use crate::syntax::occurrences;

/// `Ω_i = γ_i + ϑ_i x_{i+1}` (i < n), `Ω_n = γ_n + λ u`.
pub struct StrictFeedback {
    /// Ω_i, the right-hand sides as written (Ω_n contains u).
    pub omega: Vec<NodeId>,
    /// γ_i, i = 1..n.
    pub gamma: Vec<NodeId>,
    /// ϑ_i, i = 1..n−1.
    pub theta: Vec<NodeId>,
    /// λ(x).
    pub lambda: NodeId,
}

/// Checks the structure of `omega` (lowered from `model.dynamics`; `None` where lowering
/// failed, which skips that equation so the others still get checked).
pub fn strict_feedback(cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: &[Option<NodeId>]) -> Option<StrictFeedback> {
    let n = model.n();
    let symbols = &model.symbols;
    let input = symbols.input();
    let u_name = model.input().to_string();
    let scope = Scope { symbols, allow_input: true, context: "the dynamics" };
    let mut gamma = Vec::with_capacity(n);
    let mut theta = Vec::with_capacity(n.saturating_sub(1));
    let mut lambda = None;
    // Every error path below clears `ok`, so `failed` says whether this pass reported anything.
    let mut failed = false;

    for (i, (e, expr)) in omega.iter().zip(&model.dynamics).enumerate() {
        let Some(e) = *e else {
            failed = true;
            continue;
        };
        let eq = i + 1;
        let state_i = &model.states[i];
        let mut ok = true;
        // States beyond x_{i+1} may not appear in equation i.
        for j in (i + 2)..n {
            if g.depends_on(e, symbols.state(j)) {
                let name = model.states[j].to_string();
                let allowed: Vec<String> = model.states[..=i + 1].iter().map(|s| format!("`{s}`")).collect();
                at_occurrence(cx, expr, &name, format!(
                    "equation {eq} ({state_i}') uses `{name}`, but in strict-feedback form x_{eq}' may depend only on {}; reorder the states so each equation reaches only one state further",
                    allowed.join(", ")
                ));
                ok = false;
            }
        }
        if i + 1 < n {
            if g.depends_on(e, input) {
                at_occurrence(cx, expr, &u_name, format!(
                    "the input `{u_name}` appears in equation {eq} ({state_i}'), but in strict-feedback form it may act only in the last equation ({}'); move it, or reorder the states",
                    model.states[n - 1]
                ));
                ok = false;
            }
            let next = symbols.state(i + 1);
            let earlier = if i == 0 { "x_1".to_string() } else { format!("x_1..x_{eq}") };
            let next_name = model.states[i + 1].to_string();
            if !g.depends_on(e, next) {
                cx.error_spanned_by(expr, format!(
                    "equation {eq} ({state_i}') does not depend on `{next_name}`: its coefficient ϑ_{eq} is identically zero, so `{next_name}` cannot steer `{state_i}` and the chain from the input is broken; strict-feedback form needs x_{eq}' = γ_{eq}({earlier}) + ϑ_{eq}({earlier})·{next_name} with ϑ_{eq} ≠ 0"
                ));
                ok = false;
            } else if ok {
                match affine_split(g, e, next) {
                    Some((coefficient, rest)) => {
                        theta.push(coefficient);
                        gamma.push(rest);
                    }
                    None => {
                        let message = format!(
                            "equation {eq} ({state_i}') is not affine in `{next_name}`: strict-feedback form needs x_{eq}' = γ_{eq}({earlier}) + ϑ_{eq}({earlier})·{next_name}, with the coefficient ϑ_{eq} free of `{next_name}`"
                        );
                        at_culprit(cx, g, &scope, expr, next, message);
                        ok = false;
                    }
                }
            }
        } else {
            if !g.depends_on(e, input) {
                cx.error_spanned_by(expr, format!(
                    "the input `{u_name}` does not appear in the last equation ({state_i}'): λ(x) ≡ 0, so the controller has nothing to act with; the last equation must read γ_n(x) + λ(x)·{u_name} with λ ≠ 0"
                ));
                ok = false;
            } else if ok {
                match affine_split(g, e, input) {
                    Some((coefficient, rest)) => {
                        lambda = Some(coefficient);
                        gamma.push(rest);
                    }
                    None => {
                        let message = format!(
                            "the last equation ({state_i}') is not affine in the input `{u_name}`: it must read γ_n(x) + λ(x)·{u_name}, with λ free of `{u_name}`"
                        );
                        at_culprit(cx, g, &scope, expr, input, message);
                        ok = false;
                    }
                }
            }
        }
        failed |= !ok;
    }
    if failed {
        return None;
    }
    let omega = omega.iter().copied().collect::<Option<Vec<_>>>()?;
    Some(StrictFeedback { omega, gamma, theta, lambda: lambda? })
}

/// Errors at the first occurrence of `name` in `expr` (or the whole expression).
fn at_occurrence(cx: &mut Ctxt, expr: &Expr, name: &str, message: String) {
    let mut found = Vec::new();
    occurrences(expr, name, &mut found);
    match found.first() {
        Some(ident) => cx.error_spanned_by(ident, message),
        None => cx.error_spanned_by(expr, message),
    }
}
