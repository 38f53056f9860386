//! Phase 6b, emission of items: what every design's items go through. Each design (in
//! `designs`) builds its [`Common`] methods and its own methods, documented with the derived
//! laws so `cargo doc` shows users what their controller is, and hands them to [`assemble`].

pub mod law;

mod tracking;

pub use tracking::{track_items, Track};

use proc_macro2::{Literal, TokenStream};
use quote::quote;
use syn::Ident;

use crate::dag::{Graph, NodeId};
use crate::derivation::Written;
use crate::emit::straight_line;
use crate::model::Model;
use crate::pretty::formula;

/// The generated items of one system.
pub struct Emitted {
    pub tokens: TokenStream,
    /// Operations in the body of `control`.
    pub control_ops: usize,
    /// What `derivation()` and `derivation_latex()` return.
    pub derivation: Written,
    /// Operations in the body of the staged law's `control`.
    pub staged_ops: usize,
    /// Operations in the body of the staged law's `track`, for a system with a reference.
    pub staged_track_ops: Option<usize>,
    /// The tracking law, for a system with a reference.
    pub tracking: Option<Tracked>,
    /// u_1..u_m of a several-input design (empty for one input: `Designed::control`).
    pub controls: Vec<NodeId>,
}

/// The tracking law a design emitted as `track`.
pub struct Tracked {
    /// u(x, r) in the DAG.
    pub law: NodeId,
    /// Operations in the body of `track`.
    pub ops: usize,
}

pub fn body(statements: &[TokenStream], value: TokenStream) -> TokenStream {
    quote!({ #(#statements)* #value })
}

/// `dynamics` of an input-affine design: its doc (every equation as written) and body.
pub fn affine_dynamics(g: &Graph, model: &Model, omega: &[NodeId]) -> (String, TokenStream) {
    let (stmts, values, _) = straight_line(g, model, omega);
    let mut doc = String::from("The plant's dynamics as written, `x' = f(x) + g(x)·u`:\n\n");
    for (state, &o) in model.states.iter().zip(omega) {
        doc.push_str(&format!("- `{state}' = {}`\n", formula(g, &model.symbols, o)));
    }
    (doc, body(&stmts, quote!([#(#values),*])))
}

/// The body computing one value, and its operation count.
pub fn value_body(g: &Graph, model: &Model, root: NodeId) -> (TokenStream, usize) {
    let (stmts, values, ops) = straight_line(g, model, &[root]);
    (body(&stmts, values[0].clone()), ops)
}

/// `try_control`'s first step: an error for the first non-finite state component.
pub fn state_checks(n: usize) -> TokenStream {
    let checks = (0..n).map(|i| {
        let i = Literal::usize_unsuffixed(i);
        quote! {
            if !x[#i].is_finite() {
                return ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteState { index: #i });
            }
        }
    });
    quote!(#(#checks)*)
}

/// `try_control`'s gain check: an error for the first gain (or rate) `self.<field>[m]` (or the
/// scalar `self.<field>`, for `len = None`) that is not > 0 and finite — NaN included, hence
/// `!(α > 0)`: with α ≤ 0 the assigned eigenvalue −α/2 is not stable.
pub fn gain_checks(field: &Ident, len: Option<usize>) -> TokenStream {
    let gains: Vec<(usize, TokenStream)> = match len {
        Some(len) => (0..len)
            .map(|m| {
                let i = Literal::usize_unsuffixed(m);
                (m, quote!(self.#field[#i]))
            })
            .collect(),
        None => vec![(0, quote!(self.#field))],
    };
    let checks = gains.into_iter().map(|(m, gain)| {
        let index = Literal::usize_unsuffixed(m);
        quote! {
            if !(#gain > 0.0 && #gain.is_finite()) {
                return ::core::result::Result::Err(::pi_runtime::ControlError::NonPositiveGain { index: #index, value: #gain as f64 });
            }
        }
    });
    quote!(#(#checks)*)
}

/// Bodies and docs of the methods every design generates.
pub struct Common {
    pub dynamics_doc: String,
    pub dynamics_body: TokenStream,
    pub control_doc: String,
    pub control_body: TokenStream,
    pub try_control_doc: &'static str,
    pub try_control_body: TokenStream,
    /// The design's named steps written out (`derivation::write`), for `derivation()`.
    pub derivation: Written,
    /// The staged law (`law()` and `<Name>Law`), from [`law::law`].
    pub law: law::Law,
}

/// The generated items of a design: one inherent impl with the common methods and the design's
/// own `methods`, the `Plant` and `Controller` impls and the design's trait impl `design_trait`,
/// all at the system's scalar (`Plant<N, f32>` for `scalar = f32`; `Plant<N, f64>` is `Plant<N>`).
pub fn assemble(model: &Model, common: Common, methods: TokenStream, design_trait: TokenStream, control_ops: usize) -> Emitted {
    let name = &model.item.ident;
    let derivation = common.derivation.clone();
    let (staged_ops, staged_track_ops) = (common.law.control_ops, common.law.track_ops);
    let (law_method, law_items) = (common.law.method.clone(), common.law.items.clone());
    let common = common_methods(model, common);
    let inherent = quote! {
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl #name {
            #common
            #law_method
            #methods
        }
        #law_items
    };
    let plant_and_controller = plant_and_controller(model);
    let traits = quote!(#plant_and_controller #design_trait);
    Emitted { tokens: quote!(#inherent #traits), control_ops, staged_ops, staged_track_ops, derivation, tracking: None, controls: Vec::new() }
}

/// `STATE_DIM`, `dynamics`, `control` and `try_control`, inside the inherent impl.
fn common_methods(model: &Model, common: Common) -> TokenStream {
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    let Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc, try_control_body, derivation, .. } =
        common;
    let (derivation_doc, latex_doc) = derivation_docs(&derivation);
    let Written { text, latex } = derivation;
    quote! {
        /// The number of states n.
        pub const STATE_DIM: usize = #n;

        #[doc = #dynamics_doc]
        #[inline]
        pub fn dynamics(&self, x: &[#s; #n], u: #s) -> [#s; #n] #dynamics_body

        #[doc = #control_doc]
        #[inline]
        pub fn control(&self, x: &[#s; #n]) -> #s #control_body

        #[doc = #try_control_doc]
        #[inline]
        pub fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_control_body

        #[doc = #derivation_doc]
        pub fn derivation() -> &'static str {
            #text
        }

        #[doc = #latex_doc]
        pub fn derivation_latex() -> &'static str {
            #latex
        }
    }
}

/// A derivation this long or shorter is also shown on the doc page of `derivation()`.
const DERIVATION_SHOWN_IN_DOCS: usize = 4000;

/// The doc comments of `derivation()` and `derivation_latex()`.
pub(crate) fn derivation_docs(derivation: &Written) -> (String, String) {
    let mut text = String::from(
        "The whole derivation of [`control`](Self::control), untruncated, as plain text: the design's \
         steps in order, one `name = formula` each, every name defined before it is used. `w_k` names \
         a sub-expression several steps share (written once instead of expanded); a line starting \
         with `+` or `−` continues a long sum. The same as LaTeX: \
         [`derivation_latex`](Self::derivation_latex).",
    );
    if derivation.text.len() <= DERIVATION_SHOWN_IN_DOCS {
        text.push_str("\n\n```text\n");
        text.push_str(&derivation.text);
        text.push_str("```");
    } else {
        let lines = derivation.text.lines().count();
        text.push_str(&format!("\n\nIt has {lines} lines ({} bytes): print it.", derivation.text.len()));
    }
    let mut latex = String::from(
        "The same derivation as [`derivation`](Self::derivation), as LaTeX for the body of a document \
         that loads `amsmath`: each heading a paragraph, each group of definitions an `align*` block.",
    );
    if derivation.latex.len() <= DERIVATION_SHOWN_IN_DOCS {
        latex.push_str("\n\n```latex\n");
        latex.push_str(&derivation.latex);
        latex.push_str("```");
    }
    (text, latex)
}

/// The `Plant` and `Controller` impls, at the system's scalar.
fn plant_and_controller(model: &Model) -> TokenStream {
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::Plant<#n, #s> for #name {
            #[inline]
            fn dynamics(&self, x: &[#s; #n], u: #s) -> [#s; #n] { #name::dynamics(self, x, u) }
        }
        #[automatically_derived]
        impl ::pi_runtime::Controller<#n, #s> for #name {
            #[inline]
            fn control(&self, x: &[#s; #n]) -> #s { #name::control(self, x) }
            #[inline]
            fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> { #name::try_control(self, x) }
        }
    }
}
