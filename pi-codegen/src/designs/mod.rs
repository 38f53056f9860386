//! The P&I designs, one folder each behind one seam: a design owns its declaration (its keys, its
//! fields, its reference count and their checks, in `<name>/declaration.rs`), its structure check,
//! its derivation and its items. The model consults [`Registry`] to declare the design the keys
//! select; `lib.rs` lowers the dynamics and calls [`Design::derive`] once.
//!
//! Every design emits through `items::assemble` (the common methods and trait impls), so what
//! all designs share is written once.
//!
//! A new design is a folder here (`mod.rs` with its [`Design`], `declaration.rs` with its
//! [`Entry`] and [`Declared`], then its structure check, law, steps and items) and its line in
//! [`ALL`], which [`of`] reads; `model.rs` and `lib.rs` stay as they are. Besides that it needs:
//! - in `pi-runtime`: the trait its emitted impl names (exported at the crate root) and a
//!   certificate for it among the runtime's checks;
//! - its system in `pi_control::paper` (`src/paper.rs`), a gallery example under `examples/`
//!   asserted by the gallery tests, and, if it runs on a microcontroller, a law in
//!   `examples/firmware`;
//! - ui cases under `tests/ui/<name>/` for its messages, and its section and keys in
//!   docs/method.md and the README.

pub mod adaptive;
mod chain;
mod damping;
mod manifold;
mod multi_input;
mod theorem1;

use proc_macro2::Span;
use syn::ItemStruct;

use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::diff::Derivative;
use crate::lower::{lower, Scope};
use crate::items::Emitted;
use crate::model::{Declared, Designs, Keys, Model};

/// A derived design: its emitted items and the DAG root of u(x) (for `Derivation::evaluate_control`).
pub struct Designed {
    pub emitted: Emitted,
    pub control: NodeId,
    /// The adaptive laws, when the model declares `unknown` (`adaptive`).
    pub adapted: Option<adaptive::Adapted>,
}

/// One P&I design, declared ([`Declared`]) and derived.
pub trait Design: Declared {
    /// Lowers the design's own expressions, checks what it needs of the dynamics `omega` (lowered
    /// from `model.dynamics`; `None` where lowering failed), derives the law and emits the items.
    /// Errors go into `cx`, which is checked before anything is derived from a broken model.
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed>;
}

/// A design's entry in the registry: which keys are its own, whether the keys given select it,
/// and the check of those keys that declares it.
pub trait Entry {
    /// The design's folder name, which also tells entries apart.
    fn name(&self) -> &'static str;
    /// The keys this design reads besides `model::SHARED_KEYS`.
    fn keys(&self) -> &'static [&'static str];
    /// Whether the keys given (and the struct, for a field's type) select this design. Designs
    /// are tried in the order of [`ALL`]; [`DEFAULT`] is declared when none is selected.
    fn selects(&self, keys: &Keys, item: Option<&ItemStruct>) -> bool;
    /// Checks the design's keys; the design, or `None` after recording why not.
    fn declare(&self, cx: &mut Ctxt, keys: &Keys, item: Option<&ItemStruct>) -> Option<Box<dyn Design>>;
    /// Errors for this design's keys when another design is declared.
    fn stray(&self, _cx: &mut Ctxt, _keys: &Keys) {}
    /// Whether this design takes a list of inputs `input = [u1, …, um]`.
    fn several_inputs(&self) -> bool {
        false
    }
}

/// Every design, in the order the keys are tried: the first that [`Entry::selects`] is declared,
/// so a design whose keys overlap another's (the chain's `rate` array) comes before it. The
/// adaptive design comes first: it declares the design the other keys select underneath.
pub const ALL: [&dyn Entry; 6] = [&adaptive::Entry, &damping::Entry, &theorem1::Entry, &multi_input::Entry, &chain::Entry, &manifold::Entry];

/// The design declared when no design's keys are given: its check says which keys are missing.
const DEFAULT: &dyn Entry = &theorem1::Entry;

/// The design the keys select.
pub fn of(keys: &Keys, item: Option<&ItemStruct>) -> &'static dyn Entry {
    ALL.into_iter().find(|entry| entry.selects(keys, item)).unwrap_or(DEFAULT)
}

/// The design the keys select besides the adaptive option: the form the adaptive design runs on.
pub fn underneath(keys: &Keys, item: Option<&ItemStruct>) -> &'static dyn Entry {
    ALL.into_iter().filter(|entry| entry.name() != "adaptive").find(|entry| entry.selects(keys, item)).unwrap_or(DEFAULT)
}

/// The registry the model consults ([`model::Designs`](crate::model::Designs)).
pub struct Registry;

impl Designs for Registry {
    type Design = dyn Design;

    fn keys(&self) -> Vec<&'static str> {
        let mut keys: Vec<&'static str> = Vec::new();
        for key in ALL.iter().flat_map(|entry| entry.keys()) {
            if !keys.contains(key) {
                keys.push(key);
            }
        }
        keys
    }

    fn several_inputs(&self, keys: &Keys, item: Option<&ItemStruct>) -> bool {
        of(keys, item).several_inputs()
    }

    fn declare(&self, cx: &mut Ctxt, keys: &Keys, item: Option<&ItemStruct>) -> Option<Box<dyn Design>> {
        let selected = of(keys, item);
        let underneath = underneath(keys, item);
        for entry in ALL {
            if entry.name() != selected.name() && entry.name() != underneath.name() {
                entry.stray(cx, keys);
            }
        }
        selected.declare(cx, keys, item)
    }
}

/// d/dt along the drift and the reference: the field `{x_j: f_j(x), r_k: r_{k+1}}`, under which
/// the derivative of Ψ is L_fΨ + ∂_tΨ (docs/method.md §4; without a reference, L_fΨ).
pub fn time_derivative(g: &mut Graph, model: &Model, drift: &[NodeId]) -> Derivative {
    Derivative::in_time(g, &model.symbols, drift.iter().enumerate().map(|(j, &f)| (model.symbols.state(j), f)))
}

/// The derivative along the input field g: L_gΨ = ∇Ψ·g.
pub fn along_input(model: &Model, input_field: &[NodeId]) -> Derivative {
    Derivative::along(input_field.iter().enumerate().map(|(j, &g)| (model.symbols.state(j), g)))
}

/// A design's manifold `expr` lowered over the states (`context` names it in errors), once it
/// and the dynamics lowered without error.
fn lowered_manifold(cx: &mut Ctxt, g: &mut Graph, model: &Model, expr: &syn::Expr, context: &'static str) -> syn::Result<NodeId> {
    let scope = Scope { symbols: &model.symbols, allow_input: false, context };
    let manifold = lower(cx, g, &scope, expr);
    checked(cx, manifold, "invalid manifold")
}

/// The result of a design's step once it reported no error: the errors `cx` holds, else
/// `value`, or `message` where the step failed without saying why.
fn checked<T>(cx: &mut Ctxt, value: Option<T>, message: &str) -> syn::Result<T> {
    cx.check()?;
    value.ok_or_else(|| syn::Error::new(Span::call_site(), message))
}

/// An error when some integer power in the derivation overflowed i32.
fn overflow_check(graph: &Graph) -> syn::Result<()> {
    if graph.overflowed() {
        return Err(syn::Error::new(
            Span::call_site(),
            "an integer power in the derivation exceeds i32: use smaller `powi` exponents",
        ));
    }
    Ok(())
}
