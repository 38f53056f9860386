//! Recursive P&I on a first manifold Ψ_1 of relative degree R (docs/method.md §5): `manifold = Ψ_1,
//! rate = alpha` with `alpha: [f64; R]`; each step is the four-step procedure of the manifold
//! design applied to Ψ_k, the next Ψ_{k+1} playing the input, and the input assigns Ψ_R. With
//! `reference = r`, Ψ_1 may use r, r.dot(), … and the chain is also derived as a tracking law.

mod declaration;
mod items;
mod law;
mod steps;

pub use declaration::Entry;

use syn::{Expr, Ident, Type};

use super::{checked, lowered_manifold, overflow_check, Design, Designed};
use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::model::Model;

/// The declaration: Ψ_1 as written, the `[f64; R]` rates field (its name and type, for errors)
/// and R.
pub struct Chain {
    pub manifold: Expr,
    pub rate: Ident,
    pub rates_ty: Type,
    pub order: usize,
}

impl Design for Chain {
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed> {
        let psi_1 = lowered_manifold(cx, g, model, &self.manifold, "the manifold Ψ_1")?;
        let omega: Vec<_> = omega.into_iter().flatten().collect();
        let laws = law::derive(cx, g, model, self, omega, psi_1);
        let laws = checked(cx, laws, "invalid manifold design")?;
        overflow_check(g)?;
        Ok(Designed { emitted: items::chain(g, model, &self.rate, &laws), control: laws.regulation.control, adapted: None })
    }
}
