//! The adaptive items: `UNKNOWN_DIM`, `unknowns`, `adaptive_control`/`try_adaptive_control`,
//! `adaptation`, `adaptive_zeta` (and with a reference `adaptive_track`, `try_adaptive_track`,
//! `tracking_adaptation`, `adaptive_tracking_zeta`), the storage V, the derivation, the
//! `AdaptiveSystem` impl and the staged, stateful `<Name>Adaptive` holding θ̂.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::law::{AdaptiveLaw, Laws};
use super::structure::Structure;
use super::{Base, Declaration, Symbolic};
use crate::dag::{Graph, NodeId};
use crate::derivation::{write, Written};
use crate::emit::{literal, straight_line, straight_line_staged};
use crate::items::law::{gain_result, regular_result, regular_test, singular_check, static_roots};
use crate::items::{body, controller_impl, finite_checks, gain_checks, positive_checks, state_checks};
use crate::model::Model;
use crate::pretty::formula;
use crate::stage::{stage_bodies, Level};

/// The tokens of every adaptive item, and the adaptive derivation written out.
pub fn adaptive(g: &Graph, model: &Model, decl: &Declaration, _sym: &Symbolic, structure: &Structure, laws: &Laws) -> (TokenStream, Written) {
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n = model.n();
    let p = decl.p();
    let n_lit = Literal::usize_unsuffixed(n);
    let p_lit = Literal::usize_unsuffixed(p);
    let manifold = matches!(decl.base, Base::Manifold { .. });
    let checks = all_gain_checks(model, decl);
    let unknown_fields = &decl.unknowns;
    let adaptation_field = &decl.adaptation;
    let unknown_list: Vec<String> = decl.unknowns.iter().map(|u| format!("`{u}`")).collect();
    let unknown_list = unknown_list.join(", ");

    let written = write(g, &model.symbols, &super::steps::steps(g, model, decl, structure, laws));

    let regulation = law_methods(g, model, decl, &checks, &laws.regulation, false);
    let tracking = laws.tracking.as_ref().map(|law| law_methods(g, model, decl, &checks, law, true));
    let k = model.reference.as_ref().map_or(0, |r| r.values);
    let k_lit = Literal::usize_unsuffixed(k);
    let trait_law = laws.tracking.as_ref().unwrap_or(&laws.regulation);
    let (stmts, values, _) = straight_line(g, model, &[trait_law.dissipation]);
    let dissipation_body = body(&stmts, values[0].clone());
    let zero = literal(model.scalar, 0.0);
    let (stmts, values, _) = straight_line(g, model, &trait_law.zeta);
    let padded: Vec<TokenStream> = (0..n).map(|i| values.get(i).cloned().unwrap_or_else(|| zero.clone())).collect();
    let errors_body = body(&stmts, quote!([#(#padded),*]));
    let (law_call, try_call, rate_call, storage_call) = if laws.tracking.is_some() {
        (
            quote!(#name::adaptive_track(self, x, theta, r)),
            quote!(#name::try_adaptive_track(self, x, theta, r)),
            quote!(#name::tracking_adaptation(self, x, theta, r)),
            quote!(#name::adaptive_tracking_storage(self, x, theta, r)),
        )
    } else {
        (
            quote!(#name::adaptive_control(self, x, theta)),
            quote!(#name::try_adaptive_control(self, x, theta)),
            quote!(#name::adaptation(self, x, theta)),
            quote!(#name::adaptive_storage(self, x, theta)),
        )
    };
    let gains: Vec<TokenStream> = (0..p)
        .map(|k| {
            let k = Literal::usize_unsuffixed(k);
            quote!(self.#adaptation_field[#k])
        })
        .collect();
    let (constructor, stateful) = stateful(g, model, decl, &checks, laws);
    let stateful_name = format_ident!("{}Adaptive", name);
    let derivation_text = &written.text;
    let derivation_latex = crate::items::latex_value(&written, quote!(Self::adaptive_derivation()));
    let form = if manifold { "the manifold form (§9, the n = 1 case)" } else { "Theorem 1's form with tuning functions" };
    let tokens = quote! {
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl #name {
            /// P, the number of unknown parameters θ (`unknown = [..]`).
            pub const UNKNOWN_DIM: usize = #p_lit;

            #[doc = concat!("The unknowns' true values, the fields ", #unknown_list, " in declared order. The plant's `dynamics` uses them; the adaptive law does not.")]
            #[inline]
            pub fn unknowns(&self) -> [#s; #p_lit] {
                [#(self.#unknown_fields),*]
            }

            #regulation
            #tracking

            #[doc = concat!("The adaptive design's derivation (", #form, ") as plain text: the regressors w_i, each level's z_m, w̄_m, τ_m and φ_m, the law and the estimator θ̂' = Γτ_n.")]
            pub fn adaptive_derivation() -> &'static str {
                #derivation_text
            }

            /// The same as [`adaptive_derivation`](Self::adaptive_derivation), as LaTeX (needs `amsmath`), written out by `{}` or `.to_string()`.
            pub fn adaptive_derivation_latex() -> ::pi_runtime::derivation::Latex {
                #derivation_latex
            }

            #[doc = concat!("The stateful adaptive law [`", stringify!(#stateful_name), "`] from the estimate θ̂(0) = `estimate`: the parameter-only parts precomputed once, as [`law`](Self::law) does; build it again after changing a field.")]
            #[inline]
            pub fn adaptive(&self, estimate: [#s; #p_lit]) -> #stateful_name #constructor
        }

        #[automatically_derived]
        impl ::pi_runtime::adaptive::AdaptiveSystem<#n_lit, #p_lit, #k_lit, #s> for #name {
            #[inline]
            fn unknowns(&self) -> [#s; #p_lit] { #name::unknowns(self) }
            #[inline]
            fn adaptation_gains(&self) -> [#s; #p_lit] { [#(#gains),*] }
            #[inline]
            fn control_with(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit], r: &[#s; #k_lit]) -> #s { #law_call }
            #[inline]
            fn try_control_with(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit], r: &[#s; #k_lit]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> { #try_call }
            #[inline]
            fn estimate_rate(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit], r: &[#s; #k_lit]) -> [#s; #p_lit] { #rate_call }
            #[allow(unused_parens, unused_variables)]
            #[inline]
            fn errors(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit], r: &[#s; #k_lit]) -> [#s; #n_lit] #errors_body
            #[inline]
            fn lyapunov(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit], r: &[#s; #k_lit]) -> #s { #storage_call }
            #[allow(unused_parens, unused_variables)]
            #[inline]
            fn dissipation(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit], r: &[#s; #k_lit]) -> #s #dissipation_body
        }

        #stateful
    };
    (tokens, written)
}

/// The checks every checked adaptive method starts with: the form's gains (α_m or α), then each
/// γ_k.
fn all_gain_checks(model: &Model, decl: &Declaration) -> TokenStream {
    let form_checks = match &decl.base {
        Base::StrictFeedback { gains } => gain_checks(gains, Some(model.n())),
        Base::Manifold { rate, .. } => gain_checks(rate, None),
    };
    let adaptation_checks = positive_checks(&decl.adaptation, Some(decl.p()), quote!(NonPositiveAdaptationGain));
    quote!(#form_checks #adaptation_checks)
}

fn estimate_checks(p: usize) -> TokenStream {
    finite_checks(&quote!(theta), p, quote!(NonFiniteEstimate))
}

/// The methods of one law (regulation, or tracking with `tracking`).
fn law_methods(g: &Graph, model: &Model, decl: &Declaration, checks: &TokenStream, law: &AdaptiveLaw, tracking: bool) -> TokenStream {
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(model.n());
    let p_lit = Literal::usize_unsuffixed(decl.p());
    let manifold = matches!(decl.base, Base::Manifold { .. });
    let symbols = &model.symbols;
    let (r_param, names) = if tracking {
        let k = Literal::usize_unsuffixed(model.reference.as_ref().map_or(0, |r| r.values));
        (quote!(, r: &[#s; #k]), ["adaptive_track", "try_adaptive_track", "tracking_adaptation", "adaptive_tracking_zeta", "adaptive_tracking_storage"])
    } else {
        (quote!(), ["adaptive_control", "try_adaptive_control", "adaptation", "adaptive_zeta", "adaptive_storage"])
    };
    let [control_name, try_name, adaptation_name, zeta_name, storage_name] = names.map(|n| format_ident!("{}", n));

    let (stmts, values, ops) = straight_line(g, model, &[law.control]);
    let control_body = body(&stmts, values[0].clone());
    let (stmts, values, _) = straight_line(g, model, &law.adaptation);
    let adaptation_body = body(&stmts, quote!([#(#values),*]));
    let (stmts, values, _) = straight_line(g, model, &[law.storage]);
    let storage_body = body(&stmts, values[0].clone());

    let mut roots: Vec<NodeId> = law.singular.iter().map(|(v, _)| *v).collect();
    roots.push(law.control);
    let (stmts, values, _) = straight_line(g, model, &roots);
    let (checked, u) = values.split_at(law.singular.len());
    let u = &u[0];
    let singular_checks = checked.iter().zip(&law.singular).map(|(v, (_, kind))| singular_check(v, *kind));
    let states = state_checks(model.n());
    let estimates = estimate_checks(decl.p());
    let try_body = quote! {{
        #checks
        #states
        #estimates
        #(#stmts)*
        #(#singular_checks)*
        if #u.is_finite() {
            ::core::result::Result::Ok(#u)
        } else {
            ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value: #u as f64 })
        }
    }};

    let what = if tracking { "tracking law u(x, θ̂, r)" } else { "law u(x, θ̂)" };
    let control_doc = format!(
        "The adaptive {what} (docs/method.md §9): the estimate `theta` = θ̂ stands in for the unknowns, whose \
         fields it does not read. Derived symbolically at compile time:\n\n`u = {}`\n\n\
         Along the plant with the true θ and θ̂' = [`{adaptation_name}`](Self::{adaptation_name}), \
         V = ½Σz_m² + ½(θ − θ̂)ᵀΓ⁻¹(θ − θ̂) obeys V' = −Σ(α_m/2)z_m² exactly. Straight-line code, {ops} \
         arithmetic operations; where a divisor vanishes the value is not finite: use \
         [`{try_name}`](Self::{try_name}).",
        formula(g, symbols, law.control)
    );
    let try_doc = format!(
        "The adaptive {what}, checked: an error for a gain α that is not > 0 (`ControlError::NonPositiveGain`), \
         an adaptation gain γ_k not > 0 (`NonPositiveAdaptationGain`), a non-finite state or estimate \
         (`NonFiniteState`, `NonFiniteEstimate`), a divisor (ϑ_m, λ or L_gΦ) below \
         [`pi_runtime::SINGULARITY_TOLERANCE`], or a non-finite result."
    );
    let adaptation_doc = if manifold {
        "The estimator θ̂' = Γ(∇Φ·W)ᵀΦ of the adaptive law at (x, θ̂): integrate it with the plant.".to_string()
    } else {
        "The estimator θ̂' = Γτ_n (the last tuning function) of the adaptive law at (x, θ̂): integrate it with the plant.".to_string()
    };
    let zeta = (!manifold).then(|| {
        let (stmts, values, _) = straight_line(g, model, &law.zeta);
        let zeta_body = body(&stmts, quote!([#(#values),*]));
        quote! {
            /// The adaptive error coordinates z_m = x_m − φ_{m−1}(x, θ̂) (z_1 = x_1, or x_1 − r_0 when
            /// tracking): the Theorem 1 form's ζ with the estimate's virtual controls.
            #[inline]
            pub fn #zeta_name(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit] #r_param) -> [#s; #n_lit] #zeta_body
        }
    });
    quote! {
        #[doc = #control_doc]
        #[inline]
        pub fn #control_name(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit] #r_param) -> #s #control_body

        #[doc = #try_doc]
        #[inline]
        pub fn #try_name(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit] #r_param) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_body

        #[doc = #adaptation_doc]
        #[inline]
        pub fn #adaptation_name(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit] #r_param) -> [#s; #p_lit] #adaptation_body

        #zeta

        /// V = ½Σz_m² + ½Σ(θ_k − θ̂_k)²/γ_k with the fields' (true) θ: the storage of the error system
        /// and the estimator, non-increasing along the adaptive loop.
        #[inline]
        pub fn #storage_name(&self, x: &[#s; #n_lit], theta: &[#s; #p_lit] #r_param) -> #s #storage_body
    }
}

/// `<Name>Adaptive`: the precomputed values, θ̂, and the per-call law and estimator over them.
fn stateful(g: &Graph, model: &Model, decl: &Declaration, checks: &TokenStream, laws: &Laws) -> (TokenStream, TokenStream) {
    let name = &model.item.ident;
    let adaptive_name = format_ident!("{}Adaptive", name);
    let vis = &model.item.vis;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(model.n());
    let p = decl.p();
    let p_lit = Literal::usize_unsuffixed(p);

    let body_of = |law: &AdaptiveLaw| {
        let mut roots: Vec<NodeId> = law.singular.iter().map(|(v, _)| *v).collect();
        roots.push(law.control);
        roots
    };
    let mut bodies: Vec<Vec<NodeId>> = vec![body_of(&laws.regulation), laws.regulation.adaptation.clone()];
    if let Some(tracking) = &laws.tracking {
        bodies.push(body_of(tracking));
        bodies.push(tracking.adaptation.clone());
    }
    let body_refs: Vec<&[NodeId]> = bodies.iter().map(Vec::as_slice).collect();
    // As for `law()`: collection usually saves work over the plain split but can lose on deep
    // shared DAGs; keep whichever emits the least for `control` and the estimator together.
    let cost = |staged: &crate::stage::Staged| straight_line_staged(&staged.graph, model, &staged.roots, staged.base).2;
    let collected = stage_bodies(g, model, &body_refs, Level::Collect);
    let split = stage_bodies(g, model, &body_refs, Level::Split);
    let staged = if cost(&split) < cost(&collected) { split } else { collected };
    let (fields, law_roots) = static_roots(&staged);
    let (statements, values, _) = straight_line(&staged.graph, model, &law_roots);
    let (field_values, regular) = regular_test(model, &values, fields.len());

    // Root offsets of each body in `staged.roots`.
    let mut offsets = Vec::new();
    let mut at = 0;
    for b in &bodies {
        offsets.push(at);
        at += b.len();
    }
    let per_call = |law: &AdaptiveLaw, control_at: usize, rate_at: usize| {
        let singular = &law.singular;
        let u_root = staged.roots[control_at + singular.len()];
        let (st, vals, ops) = straight_line_staged(&staged.graph, model, &[u_root], staged.base);
        let u = &vals[0];
        let control = quote!({ let theta = &self.estimate; #(#st)* #u });
        let roots = &staged.roots[control_at..=control_at + singular.len()];
        let (st, vals, _) = straight_line_staged(&staged.graph, model, roots, staged.base);
        let (checked, u) = vals.split_at(singular.len());
        let u = &u[0];
        let singular_checks = checked.iter().zip(singular).map(|(v, (_, kind))| singular_check(v, *kind));
        let states = state_checks(model.n());
        let estimates = estimate_checks(p);
        let result = regular_result(model, u);
        let try_control = quote!({
            if let ::core::option::Option::Some(error) = self.gain_error {
                return ::core::result::Result::Err(error);
            }
            let theta = &self.estimate;
            #states
            #estimates
            #(#st)*
            #(#singular_checks)*
            #result
        });
        let rate_roots = &staged.roots[rate_at..rate_at + p];
        let (st, vals, rate_ops) = straight_line_staged(&staged.graph, model, rate_roots, staged.base);
        let rate = quote!({ let theta = &self.estimate; #(#st)* [#(#vals),*] });
        (control, try_control, rate, ops, rate_ops)
    };
    let (control, try_control, rate, control_ops, rate_ops) = per_call(&laws.regulation, offsets[0], offsets[1]);
    let tracking = laws.tracking.as_ref().map(|law| {
        let k = Literal::usize_unsuffixed(model.reference.as_ref().map_or(0, |r| r.values));
        let (track, try_track, rate, _, _) = per_call(law, offsets[2], offsets[3]);
        quote! {
            /// The adaptive tracking law u(x, θ̂, r) at the held estimate, as the plant's `adaptive_track`.
            #[inline]
            pub fn track(&self, x: &[#s; #n_lit], r: &[#s; #k]) -> #s #track

            /// The adaptive tracking law, checked as the plant's `try_adaptive_track`.
            #[inline]
            pub fn try_track(&self, x: &[#s; #n_lit], r: &[#s; #k]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_track

            /// θ̂' of the tracking law at the held estimate, as the plant's `tracking_adaptation`.
            #[inline]
            pub fn tracking_rate(&self, x: &[#s; #n_lit], r: &[#s; #k]) -> [#s; #p_lit] #rate

            /// The estimator's step while tracking: θ̂ ← θ̂ + dt·θ̂'(x, θ̂, r) (explicit Euler at the sample
            /// period `dt`).
            #[inline]
            pub fn update_tracking(&mut self, x: &[#s; #n_lit], r: &[#s; #k], dt: #s) {
                let rate = self.tracking_rate(x, r);
                let mut k = 0;
                while k < #p_lit {
                    self.estimate[k] += dt * rate[k];
                    k += 1;
                }
            }
        }
    });
    let gains_checked = gain_result(checks);
    let constructor = quote!({
        #gains_checked
        #(#statements)*
        #adaptive_name { #(#fields: #field_values,)* estimate, regular: #regular, gain_error: gains.err() }
    });
    let doc = format!(
        "The stateful adaptive law of [`{name}`] for firmware loops, from [`{name}::adaptive`]: it holds the \
         estimate θ̂ and the parameter-only values of the law and the estimator, precomputed. Each period: \
         `control(&x)` ({control_ops} arithmetic operations), then `update(&x, dt)` ({rate_ops} for θ̂', \
         plus {p} multiply-adds)."
    );
    let controller = controller_impl(model, &adaptive_name);
    let items = quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[allow(dead_code)]
        #vis struct #adaptive_name {
            #(#fields: #s,)*
            estimate: [#s; #p_lit],
            regular: bool,
            gain_error: ::core::option::Option<::pi_runtime::ControlError>,
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables, dead_code)]
        impl #adaptive_name {
            /// The number of states n.
            pub const STATE_DIM: usize = #n_lit;
            /// P, the number of unknowns.
            pub const UNKNOWN_DIM: usize = #p_lit;

            /// The held estimate θ̂.
            #[inline]
            pub fn estimate(&self) -> [#s; #p_lit] {
                self.estimate
            }

            /// Replaces the held estimate.
            #[inline]
            pub fn set_estimate(&mut self, estimate: [#s; #p_lit]) {
                self.estimate = estimate;
            }

            /// The adaptive law u(x, θ̂) at the held estimate, as the plant's `adaptive_control`.
            #[inline]
            pub fn control(&self, x: &[#s; #n_lit]) -> #s #control

            /// The adaptive law, checked as the plant's `try_adaptive_control`.
            #[inline]
            pub fn try_control(&self, x: &[#s; #n_lit]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_control

            /// θ̂' at the held estimate, as the plant's `adaptation`.
            #[inline]
            pub fn rate(&self, x: &[#s; #n_lit]) -> [#s; #p_lit] #rate

            /// The estimator's step: θ̂ ← θ̂ + dt·θ̂'(x, θ̂) (explicit Euler at the sample period `dt`).
            #[inline]
            pub fn update(&mut self, x: &[#s; #n_lit], dt: #s) {
                let rate = self.rate(x);
                let mut k = 0;
                while k < #p_lit {
                    self.estimate[k] += dt * rate[k];
                    k += 1;
                }
            }

            #tracking
        }

        #controller
    };
    (constructor, items)
}

/// The certificate type and call of the `check::Certify` impl a form emits (`certify_impl`):
/// for a system with unknowns, the adaptive certificate holding the form's certificate of the
/// controller, with the checks of the adaptive law; without, the form's as given.
pub fn certificate(model: &Model, certificate: TokenStream, call: TokenStream) -> (TokenStream, TokenStream) {
    use crate::symbols::SymbolKind;
    let p = model.symbols.list.iter().filter(|s| matches!(s.kind, SymbolKind::Estimate(_))).count();
    if p == 0 {
        return (certificate, call);
    }
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    let p = Literal::usize_unsuffixed(p);
    let k = Literal::usize_unsuffixed(model.reference.as_ref().map_or(0, |r| r.values));
    (
        quote!(::pi_runtime::check::AdaptiveCertificate<#certificate>),
        quote!(::pi_runtime::check::design::adaptive::<#n, #p, #k, #s, Self, _, I>(self, #call, options)),
    )
}
