//! The adaptive design (docs/method.md §9): `unknown = [θ_1, …], adaptation = gamma` on top of
//! Theorem 1 (`gains`) or the manifold form (`manifold`, scalar `rate`). The unknowns are fields
//! the known-parameter law keeps using; the adaptive law uses an estimate θ̂ instead, which it
//! integrates itself, θ̂' = Γτ (Krstić–Kanellakopoulos–Kokotović tuning functions).
//!
//! This module owns the two keys, their checks and symbols; `structure` finds w_i(x̄_i) (θ
//! affine, outside ϑ_i, λ and Φ), `law` derives z_m, w̄_m, τ_m, φ_m, u and θ̂', `items` emits them.

mod items;
mod law;
mod steps;
mod structure;

use proc_macro2::Span;
use syn::{Expr, Ident, ItemStruct, Type};

use super::{Design, Designed};
use crate::ctxt::{suggestion, Ctxt};
use crate::dag::{Flattening, Graph, NodeId, SymbolId};
use crate::model::{Form, Model, Scalar, SymbolKind, Symbols};

pub use law::Laws;

/// The adaptive laws and their written derivation.
pub struct Adapted {
    pub laws: Laws,
    pub written: crate::derivation::Written,
}

/// `unknown = [..], adaptation = gamma`, validated.
pub struct Declaration {
    /// The unknown fields, in declared order.
    pub unknowns: Vec<Ident>,
    /// Their parameter symbols (the true values, which the plant's dynamics use).
    pub unknown_symbols: Vec<SymbolId>,
    /// The `[f64; P]` field holding Γ = diag(γ).
    pub adaptation: Ident,
    /// θ̂_k, per-call inputs of the adaptive methods.
    pub estimates: Vec<SymbolId>,
    /// γ_k.
    pub gains: Vec<SymbolId>,
}

impl Declaration {
    pub fn p(&self) -> usize {
        self.unknowns.len()
    }
}

type Key<'a> = Option<&'a (Ident, Expr)>;

/// Checks the two keys against the struct and the form, and adds θ̂ and γ to the symbols.
/// `None` without the keys or after recording why not.
pub fn declare(
    cx: &mut Ctxt,
    unknown: Key,
    adaptation: Key,
    item: &ItemStruct,
    scalar: Scalar,
    form: &Form,
    symbols: &mut Symbols,
) -> Option<Declaration> {
    let (unknown_key, unknown_value) = match (unknown, adaptation) {
        (None, None) => return None,
        (None, Some((key, _))) => {
            cx.error_spanned_by(
                key,
                "`adaptation` without `unknown`: Γ sets how fast the estimates of the unknown parameters move; list them with `unknown = [theta1, …]` (fields of the struct), or remove `adaptation`",
            );
            return None;
        }
        (Some((key, value)), None) => {
            cx.error_spanned_by(
                key,
                "`unknown` needs `adaptation = gamma`, naming a `[f64; P]` field with one adaptation gain γ_k > 0 per unknown (θ̂' = Γτ, Γ = diag(γ))",
            );
            if !matches!(ungroup(value), Expr::Array(_)) {
                cx.error_spanned_by(value, "`unknown` must be a list of field names, e.g. `unknown = [m_load, c_f]`");
            }
            return None;
        }
        (Some((key, value)), Some(_)) => (key, value),
    };
    let (_, adaptation_value) = adaptation?;
    let mut ok = true;
    match form {
        Form::StrictFeedback { .. } | Form::Manifold { .. } => {}
        Form::Chain { .. } => {
            cx.error_spanned_by(
                unknown_key,
                "the adaptive design covers Theorem 1 (`gains`) and the manifold form with a scalar `rate`; for a chain (`rate: [f64; R]`) the tuning functions would have to run through every manifold Ψ_k and their rates, which is not derived: design on Φ with a scalar rate, or make the parameters known",
            );
            ok = false;
        }
        Form::Damping { .. } => {
            cx.error_spanned_by(
                unknown_key,
                "the damping design has no adaptive version: u = u0 − L_gS leaves the unknowns' part of S' = L_fS + … to the drift, and no estimator is derived to cancel it; use Theorem 1 (`gains`) or the manifold form (`manifold`, `rate`)",
            );
            ok = false;
        }
    }
    let gains_field = match form {
        Form::StrictFeedback { gains } => Some(gains),
        Form::Manifold { rate, .. } | Form::Chain { rate, .. } => Some(rate),
        Form::Damping { .. } => None,
    };
    let Expr::Array(list) = ungroup(unknown_value) else {
        cx.error_spanned_by(unknown_value, "`unknown` must be a list of field names, e.g. `unknown = [m_load, c_f]`");
        return None;
    };
    let field_names: Vec<String> = item.fields.iter().filter_map(|f| f.ident.as_ref().map(|i| i.to_string())).collect();
    let mut unknowns: Vec<Ident> = Vec::new();
    let mut unknown_symbols = Vec::new();
    for elem in &list.elems {
        let Some(name) = single_ident(elem) else {
            cx.error_spanned_by(elem, "`unknown` entries must be plain field names, e.g. `unknown = [m_load]`");
            ok = false;
            continue;
        };
        if let Some(first) = unknowns.iter().find(|u| *u == name) {
            let mut e = syn::Error::new_spanned(name, format!("`{name}` is listed twice in `unknown`: give each unknown once"));
            e.combine(syn::Error::new_spanned(first, "first listed here"));
            cx.push(e);
            ok = false;
            continue;
        }
        let field = item.fields.iter().find(|f| f.ident.as_ref() == Some(name));
        let Some(field) = field else {
            cx.error_spanned_by(
                name,
                format!(
                    "unknown `{name}` names no field of `{}`{}: an unknown is a scalar field holding the plant's true value (which the adaptive law does not use), e.g. `{name}: {}`",
                    item.ident,
                    suggestion(&name.to_string(), field_names.iter().map(String::as_str)),
                    scalar.name()
                ),
            );
            ok = false;
            continue;
        };
        if gains_field == Some(name) {
            cx.error_spanned_by(name, format!("`{name}` is the gains field: the gains are the designer's choice, not an unknown of the plant; list plant parameters in `unknown`"));
            ok = false;
            continue;
        }
        if single_ident(adaptation_value) == Some(name) {
            cx.error_spanned_by(name, format!("`{name}` is the adaptation field: Γ is the designer's choice, not an unknown of the plant"));
            ok = false;
            continue;
        }
        if !is_scalar(&field.ty, scalar) {
            cx.error_spanned_by(&field.ty, format!("the unknown `{name}` must be a scalar field of type `{}`: each unknown is one number θ_k", scalar.name()));
            ok = false;
            continue;
        }
        match symbols.lookup(&name.to_string()) {
            Some(id) if symbols.get(id).kind == SymbolKind::Parameter => {
                unknowns.push(name.clone());
                unknown_symbols.push(id);
            }
            _ => ok = false,
        }
    }
    if list.elems.is_empty() {
        cx.error_spanned_by(unknown_value, "`unknown` is empty: list at least one field, or remove `unknown` and `adaptation`");
        ok = false;
    }
    let Some(adaptation) = single_ident(adaptation_value) else {
        cx.error_spanned_by(adaptation_value, "`adaptation` must name a field of type `[f64; P]`, e.g. `adaptation = gamma`");
        return None;
    };
    let p = list.elems.len();
    match item.fields.iter().find(|f| f.ident.as_ref() == Some(adaptation)) {
        None => {
            cx.error_spanned_by(
                adaptation,
                format!(
                    "`adaptation = {adaptation}` names no field of `{}`{}: add a field `{adaptation}: [{}; {p}]`, one adaptation gain γ_k > 0 per unknown",
                    item.ident,
                    suggestion(&adaptation.to_string(), field_names.iter().map(String::as_str)),
                    scalar.name()
                ),
            );
            ok = false;
        }
        Some(field) => {
            if !is_array_of(&field.ty, scalar, p) {
                let unknowns_text: Vec<String> = list.elems.iter().map(|e| quote::ToTokens::to_token_stream(e).to_string()).collect();
                cx.error_spanned_by(
                    &field.ty,
                    format!(
                        "the adaptation field `{adaptation}` must have type `[{}; {p}]`: one gain γ_k > 0 per unknown, and `unknown` lists {p} ({})",
                        scalar.name(),
                        unknowns_text.join(", ")
                    ),
                );
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    let estimates = unknowns.iter().enumerate().map(|(k, u)| symbols.add(format!("{u}̂"), SymbolKind::Estimate(k))).collect();
    let gains = unknowns.iter().enumerate().map(|(k, _)| symbols.add(format!("Γ_{}", k + 1), SymbolKind::AdaptationGain(k))).collect();
    Some(Declaration { unknowns, unknown_symbols, adaptation: adaptation.clone(), estimates, gains })
}

fn ungroup(expr: &Expr) -> &Expr {
    match expr {
        Expr::Group(g) => ungroup(&g.expr),
        other => other,
    }
}

fn single_ident(expr: &Expr) -> Option<&Ident> {
    match ungroup(expr) {
        Expr::Path(p) if p.qself.is_none() && p.attrs.is_empty() => p.path.get_ident(),
        _ => None,
    }
}

fn is_scalar(ty: &Type, scalar: Scalar) -> bool {
    match ty {
        Type::Path(p) => p.qself.is_none() && p.path.is_ident(scalar.name()),
        Type::Group(g) => is_scalar(&g.elem, scalar),
        Type::Paren(p) => is_scalar(&p.elem, scalar),
        _ => false,
    }
}

fn is_array_of(ty: &Type, scalar: Scalar, n: usize) -> bool {
    match ty {
        Type::Array(a) => is_scalar(&a.elem, scalar) && literal_usize(&a.len) == Some(n),
        Type::Group(g) => is_array_of(&g.elem, scalar, n),
        _ => false,
    }
}

fn literal_usize(expr: &Expr) -> Option<usize> {
    match expr {
        Expr::Lit(syn::ExprLit { lit: syn::Lit::Int(i), .. }) => i.base10_parse().ok(),
        Expr::Group(g) => literal_usize(&g.expr),
        Expr::Paren(p) => literal_usize(&p.expr),
        _ => None,
    }
}

/// The adaptive design over the form's own: the form derives the known-parameter law and its
/// items unchanged; this adds the adaptive law and its items.
pub struct Adaptive<'a> {
    pub base: Box<dyn Design + 'a>,
    pub declaration: &'a Declaration,
}

impl Adaptive<'_> {
    /// Checks where θ enters (before the form's derivation, on the fully flattened DAG, so
    /// affinity is decided exactly), derives the form, then the adaptive law.
    pub fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<(Designed, Adapted)> {
        let structure = structure::parametric(cx, g, model, self.declaration, &omega);
        let designed = self.base.derive(cx, g, model, omega)?;
        cx.check()?;
        let structure = structure.ok_or_else(|| syn::Error::new(Span::call_site(), "the unknowns do not enter as the adaptive design needs"))?;
        g.set_flattening(Flattening::Shared);
        let laws = law::derive(g, model, self.declaration, &structure);
        super::overflow_check(g)?;
        let mut designed = designed;
        let (tokens, written) = items::adaptive(g, model, self.declaration, &structure, &laws);
        designed.emitted.tokens.extend(tokens);
        Ok((designed, Adapted { laws, written }))
    }
}
