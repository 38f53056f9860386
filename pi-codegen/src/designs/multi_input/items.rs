//! The methods, staged law and trait impls of a several-input system, with doc comments
//! showing every Ψ_(i,k), D_ij, b_i and u_j.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::MultiInput as Declaration;
use super::law::{MultiLaw, MultiLaws};
use crate::dag::{Graph, NodeId};
use crate::derivation::write;
use crate::emit::{literal, straight_line, straight_line_staged};
use crate::items::law::{gain_result, law_name, law_struct, regular_test, static_roots};
use crate::items::{body, gain_checks, state_checks, Emitted, Tracked};
use crate::model::Model;
use crate::pretty::formula;
use crate::stage::{stage_bodies, Level, Staged};

/// Everything the plant's and the staged law's methods are built from.
struct Shape {
    n: Literal,
    m: Literal,
    p: Literal,
    k: Literal,
    l: Literal,
    /// K·L, the length of the stacked reference a `Tracker` reads.
    kl: Literal,
    s: proc_macro2::Ident,
}

pub fn multi_input(g: &Graph, model: &Model, declaration: &Declaration, laws: &MultiLaws) -> Emitted {
    let name = &model.item.ident;
    let law = &laws.regulation;
    let m = model.inputs.len();
    let p: usize = laws.degrees.iter().sum();
    let values = laws.reference_values(model, declaration);
    let refs = model.references.len();
    let shape = Shape {
        n: Literal::usize_unsuffixed(model.n()),
        m: Literal::usize_unsuffixed(m),
        p: Literal::usize_unsuffixed(p),
        k: Literal::usize_unsuffixed(values),
        l: Literal::usize_unsuffixed(refs),
        kl: Literal::usize_unsuffixed(values * refs),
        s: model.scalar.ty(),
    };
    let Shape { n, m: m_lit, p: p_lit, s, .. } = &shape;
    let symbols = &model.symbols;
    let show = |id| formula(g, symbols, id);
    let rate_checks = gain_checks(&declaration.rate, Some(p));
    let rate = &declaration.rate;
    let inputs: Vec<String> = model.inputs.iter().map(ToString::to_string).collect();

    // dynamics(x, u)
    let (stmts, vals, _) = straight_line(g, model, &laws.omega);
    let dynamics_body = body(&stmts, quote!([#(#vals),*]));
    let mut dynamics_doc = format!("The plant's dynamics as written, `x' = f(x) + Σ_j g_j(x)·u_j`, with `u = [{}]`:\n\n", inputs.join(", "));
    for (state, &o) in model.states.iter().zip(&laws.omega) {
        dynamics_doc.push_str(&format!("- `{state}' = {}`\n", show(o)));
    }

    let chains = chains_doc(g, model, law, &inputs);
    let (stmts, vals, control_ops) = straight_line(g, model, &law.controls);
    let control_body = body(&stmts, quote!([#(#vals),*]));
    let degrees: Vec<String> = laws.degrees.iter().map(ToString::to_string).collect();
    let mut control_doc = format!(
        "The several-input P&I law (docs/method.md §8), derived symbolically at compile time. Each \
         output Φ_i gets the chain `Ψ_(i,1) = Φ_i`, `Ψ_(i,k+1) = L_fΨ_(i,k) + (α_(i,k)/2)·Ψ_(i,k)`, up to its \
         relative degree R_i, vector relative degree ({}); the inputs `[{}]` solve `D(x)·u = −b(x)` with \
         `D_ij = L_(g_j)Ψ_(i,R_i)` and `b_i = L_fΨ_(i,R_i) + (α_(i,R_i)/2)·Ψ_(i,R_i)`, in closed form \
         `u = −adj(D)·b / det D`:\n\n{chains}\n\
         with the rates `self.{rate}` = [α_(1,1), …, α_(1,R_1), α_(2,1), …] (output 1's chain first). Under \
         this law Ψ' = AΨ exactly, A = [`manifold_matrix`](Self::manifold_matrix); the n − ΣR_i \
         residual dynamics are the designer's choice of the Φ_i. Straight-line code, {control_ops} \
         arithmetic operations. Where D(x) is singular the values are not finite: use \
         [`try_control`](Self::try_control) for a typed error naming det D.",
        degrees.join(", "),
        inputs.join(", ")
    );
    if !model.references.is_empty() {
        control_doc.push_str("\n\nThis system also tracks references: this regulation law is derived on the Φ_i at r = 0; see [`track`](Self::track).");
    }
    let try_control_body = try_body(g, model, &rate_checks, law);

    let (stmts, vals, _) = straight_line(g, model, &law.outputs.iter().flat_map(|o| o.psi.clone()).collect::<Vec<_>>());
    let manifolds_body = body(&stmts, quote!([#(#vals),*]));
    let d: Vec<NodeId> = law.outputs.iter().flat_map(|o| o.decoupling.clone()).collect();
    let (stmts, vals, _) = straight_line(g, model, &d);
    let rows = vals.chunks(m).map(|row| quote!([#(#row),*]));
    let decoupling_body = body(&stmts, quote!([#(#rows),*]));
    let (stmts, vals, _) = straight_line(g, model, &[law.determinant]);
    let determinant_body = body(&stmts, vals[0].clone());
    let mut system_roots = d.clone();
    system_roots.extend(law.outputs.iter().map(|o| o.drift));
    let (stmts, vals, _) = straight_line(g, model, &system_roots);
    let (d_vals, b_vals) = vals.split_at(m * m);
    let d_rows = d_vals.chunks(m).map(|row| quote!([#(#row),*]));
    let system_body = body(&stmts, quote!(([#(#d_rows),*], [#(#b_vals),*])));
    let matrix_body = matrix_body(g, model, laws, p);
    let degrees_lit = laws.degrees.iter().map(|&d| Literal::usize_unsuffixed(d));

    let tracking = laws.tracking.as_ref().map(|t| tracking_items(g, model, &shape, &rate_checks, t, values));
    let (tracking_methods, track_ops) = match &tracking {
        Some((methods, ops)) => (methods.clone(), Some(*ops)),
        None => (quote!(), None),
    };
    let derivation = write(g, symbols, &super::steps::steps(model, declaration, laws));
    let (derivation_doc, latex_doc) = crate::items::derivation_docs(&derivation);
    let text = crate::items::raw_string(&derivation.text);
    let latex = crate::items::latex_value(&derivation, quote!(Self::derivation()));
    let staged = staged_law(g, model, &shape, &rate_checks, laws);
    let (law_method, law_items, staged_ops, staged_track_ops) = staged;
    let manifolds_doc = format!("Every Ψ_(i,k), output by output (`[Ψ_(1,1), …, Ψ_(1,R_1), Ψ_(2,1), …]`):\n\n{chains}");
    let decoupling_doc = "The decoupling matrix D(x): row i is output i, `D_ij = L_(g_j)Ψ_(i,R_i)`, column j is input j. The law divides by its determinant.";
    let determinant_doc = "det D(x), the value `try_control` tests against [`pi_runtime::SINGULARITY_TOLERANCE`] (computed as in `control`).";

    let inherent = quote! {
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl #name {
            /// The number of states n.
            pub const STATE_DIM: usize = #n;
            /// The number of inputs m.
            pub const INPUT_DIM: usize = #m_lit;
            /// The vector relative degree (R_1, …, R_m): the length of each output's chain.
            pub const RELATIVE_DEGREES: [usize; #m_lit] = [#(#degrees_lit),*];

            #[doc = #dynamics_doc]
            #[inline]
            pub fn dynamics(&self, x: &[#s; #n], u: &[#s; #m_lit]) -> [#s; #n] #dynamics_body

            #[doc = #control_doc]
            #[inline]
            pub fn control(&self, x: &[#s; #n]) -> [#s; #m_lit] #control_body

            /// The law, checked: an error for a rate α_(i,k) that is not > 0
            /// (`ControlError::NonPositiveGain`), for a non-finite state, for |det D(x)| below
            /// [`pi_runtime::SINGULARITY_TOLERANCE`] (`ControlError::SingularDecoupling`, naming
            /// the determinant), or for a non-finite result.
            #[inline]
            pub fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<[#s; #m_lit], ::pi_runtime::ControlError> #try_control_body

            #[doc = #manifolds_doc]
            #[inline]
            pub fn manifolds(&self, x: &[#s; #n]) -> [#s; #p_lit] #manifolds_body

            /// A of the closed loop Ψ' = AΨ: block diagonal, one block per output, −α_(i,k)/2 on
            /// the diagonal and 1 above it inside each block; constant.
            #[inline]
            pub fn manifold_matrix(&self) -> [[#s; #p_lit]; #p_lit] #matrix_body

            #[doc = #decoupling_doc]
            #[inline]
            pub fn decoupling_matrix(&self, x: &[#s; #n]) -> [[#s; #m_lit]; #m_lit] #decoupling_body

            /// D(x) and b(x) together, the linear system `D(x)·u = −b(x)` that `control` solves in
            /// closed form: for a solver of one's own (an allocation with constraints, say).
            /// `b_i = L_fΨ_(i,R_i) + (α_(i,R_i)/2)·Ψ_(i,R_i)`.
            #[inline]
            pub fn decoupling_system(&self, x: &[#s; #n]) -> ([[#s; #m_lit]; #m_lit], [#s; #m_lit]) #system_body

            #[doc = #determinant_doc]
            #[inline]
            pub fn decoupling_determinant(&self, x: &[#s; #n]) -> #s #determinant_body

            #[doc = #derivation_doc]
            pub fn derivation() -> &'static str {
                #text
            }

            #[doc = #latex_doc]
            pub fn derivation_latex() -> ::pi_runtime::derivation::Latex {
                #latex
            }

            #law_method
            #tracking_methods
        }
        #law_items
    };
    let traits = trait_impls(model, &shape, laws.tracking.is_some());
    Emitted {
        tokens: quote!(#inherent #traits),
        control_ops,
        derivation,
        staged_ops,
        staged_track_ops,
        tracking: laws.tracking.as_ref().zip(track_ops).map(|(law, ops)| Tracked { law: law.controls[0], ops }),
        controls: law.controls.clone(),
        methods: Vec::new(),
    }
}

/// `- Ψ_(i,k) = …`, `- D_ij = …`, `- b_i = …`, `- det D = …` and `- u_j = …`, for the docs.
fn chains_doc(g: &Graph, model: &Model, law: &MultiLaw, inputs: &[String]) -> String {
    let show = |id| formula(g, &model.symbols, id);
    let mut doc = String::new();
    for (i, output) in law.outputs.iter().enumerate() {
        for (k, &psi) in output.psi.iter().enumerate() {
            doc.push_str(&format!("- `Ψ_({},{}) = {}`\n", i + 1, k + 1, show(psi)));
        }
        for (j, &d) in output.decoupling.iter().enumerate() {
            doc.push_str(&format!("- `D_({},{}) = {}`\n", i + 1, j + 1, show(d)));
        }
        doc.push_str(&format!("- `b_{} = {}`\n", i + 1, show(output.drift)));
    }
    doc.push_str(&format!("- `det D = {}`\n", show(law.determinant)));
    for (j, &u) in law.controls.iter().enumerate() {
        doc.push_str(&format!("- `{} = {}`\n", inputs[j], show(u)));
    }
    doc
}

/// A: diagonal −α/2, and 1 above the diagonal inside each output's block.
fn matrix_body(g: &Graph, model: &Model, laws: &MultiLaws, p: usize) -> TokenStream {
    let s = model.scalar.ty();
    let p_lit = Literal::usize_unsuffixed(p);
    let (stmts, vals, _) = straight_line(g, model, &laws.diagonal);
    let zero = literal(model.scalar, 0.0);
    let one = literal(model.scalar, 1.0);
    let diagonal = vals.iter().enumerate().map(|(k, v)| {
        let k = Literal::usize_unsuffixed(k);
        quote!(a[#k][#k] = #v;)
    });
    let mut superdiagonal = Vec::new();
    let mut offset = 0;
    for &degree in &laws.degrees {
        for k in offset..offset + degree - 1 {
            let (row, column) = (Literal::usize_unsuffixed(k), Literal::usize_unsuffixed(k + 1));
            superdiagonal.push(quote!(a[#row][#column] = #one;));
        }
        offset += degree;
    }
    quote!({
        #(#stmts)*
        let mut a: [[#s; #p_lit]; #p_lit] = [[#zero; #p_lit]; #p_lit];
        #(#diagonal)*
        #(#superdiagonal)*
        a
    })
}

/// The checks of `try_control` after the state's, over the values `[det D, u_1, …, u_m]`
/// (already bound): |det D| ≥ tolerance, then every u_j finite.
fn solve_checks(determinant: &TokenStream, controls: &[TokenStream]) -> TokenStream {
    let finite = controls.iter().map(|u| {
        quote! {
            if !#u.is_finite() {
                return ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value: #u as f64 });
            }
        }
    });
    quote! {
        if !(#determinant as f64 >= ::pi_runtime::__private::SINGULARITY_TOLERANCE || #determinant as f64 <= -::pi_runtime::__private::SINGULARITY_TOLERANCE) {
            return ::core::result::Result::Err(::pi_runtime::ControlError::SingularDecoupling { determinant: #determinant as f64 });
        }
        #(#finite)*
    }
}

/// The body of `try_control` (or `try_track`).
fn try_body(g: &Graph, model: &Model, rate_checks: &TokenStream, law: &MultiLaw) -> TokenStream {
    let mut roots = vec![law.determinant];
    roots.extend(&law.controls);
    let (statements, values, _) = straight_line(g, model, &roots);
    let checks = solve_checks(&values[0], &values[1..]);
    let state_checks = state_checks(model.n());
    let controls = &values[1..];
    quote!({
        #rate_checks
        #state_checks
        #(#statements)*
        #checks
        ::core::result::Result::Ok([#(#controls),*])
    })
}

/// `REFERENCE_ORDER`, `track`, `try_track`, `tracking_manifolds`; and the op count of `track`.
fn tracking_items(
    g: &Graph,
    model: &Model,
    shape: &Shape,
    rate_checks: &TokenStream,
    law: &MultiLaw,
    values: usize,
) -> (TokenStream, usize) {
    let Shape { n, m, p, k, l, s, .. } = shape;
    let inputs: Vec<String> = model.inputs.iter().map(ToString::to_string).collect();
    let references: Vec<String> = model.references.iter().map(|r| &r.name).map(ToString::to_string).collect();
    let order = Literal::usize_unsuffixed(values - 1);
    let (stmts, vals, track_ops) = straight_line(g, model, &law.controls);
    let track_body = body(&stmts, quote!([#(#vals),*]));
    let chains = chains_doc(g, model, law, &inputs);
    let track_doc = format!(
        "The several-input tracking law (docs/method.md §4, §8): the same chains on the Φ_i with the \
         references `[{}]`, where the time derivative also runs through them (∂_t = Σ r_(l,k+1)·∂/∂r_(l,k)), \
         and `D(x, r)·u = −b(x, r)`:\n\n{chains}\n`r[l][k]` is the k-th derivative of reference l. Under this \
         law Ψ' = AΨ along (x(t), r(t)); `track(x, &[[0.0; {values}]; {}])` is `control(x)`. Straight-line \
         code, {track_ops} arithmetic operations; [`try_track`](Self::try_track) returns an error where D \
         is singular.",
        references.join(", "),
        references.len()
    );
    let try_track_body = try_body(g, model, rate_checks, law);
    let (stmts, vals, _) = straight_line(g, model, &law.outputs.iter().flat_map(|o| o.psi.clone()).collect::<Vec<_>>());
    let manifolds_body = body(&stmts, quote!([#(#vals),*]));
    let methods = quote! {
        /// The highest derivative of the references the tracking law uses: `track` takes
        /// `r[l] = [r_l, r_l', …, r_l^(REFERENCE_ORDER)]` for each reference l.
        pub const REFERENCE_ORDER: usize = #order;

        #[doc = #track_doc]
        #[inline]
        pub fn track(&self, x: &[#s; #n], r: &[[#s; #k]; #l]) -> [#s; #m] #track_body

        /// The tracking law, checked as [`try_control`](Self::try_control), with det D(x, r).
        #[inline]
        pub fn try_track(&self, x: &[#s; #n], r: &[[#s; #k]; #l]) -> ::core::result::Result<[#s; #m], ::pi_runtime::ControlError> #try_track_body

        /// Every Ψ_(i,k)(x, r) of the tracking chains, output by output; under `track`, Ψ' = AΨ.
        #[inline]
        pub fn tracking_manifolds(&self, x: &[#s; #n], r: &[[#s; #k]; #l]) -> [#s; #p] #manifolds_body
    };
    (methods, track_ops)
}

/// `law()` and `<Name>Law`: the parameter-only parts of `control` (and `track`) precomputed.
/// Returns (the `law` method, the struct and its impls, staged `control` ops, staged `track` ops).
fn staged_law(g: &Graph, model: &Model, shape: &Shape, rate_checks: &TokenStream, laws: &MultiLaws) -> (TokenStream, TokenStream, usize, Option<usize>) {
    let Shape { n, m, k, l, s, .. } = shape;
    let name = &model.item.ident;
    let law_name = law_name(model);
    let root_list = |law: &MultiLaw| {
        let mut roots = vec![law.determinant];
        roots.extend(&law.controls);
        roots
    };
    let mut bodies = vec![root_list(&laws.regulation)];
    bodies.extend(laws.tracking.as_ref().map(root_list));
    let bodies: Vec<&[NodeId]> = bodies.iter().map(Vec::as_slice).collect();
    let width = laws.regulation.controls.len() + 1;
    let ops = |staged: &Staged| straight_line_staged(&staged.graph, model, &staged.roots, staged.base).2;
    // As for one input: keep whichever staging emits the least.
    let mut staged = stage_bodies(g, model, &bodies, Level::Collect);
    let split = stage_bodies(g, model, &bodies, Level::Split);
    if ops(&split) < ops(&staged) {
        staged = split;
    }
    let (fields, law_roots) = static_roots(&staged);
    let (statements, values, _) = straight_line(&staged.graph, model, &law_roots);
    let (field_values, regular) = regular_test(model, &values, fields.len());
    let law_doc = format!(
        "The staged law: the parameter- and rate-only parts of [`control`](Self::control), computed once. \
         Build it again after changing a field. `law().control(x)` equals `control(x)` up to rounding; \
         [`{law_name}::try_control`] returns an error wherever [`try_control`](Self::try_control) does."
    );
    let gains_checked = gain_result(rate_checks);
    let method = quote! {
        #[doc = #law_doc]
        #[inline]
        pub fn law(&self) -> #law_name {
            #gains_checked
            #(#statements)*
            #law_name { #(#fields: #field_values,)* regular: #regular, gain_error: gains.err() }
        }
    };
    let per_call = |offset: usize| {
        let roots = &staged.roots[offset..offset + width];
        let (statements, values, _) = straight_line_staged(&staged.graph, model, &roots[1..], staged.base);
        let plain = quote!({ #(#statements)* [#(#values),*] });
        let (_, _, ops) = straight_line_staged(&staged.graph, model, &roots[1..], staged.base);
        let (statements, values, _) = straight_line_staged(&staged.graph, model, roots, staged.base);
        let checks = solve_checks(&values[0], &values[1..]);
        let controls = &values[1..];
        let state_checks = state_checks(model.n());
        let nan = literal(model.scalar, f64::NAN);
        let checked = quote!({
            if let ::core::option::Option::Some(error) = self.gain_error {
                return ::core::result::Result::Err(error);
            }
            #state_checks
            #(#statements)*
            #checks
            if !self.regular {
                return ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value: #nan as f64 });
            }
            ::core::result::Result::Ok([#(#controls),*])
        });
        (plain, checked, ops)
    };
    let (control_body, try_control_body, control_ops) = per_call(0);
    let track = laws.tracking.as_ref().map(|_| per_call(width));
    let track_ops = track.as_ref().map(|t| t.2);
    let track_methods = track.map(|(track_body, try_track_body, _)| {
        quote! {
            /// The tracking law, as the plant's `track`, over the same precomputed values.
            #[inline]
            pub fn track(&self, x: &[#s; #n], r: &[[#s; #k]; #l]) -> [#s; #m] #track_body

            /// The tracking law, checked as the plant's `try_track`.
            #[inline]
            pub fn try_track(&self, x: &[#s; #n], r: &[[#s; #k]; #l]) -> ::core::result::Result<[#s; #m], ::pi_runtime::ControlError> #try_track_body
        }
    });
    let struct_doc = format!(
        "The staged law of [`{name}`], from [`{name}::law`]: the values that depend only on the \
         struct's fields, precomputed, so a call of `control` does only the state-dependent work \
         ({control_ops} arithmetic operations)."
    );
    let methods = quote! {
        /// The law u(x), as the plant's `control`, over the precomputed values.
        #[inline]
        pub fn control(&self, x: &[#s; #n]) -> [#s; #m] #control_body

        /// The law, checked as the plant's `try_control`: the same errors, in the same order.
        #[inline]
        pub fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<[#s; #m], ::pi_runtime::ControlError> #try_control_body

        #track_methods
    };
    (method, law_struct(model, &struct_doc, &fields, methods), control_ops, track_ops)
}

/// The runtime trait impls: `Plant` and `Controller` with `U = [S; M]`, `MultiInputSystem`,
/// `Certify`, and with references `Tracker<N, K·L, S, [S; M]>` (the references stacked, reference
/// l's values at `[l·K, (l + 1)·K)`, as `pi_runtime::multi_input::Joint` gives them); the staged
/// law implements `Controller` and `Tracker` too.
fn trait_impls(model: &Model, shape: &Shape, tracks: bool) -> TokenStream {
    let Shape { n, m, p, k, l, kl, s } = shape;
    let name = &model.item.ident;
    let law = law_name(model);
    let unstack = quote!(let r: [[#s; #k]; #l] = ::core::array::from_fn(|l| ::core::array::from_fn(|k| r[l * #k + k])););
    let controller = |ty: &proc_macro2::Ident| {
        let tracker = tracks.then(|| {
            quote! {
                #[automatically_derived]
                impl ::pi_runtime::Tracker<#n, #kl, #s, [#s; #m]> for #ty {
                    #[inline]
                    fn track(&self, x: &[#s; #n], r: &[#s; #kl]) -> [#s; #m] {
                        #unstack
                        #ty::track(self, x, &r)
                    }
                    #[inline]
                    fn try_track(&self, x: &[#s; #n], r: &[#s; #kl]) -> ::core::result::Result<[#s; #m], ::pi_runtime::ControlError> {
                        #unstack
                        #ty::try_track(self, x, &r)
                    }
                }
            }
        });
        quote! {
            #[automatically_derived]
            impl ::pi_runtime::Controller<#n, #s, [#s; #m]> for #ty {
                #[inline]
                fn control(&self, x: &[#s; #n]) -> [#s; #m] { #ty::control(self, x) }
                #[inline]
                fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<[#s; #m], ::pi_runtime::ControlError> { #ty::try_control(self, x) }
            }
            #tracker
        }
    };
    let (plant_controller, law_controller) = (controller(name), controller(&law));
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::Plant<#n, #s, [#s; #m]> for #name {
            #[inline]
            fn dynamics(&self, x: &[#s; #n], u: [#s; #m]) -> [#s; #n] { #name::dynamics(self, x, &u) }
        }
        #plant_controller
        #law_controller
        #[automatically_derived]
        impl ::pi_runtime::MultiInputSystem<#n, #m, #p, #s> for #name {
            const RELATIVE_DEGREES: [usize; #m] = #name::RELATIVE_DEGREES;
            #[inline]
            fn manifolds(&self, x: &[#s; #n]) -> [#s; #p] { #name::manifolds(self, x) }
            #[inline]
            fn manifold_matrix(&self) -> [[#s; #p]; #p] { #name::manifold_matrix(self) }
            #[inline]
            fn decoupling_matrix(&self, x: &[#s; #n]) -> [[#s; #m]; #m] { #name::decoupling_matrix(self, x) }
            #[inline]
            fn decoupling_determinant(&self, x: &[#s; #n]) -> #s { #name::decoupling_determinant(self, x) }
        }
        #[automatically_derived]
        impl ::pi_runtime::check::Certify<#n, #s, [#s; #m]> for #name {
            type Certificate = ::pi_runtime::check::MultiInputCertificate<#n, #m, #p>;
            fn certificate<C, I>(&self, controller: &C, options: &::pi_runtime::check::CertifyOptions<#n, I, #s>) -> Self::Certificate
            where
                C: ::pi_runtime::Controller<#n, #s, [#s; #m]> + ?::core::marker::Sized,
                I: ::pi_runtime::integrate::Integrator,
            {
                ::pi_runtime::check::design::multi_input(self, controller, options)
            }
        }
    }
}
