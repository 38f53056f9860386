//! The methods and trait impls of a chain-design system, with doc comments showing every Ψ_k,
//! L_fΨ_R, L_gΨ_R and u.

use proc_macro2::Literal;
use quote::quote;
use syn::Ident;

use super::law::ChainLaw;
use crate::dag::Graph;
use crate::designs::manifold::items::{manifold_system_impl, metric_body, try_control_body};
use crate::emit::{literal, straight_line};
use crate::items::{assemble, body, Common, Emitted};
use crate::model::Model;
use crate::pretty::formula;

const TRY_CONTROL_DOC: &str = "The chain's law, checked: an error for a non-finite state, for |L_gΨ_R(x)| below [`pi_runtime::SINGULARITY_TOLERANCE`] (`ControlError::SingularManifoldGain`), or for a non-finite result.";

pub fn chain(g: &Graph, model: &Model, rate: &Ident, law: &ChainLaw) -> Emitted {
    let n = model.n();
    let r = law.psi.len();
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let r_lit = Literal::usize_unsuffixed(r);
    let symbols = &model.symbols;
    let show = |id| formula(g, symbols, id);

    let (stmts, values, _) = straight_line(g, model, &law.omega);
    let dynamics_body = body(&stmts, quote!([#(#values),*]));
    let mut dynamics_doc = String::from("The plant's dynamics as written, `x' = f(x) + g(x)·u`:\n\n");
    for (i, &o) in law.omega.iter().enumerate() {
        dynamics_doc.push_str(&format!("- `{}' = {}`\n", model.states[i], show(o)));
    }

    let (stmts, values, control_ops) = straight_line(g, model, &[law.control]);
    let control_body = body(&stmts, values[0].clone());
    let mut chain_doc = String::new();
    for (k, &psi) in law.psi.iter().enumerate() {
        chain_doc.push_str(&format!("- `Ψ_{} = {}`\n", k + 1, show(psi)));
    }
    let control_doc = format!(
        "Recursive P&I on the manifold Ψ_1(x) = 0 of relative degree R = {r} (method.md §5), derived \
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
    let try_control_body = try_control_body(g, model, law.lie_g, law.control);

    let (stmts, values, _) = straight_line(g, model, &law.psi);
    let manifolds_body = body(&stmts, quote!([#(#values),*]));
    let (stmts, values, _) = straight_line(g, model, &law.psi[..1]);
    let manifold_body = body(&stmts, values[0].clone());
    let (stmts, values, _) = straight_line(g, model, &law.psi[r - 1..]);
    let output_body = body(&stmts, values[0].clone());
    let (stmts, values, _) = straight_line(g, model, &law.gradient);
    let gradient_body = body(&stmts, quote!([#(#values),*]));
    let (stmts, values, _) = straight_line(g, model, &[law.storage]);
    let storage_body = body(&stmts, values[0].clone());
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
    let common = Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc: TRY_CONTROL_DOC, try_control_body };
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
    let manifold_system = manifold_system_impl(model);
    let design_trait = quote! {
        #manifold_system
        #[automatically_derived]
        impl ::pi_runtime::ManifoldChain<#n_lit, #r_lit> for #name {
            #[inline]
            fn manifolds(&self, x: &[f64; #n_lit]) -> [f64; #r_lit] { #name::manifolds(self, x) }
            #[inline]
            fn manifold_matrix(&self) -> [[f64; #r_lit]; #r_lit] { #name::manifold_matrix(self) }
        }
    };
    assemble(model, common, methods, design_trait, control_ops)
}
