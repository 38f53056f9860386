//! The P&I designs, one module each behind the [`Design`] seam: a design owns its structure
//! check, its derivation and its items; `lib.rs` lowers the dynamics and calls [`of`] once.
//!
//! Every design emits through `items::assemble` (the common methods and trait impls), so what
//! all designs share is written once. Adding a design: a module here, a `Form` variant in
//! `model`, and its line in [`of`]. The adaptive design (`unknown`, `adaptation`) is an option on
//! top of a form, applied in [`derive`].

pub mod adaptive;
mod chain;
mod damping;
mod manifold;
mod theorem1;

use proc_macro2::Span;

use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::diff::Derivative;
use crate::items::Emitted;
use crate::model::{Form, Model};

/// A derived design: its emitted items and the DAG root of u(x) (for `Derivation::evaluate_control`).
pub struct Designed {
    pub emitted: Emitted,
    pub control: NodeId,
}

/// One P&I design.
pub trait Design {
    /// Lowers the design's own expressions, checks what it needs of the dynamics `omega` (lowered
    /// from `model.dynamics`; `None` where lowering failed), derives the law and emits the items.
    /// Errors go into `cx`, which is checked before anything is derived from a broken model.
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed>;
}

/// The design the attribute asks for: the one dispatch from `Form` to design.
pub fn of(form: &Form) -> Box<dyn Design + '_> {
    match form {
        Form::StrictFeedback { gains } => Box::new(theorem1::Theorem1 { gains }),
        Form::Manifold { manifold, rate } => Box::new(manifold::Manifold { manifold, rate }),
        Form::Chain { manifold, rate, rates_ty, order } => Box::new(chain::Chain { manifold, rate, rates_ty, order: *order }),
        Form::Damping { storage, nominal } => Box::new(damping::Damping { storage, nominal }),
    }
}

/// Derives the model's design, and on top of it the adaptive design when the model declares
/// `unknown` and `adaptation`.
pub fn derive(cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<(Designed, Option<adaptive::Adapted>)> {
    match &model.adaptive {
        None => Ok((of(&model.form).derive(cx, g, model, omega)?, None)),
        Some(declaration) => {
            let (designed, adapted) = adaptive::Adaptive { base: of(&model.form), declaration }.derive(cx, g, model, omega)?;
            Ok((designed, Some(adapted)))
        }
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
