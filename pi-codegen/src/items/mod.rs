//! Phase 6b, emission of items: what every design's items go through. Each design (in
//! `designs`) builds its [`Common`] methods and its own methods, documented with the derived
//! laws so `cargo doc` shows users what their controller is, and hands them to [`assemble`].

pub mod law;

mod tracking;

pub use tracking::{track_items, tracker_impl, Track};

use proc_macro2::{Literal, TokenStream};
use quote::{quote, ToTokens};
use syn::Ident;

use crate::dag::{Graph, NodeId};
use crate::derivation::Written;
use crate::emit::straight_line;
use crate::model::Model;
use crate::pretty::formula;

/// The generated items of one system.
pub struct Emitted {
    pub tokens: TokenStream,
    /// Operations in the body of `control`.
    pub control_ops: usize,
    /// What `derivation()` and `derivation_latex()` return.
    pub derivation: Written,
    /// Operations in the body of the staged law's `control`.
    pub staged_ops: usize,
    /// Operations in the body of the staged law's `track`, for a system with a reference.
    pub staged_track_ops: Option<usize>,
    /// The tracking law, for a system with a reference.
    pub tracking: Option<Tracked>,
    /// The DAG values each state-dependent generated method returns, by method name, for
    /// checking every method against the DAG (`Derivation::evaluate_method`).
    pub methods: Vec<(&'static str, Vec<NodeId>)>,
    /// u_1..u_m of a several-input design (empty for one input: `Designed::control`).
    pub controls: Vec<NodeId>,
}

/// The tracking law a design emitted as `track`.
pub struct Tracked {
    /// u(x, r) in the DAG.
    pub law: NodeId,
    /// Operations in the body of `track`.
    pub ops: usize,
}

pub fn body(statements: &[TokenStream], value: TokenStream) -> TokenStream {
    quote!({ #(#statements)* #value })
}

/// Several values of one law computed in one straight line by a private method, which every
/// generated method needing some of them calls: each shared node is emitted once, however many
/// methods use it. The method is `#[inline(always)]`, so each caller keeps only the part it uses
/// (the rest is dead code after inlining): `control` computes only what `control` needs.
///
/// A long staged law's method also has an out-of-line copy, `<name>_outlined` ([`Self::outline`]),
/// which the laws themselves call (`control`, `try_control`, `track`, …; [`Self::call`]).
#[derive(Clone)]
pub struct Shared {
    name: Ident,
    /// The out-of-line copy of the method, for a long staged law ([`Self::outline`]).
    outlined: Option<Ident>,
    /// The values the method returns, in order (distinct).
    roots: Vec<NodeId>,
    /// `(node a caller asks for, index into roots)`: the nodes of the law the values were
    /// derived from, which differ from `roots` when the method is a staged law's.
    keys: Vec<(NodeId, usize)>,
    /// Where the method is called: `self`, or, for the plant's methods over its staged law, a
    /// law built by `__pi_statics` first.
    on_law: bool,
}

impl Shared {
    /// The method `name` computing the law `law` and the `others` (duplicates computed once).
    /// The law is emitted first, so its code is laid out as when it is emitted alone (the
    /// others are mostly its sub-expressions, and the order of a long straight line decides what
    /// the register allocator has to spill).
    pub fn new(name: &str, law: NodeId, others: impl IntoIterator<Item = NodeId>) -> Shared {
        let mut distinct: Vec<NodeId> = vec![law];
        for r in others {
            if !distinct.contains(&r) {
                distinct.push(r);
            }
        }
        let keys = distinct.iter().enumerate().map(|(k, &r)| (r, k)).collect();
        Shared { name: quote::format_ident!("{}", name), outlined: None, roots: distinct, keys, on_law: false }
    }

    /// The method `name` of a staged law computing `roots` (staged nodes, its law `law` among
    /// them), where caller asks for `sources[k]`, the node of the unstaged law that `roots[k]`
    /// stands for.
    pub fn staged(name: &str, law: NodeId, roots: &[NodeId], sources: &[NodeId]) -> Shared {
        let mut shared = Shared::new(name, law, roots.iter().copied());
        shared.keys = sources
            .iter()
            .zip(roots)
            .map(|(&source, r)| (source, shared.roots.iter().position(|x| x == r).unwrap_or(0)))
            .collect();
        shared
    }

    /// The same values, which the laws' own methods get from an out-of-line copy of the method
    /// ([`Self::outlined_method`]), while the methods that return only some of them (ζ, φ, S)
    /// keep it inlined ([`Self::call_inlined`]), where the law's last step is dead code.
    pub fn outline(self) -> Shared {
        let outlined = Some(quote::format_ident!("{}_outlined", self.name));
        Shared { outlined, ..self }
    }

    /// The same values for the plant's own methods: [`Self::call`] first builds the staged law
    /// from the plant's fields (`__pi_statics`, bound to `__pi_law`), then calls the method on it.
    pub fn on_law(&self) -> Shared {
        Shared { on_law: true, ..self.clone() }
    }

    /// `fn name(&self, params) -> [S; K]` with the body, and the operations of the law alone
    /// (what `control` or `track` costs); fields from `statics_base` up when the values belong to
    /// a staged law (`crate::stage`).
    pub fn method(&self, g: &Graph, model: &Model, params: TokenStream, statics_base: Option<u32>) -> (TokenStream, usize) {
        let crate::emit::Body { statements, values, first_ops, .. } = crate::emit::body(g, model, &self.roots, statics_base);
        let (name, s, k) = (&self.name, model.scalar.ty(), Literal::usize_unsuffixed(self.roots.len()));
        let method = quote! {
            #[inline(always)]
            fn #name(&self, #params) -> [#s; #k] {
                #(#statements)*
                [#(#values),*]
            }
        };
        (method, first_ops)
    }

    /// The out-of-line copy of the method, `fn <name>_outlined(&self, params)` calling it with
    /// `args` (nothing unless [`Self::outline`]d).
    pub fn outlined_method(&self, model: &Model, params: TokenStream, args: TokenStream) -> TokenStream {
        let (name, s, k) = (&self.name, model.scalar.ty(), Literal::usize_unsuffixed(self.roots.len()));
        let outlined = self.outlined.iter();
        // Generic over a constant it does not use, so that it is compiled where it is called (as
        // an `#[inline]` function is), not in every crate that declares a system and never calls
        // the law.
        quote! {
            #(
                #[inline(never)]
                fn #outlined<const CALLED: bool>(&self, #params) -> [#s; #k] {
                    self.#name(#args)
                }
            )*
        }
    }

    /// `let [v0, v1, …] = self.name(args);`, which binds every value for [`Self::get`]: for the
    /// methods computing the law's value (through the out-of-line copy, where there is one).
    pub fn call(&self, args: TokenStream) -> TokenStream {
        match &self.outlined {
            Some(outlined) => self.call_named(quote!(#outlined::<true>), args),
            None => self.call_named(self.name.to_token_stream(), args),
        }
    }

    /// [`Self::call`] for the methods that return only some of the values (ζ, φ, S, …): always
    /// the inlined method, so each keeps only the part it uses.
    pub fn call_inlined(&self, args: TokenStream) -> TokenStream {
        self.call_named(self.name.to_token_stream(), args)
    }

    fn call_named(&self, name: TokenStream, args: TokenStream) -> TokenStream {
        let locals = (0..self.roots.len()).map(|k| quote::format_ident!("v{}", k));
        if self.on_law {
            quote!(let __pi_law = self.__pi_statics(); let [#(#locals),*] = __pi_law.#name(#args);)
        } else {
            quote!(let [#(#locals),*] = self.#name(#args);)
        }
    }

    /// After [`Self::call`], whether the law's parameter-only divisors are all non-zero (always,
    /// for an unstaged law).
    pub fn regular(&self) -> TokenStream {
        if self.on_law {
            quote!(__pi_law.regular)
        } else {
            quote!(true)
        }
    }

    /// The local holding `node` after [`Self::call`] (every node a method asks for is one of
    /// the roots; the tests compare each method with the DAG, so a missing one would show).
    pub fn get(&self, node: NodeId) -> TokenStream {
        match self.keys.iter().find(|(r, _)| *r == node) {
            Some(&(_, k)) => {
                let local = quote::format_ident!("v{}", k);
                quote!(#local)
            }
            None => quote!(::core::f64::NAN),
        }
    }

    /// The locals of `nodes`, in order.
    pub fn get_all(&self, nodes: &[NodeId]) -> Vec<TokenStream> {
        nodes.iter().map(|&n| self.get(n)).collect()
    }
}

/// `dynamics` of an input-affine design: its doc (every equation as written) and body.
pub fn affine_dynamics(g: &Graph, model: &Model, omega: &[NodeId]) -> (String, TokenStream) {
    let (stmts, values, _) = straight_line(g, model, omega);
    let mut doc = String::from("The plant's dynamics as written, `x' = f(x) + g(x)·u`:\n\n");
    for (state, &o) in model.states.iter().zip(omega) {
        doc.push_str(&format!("- `{state}' = {}`\n", formula(g, &model.symbols, o)));
    }
    (doc, body(&stmts, quote!([#(#values),*])))
}

/// `try_control`'s first step: an error for the first non-finite state component.
pub fn state_checks(n: usize) -> TokenStream {
    finite_checks(&quote!(x), n, quote!(NonFiniteState))
}

/// An error for the first non-finite component of the argument `array` (of length `len`), as
/// the `ControlError` variant `error` (`{ index }`).
pub fn finite_checks(array: &TokenStream, len: usize, error: TokenStream) -> TokenStream {
    let checks = (0..len).map(|i| {
        let i = Literal::usize_unsuffixed(i);
        quote! {
            if !#array[#i].is_finite() {
                return ::core::result::Result::Err(::pi_runtime::ControlError::#error { index: #i });
            }
        }
    });
    quote!(#(#checks)*)
}

/// `try_control`'s gain check: an error for the first gain (or rate) `self.<field>[m]` (or the
/// scalar `self.<field>`, for `len = None`) that is not > 0 and finite — NaN included, hence
/// `!(α > 0)`: with α ≤ 0 the assigned eigenvalue −α/2 is not stable.
pub fn gain_checks(field: &Ident, len: Option<usize>) -> TokenStream {
    positive_checks(field, len, quote!(NonPositiveGain))
}

/// [`gain_checks`] for any field that must hold values > 0 and finite, the first one that is not
/// reported as the `ControlError` variant `error` (`{ index, value }`).
pub fn positive_checks(field: &Ident, len: Option<usize>, error: TokenStream) -> TokenStream {
    let values: Vec<(usize, TokenStream)> = match len {
        Some(len) => (0..len)
            .map(|m| {
                let i = Literal::usize_unsuffixed(m);
                (m, quote!(self.#field[#i]))
            })
            .collect(),
        None => vec![(0, quote!(self.#field))],
    };
    let checks = values.into_iter().map(|(m, value)| {
        let index = Literal::usize_unsuffixed(m);
        quote! {
            if !(#value > 0.0 && #value.is_finite()) {
                return ::core::result::Result::Err(::pi_runtime::ControlError::#error { index: #index, value: #value as f64 });
            }
        }
    });
    quote!(#(#checks)*)
}

/// Bodies and docs of the methods every design generates.
pub struct Common {
    pub dynamics_doc: String,
    pub dynamics_body: TokenStream,
    pub control_doc: String,
    pub control_body: TokenStream,
    pub try_control_doc: &'static str,
    pub try_control_body: TokenStream,
    /// The design's named steps written out (`derivation::write`), for `derivation()`.
    pub derivation: Written,
    /// The staged law (`law()` and `<Name>Law`), from [`law::law`].
    pub law: law::Law,
}

/// The generated items of a design: one inherent impl with the common methods and the design's
/// own `methods`, the `Plant` and `Controller` impls and the design's trait impl `design_trait`,
/// all at the system's scalar (`Plant<N, f32>` for `scalar = f32`; `Plant<N, f64>` is `Plant<N>`).
pub fn assemble(model: &Model, common: Common, methods: TokenStream, design_trait: TokenStream, control_ops: usize) -> Emitted {
    let name = &model.item.ident;
    let derivation = common.derivation.clone();
    let (staged_ops, staged_track_ops) = (common.law.control_ops, common.law.track_ops);
    let (law_method, law_items) = (common.law.method.clone(), common.law.items.clone());
    let statics_method = common.law.statics_method.clone();
    let common = common_methods(model, common);
    let inherent = quote! {
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl #name {
            #common
            #law_method
            #statics_method
            #methods
        }
        #law_items
    };
    let plant_and_controller = plant_and_controller(model);
    let traits = quote!(#plant_and_controller #design_trait);
    Emitted { tokens: quote!(#inherent #traits), control_ops, staged_ops, staged_track_ops, derivation, tracking: None, methods: Vec::new(), controls: Vec::new() }
}

/// `STATE_DIM`, `dynamics`, `control` and `try_control`, inside the inherent impl.
fn common_methods(model: &Model, common: Common) -> TokenStream {
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    let Common { dynamics_doc, dynamics_body, control_doc, control_body, try_control_doc, try_control_body, derivation, .. } =
        common;
    let (derivation_doc, latex_doc) = derivation_docs(&derivation);
    let text = raw_string(&derivation.text);
    let latex = latex_value(&derivation, quote!(Self::derivation()));
    quote! {
        /// The number of states n.
        pub const STATE_DIM: usize = #n;

        #[doc = #dynamics_doc]
        #[inline]
        pub fn dynamics(&self, x: &[#s; #n], u: #s) -> [#s; #n] #dynamics_body

        #[doc = #control_doc]
        #[inline]
        pub fn control(&self, x: &[#s; #n]) -> #s #control_body

        #[doc = #try_control_doc]
        #[inline]
        pub fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> #try_control_body

        #[doc = #derivation_doc]
        pub fn derivation() -> &'static str {
            #text
        }

        #[doc = #latex_doc]
        pub fn derivation_latex() -> ::pi_runtime::derivation::Latex {
            #latex
        }
    }
}

/// The body of `derivation_latex()`: the text `text` returns (the generated `derivation()`)
/// with the LaTeX of its headings and names, which the runtime renders the formulas with; the
/// derivation itself is compiled in once.
pub(crate) fn latex_value(derivation: &Written, text: TokenStream) -> TokenStream {
    let names = derivation.names.iter().map(|(name, latex)| {
        let (name, latex) = (raw_string(name), raw_string(latex));
        quote!((#name, #latex))
    });
    let prose = derivation.prose.iter().map(|p| raw_string(p));
    quote!(::pi_runtime::derivation::Latex::new(#text, &[#(#names),*], &[#(#prose),*]))
}

/// `text` as a raw string literal `r#"…"#`: the derivation's backslashes (LaTeX) and line
/// breaks are written as they are, not escaped, which keeps the expansion a tenth shorter.
pub(crate) fn raw_string(text: &str) -> Literal {
    let mut hashes = String::from("#");
    while text.contains(&format!("\"{hashes}")) {
        hashes.push('#');
    }
    let source = format!("r{hashes}\"{text}\"{hashes}");
    source.parse().unwrap_or_else(|_| Literal::string(text))
}

/// A derivation this long or shorter is also shown on the doc page of `derivation()`.
const DERIVATION_SHOWN_IN_DOCS: usize = 4000;

/// The doc comments of `derivation()` and `derivation_latex()`.
pub(crate) fn derivation_docs(derivation: &Written) -> (String, String) {
    let mut text = String::from(
        "The whole derivation of [`control`](Self::control), untruncated, as plain text: the design's \
         steps in order, one `name = formula` each, every name defined before it is used. `w#1`, `w#2`, … \
         (`\\mathsf{w}_{k}` in LaTeX) name sub-expressions several steps share, written once instead \
         of expanded, or that split a long formula; no name of the system can spell them. A line \
         starting with `+` or `−` continues a long sum; a long derivation starts with a summary. The same as LaTeX: \
         [`derivation_latex`](Self::derivation_latex).",
    );
    if derivation.text.len() <= DERIVATION_SHOWN_IN_DOCS {
        text.push_str("\n\n```text\n");
        text.push_str(&derivation.text);
        text.push_str("```");
    } else {
        let lines = derivation.text.lines().count();
        text.push_str(&format!("\n\nIt has {lines} lines ({} bytes): print it.", derivation.text.len()));
    }
    let mut latex = String::from(
        "The same derivation as [`derivation`](Self::derivation), as LaTeX for the body of a document \
         that loads `amsmath`: each heading a paragraph, each group of definitions an `align*` block. \
         The value writes it out (`{}` in `format!`/`println!`, or `.to_string()`), rendering the text \
         of [`derivation`](Self::derivation) as it goes.",
    );
    if derivation.latex.len() <= DERIVATION_SHOWN_IN_DOCS {
        latex.push_str("\n\n```latex\n");
        latex.push_str(&derivation.latex);
        latex.push_str("```");
    }
    (text, latex)
}

/// The `Plant` and `Controller` impls, at the system's scalar.
fn plant_and_controller(model: &Model) -> TokenStream {
    let name = &model.item.ident;
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    let controller = controller_impl(model, name);
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::Plant<#n, #s> for #name {
            #[inline]
            fn dynamics(&self, x: &[#s; #n], u: #s) -> [#s; #n] { #name::dynamics(self, x, u) }
        }
        #controller
    }
}

/// The `Controller` impl of `ty` (the plant or its staged law) at the system's scalar,
/// forwarding to its inherent `control` and `try_control`.
pub fn controller_impl(model: &Model, ty: &Ident) -> TokenStream {
    let s = model.scalar.ty();
    let n = Literal::usize_unsuffixed(model.n());
    quote! {
        #[automatically_derived]
        impl ::pi_runtime::Controller<#n, #s> for #ty {
            #[inline]
            fn control(&self, x: &[#s; #n]) -> #s { #ty::control(self, x) }
            #[inline]
            fn try_control(&self, x: &[#s; #n]) -> ::core::result::Result<#s, ::pi_runtime::ControlError> { #ty::try_control(self, x) }
        }
    }
}
