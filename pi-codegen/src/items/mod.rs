//! Phase 6b, emission of items: what every design's items go through. Each design (in
//! `designs`) builds its [`Common`] methods and its own methods, documented with the derived
//! laws so `cargo doc` shows users what their controller is, and hands them to [`assemble`].

pub mod law;

mod tracking;

pub use tracking::{track_items, Track};

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::dag::{Graph, NodeId};
use crate::emit::straight_line;
use crate::model::{Model, Scalar};
use crate::pretty::formula;

/// The generated items of one system.
pub struct Emitted {
    pub tokens: TokenStream,
    /// Operations in the body of `control`.
    pub control_ops: usize,
    /// Operations in the body of the staged law's `control`.
    pub staged_ops: usize,
    /// The tracking law, for a system with a reference.
    pub tracking: Option<Tracked>,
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

/// Bodies and docs of the methods every design generates.
pub struct Common {
    pub dynamics_doc: String,
    pub dynamics_body: TokenStream,
    pub control_doc: String,
    pub control_body: TokenStream,
    pub try_control_doc: &'static str,
    pub try_control_body: TokenStream,
    /// The staged law (`law()` and `<Name>Law`), from [`law::law`].
    pub law: law::Law,
}

/// The generated items of a design: one inherent impl with the common methods and the design's
/// own `methods`, and — for f64, since the runtime traits are f64 — the `Plant` and `Controller`
/// impls and the design's trait impl `design_trait`. An f32 system is used through its
/// inherent methods.
pub fn assemble(model: &Model, common: Common, methods: TokenStream, design_trait: TokenStream, control_ops: usize) -> Emitted {
    let name = &model.item.ident;
    let staged_ops = common.law.control_ops;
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
    let traits = match model.scalar {
        Scalar::F32 => quote!(),
        Scalar::F64 => {
            let plant_and_controller = plant_and_controller(model);
            quote!(#plant_and_controller #design_trait)
        }
    };
    Emitted { tokens: quote!(#inherent #traits), control_ops, staged_ops, tracking: None }
}

/// `STATE_DIM`, `dynamics`, `control` and `try_control`, inside the inherent impl.
fn common_methods(model: &Model, common: Common) -> TokenStream {
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    let Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc, try_control_body, .. } = common;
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
    }
}

/// The `Plant` and `Controller` impls (f64 only: the runtime traits are f64).
fn plant_and_controller(model: &Model) -> TokenStream {
    let name = &model.item.ident;
    let n = Literal::usize_unsuffixed(model.n());
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::Plant<#n> for #name {
            #[inline]
            fn dynamics(&self, x: &[f64; #n], u: f64) -> [f64; #n] { #name::dynamics(self, x, u) }
        }
        #[automatically_derived]
        impl ::pi_runtime::Controller<#n> for #name {
            #[inline]
            fn control(&self, x: &[f64; #n]) -> f64 { #name::control(self, x) }
            #[inline]
            fn try_control(&self, x: &[f64; #n]) -> ::core::result::Result<f64, ::pi_runtime::ControlError> { #name::try_control(self, x) }
        }
    }
}
