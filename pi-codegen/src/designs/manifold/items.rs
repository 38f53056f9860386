//! The methods and trait impls of a manifold-design system, with doc comments showing Φ, L_fΦ,
//! L_gΦ and u.

use proc_macro2::{Literal, TokenStream};
use quote::quote;
use syn::Ident;

use super::law::{Laws, ManifoldLaw};
use crate::dag::{Graph, NodeId};
use crate::items::law::{law as staged_law, Singular, TrackLaw};
use crate::emit::{literal, straight_line};
use crate::items::{
    affine_dynamics, assemble, body, gain_checks, state_checks, track_items, value_body, Common, Emitted, Track, Tracked,
};
use crate::model::Model;
use crate::derivation::write;
use crate::pretty::{doc_line, formula};

const TRY_CONTROL_DOC: &str = "The manifold law, checked: an error for a rate α that is not > 0 (`ControlError::NonPositiveGain`), for a non-finite state, for |L_gΦ(x)| below [`pi_runtime::SINGULARITY_TOLERANCE`], or for a non-finite result.";

const TRY_TRACK_DOC: &str = "The manifold tracking law, checked: an error for a rate α that is not > 0 (`ControlError::NonPositiveGain`), for a non-finite state, for |L_gΦ(x, r)| below [`pi_runtime::SINGULARITY_TOLERANCE`], or for a non-finite result (e.g. a non-finite reference value).";

pub fn manifold(g: &Graph, model: &Model, rate: &Ident, laws: &Laws) -> Emitted {
    let law = &laws.regulation;
    let n = model.n();
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let symbols = &model.symbols;
    let rate_check = gain_checks(rate, None);
    let rate = rate.to_string();
    let show = |id| formula(g, symbols, id);

    let (dynamics_doc, dynamics_body) = affine_dynamics(g, model, &law.omega);

    let (control_body, control_ops) = value_body(g, model, law.control);
    let mut control_doc = format!(
        "The P&I control law on the manifold Φ(x) = 0 (docs/method.md §2), derived symbolically at compile time:\n\n\
         - {}\n- {}\n- {}\n- `u = −(L_fΦ + (α/2)·Φ)/L_gΦ`; written out, {}\n\n\
         with α = `self.{rate}`. Every step (Φ, ∇Φ, L_fΦ, L_gΦ, u) in full, shared sub-expressions named \
         once: [`derivation()`](Self::derivation), or as LaTeX [`derivation_latex()`](Self::derivation_latex). Under this law Φ(x(t)) = Φ(x(0))·e^(−αt/2): the manifold is \
         invariant and attractive; what happens on it is the designer's choice of Φ. \
         Straight-line code, {control_ops} arithmetic operations. Where L_gΦ(x) vanishes the value \
         is not finite: use [`try_control`](Self::try_control) to get an error instead.",
        doc_line("Φ", g, symbols, law.phi),
        doc_line("L_fΦ", g, symbols, law.lie_f),
        doc_line("L_gΦ", g, symbols, law.lie_g),
        doc_line("u", g, symbols, law.control)
    );

    if let Some(reference) = &model.reference {
        control_doc.push_str(&format!(
            "\n\nThis system also tracks `reference = {}`: this regulation law is derived on Φ at r = 0 (`Φ(x) = Φ(x, 0)` above); see [`track`](Self::track).",
            reference.name
        ));
    }

    let try_control_body = try_control_body(g, model, &rate_check, law.lie_g, law.control);

    let (manifold_body, _) = value_body(g, model, law.phi);
    let (stmts, values, _) = straight_line(g, model, &law.gradient);
    let gradient_body = body(&stmts, quote!([#(#values),*]));
    let (storage_body, _) = value_body(g, model, law.storage);
    let metric_body = metric_body(model);
    let manifold_doc = format!("The implicit manifold function `Φ(x) = {}`.", show(law.phi));

    let tracking = laws.tracking.as_ref().map(|tracking| tracking_items(g, model, &rate, &rate_check, tracking));
    let (tracking_methods, tracker, track_ops) = match tracking {
        Some((methods, tracker, ops)) => (methods, tracker, Some(ops)),
        None => (quote!(), quote!(), None),
    };
    let derivation = write(g, symbols, &super::steps::steps(model, &rate, laws));
    let values = model.reference.as_ref().map_or(2, |r| r.values);
    let singular = |lie_g| vec![(lie_g, Singular::ManifoldGain)];
    let track = laws.tracking.as_ref().map(|t| TrackLaw { control: t.control, singular: singular(t.lie_g), values });
    let staged = staged_law(g, model, law.control, &[(law.lie_g, Singular::ManifoldGain)], &rate_check, track);
    let common = Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc: TRY_CONTROL_DOC, try_control_body, derivation, law: staged };
    let methods = quote! {
        #[doc = #manifold_doc]
        #[inline]
        pub fn manifold(&self, x: &[#s; #n_lit]) -> #s #manifold_body

        /// ∇Φ(x), derived symbolically.
        #[inline]
        pub fn manifold_gradient(&self, x: &[#s; #n_lit]) -> [#s; #n_lit] #gradient_body

        /// The rank-one pseudo-Riemannian metric R(x) = ∇Φ(x)ᵀ ∇Φ(x).
        #[inline]
        pub fn metric(&self, x: &[#s; #n_lit]) -> [[#s; #n_lit]; #n_lit] #metric_body

        /// The passive output y = Φ(x).
        #[inline]
        pub fn passive_output(&self, x: &[#s; #n_lit]) -> #s {
            self.manifold(x)
        }

        /// The storage function S(x) = ½ Φ(x)²; under `control`, S' = −α S.
        #[inline]
        pub fn storage(&self, x: &[#s; #n_lit]) -> #s #storage_body

        #tracking_methods
    };
    let design_trait = manifold_system_impl(model);
    let certify = certify(model, &rate);
    let design_trait = quote!(#design_trait #tracker #certify);
    let mut emitted = assemble(model, common, methods, design_trait, control_ops);
    emitted.tracking = laws.tracking.as_ref().zip(track_ops).map(|(law, ops)| Tracked { law: law.control, ops });
    emitted
}

/// The body of `try_control` (or `try_track`, for a tracking law) of a manifold law
/// `u = …/L_gΦ`: an error for a rate not > 0 (`rate_checks`, from `gain_checks`), for a
/// non-finite state, for |L_gΦ| below the tolerance, or for a non-finite result.
pub(in crate::designs) fn try_control_body(
    g: &Graph,
    model: &Model,
    rate_checks: &TokenStream,
    lie_g: NodeId,
    control: NodeId,
) -> TokenStream {
    let (statements, values, _) = straight_line(g, model, &[lie_g, control]);
    let (lie_g, u) = (&values[0], &values[1]);
    let checks = state_checks(model.n());
    quote! {{
        #rate_checks
        #checks
        #(#statements)*
        let lie_g = #lie_g as f64;
        if !(lie_g >= ::pi_runtime::__private::SINGULARITY_TOLERANCE || lie_g <= -::pi_runtime::__private::SINGULARITY_TOLERANCE) {
            return ::core::result::Result::Err(::pi_runtime::ControlError::SingularManifoldGain { value: lie_g });
        }
        if #u.is_finite() {
            ::core::result::Result::Ok(#u)
        } else {
            ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value: #u as f64 })
        }
    }}
}

/// `metric`'s body: R(x) = ∇Φ ∇Φᵀ from `self.manifold_gradient(x)`.
pub(in crate::designs) fn metric_body(model: &Model) -> TokenStream {
    let s = model.scalar.ty();
    let n = model.n();
    let n_lit = Literal::usize_unsuffixed(n);
    let zero = literal(model.scalar, 0.0);
    // Unrolled: no index arithmetic, so no bounds-check panic path.
    let entries = (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| {
        let (i, j) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
        quote!(r[#i][#j] = d[#i] * d[#j];)
    });
    quote!({
        let d = self.manifold_gradient(x);
        let mut r: [[#s; #n_lit]; #n_lit] = [[#zero; #n_lit]; #n_lit];
        #(#entries)*
        r
    })
}

/// The `ManifoldSystem` impl at the system's scalar, forwarding to the inherent methods.
pub(in crate::designs) fn manifold_system_impl(model: &Model) -> TokenStream {
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(model.n());
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::ManifoldSystem<#n_lit, #s> for #name {
            #[inline]
            fn manifold(&self, x: &[#s; #n_lit]) -> #s { #name::manifold(self, x) }
            #[inline]
            fn manifold_gradient(&self, x: &[#s; #n_lit]) -> [#s; #n_lit] { #name::manifold_gradient(self, x) }
            #[inline]
            fn metric(&self, x: &[#s; #n_lit]) -> [[#s; #n_lit]; #n_lit] { #name::metric(self, x) }
            #[inline]
            fn passive_output(&self, x: &[#s; #n_lit]) -> #s { #name::passive_output(self, x) }
            #[inline]
            fn storage(&self, x: &[#s; #n_lit]) -> #s { #name::storage(self, x) }
        }
    }
}

/// `tracking_manifold`, the shared tracking items and the `Tracker` impl, and the op count of
/// `track`.
fn tracking_items(
    g: &Graph,
    model: &Model,
    rate: &str,
    rate_check: &TokenStream,
    law: &ManifoldLaw,
) -> (TokenStream, TokenStream, usize) {
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(model.n());
    let show = |id| formula(g, &model.symbols, id);
    let (values, r_name) = model.reference.as_ref().map_or((2, String::new()), |r| (r.values, r.name.to_string()));
    let k_lit = Literal::usize_unsuffixed(values);
    let primes: Vec<String> = (0..values).map(|k| format!("{r_name}{}", "'".repeat(k))).collect();

    let (stmts, roots, track_ops) = straight_line(g, model, &[law.control]);
    let track_body = body(&stmts, roots[0].clone());
    let track_doc = format!(
        "The P&I tracking law on the manifold Φ(x, r) = 0 (docs/method.md §4), derived symbolically at compile time:\n\n\
         - `Φ = {}`\n- `L_fΦ = {}`\n- `∂_tΦ = Σ_k (∂Φ/∂r_k)·r_(k+1) = {}`\n- `L_gΦ = {}`\n\
         - `u = −(L_fΦ + ∂_tΦ + (α/2)·Φ)/L_gΦ = {}`\n\n\
         with `r = [{}]` (the reference and its derivatives) and α = `self.{rate}`. Under this law \
         Φ(x(t), r(t)) = Φ(x(0), r(0))·e^(−αt/2); `track(x, &[0.0; {values}])` is `control(x)`. \
         Straight-line code, {track_ops} arithmetic operations. Where L_gΦ vanishes the value is not \
         finite: use [`try_track`](Self::try_track) to get an error instead.",
        show(law.phi),
        show(law.lie_f),
        show(law.partial_t),
        show(law.lie_g),
        show(law.control),
        primes.join(", ")
    );
    let try_track_body = try_control_body(g, model, rate_check, law.lie_g, law.control);
    let (stmts, roots, _) = straight_line(g, model, &[law.phi]);
    let manifold_body = body(&stmts, roots[0].clone());
    let manifold_doc = format!(
        "The tracking manifold function `Φ(x, r) = {}`; under `track`, Φ' = −(α/2)Φ.",
        show(law.phi)
    );

    let track = Track { track_doc, track_body, try_track_doc: TRY_TRACK_DOC, try_track_body };
    let (shared, tracker) = track_items(model, values, track);
    let methods = quote! {
        #shared

        #[doc = #manifold_doc]
        #[inline]
        pub fn tracking_manifold(&self, x: &[#s; #n_lit], r: &[#s; #k_lit]) -> #s #manifold_body
    };
    (methods, tracker, track_ops)
}

/// The `check::Certify` impl: the manifold certificate with the rate read from `self.<rate>`.
fn certify(model: &Model, rate: &str) -> TokenStream {
    let n_lit = Literal::usize_unsuffixed(model.n());
    let rate = Ident::new(rate, proc_macro2::Span::call_site());
    crate::designs::theorem1::items::certify_impl(
        model,
        quote!(::pi_runtime::check::ChainCertificate<#n_lit, 1>),
        quote!(::pi_runtime::check::design::manifold(self, controller, ::pi_runtime::Scalar::widen(self.#rate), options)),
    )
}
