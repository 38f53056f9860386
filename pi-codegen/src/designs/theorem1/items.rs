//! The methods and trait impls of a Theorem 1 system, with doc comments showing the laws.

use proc_macro2::Literal;
use quote::quote;
use syn::Ident;

use super::law::{Laws, Theorem1};
use super::structure::StrictFeedback;
use crate::dag::{Graph, NodeId};
use crate::items::law::{law_with, Singular, TrackLaw, OUTLINED_FROM_OPS};
use crate::emit::{literal, op_count, straight_line};
use crate::items::{assemble, body, gain_checks, state_checks, track_items, Common, Emitted, Shared, Track, Tracked};
use crate::model::Model;
use crate::derivation::write;
use crate::pretty::{doc_line, formula};

const TRY_CONTROL_DOC: &str = "Theorem 1's control law, checked: an error for a gain α_m that is not > 0 (`ControlError::NonPositiveGain`), for a non-finite state, for |ϑ_m(x)| or |λ(x)| below [`pi_runtime::SINGULARITY_TOLERANCE`], or for a non-finite result.";

const TRY_TRACK_DOC: &str = "Theorem 1's tracking law, checked: an error for a gain α_m that is not > 0 (`ControlError::NonPositiveGain`), for a non-finite state, for |ϑ_m(x)| or |λ(x)| below [`pi_runtime::SINGULARITY_TOLERANCE`], or for a non-finite result (e.g. a non-finite reference value).";

pub fn theorem1(g: &Graph, model: &Model, gains: &Ident, sf: &StrictFeedback, laws: &Laws) -> Emitted {
    let t1 = &laws.regulation;
    let n = model.n();
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let symbols = &model.symbols;
    let state_names: Vec<String> = model.states.iter().map(|s| s.to_string()).collect();
    let gain_checks = gain_checks(gains, Some(n));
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

    let mut singular: Vec<(NodeId, Singular)> =
        sf.theta.iter().enumerate().map(|(m, &theta)| (theta, Singular::Coupling(m + 1))).collect();
    singular.push((sf.lambda, Singular::InputGain));
    // The plant's `try_track` checks the same ϑ_m and λ as `try_control` (they depend on x only).
    let values = model.reference.as_ref().map_or(n + 1, |r| r.values);
    let track =
        laws.tracking.as_ref().map(|tracking| TrackLaw { control: tracking.control, singular: singular.clone(), values });
    // Every state-dependent value of a law is computed by the staged law's private per-call
    // method, which the plant's methods call too, over the staged values built from its fields:
    // the recursion is emitted once per law, and the plant's `control` costs what the staged
    // one does plus the parameter-only values.
    // ζ_m = x_m − φ_{m−1}, S = ½ Σ ζ_m² and A's diagonal −α_m/2 are written from the virtual
    // controls and the gains where they are used, so ζ is exactly x − φ.
    let control_extra: Vec<NodeId> = t1.virtual_controls.clone();
    let track_extra: Vec<NodeId> = laws.tracking.as_ref().map_or(Vec::new(), |t| t.virtual_controls.clone());
    let law = law_with(g, model, t1.control, &control_extra, &singular, &gain_checks, track, &track_extra);
    // The plant keeps its own emission of the law where that is the cheaper `control`: a short
    // law (not called out of line) whose staged values, computed on every call of the plant's
    // methods, cost more operations than staging saves (E1–E3, measured with callgrind); a
    // short law is cheap to emit twice. And in f32, where the staged law's precomputed
    // parameter products are rounded to f32 before they meet the state, and the linearisation
    // the certificate takes by finite differences notices (E2 f32: inconclusive eigenvalues).
    let short = law.control_ops < OUTLINED_FROM_OPS;
    let own = matches!(model.scalar, crate::model::Scalar::F32)
        || (short && op_count(g, model, &[t1.control], None) <= law.statics_ops + law.control_ops);
    // The plant's own method of a law: its couplings, λ (for the checks) and `extra`, then u.
    let own_law = |name: &str, law: NodeId, extra: &[NodeId], params: proc_macro2::TokenStream| {
        let mut roots: Vec<NodeId> = sf.theta.clone();
        roots.push(sf.lambda);
        roots.extend(extra);
        let shared = Shared::new(name, law, roots);
        let (method, ops) = shared.method(g, model, params, None);
        (shared, method, ops)
    };
    let (shared, shared_method, law_ops) = if own {
        own_law("__pi_regulation", t1.control, &control_extra, quote!(x: &[#s; #n_lit]))
    } else {
        (law.control.on_law(), quote!(), law.statics_ops + law.control_ops)
    };
    let call = shared.call(quote!(x));
    let part = shared.call_inlined(quote!(x));

    // control
    let control_ops = law_ops;
    let u = shared.get(t1.control);
    // As the staged law's `control`: unchecked (a parameter-only divisor that vanished is
    // reported by `try_control`).
    let control_body = quote!({ #call #u });
    let mut control_doc = format!(
        "Theorem 1's control law (P&I on a strict-feedback system), derived symbolically at compile time:\n\n\
         `u(x) = −(γ_n + b_n)/λ`, where `b_m = (α_m/2)·(x_m − φ_{{m−1}}) − φ_{{m−1}}'` (φ_0 = 0, φ' the time \
         derivative along the open loop, γ and λ as in [`dynamics`](Self::dynamics), φ_m as in \
         [`virtual_controls`](Self::virtual_controls)), with α_m = `self.{gains}[m−1]`. Written out:\n\n{}\n\n\
         Every step (γ_i, ϑ_i, λ, each φ_m' and b_m and φ_m, u) in full, shared sub-expressions named once: \
         [`derivation()`](Self::derivation), or as LaTeX [`derivation_latex()`](Self::derivation_latex).\n\n\
         Straight-line code, {control_ops} arithmetic operations; \
         no allocation, no panic. Where λ(x) or some ϑ_m(x) vanish the value is not finite: use \
         [`try_control`](Self::try_control) to get an error instead.",
        doc_line("u", g, symbols, t1.control)
    );
    if let Some(reference) = &model.reference {
        control_doc.push_str(&format!(
            "\n\nThis system also tracks `reference = {}`: this regulation law is the law at r ≡ 0; see [`track`](Self::track).",
            reference.name
        ));
    }

    let try_control_body = checked(model, sf, &gain_checks, &shared, quote!(x), t1.control);

    // virtual controls, zeta, storage
    let values = shared.get_all(&t1.virtual_controls);
    let virtual_body = quote!({ #part [#(#values),*] });
    let mut virtual_doc = String::from(
        "The virtual control laws `[φ_0 = 0, φ_1(x), …, φ_{n−1}(x)]` of Theorem 1: φ_m is the value \
         x_{m+1} is steered to, and `Ψ_m = x_{m+1} − φ_m(x) = 0` is the implicit manifold of step m.\n\n",
    );
    for (m, &phi) in t1.virtual_controls.iter().enumerate().skip(1) {
        virtual_doc.push_str(&format!("- `φ_{m} = {}`\n", formula(g, symbols, phi)));
    }
    let zetas = zeta_values(&shared.get_all(&t1.virtual_controls));
    let zeta_body = quote!({ #part [#(#zetas),*] });
    let squares = zetas.iter().map(|z| quote!((#z) * (#z)));
    let half = literal(model.scalar, 0.5);
    let storage_body = quote!({ #part #half * (#(#squares)+*) });

    // equilibrium by forward substitution, x*_1 = 0, x*_{m+1} = φ_m(x*), done in the DAG.
    let equilibrium = crate::emit::body(g, model, &t1.equilibrium, None);
    let (stmts, values) = (&equilibrium.statements, &equilibrium.values);
    let equilibrium_body = quote!({ #(#stmts)* [#(#values),*] });
    let zero = literal(model.scalar, 0.0);

    // A(x): diagonal −α_m/2, superdiagonal ϑ_m(x).
    let gains_field = model.gains_field();
    let diagonal = (0..n).map(|m| {
        let m = Literal::usize_unsuffixed(m);
        quote!(a[#m][#m] = -(#half * self.#gains_field[#m]);)
    });
    let superdiagonal = sf.theta.iter().enumerate().map(|(m, &theta)| {
        let v = shared.get(theta);
        let (r, c) = (Literal::usize_unsuffixed(m), Literal::usize_unsuffixed(m + 1));
        quote!(a[#r][#c] = #v;)
    });
    let zeta_matrix_body = quote!({
        #part
        let mut a: [[#s; #n_lit]; #n_lit] = [[#zero; #n_lit]; #n_lit];
        #(#diagonal)*
        #(#superdiagonal)*
        a
    });

    let (track_shared, track_method, track_ops) = match (&laws.tracking, own) {
        (Some(tracking), true) => {
            let k_lit = Literal::usize_unsuffixed(model.reference.as_ref().map_or(n + 1, |r| r.values));
            let (shared, method, ops) =
                own_law("__pi_tracking", tracking.control, &track_extra, quote!(x: &[#s; #n_lit], r: &[#s; #k_lit]));
            (Some(shared), method, ops)
        }
        _ => (law.track.as_ref().map(Shared::on_law), quote!(), law.statics_ops + law.track_ops.unwrap_or(0)),
    };
    let tracking = laws
        .tracking
        .as_ref()
        .zip(track_shared.as_ref())
        .map(|(tracking, shared)| tracking_items(g, model, &gains, &gain_checks, sf, tracking, shared, track_ops));
    let (tracking_methods, tracker, track_ops) = match tracking {
        Some((methods, tracker, ops)) => (methods, tracker, Some(ops)),
        None => (quote!(), quote!(), None),
    };
    let derivation = write(g, symbols, &super::steps::steps(model, &gains, sf, laws));
    let common = Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc: TRY_CONTROL_DOC, try_control_body, derivation, law };
    let methods = quote! {
        #shared_method
        #track_method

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

        #tracking_methods
    };
    let design_trait = quote! {
        #[automatically_derived]
        impl ::pi_runtime::PiSystem<#n_lit, #s> for #name {
            #[inline]
            fn virtual_controls(&self, x: &[#s; #n_lit]) -> [#s; #n_lit] { #name::virtual_controls(self, x) }
            #[inline]
            fn zeta(&self, x: &[#s; #n_lit]) -> [#s; #n_lit] { #name::zeta(self, x) }
            #[inline]
            fn storage(&self, x: &[#s; #n_lit]) -> #s { #name::storage(self, x) }
            #[inline]
            fn equilibrium(&self) -> [#s; #n_lit] { #name::equilibrium(self) }
            #[inline]
            fn zeta_matrix(&self, x: &[#s; #n_lit]) -> [[#s; #n_lit]; #n_lit] { #name::zeta_matrix(self, x) }
        }
        #tracker
    };
    let certify = certify_impl(
        model,
        quote!(::pi_runtime::check::Certificate<#n_lit>),
        quote!(::pi_runtime::check::design::theorem1(self, controller, options)),
    );
    let design_trait = quote!(#design_trait #certify);
    let mut emitted = assemble(model, common, methods, design_trait, control_ops);
    emitted.tracking = laws.tracking.as_ref().zip(track_ops).map(|(law, ops)| Tracked { law: law.control, ops });
    let mut zeta_matrix = t1.diagonal.clone();
    zeta_matrix.extend(&sf.theta);
    emitted.methods = vec![
        ("control", vec![t1.control]),
        ("virtual_controls", t1.virtual_controls.clone()),
        ("zeta", t1.zeta.clone()),
        ("storage", vec![t1.storage]),
        ("zeta_matrix", zeta_matrix),
        ("equilibrium", t1.equilibrium.clone()),
    ];
    if let Some(tracking) = &laws.tracking {
        emitted.methods.extend([
            ("track", vec![tracking.control]),
            ("tracking_virtual_controls", tracking.virtual_controls.clone()),
            ("tracking_zeta", tracking.zeta.clone()),
            ("reference_state", tracking.equilibrium.clone()),
        ]);
    }
    emitted
}

/// ζ_m = x_m − φ_{m−1} from the locals `phis` of φ_0..φ_{n−1}.
fn zeta_values(phis: &[proc_macro2::TokenStream]) -> Vec<proc_macro2::TokenStream> {
    phis.iter()
        .enumerate()
        .map(|(m, phi)| {
            let m = Literal::usize_unsuffixed(m);
            quote!(x[#m] - #phi)
        })
        .collect()
}

/// The body of `try_control` (or `try_track`, for the tracking law `u`): the gains, then the
/// law plus its singular values from the shared method, checked.
fn checked(
    model: &Model,
    sf: &StrictFeedback,
    gain_checks: &proc_macro2::TokenStream,
    shared: &Shared,
    args: proc_macro2::TokenStream,
    u: NodeId,
) -> proc_macro2::TokenStream {
    // All values first, then the checks: on a singular state the law's value is simply not used.
    let call = shared.call(args);
    let regular = shared.regular();
    let thetas = shared.get_all(&sf.theta);
    let (lambda, u) = (shared.get(sf.lambda), shared.get(u));
    let checks = thetas.iter().enumerate().map(|(m, v)| {
        let equation = Literal::usize_unsuffixed(m + 1);
        quote! {
            if !is_regular(#v as f64) {
                return ::core::result::Result::Err(::pi_runtime::ControlError::SingularCoupling { equation: #equation, value: #v as f64 });
            }
        }
    });
    let state_checks = state_checks(model.n());
    quote! {{
        #[inline(always)]
        fn is_regular(v: f64) -> bool {
            v >= ::pi_runtime::__private::SINGULARITY_TOLERANCE || v <= -::pi_runtime::__private::SINGULARITY_TOLERANCE
        }
        #gain_checks
        #state_checks
        #call
        #(#checks)*
        if !is_regular(#lambda as f64) {
            return ::core::result::Result::Err(::pi_runtime::ControlError::SingularInputGain { value: #lambda as f64 });
        }
        if #u.is_finite() && #regular {
            ::core::result::Result::Ok(#u)
        } else {
            let value = if #regular { #u as f64 } else { f64::NAN };
            ::core::result::Result::Err(::pi_runtime::ControlError::NonFiniteOutput { value })
        }
    }}
}

/// The tracking methods (docs/method.md §4) and the `Tracker` impl, and the op count of `track`.
fn tracking_items(
    g: &Graph,
    model: &Model,
    gains: &str,
    gain_checks: &proc_macro2::TokenStream,
    sf: &StrictFeedback,
    tracking: &Theorem1,
    shared: &Shared,
    track_ops: usize,
) -> (proc_macro2::TokenStream, proc_macro2::TokenStream, usize) {
    let n = model.n();
    let s = model.scalar.ty();
    let n_lit = Literal::usize_unsuffixed(n);
    let symbols = &model.symbols;
    let values = model.reference.as_ref().map_or(n + 1, |r| r.values);
    let k_lit = Literal::usize_unsuffixed(values);
    let r_name = model.reference.as_ref().map(|r| r.name.to_string()).unwrap_or_default();

    let call = shared.call(quote!(x, r));
    let part = shared.call_inlined(quote!(x, r));

    let u = shared.get(tracking.control);
    let track_body = quote!({ #call #u });
    let primes: Vec<String> = (0..values).map(|k| format!("{r_name}{}", "'".repeat(k))).collect();
    let track_doc = format!(
        "Theorem 1's tracking law (docs/method.md §4): x_1 follows the reference `{r_name}`. Derived symbolically at \
         compile time by the recursion from φ_0 = {r_name}, the Lie derivative running over the states and the \
         reference (each r_k with time derivative r_(k+1)):\n\n\
         `u(x, r) = {}`\n\n\
         with `r = [{}]` (the reference and its derivatives) and α_m = `self.{gains}[m−1]`. Under this law the \
         tracking errors ζ (`tracking_zeta`, ζ_1 = x_1 − {r_name}) obey ζ' = A(x) ζ exactly, as in regulation; \
         `track(x, &[0.0; {values}])` is `control(x)`. Straight-line code, {track_ops} arithmetic operations. \
         Where λ(x) or some ϑ_m(x) vanish the value is not finite: use [`try_track`](Self::try_track) to get an \
         error instead.",
        formula(g, symbols, tracking.control),
        primes.join(", ")
    );
    let try_track_body = checked(model, sf, gain_checks, &shared, quote!(x, r), tracking.control);

    let phis = shared.get_all(&tracking.virtual_controls);
    let virtual_body = quote!({ #part [#(#phis),*] });
    let mut virtual_doc = format!(
        "The tracking virtual controls `[φ_0 = {r_name}, φ_1(x, r), …, φ_{{n−1}}(x, r)]`: φ_m is the value \
         x_{{m+1}} is steered to while x_1 follows `{r_name}`.\n\n"
    );
    for (m, &phi) in tracking.virtual_controls.iter().enumerate().skip(1) {
        virtual_doc.push_str(&format!("- `φ_{m} = {}`\n", formula(g, symbols, phi)));
    }
    let zetas = zeta_values(&phis);
    let zeta_body = quote!({ #part [#(#zetas),*] });

    // The desired trajectory by forward substitution, x_1 = r_0, x_{m+1} = φ_m(x, r), done in the
    // DAG, so a component that is exactly zero folds to +0.0.
    let desired = crate::emit::body(g, model, &tracking.equilibrium, None);
    let (stmts, xd) = (&desired.statements, &desired.values);
    let reference_state_body = quote!({ #(#stmts)* [#(#xd),*] });

    let track = Track { track_doc, track_body, try_track_doc: TRY_TRACK_DOC, try_track_body };
    let (common_tracking, tracker) = track_items(model, values, track);
    let methods = quote! {
        #common_tracking

        #[doc = #virtual_doc]
        #[inline]
        pub fn tracking_virtual_controls(&self, x: &[#s; #n_lit], r: &[#s; #k_lit]) -> [#s; #n_lit] #virtual_body

        /// The tracking errors ζ_m = x_m − φ_{m−1}(x, r), ζ_1 = x_1 − r_0; under `track` they obey
        /// ζ' = A(x) ζ with the same A(x) as regulation (`zeta_matrix`).
        #[inline]
        pub fn tracking_zeta(&self, x: &[#s; #n_lit], r: &[#s; #k_lit]) -> [#s; #n_lit] #zeta_body

        /// The desired trajectory x_d for the reference values `r`: the state where
        /// `tracking_zeta` = 0 (`x_1 = r_0`, `x_{m+1} = φ_m(x, r)`).
        #[inline]
        pub fn reference_state(&self, r: &[#s; #k_lit]) -> [#s; #n_lit] #reference_state_body
    };
    (methods, tracker, track_ops)
}

/// The `check::Certify` impl of a design at the system's scalar: `certificate` is the design's
/// certificate type, `call` the expression computing it from `self`, `controller` and `options`.
pub(in crate::designs) fn certify_impl(
    model: &Model,
    certificate: proc_macro2::TokenStream,
    call: proc_macro2::TokenStream,
) -> proc_macro2::TokenStream {
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    // With unknowns the system's certificate is the adaptive design's, holding this one.
    let (certificate, call) = crate::designs::adaptive::certificate(model, certificate, call);
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::check::Certify<#n, #s> for #name {
            type Certificate = #certificate;
            fn certificate<C, I>(&self, controller: &C, options: &::pi_runtime::check::CertifyOptions<#n, I, #s>) -> #certificate
            where
                C: ::pi_runtime::Controller<#n, #s> + ?::core::marker::Sized,
                I: ::pi_runtime::integrate::Integrator,
            {
                #call
            }
        }
    }
}
