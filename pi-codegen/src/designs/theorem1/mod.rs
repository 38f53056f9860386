//! Theorem 1 on a strict-feedback system (docs/method.md §1): `gains = alpha`, one α_m per state.

mod declaration;
pub(super) mod items;
mod law;
mod steps;
pub(in crate::designs) mod structure;

pub use declaration::Entry;

use syn::Ident;

use super::{checked, overflow_check, Design, Designed};
use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::model::Model;

/// The declaration: the `[f64; n]` field holding α_1..α_n.
pub struct Theorem1 {
    pub gains: Ident,
}

impl Design for Theorem1 {
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed> {
        // Structure is checked even when some equation failed to lower, so one compile reports
        // every problem.
        let sf = structure::strict_feedback(cx, g, model, &omega);
        let sf = checked(cx, sf, "the dynamics are not in strict-feedback form")?;
        let laws = law::theorem1(g, model, &sf);
        overflow_check(g)?;
        Ok(Designed { emitted: items::theorem1(g, model, &self.gains, &sf, &laws), control: laws.regulation.control, adapted: None })
    }
}
