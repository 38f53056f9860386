//! Phase 2, model: what every design shares — states, inputs, dynamics, scalar, reference and the
//! struct's parameters — validated and kept as the user's syn nodes so every later error can
//! point at the user's token. The design's own keys and fields are checked by the design the
//! keys select: the model consults the registry through [`Designs`] and asks the selected design
//! what it needs through [`Declared`].

use std::collections::HashMap;

use proc_macro2::Span;
use syn::{Expr, Field, Fields, Ident, Item, ItemStruct, Type};

use crate::ctxt::{suggestion, Ctxt};
use crate::parse::AttrArgs;
use crate::symbols::{SymbolKind, Symbols};
use crate::syntax::{describe_item, ident_list, is_type_named, single_ident, ungroup};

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

    /// Whether `ty` is this scalar type.
    pub fn is(self, ty: &Type) -> bool {
        is_type_named(ty, self.name())
    }

    /// For a field written in the other float type: how to switch the whole system to it.
    pub fn other_scalar_hint(self, ty: &Type) -> &'static str {
        let ty = quote::ToTokens::to_token_stream(ty).to_string();
        match self {
            Scalar::F64 if ty.contains("f32") => "; for a single-precision system add `scalar = f32` to the attribute",
            Scalar::F32 if ty.contains("f64") => "; or remove `scalar = f32` for a double-precision system",
            _ => "",
        }
    }
}

/// The keys every design reads.
pub const SHARED_KEYS: [&str; 5] = ["state", "input", "dynamics", "scalar", "reference"];

/// The attribute's entries by key, each key given at most once: the key as written (for spans)
/// and its value.
pub type Keys = HashMap<&'static str, (Ident, Expr)>;

/// What the model asks of the design the keys selected (each design answers in its
/// `declaration.rs`; `designs::Design` extends this trait).
pub trait Declared {
    /// The struct fields this design reads besides the parameters (its gains, its rate).
    fn fields(&self) -> Vec<&Ident> {
        Vec::new()
    }
    /// Checks the type of `field`, one of [`Declared::fields`], and records its symbols.
    fn check_field(&self, _cx: &mut Ctxt, _field: &Field, _scalar: Scalar, _n: usize, _symbols: &mut Symbols) {}
    /// The error when `name`, one of [`Declared::fields`], names no field of `item`;
    /// `suggestion` is the ` (did you mean …?)` for the closest field name, or empty.
    fn missing_field(&self, _name: &Ident, _item: &ItemStruct, _scalar: Scalar, _n: usize, _suggestion: &str) -> String {
        String::new()
    }
    /// The array field [`SymbolKind::Gain`] symbols index and how many gains there are.
    fn gains(&self, _n: usize) -> Option<(&Ident, usize)> {
        None
    }
    /// K, the number of reference values r_0..r_{K−1} the tracking law needs for `reference = r`:
    /// j + R + 1 for j the highest `.dot()` order the design writes and R the relative degree it
    /// assigns.
    fn reference_values(&self, reference: &Ident, n: usize) -> usize;
    /// Symbols of the design's own that no field declares, added after the gains.
    fn add_symbols(&self, _symbols: &mut Symbols, _n: usize) {}
    /// Why `reference` is refused, for a design that does not track.
    fn refuses_reference(&self) -> Option<&'static str> {
        None
    }
}

/// The registry of designs, as the model consults it (`designs::Registry`).
pub trait Designs {
    /// What declaring a design gives: the design behind [`Declared`].
    type Design: Declared + ?Sized;
    /// Every design's own keys, without repeats.
    fn keys(&self) -> Vec<&'static str>;
    /// Whether the design the keys select takes a list of inputs `input = [u1, …, um]`.
    fn several_inputs(&self, keys: &Keys, item: Option<&ItemStruct>) -> bool;
    /// The design the keys select, with its own keys checked; `None` after recording why not.
    fn declare(&self, cx: &mut Ctxt, keys: &Keys, item: Option<&ItemStruct>) -> Option<Box<Self::Design>>;
}

/// The `reference = r` of a tracking controller (docs/method.md §4).
pub struct Reference {
    pub name: Ident,
    /// K, the number of reference values r_0..r_{K−1} the tracking law needs
    /// ([`Declared::reference_values`]).
    pub values: usize,
}

/// The validated model of one `#[pi_system]` item.
pub struct Model {
    pub item: ItemStruct,
    pub scalar: Scalar,
    pub states: Vec<Ident>,
    /// The inputs in order: one for `input = u`, m for `input = [u1, …, um]`.
    pub inputs: Vec<Ident>,
    pub dynamics: Vec<Expr>,
    /// The reference to track, if any: then the law is derived as a tracking law too. With
    /// `reference = [r1, …, rL]` (designs with several inputs) the first of [`Model::references`].
    pub reference: Option<Reference>,
    /// Every reference signal, in order (`reference = [r1, …, rL]`; at most one otherwise).
    pub references: Vec<Reference>,
    /// Whether generated code takes the inputs as `u: &[_; M]` and the references as
    /// `r: &[[_; K]; L]`: the design takes several inputs ([`Designs::several_inputs`]).
    pub vector_input: bool,
    pub symbols: Symbols,
    /// The array field the [`SymbolKind::Gain`] symbols index ([`Declared::gains`]).
    gains_field: Option<Ident>,
}

impl Model {
    pub fn n(&self) -> usize {
        self.states.len()
    }

    /// Whether generated code takes `u: &[_; M]` and `r: &[[_; K]; L]`.
    pub fn vector_input(&self) -> bool {
        self.vector_input
    }

    /// The input of a single-input design (the first of several).
    pub fn input(&self) -> &Ident {
        &self.inputs[0]
    }

    /// The array field the [`SymbolKind::Gain`] symbols index: `gains` of Theorem 1, or `rate`
    /// of the chain design.
    pub fn gains_field(&self) -> Option<&Ident> {
        self.gains_field.as_ref()
    }
}

/// Builds and validates the model and declares the design the keys select from `designs`.
/// Returns `None` when errors were recorded in `cx`.
pub fn build<D: Designs>(cx: &mut Ctxt, args: AttrArgs, item: Item, designs: &D) -> Option<(Model, Box<D::Design>)> {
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

    let values = keys(cx, args, designs);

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
        distinct(cx, states, "state name", "each state needs its own name");
    }
    let several_inputs = designs.several_inputs(&values, item.as_ref());
    let inputs = values.get("input").and_then(|(_, value)| inputs(cx, value, several_inputs));
    if let (Some(states), Some(inputs)) = (&states, &inputs) {
        for input in inputs {
            if let Some(s) = states.iter().find(|s| *s == input) {
                cx.error_spanned_by(input, format!("the input `{input}` has the same name as state `{s}`: rename one of them"));
            }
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

    let design = designs.declare(cx, &values, item.as_ref());
    let reference_names = reference_names(cx, &values, states.as_deref(), inputs.as_deref(), item.as_ref(), design.as_deref(), several_inputs);

    let item = item?;
    let (states, inputs, dynamics, design) = (states?, inputs?, dynamics?, design?);
    if states.is_empty() {
        if let Some((_, value)) = values.get("state") {
            cx.error_spanned_by(value, "`state` is empty: a system needs at least one state");
        }
        return None;
    }
    let mut symbols = fields(cx, &item, scalar, &states, &inputs, &*design)?;
    if states.len() != dynamics.len() {
        return None;
    }
    let references: Vec<Reference> = reference_names
        .into_iter()
        .enumerate()
        .map(|(l, name)| {
            let values = design.reference_values(&name, states.len());
            for k in 0..values {
                symbols.add(format!("{name}{}", "'".repeat(k)), SymbolKind::Reference(l, k));
            }
            Reference { name, values }
        })
        .collect();
    let reference = references.first().map(|r| Reference { name: r.name.clone(), values: r.values });
    let gains_field = design.gains(states.len()).map(|(field, _)| field.clone());
    // Field problems (recorded in `cx`) do not stop the caller from also checking the
    // expressions, so one compile shows every problem; it derives nothing while `cx` has errors.
    Some((Model { item, scalar, states, inputs, dynamics, reference, references, vector_input: several_inputs, symbols, gains_field }, design))
}

/// The entries by key, each at most once and all known: the shared keys and every design's.
fn keys<D: Designs>(cx: &mut Ctxt, args: AttrArgs, designs: &D) -> Keys {
    let known: Vec<&'static str> = SHARED_KEYS.into_iter().chain(designs.keys()).collect();
    let mut values = Keys::new();
    for entry in args.entries {
        let name = entry.key.to_string();
        let Some(key) = known.iter().copied().find(|k| *k == name) else {
            cx.error_spanned_by(
                &entry.key,
                format!(
                    "unknown key `{name}`{}; the keys are: {}",
                    suggestion(&name, known.iter().copied()),
                    known.join(", ")
                ),
            );
            continue;
        };
        if let Some((first, _)) = values.get(key) {
            cx.error_with_other(&entry.key, format!("duplicate key `{key}`: give it once"), first, format!("`{key}` first given here"));
            continue;
        }
        values.insert(key, (entry.key, entry.value));
    }
    values
}

/// An error at every repeated name of `names`, pointing back at its first use.
fn distinct(cx: &mut Ctxt, names: &[Ident], what: &str, why: &str) {
    let mut seen: HashMap<String, &Ident> = HashMap::new();
    for s in names {
        if let Some(first) = seen.insert(s.to_string(), s) {
            cx.error_with_other(s, format!("duplicate {what} `{s}`: {why}"), first, format!("`{s}` first declared here"));
        }
    }
}

/// `input = u`, or `input = [u1, …, um]` for a design that takes several inputs.
fn inputs(cx: &mut Ctxt, value: &Expr, several: bool) -> Option<Vec<Ident>> {
    if let Some(i) = single_ident(value) {
        return Some(vec![i.clone()]);
    }
    if several && matches!(ungroup(value), Expr::Array(_)) {
        let inputs = ident_list(cx, value, "input", "input = [u1, u2]")?;
        if inputs.is_empty() {
            cx.error_spanned_by(value, "`input` is empty: a system needs at least one input");
            return None;
        }
        distinct(cx, &inputs, "input name", "each input needs its own name");
        return Some(inputs);
    }
    if matches!(ungroup(value), Expr::Array(_)) {
        cx.error_spanned_by(value, "this design has one input, so `input` must be a single name, e.g. `input = u`; several inputs take one manifold per input: `manifold = [Φ_1, …, Φ_m]` with `rate` (docs/method.md §8)");
        return None;
    }
    cx.error_spanned_by(value, "`input` must be a single name, e.g. `input = u`");
    None
}

/// The names of `reference = r` (or, for a design with several inputs, `reference = [r1, …]`),
/// each checked by [`reference_name`].
fn reference_names(
    cx: &mut Ctxt,
    values: &Keys,
    states: Option<&[Ident]>,
    inputs: Option<&[Ident]>,
    item: Option<&ItemStruct>,
    design: Option<&(impl Declared + ?Sized)>,
    several: bool,
) -> Vec<Ident> {
    let Some((key, value)) = values.get("reference") else { return Vec::new() };
    if several && matches!(ungroup(value), Expr::Array(_)) {
        let names = ident_list(cx, value, "reference", "reference = [r1, r2]").unwrap_or_default();
        distinct(cx, &names, "reference name", "each reference needs its own name");
        return names.iter().filter_map(|r| reference_name(cx, key, r, states, inputs, item, design)).collect();
    }
    let Some(reference) = single_ident(value) else {
        cx.error_spanned_by(value, "`reference` must be a single name, e.g. `reference = r`: it stands for r(t); write its derivatives in the manifold as `r.dot()`, `r.dot().dot()`, …");
        return Vec::new();
    };
    reference_name(cx, key, reference, states, inputs, item, design).into_iter().collect()
}

/// The reference `reference`, checked: unlike every state, the input and every field (`None`
/// after recording why not, so a bad reference is reported once and not again at every use of
/// its name), with a design that tracks.
fn reference_name(
    cx: &mut Ctxt,
    key: &Ident,
    reference: &Ident,
    states: Option<&[Ident]>,
    inputs: Option<&[Ident]>,
    item: Option<&ItemStruct>,
    design: Option<&(impl Declared + ?Sized)>,
) -> Option<Ident> {
    // One error, at the reference: where the other name is declared is said in its text.
    if let Some(states) = states {
        if let Some(position) = states.iter().position(|s| s == reference) {
            let listed: Vec<String> = states.iter().map(ToString::to_string).collect();
            cx.error_spanned_by(reference, format!("the reference `{reference}` has the same name as state `{reference}` (state {} of `state = [{}]`): the state is what follows the reference; rename the reference, e.g. `reference = {reference}_ref`", position + 1, listed.join(", ")));
            return None;
        }
    }
    if inputs.is_some_and(|inputs| inputs.contains(reference)) {
        cx.error_spanned_by(reference, format!("the reference `{reference}` has the same name as the input: rename one of them"));
        return None;
    }
    if let Some(item) = item {
        if let Some(field) = item.fields.iter().find(|f| f.ident.as_ref() == Some(reference)) {
            let ty = quote::ToTokens::to_token_stream(&field.ty).to_string().replace(' ', "");
            cx.error_spanned_by(reference, format!("the reference `{reference}` has the same name as the field `{reference}: {ty}` of `{}`: in expressions a name must mean one thing; rename the reference or the field", item.ident));
            return None;
        }
    }
    if let Some(why) = design.and_then(|d| d.refuses_reference()) {
        // Kept (nothing is derived after an error), so its uses in expressions are not reported
        // again as unknown names.
        cx.error_spanned_by(key, why);
    }
    Some(reference.clone())
}

/// Checks the struct and turns its scalar fields into parameter symbols; the design checks
/// its own fields ([`Declared::fields`]).
fn fields(cx: &mut Ctxt, item: &ItemStruct, scalar: Scalar, states: &[Ident], inputs: &[Ident], design: &(impl Declared + ?Sized)) -> Option<Symbols> {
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
    for (j, input) in inputs.iter().enumerate() {
        symbols.add(input.to_string(), SymbolKind::Input(j));
    }

    let own = design.fields();
    let mut found = vec![false; own.len()];
    for field in &named.named {
        let Some(name) = &field.ident else { continue };
        let text = name.to_string();
        if let Some(s) = states.iter().find(|s| *s == name) {
            cx.error_spanned_by(name, format!("field `{name}` has the same name as state `{s}`: in the dynamics a name must mean one thing; rename the field or the state"));
            continue;
        }
        if inputs.contains(name) {
            cx.error_spanned_by(name, format!("field `{name}` has the same name as the input: rename the field or the input"));
            continue;
        }
        if let Some(k) = own.iter().position(|o| *o == name) {
            found[k] = true;
            design.check_field(cx, field, scalar, n, &mut symbols);
            continue;
        }
        if scalar.is(&field.ty) {
            symbols.add(text, SymbolKind::Parameter);
        } else {
            symbols.other_fields.insert(text, field.ty.clone());
        }
    }
    let field_names: Vec<String> = named.named.iter().filter_map(|f| f.ident.as_ref().map(|i| i.to_string())).collect();
    for (own, _) in own.iter().zip(&found).filter(|(_, found)| !**found) {
        let suggestion = suggestion(&own.to_string(), field_names.iter().map(String::as_str));
        cx.error_spanned_by(own, design.missing_field(own, item, scalar, n, &suggestion));
    }
    if let Some((_, gains)) = design.gains(n) {
        for m in 0..gains {
            symbols.add(format!("(α_{}/2)", m + 1), SymbolKind::Gain(m));
        }
    }
    design.add_symbols(&mut symbols, n);
    Some(symbols)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    /// A design that takes several inputs and a key of its own, declared outside this module
    /// the way a design folder declares one.
    struct ManyInputs;
    /// Reads two fields of its own, `gamma` and `alpha`.
    struct Declaration {
        fields: [Ident; 2],
    }

    impl Declared for Declaration {
        fn fields(&self) -> Vec<&Ident> {
            self.fields.iter().collect()
        }
        fn check_field(&self, _cx: &mut Ctxt, field: &Field, _scalar: Scalar, _n: usize, symbols: &mut Symbols) {
            symbols.other_fields.insert(field.ident.as_ref().unwrap().to_string(), field.ty.clone());
        }
        fn missing_field(&self, name: &Ident, _item: &ItemStruct, _scalar: Scalar, _n: usize, _suggestion: &str) -> String {
            format!("no field `{name}`")
        }
        fn reference_values(&self, _reference: &Ident, n: usize) -> usize {
            n + 1
        }
    }

    impl Designs for ManyInputs {
        type Design = Declaration;
        fn keys(&self) -> Vec<&'static str> {
            vec!["extra"]
        }
        fn several_inputs(&self, keys: &Keys, _item: Option<&ItemStruct>) -> bool {
            keys.contains_key("extra")
        }
        fn declare(&self, _cx: &mut Ctxt, keys: &Keys, _item: Option<&ItemStruct>) -> Option<Box<Declaration>> {
            let fields = [Ident::new("gamma", Span::call_site()), Ident::new("alpha", Span::call_site())];
            keys.contains_key("extra").then_some(Box::new(Declaration { fields }))
        }
    }

    fn build_with(attr: proc_macro2::TokenStream) -> (Option<Model>, syn::Result<()>) {
        build_with_item(attr, syn::parse_quote!(struct P { k: f64, gamma: [f64; 2], alpha: [f64; 2] }))
    }

    fn build_with_item(attr: proc_macro2::TokenStream, item: Item) -> (Option<Model>, syn::Result<()>) {
        let mut cx = Ctxt::new();
        let args = crate::parse::attr_args(attr).unwrap();
        let model = build(&mut cx, args, item, &ManyInputs).map(|(model, _)| model);
        (model, cx.check())
    }

    #[test]
    fn a_design_that_takes_several_inputs_gets_them_in_order() {
        let (model, errors) = build_with(quote!(state = [x1, x2], input = [u1, u2], extra = 1, dynamics = [u1, u2]));
        assert!(errors.is_ok());
        let model = model.unwrap();
        let inputs: Vec<String> = model.inputs.iter().map(ToString::to_string).collect();
        assert_eq!(inputs, ["u1", "u2"]);
        let kinds: Vec<SymbolKind> = ["u1", "u2"].iter().map(|u| model.symbols.get(model.symbols.lookup(u).unwrap()).kind.clone()).collect();
        assert_eq!(kinds, [SymbolKind::Input(0), SymbolKind::Input(1)]);
    }

    #[test]
    fn a_single_input_design_refuses_a_list_of_inputs() {
        let (model, errors) = build_with(quote!(state = [x1], input = [u1, u2], dynamics = [u1]));
        assert!(model.is_none());
        let message = errors.unwrap_err().to_string();
        assert!(message.contains("`input` must be a single name, e.g. `input = u`"), "{message}");
    }

    #[test]
    fn repeated_inputs_are_reported() {
        let (_, errors) = build_with(quote!(state = [x1], input = [u1, u1], extra = 1, dynamics = [u1]));
        let message = errors.unwrap_err().to_string();
        assert!(message.contains("duplicate input name `u1`"), "{message}");
    }

    #[test]
    fn every_field_a_design_reads_is_checked_and_missing_ones_reported() {
        let (model, errors) = build_with(quote!(state = [x1], input = [u1, u2], extra = 1, dynamics = [u1]));
        assert!(errors.is_ok());
        let model = model.unwrap();
        assert!(model.symbols.other_fields.contains_key("gamma") && model.symbols.other_fields.contains_key("alpha"));
        assert!(model.symbols.lookup("k").is_some());

        let (_, errors) = build_with_item(quote!(state = [x1], input = u, extra = 1, dynamics = [u]), syn::parse_quote!(struct P { k: f64 }));
        let messages: Vec<String> = errors.unwrap_err().into_iter().map(|e| e.to_string()).collect();
        assert_eq!(messages, ["no field `gamma`", "no field `alpha`"]);
    }
}
