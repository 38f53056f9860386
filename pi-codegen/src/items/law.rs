//! The staged law of every design: `<Name>Law`, a `Copy` struct of the parameter-only values
//! (computed once by the plant's `law()`), with per-call `control` and `try_control` over them
//! and the `Controller` (and, with a reference, `Tracker`) impl at the system's scalar. The
//! split itself is `crate::stage`.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::{controller_impl, state_checks, tracker_impl, Shared};
use crate::dag::{Graph, NodeId};
use crate::emit::{literal, op_count, static_field};
use crate::model::Model;
use crate::stage::{stage_bodies_counted, Level, Staged};

/// A value the law divides by, checked by `try_control` (in this order, after the state).
#[derive(Clone, Copy)]
pub enum Singular {
    /// ϑ_m of Theorem 1, m 1-based: `ControlError::SingularCoupling`.
    Coupling(usize),
    /// λ of Theorem 1: `ControlError::SingularInputGain`.
    InputGain,
    /// L_gΦ of the manifold design: `ControlError::SingularManifoldGain`.
    ManifoldGain,
}

/// The tracking law of a system with a reference, staged with its control law.
pub struct TrackLaw {
    /// u(x, r) in the DAG.
    pub control: NodeId,
    /// The values the plant's `try_track` checks, in its order.
    pub singular: Vec<(NodeId, Singular)>,
    /// K, the number of reference values `track` takes.
    pub values: usize,
}

/// The staged-law items of one system.
pub struct Law {
    /// `fn __pi_statics(&self) -> <Name>Law`, for the plant's inherent impl: the precomputed
    /// values without the gain checks, which the plant's own methods build their law from.
    pub statics_method: TokenStream,
    /// Operations of `__pi_statics`.
    pub statics_ops: usize,
    /// The per-call values of `control`, for the plant's methods: [`Shared::on_law`].
    pub control: Shared,
    /// The per-call values of `track`, for a system with a reference.
    pub track: Option<Shared>,
    /// `pub fn law(&self) -> <Name>Law`, for the plant's inherent impl.
    pub method: TokenStream,
    /// The struct, its inherent impl and its `Controller` (and `Tracker`) impl.
    pub items: TokenStream,
    /// Operations in the staged `control`.
    pub control_ops: usize,
    /// Operations in the staged `track`, for a system with a reference.
    pub track_ops: Option<usize>,
}

/// The name of the staged law of `model`'s struct.
pub fn law_name(model: &Model) -> Ident {
    format_ident!("{}Law", model.item.ident)
}

/// Stages `control` (and the singular values `singular` that `try_control` checks), and with it
/// `track`'s law, if any, for `track` and `try_track` (and the `Tracker` impl).
/// `gain_checks` are the plant's checks of its gains or rates (`items::gain_checks`, written
/// against `self`): `law()` runs them once and the staged `try_control` returns their error, so
/// it refuses exactly where the plant's does.
pub fn law(
    g: &Graph,
    model: &Model,
    control: NodeId,
    singular: &[(NodeId, Singular)],
    gain_checks: &TokenStream,
    track: Option<TrackLaw>,
) -> Law {
    law_with(g, model, control, &[], singular, gain_checks, track, &[])
}

/// [`law`], whose per-call methods also return the values `control_extra` (with `control`)
/// and `track_extra` (with `track`), so the plant's methods that need them (ζ, the virtual
/// controls, …) project the staged law instead of emitting the recursion once more.
#[allow(clippy::too_many_arguments)]
pub fn law_with(
    g: &Graph,
    model: &Model,
    control: NodeId,
    control_extra: &[NodeId],
    singular: &[(NodeId, Singular)],
    gain_checks: &TokenStream,
    track: Option<TrackLaw>,
    track_extra: &[NodeId],
) -> Law {
    let name = &model.item.ident;
    let law_name = law_name(model);
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());

    // Control and tracking are staged together, so both read one set of precomputed fields.
    let body = |singular: &[(NodeId, Singular)], u: NodeId| {
        let mut roots: Vec<NodeId> = singular.iter().map(|(r, _)| *r).collect();
        roots.push(u);
        roots
    };
    // The laws' own bodies first; the values the plant's other methods project come after them,
    // staged with them but not counted in how they are staged.
    let mut owned = vec![body(singular, control)];
    owned.extend(track.as_ref().map(|track| body(&track.singular, track.control)));
    let counted = owned.len();
    owned.push(control_extra.to_vec());
    if track.is_some() {
        owned.push(track_extra.to_vec());
    }
    let bodies: Vec<&[NodeId]> = owned.iter().map(Vec::as_slice).collect();
    // Where each body's roots start in `Staged::roots`.
    let starts: Vec<usize> = bodies.iter().scan(0, |at, b| { let start = *at; *at += b.len(); Some(start) }).collect();
    let counted_len = starts.get(counted).copied().unwrap_or(0);
    // Collection is meant to save work over the plain split, but its local rules can lose on
    // deep shared DAGs (chain-n: +4 %); keep whichever emits the least (ties to collection).
    // `Level::Cancel` is skipped: it never beat both on the benchmark systems, and every level
    // costs one more emission of the law at compile time. The cost is `control`'s first (the law
    // a regulation loop runs), then all roots: staged with `track`, the shared sums differ.
    let ops = |staged: &Staged, roots: &[NodeId]| op_count(&staged.graph, model, roots, Some(staged.base));
    let control = |staged: &Staged| ops(staged, &staged.roots[..=singular.len()]);
    let mut staged = stage_bodies_counted(g, model, &bodies, counted, Level::Collect);
    let split = stage_bodies_counted(g, model, &bodies, counted, Level::Split);
    let (collected, plain) = (control(&staged), control(&split));
    // All roots are counted only to break a tie, and differ from control's only with `track`.
    let tie = plain == collected
        && counted > 1
        && ops(&split, &split.roots[..counted_len]) < ops(&staged, &staged.roots[..counted_len]);
    if plain < collected || tie {
        staged = split;
    }
    // law(): the precomputed values, and whether every one is finite and no divisor vanished.
    let (fields, law_roots) = static_roots(&staged);
    let crate::emit::Body { statements, values, ops: statics_ops, .. } = crate::emit::body(&staged.graph, model, &law_roots, None);
    let (field_values, regular) = regular_test(model, &values, fields.len());
    let law_doc = format!(
        "The staged control law: the parameter- and gain-only parts of [`control`](Self::control), \
         computed once. Build it again after changing a field. `law().control(x)` equals \
         `control(x)` up to rounding; [`{law_name}::try_control`] returns an error wherever \
         [`try_control`](Self::try_control) does."
    );
    let gains_checked = gain_result(gain_checks);
    let method = quote! {
        #[doc = #law_doc]
        #[inline]
        pub fn law(&self) -> #law_name {
            #gains_checked
            #law_name { gain_error: gains.err(), ..self.__pi_statics() }
        }
    };
    let statics_method = quote! {
        #[inline(always)]
        fn __pi_statics(&self) -> #law_name {
            #(#statements)*
            #law_name { #(#fields: #field_values,)* regular: #regular, gain_error: ::core::option::Option::None }
        }
    };

    let params = quote!(x: &[#s; #n]);
    // A law's roots and sources: its own body's, then its projected values'.
    let parts = |own: usize, extra: usize| {
        let mut roots = staged.roots[starts[own]..starts[own] + bodies[own].len()].to_vec();
        roots.extend(&staged.roots[starts[extra]..starts[extra] + bodies[extra].len()]);
        let mut sources = bodies[own].to_vec();
        sources.extend(bodies[extra]);
        (roots, sources)
    };
    let (roots, sources) = parts(0, counted);
    let (control_method, control_body, try_control_body, control_ops, control_shared) =
        per_call(&staged, model, &roots, &sources, singular, "__pi_control", params, quote!(x));
    let mut track_shared = None;
    let track = track.map(|track| {
        let (roots, sources) = parts(1, counted + 1);
        let k = Literal::usize_unsuffixed(track.values);
        let params = quote!(x: &[#s; #n], r: &[#s; #k]);
        let (method, body, try_body, ops, shared) =
            per_call(&staged, model, &roots, &sources, &track.singular, "__pi_track", params, quote!(x, r));
        track_shared = Some(shared);
        (k, body, try_body, ops, method)
    });
    let track_ops = track.as_ref().map(|t| t.3);

    let struct_doc = format!(
        "The staged control law of [`{name}`], from [`{name}::law`]: the values that depend only on \
         the struct's fields, precomputed, so a call of `control` does only the state-dependent \
         work ({control_ops} arithmetic operations)."
    );
    // The runtime traits at the system's scalar (`Controller<N, f32>` for `scalar = f32`), as the
    // plant implements them.
    let tracker = track.as_ref().map(|(k, _, _, _, _)| tracker_impl(model, &law_name, k));
    let controller = controller_impl(model, &law_name);
    let controller = quote!(#controller #tracker);
    let track_methods = track.map(|(k, track_body, try_track_body, _, method)| {
        quote! {
            #method

            /// The tracking law u(x, r), as the plant's `track`, over the same precomputed values
            /// (the reference values `r` are per-call inputs).
            #[inline]
            pub fn track(&self, x: &[#s; #n], r: &[#s; #k]) -> #s #track_body

            /// The tracking law, checked as the plant's `try_track`: the same errors, in the same
            /// order, as [`try_control`](Self::try_control), for the tracking law's values.
            #[inline]
            pub fn try_track(&self, x: &[#s; #n], r: &[#s; #k]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_track_body
        }
    });
    let methods = quote! {
        #control_method

        /// The control law u(x), as the plant's `control`, over the precomputed values.
        #[inline]
        pub fn control(&self, x: &[#s; #n]) -> #s #control_body

        /// The control law, checked as the plant's `try_control`: an error for a gain or rate
        /// that is not > 0, for a non-finite state, for a singular value the law divides by,
        /// or for a non-finite result.
        #[inline]
        pub fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_control_body

        #track_methods
    };
    let items = law_struct(model, &struct_doc, &fields, methods);
    let items = quote!(#items #controller);
    Law { method, items, control_ops, track_ops, statics_method, statics_ops, control: control_shared, track: track_shared }
}

/// `<Name>Law`: the struct of the precomputed `fields`, whether they are regular and the gain
/// error `law()` found, and its inherent impl with `STATE_DIM` and the per-call `methods`.
pub(crate) fn law_struct(model: &Model, doc: &str, fields: &[Ident], methods: TokenStream) -> TokenStream {
    let law_name = law_name(model);
    let vis = &model.item.vis;
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[allow(dead_code)]
        #vis struct #law_name {
            #(#fields: #s,)*
            regular: bool,
            gain_error: ::core::option::Option<::pi_runtime::ControlError>,
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables, dead_code)]
        impl #law_name {
            /// The number of states n.
            pub const STATE_DIM: usize = #n;

            #methods
        }
    }
}

/// A per-call law of this many operations or more is called out of line by `control`, `track`
/// and their checked forms, staged and the plant's (`Shared::outline`).
// Measured with callgrind (benches/expansion.sh's method): LLVM compiles a long straight line
// alone into fewer instructions per call than inlined into a caller that returns one of its
// values (chain-9, 1,120 operations, and up; the 10-state system), while on a short one the call,
// the values returned through memory and the parameters no longer folded into the law cost more
// (chain-8, 741 operations, and down; E1–E3).
pub(crate) const OUTLINED_FROM_OPS: usize = 1000;

/// The per-call law at `staged.roots[offset..]` (its `singular` values, then u): the private
/// method `name(params)` computing them, the bodies calling it unchecked and checked as the
/// plant's `try_control`/`try_track`, and the unchecked op count.
#[allow(clippy::too_many_arguments)]
fn per_call(
    staged: &Staged,
    model: &Model,
    roots: &[NodeId],
    sources: &[NodeId],
    singular: &[(NodeId, Singular)],
    name: &str,
    params: TokenStream,
    args: TokenStream,
) -> (TokenStream, TokenStream, TokenStream, usize, Shared) {
    let u_root = roots[singular.len()];
    let shared = Shared::staged(name, u_root, roots, sources);
    let (method, ops) = shared.method(&staged.graph, model, params.clone(), Some(staged.base));
    let shared = if ops >= OUTLINED_FROM_OPS { shared.outline() } else { shared };
    let outlined = shared.outlined_method(model, params, args.clone());
    let method = quote!(#method #outlined);
    let call = shared.call(args);
    let u = shared.get(sources[singular.len()]);
    let body = quote!({ #call #u });

    // The same checks, in the same order, as the plant's.
    let checked: Vec<TokenStream> = sources[..singular.len()].iter().map(|&r| shared.get(r)).collect();
    let checks = checked.iter().zip(singular).map(|(v, &(_, kind))| singular_check(v, kind));
    let state_checks = state_checks(model.n());
    let result = regular_result(model, &u);
    let try_body = quote! {{
        if let ::core::option::Option::Some(error) = self.gain_error {
            return ::core::result::Result::Err(error);
        }
        #state_checks
        #call
        #(#checks)*
        #result
    }};
    (method, body, try_body, ops, shared)
}

/// `let gains = …;`, the result of the gain checks `checks` (written against `self`) run once, for
/// `law()` to store the first error: the staged `try_control` returns it.
pub(crate) fn gain_result(checks: &TokenStream) -> TokenStream {
    quote! {
        let gains: ::core::result::Result<(), ::pi_runtime::ControlError> = (|| {
            #checks
            ::core::result::Result::Ok(())
        })();
    }
}

/// The staged `try_control`'s last step: `Ok(u)` for a finite `u` when the precomputed values are
/// regular, else `NonFiniteOutput` (NaN for irregular values: a parameter-only divisor that
/// vanished makes the unstaged law non-finite even where staging cancelled the division).
pub(crate) fn regular_result(model: &Model, u: &TokenStream) -> TokenStream {
    let nan = literal(model.scalar, f64::NAN);
    quote! {
        if #u.is_finite() && self.regular {
            ::core::result::Result::Ok(#u)
        } else {
            let value = if self.regular { #u } else { #nan };
            ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value: value as f64 })
        }
    }
}

/// The check of a value `v` the law divides by: an error of kind `kind` when |v| is below
/// `SINGULARITY_TOLERANCE`.
pub(crate) fn singular_check(v: &TokenStream, kind: Singular) -> TokenStream {
    let error = match kind {
        Singular::Coupling(m) => {
            let m = Literal::usize_unsuffixed(m);
            quote!(::pi_runtime::ControlError::SingularCoupling { equation: #m, value: #v as f64 })
        }
        Singular::InputGain => quote!(::pi_runtime::ControlError::SingularInputGain { value: #v as f64 }),
        Singular::ManifoldGain => quote!(::pi_runtime::ControlError::SingularManifoldGain { value: #v as f64 }),
    };
    quote! {
        if !(#v as f64 >= ::pi_runtime::__private::SINGULARITY_TOLERANCE || #v as f64 <= -::pi_runtime::__private::SINGULARITY_TOLERANCE) {
            return ::core::result::Result::Err(#error);
        }
    }
}

/// The staged law's stored values: a field per parameter-only value, and the roots that compute
/// them followed by the divisors the law needs.
pub(crate) fn static_roots(staged: &Staged) -> (Vec<Ident>, Vec<NodeId>) {
    let fields = staged.statics.iter().map(|&(k, _)| static_field(k as u32)).collect();
    let mut roots: Vec<NodeId> = staged.statics.iter().map(|&(_, e)| e).collect();
    roots.extend(&staged.denominators);
    (fields, roots)
}

/// Splits the values of [`static_roots`] into the fields' values and the test that every one is
/// finite and no divisor vanished.
pub(crate) fn regular_test<'v>(model: &Model, values: &'v [TokenStream], fields: usize) -> (&'v [TokenStream], TokenStream) {
    let (field_values, denominators) = values.split_at(fields);
    let zero = literal(model.scalar, 0.0);
    let regular = field_values
        .iter()
        .map(|v| quote!(#v.is_finite()))
        .chain(denominators.iter().map(|d| quote!(#d != #zero)))
        .fold(quote!(true), |acc, c| quote!(#acc && #c));
    (field_values, regular)
}
