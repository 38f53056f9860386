//! The methods and trait impls of a chain-design system, with doc comments showing every Ψ_k,
//! L_fΨ_R, L_gΨ_R and u.

use proc_macro2::{Literal, TokenStream};
use quote::quote;
use syn::Ident;

use super::law::{ChainLaw, ChainLaws};
use crate::dag::Graph;
use crate::derivation::write;
use crate::designs::manifold::items::{manifold_system_impl, metric_body, try_control_body};
use crate::emit::{literal, straight_line};
use crate::items::law::{law as staged_law, Singular, TrackLaw};
use crate::items::{
    affine_dynamics, assemble, body, gain_checks, track_items, value_body, Common, Emitted, Track, Tracked,
};
use crate::model::Model;
use crate::pretty::formula;

const TRY_CONTROL_DOC: &str = "The chain's law, checked: an error for a rate α_k that is not > 0 (`ControlError::NonPositiveGain`), for a non-finite state, for |L_gΨ_R(x)| below [`pi_runtime::SINGULARITY_TOLERANCE`] (`ControlError::SingularManifoldGain`), or for a non-finite result.";

const TRY_TRACK_DOC: &str = "The chain's tracking law, checked: an error for a rate α_k that is not > 0 (`ControlError::NonPositiveGain`), for a non-finite state, for |L_gΨ_R(x, r)| below [`pi_runtime::SINGULARITY_TOLERANCE`] (`ControlError::SingularManifoldGain`), or for a non-finite result (e.g. a non-finite reference value).";

pub fn chain(g: &Graph, model: &Model, rate: &Ident, laws: &ChainLaws) -> Emitted {
    let law = &laws.regulation;
    let n = model.n();
    let r = law.psi.len();
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let r_lit = Literal::usize_unsuffixed(r);
    let symbols = &model.symbols;
    let show = |id| formula(g, symbols, id);
    let rate_checks = gain_checks(rate, Some(r));

    let (dynamics_doc, dynamics_body) = affine_dynamics(g, model, &law.omega);

    let (control_body, control_ops) = value_body(g, model, law.control);
    let chain_doc = chain_doc(g, model, law);
    let mut control_doc = format!(
        "Recursive P&I on the manifold Ψ_1(x) = 0 of relative degree R = {r} (docs/method.md §5), derived \
         symbolically at compile time: `Ψ_(k+1) = L_fΨ_k + (α_k/2)·Ψ_k` for k < R, and the input \
         assigns the last one:\n\n{chain_doc}- `L_fΨ_{r} = {}`\n- `L_gΨ_{r} = {}`\n\
         - `u = −(L_fΨ_{r} + (α_{r}/2)·Ψ_{r})/L_gΨ_{r} = {}`\n\n\
         with α_k = `self.{rate}[k−1]`. Under this law Ψ' = AΨ exactly, A = \
         [`manifold_matrix`](Self::manifold_matrix) (diagonal −α_k/2, superdiagonal 1), so every Ψ_k \
         decays; what happens on Ψ = 0 (the n − R residual dynamics) is the designer's choice of Ψ_1. \
         Straight-line code, {control_ops} arithmetic operations. Where L_gΨ_{r}(x) vanishes the value \
         is not finite: use [`try_control`](Self::try_control) to get an error instead.",
        show(law.lie_f),
        show(law.lie_g),
        show(law.control)
    );
    if let Some(reference) = &model.reference {
        control_doc.push_str(&format!(
            "\n\nThis system also tracks `reference = {}`: this regulation law is derived on Ψ_1 at r = 0 (`Ψ_1(x) = Ψ_1(x, 0)` above); see [`track`](Self::track).",
            reference.name
        ));
    }
    let try_control_body = try_control_body(g, model, &rate_checks, law.lie_g, law.control);

    let (stmts, values, _) = straight_line(g, model, &law.psi);
    let manifolds_body = body(&stmts, quote!([#(#values),*]));
    let (stmts, values, _) = straight_line(g, model, &law.psi[..1]);
    let manifold_body = body(&stmts, values[0].clone());
    let (stmts, values, _) = straight_line(g, model, &law.psi[r - 1..]);
    let output_body = body(&stmts, values[0].clone());
    let (stmts, values, _) = straight_line(g, model, &law.gradient);
    let gradient_body = body(&stmts, quote!([#(#values),*]));
    let (storage_body, _) = value_body(g, model, law.storage);
    let metric_body = metric_body(model);

    // A: diagonal −α_k/2, superdiagonal 1.
    let (stmts, values, _) = straight_line(g, model, &law.diagonal);
    let zero = literal(model.scalar, 0.0);
    let one = literal(model.scalar, 1.0);
    let diagonal = values.iter().enumerate().map(|(k, v)| {
        let k = Literal::usize_unsuffixed(k);
        quote!(a[#k][#k] = #v;)
    });
    let superdiagonal = (0..r - 1).map(|k| {
        let (row, column) = (Literal::usize_unsuffixed(k), Literal::usize_unsuffixed(k + 1));
        quote!(a[#row][#column] = #one;)
    });
    let matrix_body = quote!({
        #(#stmts)*
        let mut a: [[#s; #r_lit]; #r_lit] = [[#zero; #r_lit]; #r_lit];
        #(#diagonal)*
        #(#superdiagonal)*
        a
    });

    let manifolds_doc = format!("The chain `[Ψ_1(x), …, Ψ_{r}(x)]`:\n\n{chain_doc}");
    let manifold_doc = format!("The designer's manifold function `Ψ_1(x) = {}`.", show(law.psi[0]));
    let last = format!("Ψ_{r}");
    let gradient_doc = format!("∇{last}(x), derived symbolically: the gradient of the step the input acts on.");
    let metric_doc = format!("The rank-one pseudo-Riemannian metric R(x) = ∇{last}(x)ᵀ ∇{last}(x) of the last step.");
    let output_doc = format!("The passive output of the last step, y = `{last}(x) = {}`.", show(law.psi[r - 1]));
    let storage_doc = format!("The storage function of the last step, S(x) = ½ {last}(x)²; under `control`, S' = −α_{r} S.");
    let derivation = write(g, symbols, &super::steps::steps(model, &rate.to_string(), laws));
    let values = model.reference.as_ref().map_or(1, |r| r.values);
    let singular = |lie_g| vec![(lie_g, Singular::ManifoldGain)];
    let track = laws.tracking.as_ref().map(|t| TrackLaw { control: t.control, singular: singular(t.lie_g), values });
    let staged = staged_law(g, model, law.control, &[(law.lie_g, Singular::ManifoldGain)], &rate_checks, track);
    let common = Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc: TRY_CONTROL_DOC, try_control_body, derivation, law: staged };
    let methods = quote! {
        /// R, the relative degree of Ψ_1: the number of manifolds in the chain.
        pub const RELATIVE_DEGREE: usize = #r_lit;

        #[doc = #manifolds_doc]
        #[inline]
        pub fn manifolds(&self, x: &[#s; #n_lit]) -> [#s; #r_lit] #manifolds_body

        /// A of the closed loop Ψ' = AΨ: diagonal −α_k/2, superdiagonal 1, constant.
        #[inline]
        pub fn manifold_matrix(&self) -> [[#s; #r_lit]; #r_lit] #matrix_body

        #[doc = #manifold_doc]
        #[inline]
        pub fn manifold(&self, x: &[#s; #n_lit]) -> #s #manifold_body

        #[doc = #gradient_doc]
        #[inline]
        pub fn manifold_gradient(&self, x: &[#s; #n_lit]) -> [#s; #n_lit] #gradient_body

        #[doc = #metric_doc]
        #[inline]
        pub fn metric(&self, x: &[#s; #n_lit]) -> [[#s; #n_lit]; #n_lit] #metric_body

        #[doc = #output_doc]
        #[inline]
        pub fn passive_output(&self, x: &[#s; #n_lit]) -> #s #output_body

        #[doc = #storage_doc]
        #[inline]
        pub fn storage(&self, x: &[#s; #n_lit]) -> #s #storage_body
    };
    let tracking =
        laws.tracking.as_ref().map(|tracking| tracking_items(g, model, &rate.to_string(), &rate_checks, tracking));
    let (tracking_methods, tracker, track_ops) = match tracking {
        Some((methods, tracker, ops)) => (methods, tracker, Some(ops)),
        None => (quote!(), quote!(), None),
    };
    let methods = quote!(#methods #tracking_methods);
    let manifold_system = manifold_system_impl(model);
    let design_trait = quote! {
        #manifold_system
        #tracker
        #[automatically_derived]
        impl ::pi_runtime::ManifoldChain<#n_lit, #r_lit, #s> for #name {
            #[inline]
            fn manifolds(&self, x: &[#s; #n_lit]) -> [#s; #r_lit] { #name::manifolds(self, x) }
            #[inline]
            fn manifold_matrix(&self) -> [[#s; #r_lit]; #r_lit] { #name::manifold_matrix(self) }
        }
    };
    let certify = certify(model, r);
    let design_trait = quote!(#design_trait #certify);
    let mut emitted = assemble(model, common, methods, design_trait, control_ops);
    emitted.tracking = laws.tracking.as_ref().zip(track_ops).map(|(law, ops)| Tracked { law: law.control, ops });
    emitted
}

/// `- Ψ_k = …` for every step, for the docs.
fn chain_doc(g: &Graph, model: &Model, law: &ChainLaw) -> String {
    let mut doc = String::new();
    for (k, &psi) in law.psi.iter().enumerate() {
        doc.push_str(&format!("- `Ψ_{} = {}`\n", k + 1, formula(g, &model.symbols, psi)));
    }
    doc
}

/// `tracking_manifolds`, the shared tracking items and the `Tracker` impl, and the op count of
/// `track`.
fn tracking_items(
    g: &Graph,
    model: &Model,
    rate: &str,
    rate_checks: &TokenStream,
    law: &ChainLaw,
) -> (TokenStream, TokenStream, usize) {
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(model.n());
    let r = law.psi.len();
    let r_lit = Literal::usize_unsuffixed(r);
    let show = |id| formula(g, &model.symbols, id);
    let (values, r_name) = model.reference.as_ref().map_or((1, String::new()), |r| (r.values, r.name.to_string()));
    let k_lit = Literal::usize_unsuffixed(values);
    let primes: Vec<String> = (0..values).map(|k| format!("{r_name}{}", "'".repeat(k))).collect();

    let (stmts, roots, track_ops) = straight_line(g, model, &[law.control]);
    let track_body = body(&stmts, roots[0].clone());
    let chain_doc = chain_doc(g, model, law);
    let track_doc = format!(
        "The recursive P&I tracking law on Ψ_1(x, r) = 0 of relative degree R = {r} (docs/method.md §4, §5), \
         derived symbolically at compile time: `Ψ_(k+1) = L_fΨ_k + ∂_tΨ_k + (α_k/2)·Ψ_k` for k < R, \
         ∂_t = Σ_j r_(j+1)·∂/∂r_j:\n\n{chain_doc}- `L_fΨ_{r} + ∂_tΨ_{r} = {}`\n- `L_gΨ_{r} = {}`\n\
         - `u = −(L_fΨ_{r} + ∂_tΨ_{r} + (α_{r}/2)·Ψ_{r})/L_gΨ_{r} = {}`\n\n\
         with `r = [{}]` (the reference and its derivatives) and α_k = `self.{rate}[k−1]`. Under this \
         law Ψ' = AΨ along (x(t), r(t)), A = [`manifold_matrix`](Self::manifold_matrix); \
         `track(x, &[0.0; {values}])` is `control(x)`. Straight-line code, {track_ops} arithmetic \
         operations. Where L_gΨ_{r} vanishes the value is not finite: use [`try_track`](Self::try_track) \
         to get an error instead.",
        show(law.lie_f),
        show(law.lie_g),
        show(law.control),
        primes.join(", ")
    );
    let try_track_body = try_control_body(g, model, rate_checks, law.lie_g, law.control);
    let (stmts, roots, _) = straight_line(g, model, &law.psi);
    let manifolds_body = body(&stmts, quote!([#(#roots),*]));
    let manifolds_doc = format!("The tracking chain `[Ψ_1(x, r), …, Ψ_{r}(x, r)]`; under `track`, Ψ' = AΨ:\n\n{chain_doc}");

    let track = Track { track_doc, track_body, try_track_doc: TRY_TRACK_DOC, try_track_body };
    let (shared, tracker) = track_items(model, values, track);
    let methods = quote! {
        #shared

        #[doc = #manifolds_doc]
        #[inline]
        pub fn tracking_manifolds(&self, x: &[#s; #n_lit], r: &[#s; #k_lit]) -> [#s; #r_lit] #manifolds_body
    };
    (methods, tracker, track_ops)
}

/// The `check::Certify` impl: the chain certificate of relative degree `r`.
fn certify(model: &Model, r: usize) -> TokenStream {
    let n_lit = Literal::usize_unsuffixed(model.n());
    let r_lit = Literal::usize_unsuffixed(r);
    crate::designs::theorem1::items::certify_impl(
        model,
        quote!(::pi_runtime::check::ChainCertificate<#n_lit, #r_lit>),
        quote!(::pi_runtime::check::design::chain::<#n_lit, #r_lit, _, _, _, _>(self, controller, options)),
    )
}
