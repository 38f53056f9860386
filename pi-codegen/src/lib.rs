//! The derivation behind `#[pi_system]`, as a plain library on `proc_macro2` so it can be unit
//! tested and benchmarked without a compiler round trip.
//!
//! Phases, one module each: `parse` (attribute and item) → `model` (validated declaration,
//! keeping the user's syn nodes for spans) → `lower` (expressions into the hash-consed `dag`) →
//! `structure` (strict-feedback form: γ, ϑ, λ) or `manifold` → `derive` (Theorem 1's recursion,
//! with the memoised Lie derivative of `diff`) → `emit` / `items` (straight-line code and
//! documented items). Errors from every phase are collected in one `ctxt::Ctxt`; on error the
//! struct is still emitted (`fallback`), so users see the real error and nothing else. The
//! public surface is [`expand`] (what the proc-macro calls) and [`Derivation`] (for tests and
//! benchmarks: op counts, sizes, and an interpreter of the derived law).

#![warn(missing_docs)]

mod ctxt;
mod dag;
mod derive;
mod diff;
mod emit;
mod fallback;
mod items;
mod lower;
mod manifold;
mod model;
mod parse;
mod pretty;
mod structure;

use proc_macro2::{Span, TokenStream};

use crate::ctxt::Ctxt;
use crate::dag::Graph;
use crate::lower::{lower, Scope};
use crate::model::{Form, Model};

/// A derived controller: the model, its DAG and the emitted items.
pub struct Derivation {
    model: Model,
    graph: Graph,
    emitted: items::Emitted,
    control: dag::NodeId,
}

impl Derivation {
    /// Runs every phase on `#[pi_system(attr)] item`.
    pub fn from_tokens(attr: TokenStream, item: TokenStream) -> syn::Result<Derivation> {
        let mut cx = Ctxt::new();
        let args = parse::attr_args(attr);
        let item = syn::parse2::<syn::Item>(item);
        let (args, item) = match (args, item) {
            (Ok(a), Ok(i)) => (a, i),
            (Err(mut a), Err(i)) => {
                a.combine(i);
                return Err(a);
            }
            (Err(e), _) | (_, Err(e)) => return Err(e),
        };
        let Some(model) = model::build(&mut cx, args, item) else {
            cx.check()?;
            return Err(syn::Error::new(Span::call_site(), "invalid #[pi_system] declaration"));
        };
        let mut graph = Graph::new();
        let scope = Scope { symbols: &model.symbols, allow_input: true, context: "the dynamics" };
        let omega: Vec<_> = model.dynamics.iter().map(|e| lower(&mut cx, &mut graph, &scope, e)).collect();
        let phi = match &model.form {
            Form::Manifold { manifold, .. } => {
                let scope = Scope { symbols: &model.symbols, allow_input: false, context: "the manifold Φ" };
                lower(&mut cx, &mut graph, &scope, manifold)
            }
            Form::StrictFeedback { .. } => None,
        };
        let (emitted, control) = match &model.form {
            Form::StrictFeedback { .. } => {
                // Structure is checked even when some equation failed to lower, so one compile
                // reports every problem.
                let sf = structure::strict_feedback(&mut cx, &mut graph, &model, &omega);
                cx.check()?;
                let sf = sf.ok_or_else(|| syn::Error::new(Span::call_site(), "the dynamics are not in strict-feedback form"))?;
                let t1 = derive::theorem1(&mut graph, &model, &sf);
                overflow_check(&graph)?;
                (items::theorem1(&graph, &model, &sf, &t1), t1.control)
            }
            Form::Manifold { manifold, .. } => {
                cx.check()?;
                let omega: Vec<_> = omega.into_iter().flatten().collect();
                let phi = phi.ok_or_else(|| syn::Error::new(Span::call_site(), "invalid manifold"))?;
                let law = manifold::derive(&mut cx, &mut graph, &model, omega, phi, manifold);
                cx.check()?;
                let law = law.ok_or_else(|| syn::Error::new(Span::call_site(), "invalid manifold design"))?;
                overflow_check(&graph)?;
                (items::manifold(&graph, &model, &law), law.control)
            }
        };
        Ok(Derivation { model, graph, emitted, control })
    }

    /// The number of states.
    pub fn state_dim(&self) -> usize {
        self.model.n()
    }

    /// Arithmetic operations and function calls in the emitted `control`.
    pub fn control_op_count(&self) -> usize {
        self.emitted.control_ops
    }

    /// Nodes in the expression DAG after the whole derivation.
    pub fn dag_size(&self) -> usize {
        self.graph.len()
    }

    /// Evaluates the derived law u(x) by interpreting the DAG (not the emitted code), for
    /// checking the emission against it. `parameter` gives each scalar field (and the rate) by
    /// name; `gains` are α_1..α_n of the strict-feedback form.
    pub fn evaluate_control(&self, x: &[f64], parameter: &dyn Fn(&str) -> f64, gains: &[f64]) -> f64 {
        use crate::model::SymbolKind;
        let symbols = &self.model.symbols;
        self.graph.eval(self.control, &|s| {
            let symbol = symbols.get(s);
            match symbol.kind {
                SymbolKind::State(j) => x.get(j).copied().unwrap_or(f64::NAN),
                SymbolKind::Input => f64::NAN,
                SymbolKind::Parameter | SymbolKind::Rate => parameter(&symbol.name),
                // The gain symbol is α_m/2.
                SymbolKind::Gain(m) => gains.get(m).map_or(f64::NAN, |a| a / 2.0),
            }
        })
    }

    /// The struct, unchanged, followed by the generated items.
    pub fn to_tokens(&self) -> TokenStream {
        let item = &self.model.item;
        let generated = &self.emitted.tokens;
        quote::quote!(#item #generated)
    }
}

fn overflow_check(graph: &Graph) -> syn::Result<()> {
    if graph.overflowed() {
        return Err(syn::Error::new(
            Span::call_site(),
            "an integer power in the derivation exceeds i32: use smaller `powi` exponents",
        ));
    }
    Ok(())
}

/// Expands `#[pi_system(attr)] item`: the struct and its controller, or the struct and the errors.
pub fn expand(attr: TokenStream, item: TokenStream) -> TokenStream {
    match Derivation::from_tokens(attr, item.clone()) {
        Ok(derivation) => derivation.to_tokens(),
        Err(error) => fallback::with_errors(item, error),
    }
}

