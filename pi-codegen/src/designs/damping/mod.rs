//! The damping (forwarding) design (docs/method.md §6): `storage = S, nominal = u0` gives
//! u = u_0(x) − L_gS(x), so that S' = L_fS + L_gS·u_0 − (L_gS)² along the closed loop.

mod declaration;
mod items;
mod law;
mod steps;

pub use declaration::Entry;

use syn::Expr;

use super::{checked, overflow_check, Design, Designed};
use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::lower::{lower, Scope};
use crate::model::Model;

/// The declaration: S and u_0 as written.
pub struct Damping {
    pub storage: Expr,
    pub nominal: Expr,
}

impl Design for Damping {
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed> {
        let symbols = &model.symbols;
        let storage = lower(cx, g, &Scope { symbols, allow_input: false, context: "the storage S" }, &self.storage);
        let nominal = lower(cx, g, &Scope { symbols, allow_input: false, context: "the nominal law u0" }, &self.nominal);
        let (storage, nominal) = checked(cx, storage.zip(nominal), "invalid damping design")?;
        let omega: Vec<_> = omega.into_iter().flatten().collect();
        let law = law::derive(cx, g, model, self, omega, storage, nominal);
        let law = checked(cx, law, "invalid damping design")?;
        overflow_check(g)?;
        Ok(Designed { emitted: items::damping(g, model, &law), control: law.control, adapted: None })
    }
}
