//! The declaration of the several-input design: `input = [u1, …, um]`, `manifold = [Φ_1, …,
//! Φ_m]` (one per input), `rate = alpha` with `alpha: [f64; P]`, P = ΣR_i, and optionally
//! `reference = r` or `reference = [r1, …, rL]`; checked here, the relative degrees in `law`.

use proc_macro2::Span;
use syn::{Expr, Ident, ItemStruct, Type};

use crate::ctxt::Ctxt;
use crate::lower::reference_order;
use crate::model::{ident_list, is_array_of, literal_usize, single_ident, ungroup, ungroup_type, Form, Scalar, SymbolKind, Symbols, Values};

/// What the attribute declares for the several-input design.
pub struct Declaration {
    /// Φ_1..Φ_m as written.
    pub manifolds: Vec<Expr>,
    /// The `manifold = …` value, for errors about the list as a whole.
    pub manifold_value: Expr,
    /// The rates field and its declared type (for errors), and P as declared (0 when the
    /// length is not a literal; the field check reports that).
    pub rate: Ident,
    pub rates_ty: Option<Type>,
    pub order: usize,
    /// The reference signals r_1..r_L (empty: regulation only).
    pub references: Vec<Ident>,
}

impl Declaration {
    /// The highest derivative of each reference any Φ_i uses.
    pub fn reference_orders(&self) -> Vec<usize> {
        self.references.iter().map(|r| self.manifolds.iter().map(|phi| reference_order(phi, r)).max().unwrap_or(0)).collect()
    }

    /// The symbols r_{l,k}: enough derivatives for any relative degree R_i ≤ n (the law uses
    /// r_{l,0..order_l + R_i}; one more so the time derivative of the last has a seed).
    pub fn add_references(&self, symbols: &mut Symbols, n: usize) {
        for (l, (name, order)) in self.references.iter().zip(self.reference_orders()).enumerate() {
            for k in 0..=order + n + 1 {
                symbols.add(format!("{name}{}", "'".repeat(k)), SymbolKind::Reference(l, k));
            }
        }
    }

    /// The rates field must be `[S; P]` with a literal P ≥ 1.
    pub fn check_rate_field(&self, cx: &mut Ctxt, ty: &Type, scalar: Scalar) {
        if self.order == 0 || !is_array_of(ty, scalar, self.order) {
            cx.error_spanned_by(
                ty,
                format!(
                    "the rate field `{}` must have type `[{}; P]` with a literal P ≥ 1: one rate α_(i,k) > 0 per manifold Ψ_(i,k), P = R_1 + … + R_m (the relative degrees of Φ_1..Φ_m), output 1's chain first",
                    self.rate,
                    scalar.name()
                ),
            );
        }
    }
}

/// The several-input form from the attribute's keys, or `None` after recording why not.
pub fn form(
    cx: &mut Ctxt,
    values: &Values,
    attr_span: Span,
    item: Option<&ItemStruct>,
    inputs: Option<&[Ident]>,
    states: Option<&[Ident]>,
) -> Option<Form> {
    let mut ok = true;
    for (other, design) in [("gains", "Theorem 1 (strict-feedback form)"), ("storage", "the damping design"), ("nominal", "the damping design")] {
        if let Some((key, _)) = values.get(other) {
            cx.error_spanned_by(
                key,
                format!("`{other}` selects {design}, which has one input; with several inputs give one manifold per input, `manifold = [Φ_1, …, Φ_m]`, and `rate = alpha` with `alpha: [f64; P]`, P = R_1 + … + R_m"),
            );
            ok = false;
        }
    }
    let manifold = values.get("manifold");
    let Some((_, manifold_value)) = manifold else {
        if ok {
            cx.error_at(attr_span, "missing key `manifold`: with several inputs give one manifold per input, e.g. `manifold = [q1 - c1, q2 - c2]` (docs/method.md §8)");
        }
        return None;
    };
    let manifolds: Vec<Expr> = match ungroup(manifold_value) {
        Expr::Array(list) => list.elems.iter().cloned().collect(),
        single => vec![single.clone()],
    };
    if let Some(inputs) = inputs {
        if manifolds.len() != inputs.len() {
            let names: Vec<String> = inputs.iter().map(ToString::to_string).collect();
            cx.error_spanned_by(
                manifold_value,
                format!(
                    "{} manifold{} for {} input{} ({}): the several-input design needs one manifold Φ_i per input, so that D(x)u = −b(x) is square; give exactly {} manifolds",
                    manifolds.len(),
                    if manifolds.len() == 1 { "" } else { "s" },
                    inputs.len(),
                    if inputs.len() == 1 { "" } else { "s" },
                    names.join(", "),
                    inputs.len()
                ),
            );
            ok = false;
        }
        if inputs.len() > 3 {
            cx.error_spanned_by(
                manifold_value,
                format!("{} inputs: the several-input design solves D(x)u = −b(x) in closed form, for at most 3 inputs; split the plant into loops of at most 3 inputs", inputs.len()),
            );
            ok = false;
        }
    }
    let rate = match values.get("rate") {
        None => {
            cx.error_at(attr_span, "missing key `rate`: name a `[f64; P]` field holding the rates α_(i,k), P = R_1 + … + R_m, output 1's chain first, e.g. `rate = alpha`");
            None
        }
        Some((_, value)) => match single_ident(value) {
            Some(r) => Some(r.clone()),
            None => {
                cx.error_spanned_by(value, "`rate` must name a field of type `[f64; P]`, e.g. `rate = alpha`");
                None
            }
        },
    };
    let references = match values.get("reference") {
        None => Some(Vec::new()),
        Some((_, value)) => match (single_ident(value), ungroup(value)) {
            (Some(r), _) => Some(vec![r.clone()]),
            (None, Expr::Array(_)) => ident_list(cx, value, "reference", "reference = [r1, r2]"),
            _ => {
                cx.error_spanned_by(value, "`reference` must be a name or a list of names, e.g. `reference = [r1, r2]`: each stands for a signal r_l(t); write its derivatives in the manifolds as `r1.dot()`, …");
                None
            }
        },
    };
    let references = references.filter(|refs| distinct_references(cx, refs, states, inputs, item));
    let rate = rate?;
    let rates_ty = item
        .and_then(|item| item.fields.iter().find(|f| f.ident.as_ref() == Some(&rate)))
        .map(|f| ungroup_type(&f.ty).clone());
    let order = match &rates_ty {
        Some(Type::Array(array)) => literal_usize(&array.len).unwrap_or(0),
        _ => 0,
    };
    let references = references?;
    ok.then(|| Form::MultiInput(Declaration { manifolds, manifold_value: manifold_value.clone(), rate, rates_ty, order, references }))
}

/// Each reference name means one thing: not a state, an input, a field or another reference.
fn distinct_references(cx: &mut Ctxt, references: &[Ident], states: Option<&[Ident]>, inputs: Option<&[Ident]>, item: Option<&ItemStruct>) -> bool {
    let mut ok = true;
    for (l, r) in references.iter().enumerate() {
        let clash = if states.is_some_and(|s| s.contains(r)) {
            Some("a state")
        } else if inputs.is_some_and(|i| i.contains(r)) {
            Some("an input")
        } else if item.is_some_and(|item| item.fields.iter().any(|f| f.ident.as_ref() == Some(r))) {
            Some("a field")
        } else if references[..l].contains(r) {
            Some("another reference")
        } else {
            None
        };
        if let Some(what) = clash {
            cx.error_spanned_by(r, format!("the reference `{r}` has the same name as {what}: in expressions a name must mean one thing; rename the reference, e.g. `{r}_ref`"));
            ok = false;
        }
    }
    ok
}
