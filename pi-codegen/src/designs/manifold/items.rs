//! The methods and trait impls of a manifold-design system, with doc comments showing Φ, L_fΦ,
//! L_gΦ and u.

use proc_macro2::Literal;
use quote::quote;
use syn::Ident;

use super::law::ManifoldLaw;
use crate::items::law::{law as staged_law, Singular};
use crate::dag::Graph;
use crate::emit::{literal, straight_line};
use crate::items::{assemble, body, state_checks, Common, Emitted};
use crate::model::Model;
use crate::pretty::formula;

const TRY_CONTROL_DOC: &str = "The manifold law, checked: an error for a non-finite state, for |L_gΦ(x)| below [`pi_runtime::SINGULARITY_TOLERANCE`], or for a non-finite result.";

pub fn manifold(g: &Graph, model: &Model, rate: &Ident, law: &ManifoldLaw) -> Emitted {
    let n = model.n();
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let symbols = &model.symbols;
    let rate = rate.to_string();
    let show = |id| formula(g, symbols, id);

    let (stmts, values, _) = straight_line(g, model, &law.omega);
    let dynamics_body = body(&stmts, quote!([#(#values),*]));
    let mut dynamics_doc = String::from("The plant's dynamics as written, `x' = f(x) + g(x)·u`:\n\n");
    for (i, &o) in law.omega.iter().enumerate() {
        dynamics_doc.push_str(&format!("- `{}' = {}`\n", model.states[i], show(o)));
    }

    let (stmts, values, control_ops) = straight_line(g, model, &[law.control]);
    let control_body = body(&stmts, values[0].clone());
    let control_doc = format!(
        "The P&I control law on the manifold Φ(x) = 0 (method.md §2), derived symbolically at compile time:\n\n\
         - `Φ = {}`\n- `L_fΦ = {}`\n- `L_gΦ = {}`\n- `u = −(L_fΦ + (α/2)·Φ)/L_gΦ = {}`\n\n\
         with α = `self.{rate}`. Under this law Φ(x(t)) = Φ(x(0))·e^(−αt/2): the manifold is \
         invariant and attractive; what happens on it is the designer's choice of Φ. \
         Straight-line code, {control_ops} arithmetic operations. Where L_gΦ(x) vanishes the value \
         is not finite: use [`try_control`](Self::try_control) to get an error instead.",
        show(law.phi),
        show(law.lie_f),
        show(law.lie_g),
        show(law.control)
    );

    let (statements, values, _) = straight_line(g, model, &[law.lie_g, law.control]);
    let (lie_g, u) = (&values[0], &values[1]);
    let checks = state_checks(n);
    let try_control_body = quote! {{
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
    }};

    let (stmts, values, _) = straight_line(g, model, &[law.phi]);
    let manifold_body = body(&stmts, values[0].clone());
    let (stmts, values, _) = straight_line(g, model, &law.gradient);
    let gradient_body = body(&stmts, quote!([#(#values),*]));
    let (stmts, values, _) = straight_line(g, model, &[law.storage]);
    let storage_body = body(&stmts, values[0].clone());
    let zero = literal(model.scalar, 0.0);
    // Unrolled: no index arithmetic, so no bounds-check panic path.
    let entries = (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| {
        let (i, j) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(j));
        quote!(r[#i][#j] = d[#i] * d[#j];)
    });
    let metric_body = quote!({
        let d = self.manifold_gradient(x);
        let mut r: [[#s; #n_lit]; #n_lit] = [[#zero; #n_lit]; #n_lit];
        #(#entries)*
        r
    });
    let manifold_doc = format!("The implicit manifold function `Φ(x) = {}`.", show(law.phi));

    let staged = staged_law(g, model, law.control, &[(law.lie_g, Singular::ManifoldGain)]);
    let common = Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc: TRY_CONTROL_DOC, try_control_body, law: staged };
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
    };
    let design_trait = quote! {
        #[automatically_derived]
        impl ::pi_runtime::ManifoldSystem<#n_lit> for #name {
            #[inline]
            fn manifold(&self, x: &[f64; #n_lit]) -> f64 { #name::manifold(self, x) }
            #[inline]
            fn manifold_gradient(&self, x: &[f64; #n_lit]) -> [f64; #n_lit] { #name::manifold_gradient(self, x) }
            #[inline]
            fn metric(&self, x: &[f64; #n_lit]) -> [[f64; #n_lit]; #n_lit] { #name::metric(self, x) }
            #[inline]
            fn passive_output(&self, x: &[f64; #n_lit]) -> f64 { #name::passive_output(self, x) }
            #[inline]
            fn storage(&self, x: &[f64; #n_lit]) -> f64 { #name::storage(self, x) }
        }
    };
    assemble(model, common, methods, design_trait, control_ops)
}
