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
use syn::{Expr, Field, Ident, ItemStruct};

use super::{Design, Designed};
use crate::ctxt::{suggestion, Ctxt};
use crate::dag::{Flattening, Graph, NodeId, SymbolId};
use crate::model::{Declared, Keys, Model, Scalar};
use crate::symbols::{SymbolKind, Symbols};
use crate::syntax::{is_array_of, is_type_named, single_ident, ungroup};

pub use items::certificate;
pub use law::Laws;

/// The adaptive laws and their written derivation.
pub struct Adapted {
    pub laws: Laws,
    pub written: crate::derivation::Written,
}

/// The form the adaptive recursion runs on.
pub enum Base {
    /// Theorem 1's form, with its `[f64; n]` gains field.
    StrictFeedback { gains: Ident },
    /// The manifold form, with Φ as written and the scalar rate field.
    Manifold { manifold: Expr, rate: Ident },
}

/// `unknown = [..], adaptation = gamma`, validated, over the design the other keys select.
pub struct Declaration {
    /// The unknown fields, in declared order.
    pub unknowns: Vec<Ident>,
    /// The `[f64; P]` field holding Γ = diag(γ).
    pub adaptation: Ident,
    pub base: Base,
    /// The design the other keys select, which derives the known-parameter law.
    design: Box<dyn Design>,
}

/// The declaration's symbols in the model: θ (the fields' parameter symbols), θ̂ and γ.
pub struct Symbolic {
    pub unknowns: Vec<SymbolId>,
    pub estimates: Vec<SymbolId>,
    pub gains: Vec<SymbolId>,
}

impl Declaration {
    pub fn p(&self) -> usize {
        self.unknowns.len()
    }

    fn symbolic(&self, symbols: &Symbols) -> Option<Symbolic> {
        let of_kind = |kind: &SymbolKind| symbols.list.iter().position(|s| &s.kind == kind).map(|i| SymbolId(i as u32));
        let unknowns = self.unknowns.iter().map(|u| symbols.lookup(&u.to_string())).collect::<Option<Vec<_>>>()?;
        let estimates = (0..self.p()).map(|k| of_kind(&SymbolKind::Estimate(k))).collect::<Option<Vec<_>>>()?;
        let gains = (0..self.p()).map(|k| of_kind(&SymbolKind::AdaptationGain(k))).collect::<Option<Vec<_>>>()?;
        Some(Symbolic { unknowns, estimates, gains })
    }
}

/// The registry entry: selected by `unknown` or `adaptation`, it declares the design the other
/// keys select and wraps it.
pub struct Entry;

impl crate::designs::Entry for Entry {
    fn name(&self) -> &'static str {
        "adaptive"
    }

    fn keys(&self) -> &'static [&'static str] {
        &["unknown", "adaptation"]
    }

    fn selects(&self, keys: &Keys, _item: Option<&ItemStruct>) -> bool {
        keys.contains_key("unknown") || keys.contains_key("adaptation")
    }

    fn declare(&self, cx: &mut Ctxt, keys: &Keys, item: Option<&ItemStruct>) -> Option<Box<dyn Design>> {
        let base_entry = super::underneath(keys, item);
        let design = base_entry.declare(cx, keys, item);
        let declaration = declare(cx, keys, item?, base_entry.name())?;
        let (unknowns, adaptation, base) = declaration;
        Some(Box::new(Declaration { unknowns, adaptation, base, design: design? }))
    }
}

/// Checks the two keys against the struct and the form underneath.
fn declare(cx: &mut Ctxt, keys: &Keys, item: &ItemStruct, base_name: &str) -> Option<(Vec<Ident>, Ident, Base)> {
    let scalar = match keys.get("scalar").and_then(|(_, v)| single_ident(v)).map(|i| i.to_string()).as_deref() {
        Some("f32") => Scalar::F32,
        _ => Scalar::F64,
    };
    let (unknown_key, unknown_value) = match (keys.get("unknown"), keys.get("adaptation")) {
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
    let (_, adaptation_value) = keys.get("adaptation")?;
    let mut ok = true;
    let base = match base_name {
        "theorem1" => keys.get("gains").and_then(|(_, v)| single_ident(v)).map(|gains| Base::StrictFeedback { gains: gains.clone() }),
        "manifold" => match (keys.get("manifold"), keys.get("rate").and_then(|(_, v)| single_ident(v))) {
            (Some((_, manifold)), Some(rate)) => Some(Base::Manifold { manifold: manifold.clone(), rate: rate.clone() }),
            _ => None,
        },
        "chain" => {
            cx.error_spanned_by(
                unknown_key,
                "the adaptive design covers Theorem 1 (`gains`) and the manifold form with a scalar `rate`; for a chain (`rate: [f64; R]`) the tuning functions would have to run through every manifold Ψ_k and their rates, which is not derived: design on Φ with a scalar rate, or make the parameters known",
            );
            ok = false;
            None
        }
        _ => {
            cx.error_spanned_by(
                unknown_key,
                "the damping design has no adaptive version: u = u0 − L_gS leaves the unknowns' part of S' = L_fS + … to the drift, and no estimator is derived to cancel it; use Theorem 1 (`gains`) or the manifold form (`manifold`, `rate`)",
            );
            ok = false;
            None
        }
    };
    let gains_field = match &base {
        Some(Base::StrictFeedback { gains }) => Some(gains),
        Some(Base::Manifold { rate, .. }) => Some(rate),
        None => keys.get("rate").or(keys.get("gains")).and_then(|(_, v)| single_ident(v)),
    };
    let Expr::Array(list) = ungroup(unknown_value) else {
        cx.error_spanned_by(unknown_value, "`unknown` must be a list of field names, e.g. `unknown = [m_load, c_f]`");
        return None;
    };
    let field_names: Vec<String> = item.fields.iter().filter_map(|f| f.ident.as_ref().map(|i| i.to_string())).collect();
    let mut unknowns: Vec<Ident> = Vec::new();
    for elem in &list.elems {
        let Some(name) = single_ident(elem) else {
            cx.error_spanned_by(elem, "`unknown` entries must be plain field names, e.g. `unknown = [m_load]`");
            ok = false;
            continue;
        };
        if let Some(first) = unknowns.iter().find(|u| *u == name) {
            cx.error_with_other(name, format!("`{name}` is listed twice in `unknown`: give each unknown once"), first, "first listed here");
            ok = false;
            continue;
        }
        let Some(field) = item.fields.iter().find(|f| f.ident.as_ref() == Some(name)) else {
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
        if !is_type_named(&field.ty, scalar.name()) {
            cx.error_spanned_by(&field.ty, format!("the unknown `{name}` must be a scalar field of type `{}`: each unknown is one number θ_k", scalar.name()));
            ok = false;
            continue;
        }
        unknowns.push(name.clone());
    }
    if list.elems.is_empty() {
        cx.error_spanned_by(unknown_value, "`unknown` is empty: list at least one field, or remove `unknown` and `adaptation`");
        ok = false;
    }
    let Some(adaptation) = single_ident(adaptation_value) else {
        cx.error_spanned_by(adaptation_value, "`adaptation` must name a field of type `[f64; P]`, e.g. `adaptation = gamma`");
        return None;
    };
    let base = base.filter(|_| ok)?;
    Some((unknowns, adaptation.clone(), base))
}

/// The model's questions go to the design underneath, except for the adaptation field, which
/// this design checks, and θ̂ and γ, which it adds.
impl Declared for Declaration {
    fn fields(&self) -> Vec<&Ident> {
        let mut fields = self.design.fields();
        fields.push(&self.adaptation);
        fields
    }

    fn check_field(&self, cx: &mut Ctxt, field: &Field, scalar: Scalar, n: usize, symbols: &mut Symbols) {
        if field.ident.as_ref() != Some(&self.adaptation) {
            return self.design.check_field(cx, field, scalar, n, symbols);
        }
        // Not a parameter: using it in an expression gets the non-scalar-field error.
        symbols.other_fields.insert(self.adaptation.to_string(), field.ty.clone());
        let p = self.p();
        if !is_array_of(&field.ty, scalar.name(), p) {
            let listed: Vec<String> = self.unknowns.iter().map(ToString::to_string).collect();
            cx.error_spanned_by(
                &field.ty,
                format!(
                    "the adaptation field `{}` must have type `[{}; {p}]`: one gain γ_k > 0 per unknown, and `unknown` lists {p} ({}){}",
                    self.adaptation,
                    scalar.name(),
                    listed.join(", "),
                    scalar.other_scalar_hint(&field.ty)
                ),
            );
        }
    }

    fn missing_field(&self, name: &Ident, item: &ItemStruct, scalar: Scalar, n: usize, suggestion: &str) -> String {
        if name != &self.adaptation {
            return self.design.missing_field(name, item, scalar, n, suggestion);
        }
        format!(
            "`adaptation = {name}` names no field of `{}`{suggestion}: add a field `{name}: [{}; {}]`, one adaptation gain γ_k > 0 per unknown",
            item.ident,
            scalar.name(),
            self.p()
        )
    }

    fn gains(&self, n: usize) -> Option<(&Ident, usize)> {
        self.design.gains(n)
    }

    fn reference_values(&self, reference: &Ident, n: usize) -> usize {
        self.design.reference_values(reference, n)
    }

    fn add_symbols(&self, symbols: &mut Symbols, n: usize) {
        self.design.add_symbols(symbols, n);
        for (k, u) in self.unknowns.iter().enumerate() {
            symbols.add(format!("{u}\u{302}"), SymbolKind::Estimate(k));
        }
        for k in 0..self.p() {
            symbols.add(format!("{}[{k}]", self.adaptation), SymbolKind::AdaptationGain(k));
        }
    }

    fn refuses_reference(&self) -> Option<&'static str> {
        self.design.refuses_reference()
    }
}

/// The form underneath derives the known-parameter law and its items unchanged; this adds the
/// adaptive law and its items.
impl Design for Declaration {
    /// Checks where θ enters (before the form's derivation, on the fully flattened DAG, so
    /// affinity is decided exactly), derives the form, then the adaptive law.
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed> {
        let symbolic = self.symbolic(&model.symbols).ok_or_else(|| syn::Error::new(Span::call_site(), "the adaptive design's symbols are missing"))?;
        let structure = structure::parametric(cx, g, model, self, &symbolic, &omega);
        let designed = self.design.derive(cx, g, model, omega)?;
        let structure = super::checked(cx, structure, "the unknowns do not enter as the adaptive design needs")?;
        g.set_flattening(Flattening::Shared);
        let laws = law::derive(g, model, self, &symbolic, &structure);
        super::overflow_check(g)?;
        let mut designed = designed;
        let (tokens, written) = items::adaptive(g, model, self, &symbolic, &structure, &laws);
        designed.emitted.tokens.extend(tokens);
        designed.adapted = Some(Adapted { laws, written });
        Ok(designed)
    }
}
