//! Theorem 1's structure check: decides whether the lowered dynamics are in strict-feedback form
//! and extracts γ_i, ϑ_i and λ (docs/method.md §1), or reports which sub-expression breaks which rule.

use std::collections::HashMap;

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
    // ϑ_1..ϑ_{n−1}, then λ.
    let mut coefficients = Vec::with_capacity(n);
    // Every error path below clears `ok`, so `failed` says whether this pass reported anything.
    let mut failed = false;
    // Whether another order of the states would do, decided once and only when an error needs it.
    let mut reordering = None;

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
                let advice = match reordering.get_or_insert_with(|| reorder(g, model, omega)) {
                    Reordering::Undecided => "; strict-feedback form needs each equation to reach only one state further than the one before".to_string(),
                    other => other.advice(model),
                };
                at_occurrence(cx, expr, &name, format!(
                    "equation {eq} ({state_i}') uses `{name}`, but in strict-feedback form x_{eq}' may depend only on {}{advice}",
                    allowed.join(", ")
                ));
                ok = false;
            }
        }
        if i + 1 < n {
            if g.depends_on(e, input) {
                let advice = match reordering.get_or_insert_with(|| reorder(g, model, omega)) {
                    Reordering::Undecided => "; move it".to_string(),
                    other => other.advice(model),
                };
                at_occurrence(cx, expr, &u_name, format!(
                    "the input `{u_name}` appears in equation {eq} ({state_i}'), but in strict-feedback form it may act only in the last equation ({}'){advice}",
                    model.states[n - 1]
                ));
                ok = false;
            }
        }
        // Equation i < n is affine in x_{i+1} with coefficient ϑ_i ≢ 0, the last one in u with λ ≢ 0.
        let (symbol, missing, not_affine) = if i + 1 < n {
            let earlier = if i == 0 { "x_1".to_string() } else { format!("x_1..x_{eq}") };
            let next_name = model.states[i + 1].to_string();
            (
                symbols.state(i + 1),
                format!(
                    "equation {eq} ({state_i}') does not depend on `{next_name}`: its coefficient ϑ_{eq} is identically zero, so `{next_name}` cannot steer `{state_i}` and the chain from the input is broken; strict-feedback form needs x_{eq}' = γ_{eq}({earlier}) + ϑ_{eq}({earlier})·{next_name} with ϑ_{eq} ≠ 0"
                ),
                format!(
                    "equation {eq} ({state_i}') is not affine in `{next_name}`: strict-feedback form needs x_{eq}' = γ_{eq}({earlier}) + ϑ_{eq}({earlier})·{next_name}, with the coefficient ϑ_{eq} free of `{next_name}`"
                ),
            )
        } else {
            (
                input,
                format!(
                    "the input `{u_name}` does not appear in the last equation ({state_i}'): λ(x) ≡ 0, so the controller has nothing to act with; the last equation must read γ_n(x) + λ(x)·{u_name} with λ ≠ 0"
                ),
                format!(
                    "the last equation ({state_i}') is not affine in the input `{u_name}`: it must read γ_n(x) + λ(x)·{u_name}, with λ free of `{u_name}`"
                ),
            )
        };
        if !g.depends_on(e, symbol) {
            cx.error_spanned_by(expr, missing);
            ok = false;
        } else if ok {
            match affine_split(g, e, symbol) {
                Some((coefficient, rest)) => {
                    coefficients.push(coefficient);
                    gamma.push(rest);
                }
                None => {
                    at_culprit(cx, g, &scope, expr, symbol, not_affine);
                    ok = false;
                }
            }
        }
        failed |= !ok;
    }
    if failed {
        return None;
    }
    let omega = omega.iter().copied().collect::<Option<Vec<_>>>()?;
    let lambda = coefficients.pop()?;
    Some(StrictFeedback { omega, gamma, theta: coefficients, lambda })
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

/// Whether some order of the states puts the dynamics in strict-feedback form.
enum Reordering {
    /// The states in such an order, as indices into the declared states.
    Exists(Vec<usize>),
    /// No order does.
    Impossible,
    /// Not decided: an equation failed to lower, or the search ran out of its budget.
    Undecided,
}

impl Reordering {
    /// The advice that ends a structure error: the order to declare, or the manifold design.
    fn advice(&self, model: &Model) -> String {
        match self {
            Reordering::Exists(order) => {
                let states: Vec<String> = order.iter().map(|&i| model.states[i].to_string()).collect();
                format!("; reorder the states: `state = [{}]`, with `dynamics` listed in the same order, is in strict-feedback form", states.join(", "))
            }
            Reordering::Impossible => "; no order of the states puts these dynamics in strict-feedback form, so Theorem 1 does not apply: design on a manifold instead, `manifold = Φ(x)` with a scalar `rate` (docs/method.md §2), or with `rate: [f64; R]` for a Φ of relative degree R (§5)".to_string(),
            Reordering::Undecided => String::new(),
        }
    }
}

/// Searches the orders of the states for one in strict-feedback form, on the lowered dynamics:
/// the input in exactly one equation, which comes last, and each other equation depending on
/// the states before it and on its successor, affinely on the successor. Depth first from the
/// first state, each step pruned by the equation before it, so the search is complete (n ≤ 8
/// is at most 8! orders) within a budget that only much larger systems reach.
fn reorder(g: &mut Graph, model: &Model, omega: &[Option<NodeId>]) -> Reordering {
    const BUDGET: usize = 200_000;
    let n = model.n();
    let Some(omega) = omega.iter().copied().collect::<Option<Vec<NodeId>>>() else {
        return Reordering::Undecided;
    };
    // An input named like a state already has its error; an order of such names means nothing.
    if n > 64 || model.inputs.iter().any(|u| model.states.contains(u)) {
        return Reordering::Undecided;
    }
    let symbols = &model.symbols;
    let depends: Vec<u64> = omega
        .iter()
        .map(|&e| (0..n).filter(|&j| g.depends_on(e, symbols.state(j))).fold(0, |mask, j| mask | 1 << j))
        .collect();
    let with_input: Vec<usize> = (0..n).filter(|&i| g.depends_on(omega[i], symbols.input())).collect();
    let [last] = with_input[..] else {
        return Reordering::Impossible;
    };
    let mut search = Search { g, model, omega: &omega, depends, last, affine: HashMap::new(), steps: 0, budget: BUDGET };
    let mut order = Vec::with_capacity(n);
    match search.extend(&mut order, 0) {
        Some(true) if order.iter().copied().ne(0..n) => Reordering::Exists(order),
        Some(true) => Reordering::Undecided,
        Some(false) => Reordering::Impossible,
        None => Reordering::Undecided,
    }
}

struct Search<'a> {
    g: &'a mut Graph,
    model: &'a Model,
    omega: &'a [NodeId],
    /// Bit j of `depends[i]`: equation i depends on state j.
    depends: Vec<u64>,
    /// The equation holding the input.
    last: usize,
    /// Whether equation i is affine in state j, computed when first asked.
    affine: HashMap<(usize, usize), bool>,
    steps: usize,
    budget: usize,
}

impl Search<'_> {
    /// Extends `order` (the states `used`) to a full strict-feedback order: `Some(true)` with
    /// `order` complete, `Some(false)` when none exists, `None` over budget.
    fn extend(&mut self, order: &mut Vec<usize>, used: u64) -> Option<bool> {
        let n = self.model.n();
        if order.len() == n {
            return Some(true);
        }
        let candidates: Vec<usize> = if order.len() + 1 == n { vec![self.last] } else { (0..n).filter(|&c| c != self.last).collect() };
        for c in candidates {
            if used & (1 << c) != 0 {
                continue;
            }
            self.steps += 1;
            if self.steps > self.budget {
                return None;
            }
            if let Some(&previous) = order.last() {
                let reach = used | 1 << c;
                if self.depends[previous] & !reach != 0 || self.depends[previous] & (1 << c) == 0 || !self.is_affine(previous, c) {
                    continue;
                }
            }
            order.push(c);
            match self.extend(order, used | 1 << c) {
                Some(false) => {
                    order.pop();
                }
                done => return done,
            }
        }
        Some(false)
    }

    fn is_affine(&mut self, equation: usize, state: usize) -> bool {
        if let Some(&known) = self.affine.get(&(equation, state)) {
            return known;
        }
        let affine = affine_split(self.g, self.omega[equation], self.model.symbols.state(state)).is_some();
        self.affine.insert((equation, state), affine);
        affine
    }
}
