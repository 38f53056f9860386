//! Phase 2, model: what the user declared (states, input, parameters, gains, dynamics), validated
//! and kept as the original syn nodes so every later error can point at the user's token.

use std::collections::HashMap;

use proc_macro2::Span;
use syn::{Expr, Fields, Ident, Item, ItemStruct, Type};

use crate::ctxt::{suggestion, Ctxt};
use crate::dag::SymbolId;
use crate::parse::AttrArgs;

/// The floating-point type of the state, the fields and the generated math.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Scalar {
    F64,
    F32,
}

impl Scalar {
    pub fn name(self) -> &'static str {
        match self {
            Scalar::F64 => "f64",
            Scalar::F32 => "f32",
        }
    }

    /// The type as a token, for generated code.
    pub fn ty(self) -> proc_macro2::Ident {
        proc_macro2::Ident::new(self.name(), proc_macro2::Span::call_site())
    }
}

/// Which P&I design the attribute asks for (`designs::of` maps each to its module).
pub enum Form {
    /// Theorem 1 on a strict-feedback system; `gains` names the `[f64; n]` field of α.
    StrictFeedback { gains: Ident },
    /// The four steps on a designer's manifold Φ(x) = 0 with a scalar rate α (docs/method.md §2).
    Manifold { manifold: Expr, rate: Ident },
    /// The recursive design on a first manifold Ψ_1 of relative degree R (docs/method.md §5): `rate`
    /// names a field of type `rates_ty` = `[f64; R]`, and `order` is R as declared (0 when the
    /// length is not a literal; the field check reports that).
    Chain { manifold: Expr, rate: Ident, rates_ty: Type, order: usize },
    /// Damping of a storage S around a nominal law u_0 (docs/method.md §6).
    Damping { storage: Expr, nominal: Expr },
}

#[derive(Clone, Debug, PartialEq)]
pub enum SymbolKind {
    /// 0-based state index.
    State(usize),
    Input,
    /// A scalar field of the struct: a constant for differentiation.
    Parameter,
    /// α_m/2 for the entry α_m, 0-based, of the gains array ([`Model::gains_field`]): the
    /// recursions only ever use half gains.
    Gain(usize),
    /// α of the manifold form.
    Rate,
    /// r_k, the k-th time derivative of the reference (docs/method.md §4): r_0 is the name the user
    /// gave in `reference = r`, r_k (k ≥ 1) is written `r.dot()…` with k `.dot()`s.
    Reference(usize),
    /// θ̂_k, the adaptive law's estimate of the k-th unknown (0-based, `designs::adaptive`): a
    /// per-call input `theta[k]`.
    Estimate(usize),
    /// γ_k of Γ = diag(γ), the k-th entry of the `adaptation` field (0-based).
    AdaptationGain(usize),
}

#[derive(Clone, Debug)]
pub struct Symbol {
    pub name: String,
    pub kind: SymbolKind,
}

/// Every name an expression may use, and the internal gain symbols.
#[derive(Default)]
pub struct Symbols {
    pub list: Vec<Symbol>,
    by_name: HashMap<String, SymbolId>,
    /// Fields that exist but are not scalars (for a precise error when one is used).
    pub other_fields: HashMap<String, Type>,
}

impl Symbols {
    pub(crate) fn add(&mut self, name: String, kind: SymbolKind) -> SymbolId {
        let id = SymbolId(self.list.len() as u32);
        // Gains and the reference's derivatives have no name of their own in expressions.
        if !matches!(kind, SymbolKind::Gain(_) | SymbolKind::Reference(1..) | SymbolKind::Estimate(_) | SymbolKind::AdaptationGain(_)) {
            self.by_name.insert(name.clone(), id);
        }
        self.list.push(Symbol { name, kind });
        id
    }
    pub fn lookup(&self, name: &str) -> Option<SymbolId> {
        self.by_name.get(name).copied()
    }
    pub fn get(&self, id: SymbolId) -> &Symbol {
        &self.list[id.0 as usize]
    }
    pub fn state(&self, index: usize) -> SymbolId {
        SymbolId(index as u32)
    }
    /// Names usable in expressions, in declaration order.
    pub fn names(&self) -> Vec<&str> {
        self.list
            .iter()
            .filter(|s| {
                !matches!(
                    s.kind,
                    SymbolKind::Gain(_) | SymbolKind::Rate | SymbolKind::Reference(1..) | SymbolKind::Estimate(_) | SymbolKind::AdaptationGain(_)
                )
            })
            .map(|s| s.name.as_str())
            .collect()
    }
    fn find_kind(&self, kind: &SymbolKind) -> Option<SymbolId> {
        self.list.iter().position(|s| &s.kind == kind).map(|i| SymbolId(i as u32))
    }
    pub fn input(&self) -> SymbolId {
        self.find_kind(&SymbolKind::Input).unwrap_or(SymbolId(u32::MAX))
    }
    pub fn gain(&self, index: usize) -> SymbolId {
        self.find_kind(&SymbolKind::Gain(index)).unwrap_or(SymbolId(u32::MAX))
    }
    pub fn rate(&self) -> SymbolId {
        self.find_kind(&SymbolKind::Rate).unwrap_or(SymbolId(u32::MAX))
    }
    /// r_k, if the model has a reference with at least k + 1 values.
    pub fn reference(&self, k: usize) -> Option<SymbolId> {
        self.find_kind(&SymbolKind::Reference(k))
    }
}

/// The `reference = r` of a tracking controller (docs/method.md §4).
pub struct Reference {
    pub name: Ident,
    /// K, the number of reference values r_0..r_{K−1} the tracking law needs: n + 1 in the
    /// Theorem 1 form, (highest order used in Φ) + 2 in the manifold form, (highest order used
    /// in Ψ_1) + R + 1 in the chain.
    pub values: usize,
}

/// The validated model of one `#[pi_system]` item.
pub struct Model {
    pub item: ItemStruct,
    pub scalar: Scalar,
    pub states: Vec<Ident>,
    pub input: Ident,
    pub dynamics: Vec<Expr>,
    pub form: Form,
    /// The reference to track, if any: then the law is derived as a tracking law too.
    pub reference: Option<Reference>,
    /// `unknown = [..], adaptation = gamma`: the adaptive design on top of the form.
    pub adaptive: Option<crate::designs::adaptive::Declaration>,
    pub symbols: Symbols,
}

impl Model {
    pub fn n(&self) -> usize {
        self.states.len()
    }

    /// The array field the [`SymbolKind::Gain`] symbols index: `gains` of Theorem 1, or `rate`
    /// of the chain design.
    pub fn gains_field(&self) -> Option<&Ident> {
        match &self.form {
            Form::StrictFeedback { gains } => Some(gains),
            Form::Chain { rate, .. } => Some(rate),
            Form::Manifold { .. } | Form::Damping { .. } => None,
        }
    }
}

const KEYS: [&str; 12] = [
    "state", "input", "gains", "dynamics", "scalar", "manifold", "rate", "storage", "nominal", "reference", "unknown",
    "adaptation",
];

/// Builds and validates the model. Returns `None` when errors were recorded in `cx`.
pub fn build(cx: &mut Ctxt, args: AttrArgs, item: Item) -> Option<Model> {
    let item = match item {
        Item::Struct(s) => Some(s),
        other => {
            let (what, tokens) = describe_item(&other);
            cx.error_at(
                tokens,
                format!(
                    "#[pi_system] applies to a struct with named fields (the plant's parameters and gains), not to {what}"
                ),
            );
            None
        }
    };

    // Keys: each at most once, all known.
    let mut values: HashMap<&'static str, (Ident, Expr)> = HashMap::new();
    for entry in args.entries {
        let name = entry.key.to_string();
        let Some(key) = KEYS.iter().copied().find(|k| *k == name) else {
            cx.error_spanned_by(
                &entry.key,
                format!(
                    "unknown key `{name}`{}; the keys are: {}",
                    suggestion(&name, KEYS),
                    KEYS.join(", ")
                ),
            );
            continue;
        };
        if let Some((first, _)) = values.get(key) {
            let mut e = syn::Error::new_spanned(&entry.key, format!("duplicate key `{key}`: give it once"));
            e.combine(syn::Error::new_spanned(first, format!("`{key}` first given here")));
            cx.push(e);
            continue;
        }
        values.insert(key, (entry.key, entry.value));
    }

    let attr_span = Span::call_site();
    let require = |cx: &mut Ctxt, key: &str, hint: &str| {
        if !values.contains_key(key) {
            cx.error_at(attr_span, format!("missing key `{key}`: {hint}"));
        }
    };
    require(cx, "state", "list the state names in order, e.g. `state = [x1, x2]`");
    require(cx, "input", "name the input, e.g. `input = u`");
    require(cx, "dynamics", "give one expression per state, e.g. `dynamics = [x2, u]`");

    let scalar = match values.get("scalar") {
        None => Scalar::F64,
        Some((_, value)) => match single_ident(value).map(|i| i.to_string()).as_deref() {
            Some("f64") => Scalar::F64,
            Some("f32") => Scalar::F32,
            _ => {
                cx.error_spanned_by(value, "`scalar` must be `f64` (the default) or `f32`");
                Scalar::F64
            }
        },
    };

    let states = values.get("state").and_then(|(_, value)| ident_list(cx, value, "state", "state = [x1, x2, x3]"));
    if let Some(states) = &states {
        let mut seen: HashMap<String, &Ident> = HashMap::new();
        for s in states {
            if let Some(first) = seen.insert(s.to_string(), s) {
                let mut e = syn::Error::new_spanned(s, format!("duplicate state name `{s}`: each state needs its own name"));
                e.combine(syn::Error::new_spanned(first, format!("`{s}` first declared here")));
                cx.push(e);
            }
        }
    }
    let input = values.get("input").and_then(|(_, value)| match single_ident(value) {
        Some(i) => Some(i.clone()),
        None => {
            cx.error_spanned_by(value, "`input` must be a single name, e.g. `input = u`");
            None
        }
    });
    if let (Some(states), Some(input)) = (&states, &input) {
        if let Some(s) = states.iter().find(|s| *s == input) {
            cx.error_spanned_by(input, format!("the input `{input}` has the same name as state `{s}`: rename one of them"));
        }
    }
    let dynamics = values.get("dynamics").and_then(|(_, value)| match ungroup(value) {
        Expr::Array(a) => Some(a.elems.iter().cloned().collect::<Vec<_>>()),
        other => {
            cx.error_spanned_by(other, "`dynamics` must be a list `[f1, …, fn]` with one expression per state");
            None
        }
    });
    if let (Some(states), Some(dynamics), Some((_, dyn_value))) = (&states, &dynamics, values.get("dynamics")) {
        if states.len() != dynamics.len() && !states.is_empty() {
            cx.error_spanned_by(
                dyn_value,
                format!(
                    "`dynamics` has {} expression{} but `state` has {} name{}: give exactly one derivative per state, in the same order",
                    dynamics.len(),
                    if dynamics.len() == 1 { "" } else { "s" },
                    states.len(),
                    if states.len() == 1 { "" } else { "s" }
                ),
            );
        }
    }

    let form = select_form(cx, &values, attr_span, item.as_ref());
    let reference_name = reference_name(cx, &values, states.as_deref(), input.as_ref(), item.as_ref(), form.as_ref());

    let item = item?;
    let (states, input, dynamics, form) = (states?, input?, dynamics?, form?);
    if states.is_empty() {
        if let Some((_, value)) = values.get("state") {
            cx.error_spanned_by(value, "`state` is empty: a system needs at least one state");
        }
        return None;
    }
    let mut symbols = fields(cx, &item, scalar, &states, &input, &form)?;
    if states.len() != dynamics.len() {
        return None;
    }
    let reference = reference_name.map(|name| {
        let values = match &form {
            Form::Manifold { manifold, .. } => crate::lower::reference_order(manifold, &name) + 2,
            Form::Chain { manifold, order, .. } => crate::lower::reference_order(manifold, &name) + order + 1,
            // Theorem 1 uses r_0..r_n (and damping, which does not track, derives nothing).
            Form::StrictFeedback { .. } | Form::Damping { .. } => states.len() + 1,
        };
        for k in 0..values {
            symbols.add(format!("{name}{}", "'".repeat(k)), SymbolKind::Reference(k));
        }
        Reference { name, values }
    });
    let adaptive = crate::designs::adaptive::declare(cx, values.get("unknown"), values.get("adaptation"), &item, scalar, &form, &mut symbols);
    // Field problems (recorded in `cx`) do not stop the caller from also checking the
    // expressions, so one compile shows every problem; it derives nothing while `cx` has errors.
    Some(Model { item, scalar, states, input, dynamics, form, reference, adaptive, symbols })
}

/// The name of `reference = r`, checked: a single name, unlike every state, the input and
/// every field (`None` after recording why not, or without the key, so a bad reference is
/// reported once and not again at every use of its name), with a design that tracks (not
/// damping).
fn reference_name(
    cx: &mut Ctxt,
    values: &Values,
    states: Option<&[Ident]>,
    input: Option<&Ident>,
    item: Option<&ItemStruct>,
    form: Option<&Form>,
) -> Option<Ident> {
    let (key, value) = values.get("reference")?;
    let Some(reference) = single_ident(value) else {
        cx.error_spanned_by(value, "`reference` must be a single name, e.g. `reference = r`: it stands for r(t); write its derivatives in the manifold as `r.dot()`, `r.dot().dot()`, …");
        return None;
    };
    if let Some(s) = states.and_then(|states| states.iter().find(|s| *s == reference)) {
        let mut e = syn::Error::new_spanned(reference, format!("the reference `{reference}` has the same name as state `{s}`: the state is what follows the reference; rename the reference, e.g. `reference = {reference}_ref`"));
        e.combine(syn::Error::new_spanned(s, format!("state `{s}` declared here")));
        cx.push(e);
        return None;
    }
    if input == Some(reference) {
        cx.error_spanned_by(reference, format!("the reference `{reference}` has the same name as the input: rename one of them"));
        return None;
    }
    if let Some(item) = item {
        if let Some(field) = item.fields.iter().filter_map(|f| f.ident.as_ref()).find(|f| *f == reference) {
            let mut e = syn::Error::new_spanned(reference, format!("the reference `{reference}` has the same name as a field of `{}`: in expressions a name must mean one thing; rename the reference or the field", item.ident));
            e.combine(syn::Error::new_spanned(field, format!("field `{field}` declared here")));
            cx.push(e);
            return None;
        }
    }
    if let Some(Form::Damping { .. }) = form {
        // Kept (nothing is derived after an error), so its uses in S are not reported again as
        // unknown names.
        cx.error_spanned_by(key, "the damping design does not track a reference: `reference` works with Theorem 1 (`gains`) and the manifold designs (`manifold`, with a scalar or `[f64; R]` rate); remove it, or design on a manifold");
    }
    Some(reference.clone())
}

type Values = HashMap<&'static str, (Ident, Expr)>;

/// The design the keys select: Theorem 1 (`gains`), the manifold designs (`manifold` + `rate`;
/// a `[f64; R]` rate field selects the chain of relative degree R) or damping (`storage` +
/// `nominal`). `None` after recording why not.
fn select_form(cx: &mut Ctxt, values: &Values, attr_span: Span, item: Option<&ItemStruct>) -> Option<Form> {
    if let Some((storage_key, storage)) = values.get("storage") {
        return damping_form(cx, values, attr_span, storage_key, storage);
    }
    if let Some((nominal_key, _)) = values.get("nominal") {
        cx.error_spanned_by(nominal_key, "`nominal` belongs to the damping design: give it together with `storage = S(x)` (u = u0 − L_gS)");
    }
    let form = match (values.get("gains"), values.get("manifold")) {
        (Some((gk, _)), Some((mk, _))) => {
            let mut e = syn::Error::new_spanned(mk, "`manifold` and `gains` exclude each other: `gains` selects Theorem 1 (strict-feedback form), `manifold` the design on a chosen manifold Φ(x) = 0 with `rate`");
            e.combine(syn::Error::new_spanned(gk, "`gains` given here"));
            cx.push(e);
            None
        }
        (Some((_, value)), None) => {
            if let Some((rk, _)) = values.get("rate") {
                cx.error_spanned_by(rk, "`rate` belongs to the manifold form (`manifold = …`); with `gains` each α_m comes from the gains array");
            }
            match single_ident(value) {
                Some(g) => Some(Form::StrictFeedback { gains: g.clone() }),
                None => {
                    cx.error_spanned_by(value, "`gains` must name a field of type `[f64; n]`, e.g. `gains = alpha`");
                    None
                }
            }
        }
        (None, Some((_, manifold))) => match values.get("rate") {
            None => {
                cx.error_at(attr_span, "missing key `rate`: the manifold form needs `rate = alpha`, naming a scalar field holding α > 0 (Φ' = −(α/2)Φ)");
                None
            }
            Some((_, value)) => match single_ident(value) {
                Some(r) => Some(manifold_or_chain(manifold, r, item)),
                None => {
                    cx.error_spanned_by(value, "`rate` must name a scalar field, e.g. `rate = alpha`");
                    None
                }
            },
        },
        (None, None) => {
            cx.error_at(
                attr_span,
                "missing key `gains`: name the `[f64; n]` field holding α_1..α_n, e.g. `gains = alpha` (or give `manifold = Φ(x)` and `rate` for the manifold design, or `storage = S(x)` and `nominal = u0(x)` for the damping design)",
            );
            None
        }
    };
    form
}

/// `storage = S, nominal = u0`, which no other design key may join.
fn damping_form(cx: &mut Ctxt, values: &Values, attr_span: Span, storage_key: &Ident, storage: &Expr) -> Option<Form> {
    let mut ok = true;
    for other in ["gains", "manifold"] {
        if let Some((key, _)) = values.get(other) {
            let mut e = syn::Error::new_spanned(key, format!("`{other}` and `storage` exclude each other: `storage` selects the damping design u = u0 − L_gS on a storage function S, `{other}` another design"));
            e.combine(syn::Error::new_spanned(storage_key, "`storage` given here"));
            cx.push(e);
            ok = false;
        }
    }
    if let Some((rate_key, _)) = values.get("rate") {
        cx.error_spanned_by(rate_key, "`rate` belongs to the manifold form; the damping design has no rate: its damping term −L_gS is set by S (scale S to change it)");
        ok = false;
    }
    let nominal = match values.get("nominal") {
        Some((_, nominal)) => Some(nominal.clone()),
        None => {
            cx.error_at(attr_span, "missing key `nominal`: the damping design needs `nominal = u0(x)`, the law it adds the damping −L_gS to (`nominal = 0.0` for none)");
            None
        }
    };
    let nominal = nominal.filter(|_| ok)?;
    Some(Form::Damping { storage: storage.clone(), nominal })
}

/// The manifold form for a scalar `rate` field, the chain of relative degree R for a
/// `[f64; R]` one (the field's type is checked in `fields`).
fn manifold_or_chain(manifold: &Expr, rate: &Ident, item: Option<&ItemStruct>) -> Form {
    let rate_ty = item.and_then(|item| item.fields.iter().find(|f| f.ident.as_ref() == Some(rate))).map(|f| &f.ty);
    match rate_ty.map(ungroup_type) {
        Some(Type::Array(array)) => Form::Chain {
            manifold: manifold.clone(),
            rate: rate.clone(),
            rates_ty: Type::Array(array.clone()),
            order: literal_usize(&array.len).unwrap_or(0),
        },
        _ => Form::Manifold { manifold: manifold.clone(), rate: rate.clone() },
    }
}

fn ungroup_type(ty: &Type) -> &Type {
    match ty {
        Type::Group(g) => ungroup_type(&g.elem),
        Type::Paren(p) => ungroup_type(&p.elem),
        other => other,
    }
}

fn describe_item(item: &Item) -> (&'static str, Span) {
    use syn::spanned::Spanned;
    match item {
        Item::Enum(e) => ("an enum", e.enum_token.span),
        Item::Union(u) => ("a union", u.union_token.span),
        Item::Fn(f) => ("a function", f.sig.fn_token.span),
        Item::Impl(i) => ("an impl block", i.impl_token.span),
        Item::Trait(t) => ("a trait", t.trait_token.span),
        other => ("this item", other.span()),
    }
}

/// `expr` without the invisible groups `macro_rules!` wraps `$x:expr` fragments in.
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

fn ident_list(cx: &mut Ctxt, value: &Expr, key: &str, example: &str) -> Option<Vec<Ident>> {
    let Expr::Array(array) = ungroup(value) else {
        cx.error_spanned_by(value, format!("`{key}` must be a list of names, e.g. `{example}`"));
        return None;
    };
    let mut names = Vec::new();
    let mut ok = true;
    for elem in &array.elems {
        match single_ident(elem) {
            Some(i) => names.push(i.clone()),
            None => {
                cx.error_spanned_by(elem, format!("`{key}` entries must be plain names, e.g. `{example}`"));
                ok = false;
            }
        }
    }
    ok.then_some(names)
}

/// Checks the struct and turns its scalar fields into parameter symbols.
fn fields(cx: &mut Ctxt, item: &ItemStruct, scalar: Scalar, states: &[Ident], input: &Ident, form: &Form) -> Option<Symbols> {
    use syn::spanned::Spanned;
    let n = states.len();
    if !item.generics.params.is_empty() || item.generics.where_clause.is_some() {
        cx.error_spanned_by(
            &item.generics,
            "#[pi_system] does not support generic structs: the generated code is straight-line f64 (or f32) arithmetic on concrete fields; remove the generic parameters",
        );
    }
    let named = match &item.fields {
        Fields::Named(named) => named,
        Fields::Unnamed(u) => {
            cx.error_at(u.span(), "#[pi_system] needs a struct with named fields (`struct Plant { m: f64, alpha: [f64; n] }`): expressions refer to parameters by field name");
            return None;
        }
        Fields::Unit => {
            cx.error_spanned_by(&item.ident, "#[pi_system] needs a struct with named fields: at least the gains field, e.g. `struct Plant { alpha: [f64; n] }`");
            return None;
        }
    };

    let mut symbols = Symbols::default();
    for s in states {
        let index = symbols.list.len();
        symbols.add(s.to_string(), SymbolKind::State(index));
    }
    symbols.add(input.to_string(), SymbolKind::Input);

    let mut gains_found = false;
    let mut rate_found = false;
    for field in &named.named {
        let Some(name) = &field.ident else { continue };
        let text = name.to_string();
        if let Some(s) = states.iter().find(|s| *s == name) {
            cx.error_spanned_by(name, format!("field `{name}` has the same name as state `{s}`: in the dynamics a name must mean one thing; rename the field or the state"));
            continue;
        }
        if name == input {
            cx.error_spanned_by(name, format!("field `{name}` has the same name as the input: rename the field or the input"));
            continue;
        }
        match form {
            Form::StrictFeedback { gains } if gains == name => {
                gains_found = true;
                // Not a parameter: using it in an expression gets the non-scalar-field error.
                symbols.other_fields.insert(text.clone(), field.ty.clone());
                if !is_array_of(&field.ty, scalar, n) {
                    cx.error_spanned_by(
                        &field.ty,
                        format!(
                            "the gains field `{name}` must have type `[{}; {n}]` (one gain α_m > 0 per state, n = {n}){}",
                            scalar.name(),
                            other_scalar_hint(&field.ty, scalar)
                        ),
                    );
                }
                continue;
            }
            Form::Manifold { rate, .. } if rate == name => {
                rate_found = true;
                if !is_scalar(&field.ty, scalar) {
                    cx.error_spanned_by(
                        &field.ty,
                        format!(
                            "the rate field `{name}` must have type `{0}` (α > 0 in Φ' = −(α/2)Φ), or `[{0}; R]` for a manifold of relative degree R{1}",
                            scalar.name(),
                            other_scalar_hint(&field.ty, scalar)
                        ),
                    );
                }
                symbols.add(text, SymbolKind::Rate);
                continue;
            }
            Form::Chain { rate, order, .. } if rate == name => {
                rate_found = true;
                // Not a parameter: using it in an expression gets the non-scalar-field error.
                symbols.other_fields.insert(text.clone(), field.ty.clone());
                if *order == 0 || !is_array_of(&field.ty, scalar, *order) {
                    cx.error_spanned_by(
                        &field.ty,
                        format!("the rate field `{name}` must have type `[{0}; R]` with a literal R ≥ 1, one rate α_k > 0 per manifold Ψ_k of the chain (R = the relative degree of Ψ_1), or `{0}` for R = 1", scalar.name()),
                    );
                }
                continue;
            }
            _ => {}
        }
        if is_scalar(&field.ty, scalar) {
            symbols.add(text, SymbolKind::Parameter);
        } else {
            symbols.other_fields.insert(text, field.ty.clone());
        }
    }
    let field_names: Vec<String> = named.named.iter().filter_map(|f| f.ident.as_ref().map(|i| i.to_string())).collect();
    match form {
        Form::StrictFeedback { gains } if !gains_found => cx.error_spanned_by(
            gains,
            format!(
                "`gains = {gains}` names no field of `{}`{}: add a field `{gains}: [{}; {n}]` holding α_1..α_n",
                item.ident,
                suggestion(&gains.to_string(), field_names.iter().map(String::as_str)),
                scalar.name()
            ),
        ),
        Form::Manifold { rate, .. } | Form::Chain { rate, .. } if !rate_found => cx.error_spanned_by(
            rate,
            format!(
                "`rate = {rate}` names no field of `{}`{}: add a field `{rate}: {}` holding α",
                item.ident,
                suggestion(&rate.to_string(), field_names.iter().map(String::as_str)),
                scalar.name()
            ),
        ),
        _ => {}
    }
    let gains = match form {
        Form::StrictFeedback { .. } => n,
        Form::Chain { order, .. } => *order,
        Form::Manifold { .. } | Form::Damping { .. } => 0,
    };
    for m in 0..gains {
        symbols.add(format!("(α_{}/2)", m + 1), SymbolKind::Gain(m));
    }
    Some(symbols)
}

/// For a field written in the other float type: how to switch the whole system to it.
fn other_scalar_hint(ty: &Type, scalar: Scalar) -> &'static str {
    let ty = quote::ToTokens::to_token_stream(ty).to_string();
    match scalar {
        Scalar::F64 if ty.contains("f32") => "; for a single-precision system add `scalar = f32` to the attribute",
        Scalar::F32 if ty.contains("f64") => "; or remove `scalar = f32` for a double-precision system",
        _ => "",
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

/// An integer literal, also inside the invisible groups `macro_rules!` wraps fragments in.
fn literal_usize(expr: &Expr) -> Option<usize> {
    match expr {
        Expr::Lit(syn::ExprLit { lit: syn::Lit::Int(i), .. }) => i.base10_parse().ok(),
        Expr::Group(g) => literal_usize(&g.expr),
        Expr::Paren(p) => literal_usize(&p.expr),
        _ => None,
    }
}
