//! The methods and trait impls of a damping-design system, with doc comments showing S, u_0,
//! L_gS, u and S'.

use proc_macro2::Literal;
use quote::quote;

use super::law::DampingLaw;
use crate::dag::Graph;
use crate::derivation::write;
use crate::emit::straight_line;
use crate::items::{affine_dynamics, assemble, state_checks, value_body, Common, Emitted};
use crate::model::Model;
use crate::pretty::formula;

const TRY_CONTROL_DOC: &str = "The damping law, checked: an error for a non-finite state or for a non-finite result (u = u0 − L_gS has no division of its own; one in S or u0 shows up here).";

pub fn damping(g: &Graph, model: &Model, law: &DampingLaw) -> Emitted {
    let n = model.n();
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let show = |id| formula(g, &model.symbols, id);

    let (dynamics_doc, dynamics_body) = affine_dynamics(g, model, &law.omega);

    let (control_body, control_ops) = value_body(g, model, law.control);
    let control_doc = format!(
        "The damping (forwarding) law u = u0 − L_gS (docs/method.md §6), derived symbolically at compile time:\n\n\
         - `S = {}`\n- `u0 = {}`\n- `L_fS = {}`\n- `L_gS = {}`\n- `u = {}`\n\n\
         Along the closed loop S' = L_fS + L_gS·u0 − (L_gS)² ([`storage_rate`](Self::storage_rate)), so S \
         decreases wherever L_fS + L_gS·u0 ≤ 0: that is the designer's part, to be checked along runs. \
         Straight-line code, {control_ops} arithmetic operations.",
        show(law.storage),
        show(law.nominal),
        show(law.lie_f),
        show(law.lie_g),
        show(law.control)
    );
    let (statements, values, _) = straight_line(g, model, &[law.control]);
    let u = &values[0];
    let checks = state_checks(n);
    let try_control_body = quote! {{
        #checks
        #(#statements)*
        if #u.is_finite() {
            ::core::result::Result::Ok(#u)
        } else {
            ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value: #u as f64 })
        }
    }};

    let (storage_body, _) = value_body(g, model, law.storage);
    let (rate_body, _) = value_body(g, model, law.storage_rate);
    let storage_doc = format!("The storage function `S(x) = {}`.", show(law.storage));
    let rate_doc = format!(
        "S' along the closed loop, `L_fS + L_gS·u0 − (L_gS)² = {}`: S decreases where this is negative.",
        show(law.storage_rate)
    );

    let derivation = write(g, &model.symbols, &super::steps::steps(model, law));
    let staged = crate::items::law::law(g, model, law.control, &[], &quote::quote!(), None);
    let common = Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc: TRY_CONTROL_DOC, try_control_body, derivation, law: staged };
    let methods = quote! {
        #[doc = #storage_doc]
        #[inline]
        pub fn storage(&self, x: &[#s; #n_lit]) -> #s #storage_body

        #[doc = #rate_doc]
        #[inline]
        pub fn storage_rate(&self, x: &[#s; #n_lit]) -> #s #rate_body
    };
    let design_trait = quote! {
        #[automatically_derived]
        impl ::pi_runtime::DampedSystem<#n_lit, #s> for #name {
            #[inline]
            fn storage(&self, x: &[#s; #n_lit]) -> #s { #name::storage(self, x) }
            #[inline]
            fn storage_rate(&self, x: &[#s; #n_lit]) -> #s { #name::storage_rate(self, x) }
        }
    };
    let certify = certify(model);
    let design_trait = quote!(#design_trait #certify);
    assemble(model, common, methods, design_trait, control_ops)
}

/// The `check::Certify` impl: the damping certificate.
fn certify(model: &Model) -> proc_macro2::TokenStream {
    let n_lit = Literal::usize_unsuffixed(model.n());
    crate::designs::theorem1::items::certify_impl(
        model,
        quote!(::pi_runtime::check::DampingCertificate<#n_lit>),
        quote!(::pi_runtime::check::design::damping(self, controller, options)),
    )
}
