//! The methods and trait impls of a Theorem 1 system, with doc comments showing the laws.

use proc_macro2::Literal;
use quote::quote;
use syn::Ident;

use super::law::Theorem1;
use super::structure::StrictFeedback;
use crate::dag::{Graph, NodeId};
use crate::items::law::{law, Singular};
use crate::emit::{literal, straight_line};
use crate::items::{assemble, body, state_checks, Common, Emitted};
use crate::model::Model;
use crate::pretty::formula;

const TRY_CONTROL_DOC: &str = "Theorem 1's control law, checked: an error for a non-finite state, for |ϑ_m(x)| or |λ(x)| below [`pi_runtime::SINGULARITY_TOLERANCE`], or for a non-finite result.";

pub fn theorem1(g: &Graph, model: &Model, gains: &Ident, sf: &StrictFeedback, t1: &Theorem1) -> Emitted {
    let n = model.n();
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let symbols = &model.symbols;
    let state_names: Vec<String> = model.states.iter().map(|s| s.to_string()).collect();
    let gains = gains.to_string();

    // dynamics
    let (stmts, values, _) = straight_line(g, model, &sf.omega);
    let dynamics_body = body(&stmts, quote!([#(#values),*]));
    let mut dynamics_doc = String::from("The plant's dynamics as written, `x' = f(x, u)`:\n\n");
    for (i, &o) in sf.omega.iter().enumerate() {
        dynamics_doc.push_str(&format!("- `{}' = {}`\n", state_names[i], formula(g, symbols, o)));
    }
    dynamics_doc.push_str("\nStrict-feedback structure found by `#[pi_system]`:\n\n");
    for i in 0..n {
        dynamics_doc.push_str(&format!("- `γ_{} = {}`\n", i + 1, formula(g, symbols, sf.gamma[i])));
        if i + 1 < n {
            dynamics_doc.push_str(&format!("- `ϑ_{} = {}`\n", i + 1, formula(g, symbols, sf.theta[i])));
        }
    }
    dynamics_doc.push_str(&format!("- `λ = {}`\n", formula(g, symbols, sf.lambda)));

    // control
    let (stmts, values, control_ops) = straight_line(g, model, &[t1.control]);
    let control_body = body(&stmts, values[0].clone());
    let control_doc = format!(
        "Theorem 1's control law (P&I on a strict-feedback system), derived symbolically at compile time:\n\n\
         `u(x) = −(γ_n + b_n)/λ = {}`\n\n\
         with α_m = `self.{gains}[m−1]`. Straight-line code, {control_ops} arithmetic operations; \
         no allocation, no panic. Where λ(x) or some ϑ_m(x) vanish the value is not finite: use \
         [`try_control`](Self::try_control) to get an error instead.",
        formula(g, symbols, t1.control)
    );

    // try_control: the law plus its singular values, checked.
    let mut roots: Vec<NodeId> = sf.theta.clone();
    roots.push(sf.lambda);
    roots.push(t1.control);
    // All values first, then the checks: one straight line (so long bodies can be cut into
    // blocks), and on a singular state the law's value is simply not used.
    let (statements, values, _) = straight_line(g, model, &roots);
    let (thetas, rest) = values.split_at(sf.theta.len());
    let (lambda, u) = (&rest[0], &rest[1]);
    let checks = thetas.iter().enumerate().map(|(m, v)| {
        let equation = Literal::usize_unsuffixed(m + 1);
        quote! {
            if !is_regular(#v as f64) {
                return ::core::result::Result::Err(::pi_runtime::ControlError::SingularCoupling { equation: #equation, value: #v as f64 });
            }
        }
    });
    let state_checks = state_checks(n);
    let try_control_body = quote! {{
        #[inline(always)]
        fn is_regular(v: f64) -> bool {
            v >= ::pi_runtime::__private::SINGULARITY_TOLERANCE || v <= -::pi_runtime::__private::SINGULARITY_TOLERANCE
        }
        #state_checks
        #(#statements)*
        #(#checks)*
        if !is_regular(#lambda as f64) {
            return ::core::result::Result::Err(::pi_runtime::ControlError::SingularInputGain { value: #lambda as f64 });
        }
        if #u.is_finite() {
            ::core::result::Result::Ok(#u)
        } else {
            ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value: #u as f64 })
        }
    }};

    // virtual controls, zeta, storage
    let (stmts, values, _) = straight_line(g, model, &t1.virtual_controls);
    let virtual_body = body(&stmts, quote!([#(#values),*]));
    let mut virtual_doc = String::from(
        "The virtual control laws `[φ_0 = 0, φ_1(x), …, φ_{n−1}(x)]` of Theorem 1: φ_m is the value \
         x_{m+1} is steered to, and `Ψ_m = x_{m+1} − φ_m(x) = 0` is the implicit manifold of step m.\n\n",
    );
    for (m, &phi) in t1.virtual_controls.iter().enumerate().skip(1) {
        virtual_doc.push_str(&format!("- `φ_{m} = {}`\n", formula(g, symbols, phi)));
    }
    let (stmts, values, _) = straight_line(g, model, &t1.zeta);
    let zeta_body = body(&stmts, quote!([#(#values),*]));
    let (stmts, values, _) = straight_line(g, model, &[t1.storage]);
    let storage_body = body(&stmts, values[0].clone());

    // equilibrium by forward substitution: x*_1 = 0, x*_{m+1} = φ_m(x*).
    let zero = literal(model.scalar, 0.0);
    let assignments = (1..n).map(|m| {
        let (stmts, values, _) = straight_line(g, model, &[t1.virtual_controls[m]]);
        let v = &values[0];
        let m = Literal::usize_unsuffixed(m);
        quote!(x[#m] = { #(#stmts)* #v };)
    });
    let equilibrium_body = quote!({
        let mut x: [#s; #n_lit] = [#zero; #n_lit];
        #(#assignments)*
        x
    });

    // A(x): diagonal −α_m/2, superdiagonal ϑ_m(x).
    let mut roots = t1.diagonal.clone();
    roots.extend(&sf.theta);
    let (stmts, values, _) = straight_line(g, model, &roots);
    let diagonal = (0..n).map(|m| {
        let v = &values[m];
        let m = Literal::usize_unsuffixed(m);
        quote!(a[#m][#m] = #v;)
    });
    let superdiagonal = (0..n.saturating_sub(1)).map(|m| {
        let v = &values[n + m];
        let (r, c) = (Literal::usize_unsuffixed(m), Literal::usize_unsuffixed(m + 1));
        quote!(a[#r][#c] = #v;)
    });
    let zeta_matrix_body = quote!({
        #(#stmts)*
        let mut a: [[#s; #n_lit]; #n_lit] = [[#zero; #n_lit]; #n_lit];
        #(#diagonal)*
        #(#superdiagonal)*
        a
    });

    let mut singular: Vec<(NodeId, Singular)> =
        sf.theta.iter().enumerate().map(|(m, &theta)| (theta, Singular::Coupling(m + 1))).collect();
    singular.push((sf.lambda, Singular::InputGain));
    let law = law(g, model, t1.control, &singular);
    let common = Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc: TRY_CONTROL_DOC, try_control_body, law };
    let methods = quote! {
        #[doc = #virtual_doc]
        #[inline]
        pub fn virtual_controls(&self, x: &[#s; #n_lit]) -> [#s; #n_lit] #virtual_body

        /// The error coordinates ζ_m = x_m − φ_{m−1}(x); under `control` they obey ζ' = A(x) ζ.
        #[inline]
        pub fn zeta(&self, x: &[#s; #n_lit]) -> [#s; #n_lit] #zeta_body

        /// The storage function S(x) = ½ Σ ζ_m².
        #[inline]
        pub fn storage(&self, x: &[#s; #n_lit]) -> #s #storage_body

        /// The closed-loop equilibrium: the state where ζ = 0 (`x*_1 = 0`, `x*_{m+1} = φ_m(x*)`).
        #[inline]
        pub fn equilibrium(&self) -> [#s; #n_lit] #equilibrium_body

        /// A(x) of the closed loop ζ' = A(x) ζ: diagonal −α_m/2, superdiagonal ϑ_m(x).
        #[inline]
        pub fn zeta_matrix(&self, x: &[#s; #n_lit]) -> [[#s; #n_lit]; #n_lit] #zeta_matrix_body
    };
    let design_trait = quote! {
        #[automatically_derived]
        impl ::pi_runtime::PiSystem<#n_lit> for #name {
            #[inline]
            fn virtual_controls(&self, x: &[f64; #n_lit]) -> [f64; #n_lit] { #name::virtual_controls(self, x) }
            #[inline]
            fn zeta(&self, x: &[f64; #n_lit]) -> [f64; #n_lit] { #name::zeta(self, x) }
            #[inline]
            fn storage(&self, x: &[f64; #n_lit]) -> f64 { #name::storage(self, x) }
            #[inline]
            fn equilibrium(&self) -> [f64; #n_lit] { #name::equilibrium(self) }
            #[inline]
            fn zeta_matrix(&self, x: &[f64; #n_lit]) -> [[f64; #n_lit]; #n_lit] { #name::zeta_matrix(self, x) }
        }
    };
    assemble(model, common, methods, design_trait, control_ops)
}
