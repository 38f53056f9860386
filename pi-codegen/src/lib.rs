//! The derivation behind `#[pi_system]`, as a plain library on `proc_macro2` so it can be unit
//! tested and benchmarked without a compiler round trip.
//!
//! Phases, one module each: `parse` (attribute and item) → `model` (the validated declaration
//! every design shares, keeping the user's syn nodes for spans; names in `symbols`, syn reading
//! in `syntax`) → `lower` (expressions into the hash-consed `dag`) → `designs` (one folder per
//! P&I design behind one seam: its declaration, its structure check, e.g. Theorem 1's
//! strict-feedback form, its derivation with the memoised Lie derivative of `diff`, and its
//! items) → `emit` / `items` (straight-line code; the items every design shares). Errors from
//! every phase are collected in one `ctxt::Ctxt`; on error the struct is still emitted
//! (`fallback`), so users see the real error and nothing else. The public surface is [`expand`]
//! (what the proc-macro calls) and [`Derivation`] (for tests and benchmarks: op counts, sizes,
//! and an interpreter of the derived law).

#![warn(missing_docs)]

mod ctxt;
mod dag;
mod derivation;
mod designs;
mod diff;
mod emit;
mod fallback;
mod items;
mod lower;
mod model;
mod parse;
mod pretty;
mod stage;
mod structure;
mod symbols;
mod syntax;

use proc_macro2::{Span, TokenStream};

use crate::ctxt::Ctxt;
use crate::dag::Graph;
use crate::lower::{lower, Scope};
use crate::model::Model;

/// A derived controller: the model, its DAG and the emitted items.
pub struct Derivation {
    model: Model,
    graph: Graph,
    emitted: items::Emitted,
    control: dag::NodeId,
    adapted: Option<designs::adaptive::Adapted>,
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
        let Some((model, design)) = model::build(&mut cx, args, item, &designs::Registry) else {
            cx.check()?;
            return Err(syn::Error::new(Span::call_site(), "invalid #[pi_system] declaration"));
        };
        let mut graph = Graph::new();
        let scope = Scope { symbols: &model.symbols, allow_input: true, context: "the dynamics" };
        let omega: Vec<_> = model.dynamics.iter().map(|e| lower(&mut cx, &mut graph, &scope, e)).collect();
        let designed = design.derive(&mut cx, &mut graph, &model, omega)?;
        let designs::Designed { emitted, control, adapted } = designed;
        Ok(Derivation { model, graph, emitted, control, adapted })
    }

    /// The number of states.
    pub fn state_dim(&self) -> usize {
        self.model.n()
    }

    /// Arithmetic operations and function calls in the emitted `control`.
    pub fn control_op_count(&self) -> usize {
        self.emitted.control_ops
    }

    /// What the generated `derivation()` returns: the design's steps as plain text.
    pub fn derivation_text(&self) -> &str {
        &self.emitted.derivation.text
    }

    /// What the generated `derivation_latex()` writes out, printed from the DAG.
    pub fn derivation_latex(&self) -> &str {
        &self.emitted.derivation.latex
    }

    /// The LaTeX of the names and of the headings the generated `derivation_latex()` renders
    /// [`Self::derivation_text`] with (`pi_runtime::derivation::Latex`).
    pub fn derivation_latex_tables(&self) -> (&[(String, String)], &[String]) {
        (&self.emitted.derivation.names, &self.emitted.derivation.prose)
    }

    /// Arithmetic operations and function calls in the staged law's `control` (the per-call part;
    /// `crate::stage` at its full level).
    pub fn staged_op_count(&self) -> usize {
        self.emitted.staged_ops
    }

    /// Per-call operations of the staged `control` at each staging level — split, cancel,
    /// collect — to show what each part buys.
    pub fn staged_op_counts(&self) -> [usize; 3] {
        [stage::Level::Split, stage::Level::Cancel, stage::Level::Collect].map(|level| {
            let staged = stage::stage(&self.graph, &self.model, &[self.control], level);
            emit::straight_line_staged(&staged.graph, &self.model, &staged.roots, staged.base).2
        })
    }

    /// Arithmetic operations and function calls in the emitted `track`, for a system with a
    /// `reference`.
    pub fn track_op_count(&self) -> Option<usize> {
        self.emitted.tracking.as_ref().map(|t| t.ops)
    }

    /// Arithmetic operations and function calls in the staged law's `track` (the per-call part),
    /// for a system with a `reference`.
    pub fn staged_track_op_count(&self) -> Option<usize> {
        self.emitted.staged_track_ops
    }

    /// Nodes in the expression DAG after the whole derivation.
    pub fn dag_size(&self) -> usize {
        self.graph.len()
    }

    /// Evaluates the derived law u(x) by interpreting the DAG (not the emitted code), for
    /// checking the emission against it. `parameter` gives each scalar field (and the rate) by
    /// name; `gains` are the entries of the gains array: α_1..α_n of the strict-feedback form,
    /// α_1..α_R of the chain design.
    pub fn evaluate_control(&self, x: &[f64], parameter: &dyn Fn(&str) -> f64, gains: &[f64]) -> f64 {
        self.evaluate(self.control, x, &[], parameter, gains)
    }

    /// Evaluates every input u_1..u_m of the derived law (one value for a single-input design)
    /// by interpreting the DAG; `gains` are the rates, output 1's chain first.
    pub fn evaluate_controls(&self, x: &[f64], parameter: &dyn Fn(&str) -> f64, gains: &[f64]) -> Vec<f64> {
        if self.emitted.controls.is_empty() {
            return vec![self.evaluate_control(x, parameter, gains)];
        }
        self.emitted.controls.iter().map(|&u| self.evaluate(u, x, &[], parameter, gains)).collect()
    }

    /// Evaluates the derived tracking law u(x, r) by interpreting the DAG, for a system with a
    /// `reference`; `r` = [r_0, r_1, …]. `None` without a reference.
    pub fn evaluate_track(&self, x: &[f64], r: &[f64], parameter: &dyn Fn(&str) -> f64, gains: &[f64]) -> Option<f64> {
        let law = self.emitted.tracking.as_ref()?.law;
        Some(self.evaluate(law, x, r, parameter, gains))
    }

    /// The values a generated method returns, by interpreting the DAG they were emitted from:
    /// `"control"`, `"virtual_controls"`, `"zeta"`, `"storage"`, `"equilibrium"`, and with a
    /// reference `"track"`, `"tracking_virtual_controls"`, `"tracking_zeta"` and
    /// `"reference_state"` (Theorem 1); `"zeta_matrix"` gives A's diagonal, then its
    /// superdiagonal ϑ_1..ϑ_{n−1}. Arguments as for [`Self::evaluate_track`]; `None` for a
    /// method the design does not list ([`Self::methods`]).
    pub fn evaluate_method(
        &self,
        method: &str,
        x: &[f64],
        r: &[f64],
        parameter: &dyn Fn(&str) -> f64,
        gains: &[f64],
    ) -> Option<Vec<f64>> {
        let (_, roots) = self.emitted.methods.iter().find(|(name, _)| *name == method)?;
        Some(self.evaluate_all(roots, x, r, &[], parameter, gains, &[]))
    }

    /// The methods [`Self::evaluate_method`] evaluates.
    pub fn methods(&self) -> Vec<&'static str> {
        self.emitted.methods.iter().map(|(name, _)| *name).collect()
    }

    /// What the generated `adaptive_derivation()` returns, for a system with `unknown`.
    pub fn adaptive_derivation_text(&self) -> Option<&str> {
        self.adapted.as_ref().map(|a| a.written.text.as_str())
    }

    /// What the generated `adaptive_derivation_latex()` writes out, printed from the DAG.
    pub fn adaptive_derivation_latex(&self) -> Option<&str> {
        self.adapted.as_ref().map(|a| a.written.latex.as_str())
    }

    /// Evaluates the adaptive law by interpreting the DAG: `(u, θ̂')` at state `x`, estimate
    /// `theta` and, with `r` non-empty and a reference declared, the tracking law at `r`.
    /// `adaptation_gains` are γ_1..γ_P. `None` without `unknown`.
    pub fn evaluate_adaptive(
        &self,
        x: &[f64],
        theta: &[f64],
        r: &[f64],
        parameter: &dyn Fn(&str) -> f64,
        gains: &[f64],
        adaptation_gains: &[f64],
    ) -> Option<(f64, Vec<f64>)> {
        let laws = &self.adapted.as_ref()?.laws;
        let law = match (&laws.tracking, r.is_empty()) {
            (Some(tracking), false) => tracking,
            _ => &laws.regulation,
        };
        let mut roots = vec![law.control];
        roots.extend(&law.adaptation);
        let values = self.evaluate_all(&roots, x, r, theta, parameter, gains, adaptation_gains);
        Some((values[0], values[1..].to_vec()))
    }

    fn evaluate(&self, root: dag::NodeId, x: &[f64], r: &[f64], parameter: &dyn Fn(&str) -> f64, gains: &[f64]) -> f64 {
        self.evaluate_all(&[root], x, r, &[], parameter, gains, &[])[0]
    }

    #[allow(clippy::too_many_arguments)]
    fn evaluate_all(
        &self,
        roots: &[dag::NodeId],
        x: &[f64],
        r: &[f64],
        theta: &[f64],
        parameter: &dyn Fn(&str) -> f64,
        gains: &[f64],
        adaptation_gains: &[f64],
    ) -> Vec<f64> {
        use crate::symbols::SymbolKind;
        let symbols = &self.model.symbols;
        self.graph.eval_all(roots, &|s| {
            let symbol = symbols.get(s);
            match symbol.kind {
                SymbolKind::State(j) => x.get(j).copied().unwrap_or(f64::NAN),
                SymbolKind::Input(_) => f64::NAN,
                SymbolKind::Parameter | SymbolKind::Rate => parameter(&symbol.name),
                // The gain symbol is α_m/2.
                SymbolKind::Gain(m) => gains.get(m).map_or(f64::NAN, |a| a / 2.0),
                // Absent values are 0: the regulation law is the tracking law at r = 0.
                SymbolKind::Reference(0, k) => r.get(k).copied().unwrap_or(0.0),
                SymbolKind::Reference(..) => 0.0,
                SymbolKind::Estimate(k) => theta.get(k).copied().unwrap_or(f64::NAN),
                SymbolKind::AdaptationGain(k) => adaptation_gains.get(k).copied().unwrap_or(f64::NAN),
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

/// The `#[pi_system]` attribute and item of chain-n, the benchmark family of docs/method.md §3:
/// `x_1' = −x_1³ + x_2`, `x_i' = x_{i−1}·sin(x_i) + x_{i+1}`, `x_n' = x_{n−1}·sin(x_n) +
/// (2 + cos x_1)·u`, gains `alpha: [f64; n]`. One definition for the growth tests, the
/// derivation tests and the benchmarks; not part of the API (hidden, and free to change).
#[doc(hidden)]
pub fn chain_family(n: usize) -> (TokenStream, TokenStream) {
    let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let dynamics: Vec<String> = (1..=n)
        .map(|i| {
            let next = if i < n { format!("x{}", i + 1) } else { "(2.0 + x1.cos()) * u".to_string() };
            if i == 1 {
                format!("-x1.powi(3) + {next}")
            } else {
                format!("x{} * x{i}.sin() + {next}", i - 1)
            }
        })
        .collect();
    let attr = format!("state = [{}], input = u, gains = alpha, dynamics = [{}]", states.join(", "), dynamics.join(", "));
    let item = format!("pub struct Chain{n} {{ pub alpha: [f64; {n}] }}");
    // Both strings are valid Rust token text by construction.
    (attr.parse().unwrap_or_default(), item.parse().unwrap_or_default())
}

/// Expands `#[pi_system(attr)] item`: the struct and its controller, or the struct and the errors.
pub fn expand(attr: TokenStream, item: TokenStream) -> TokenStream {
    match Derivation::from_tokens(attr, item.clone()) {
        Ok(derivation) => derivation.to_tokens(),
        Err(error) => fallback::with_errors(item, error),
    }
}

