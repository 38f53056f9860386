//! Several inputs, one manifold per input (docs/method.md §8): `input = [u1, …, um]`,
//! `manifold = [Φ_1, …, Φ_m]`, `rate = alpha` with `alpha: [f64; R_1 + … + R_m]`. Each output
//! gets the chain of the relative-degree design; the inputs solve D(x)u = −b(x), so that
//! Ψ' = AΨ with A block diagonal, one upper-bidiagonal block per output.

mod declaration;
mod items;
mod law;
mod steps;

pub use declaration::Entry;

use syn::{Expr, Ident, Type};

use super::{checked, overflow_check, Design, Designed};
use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::lower::{lower, Scope};
use crate::model::Model;

/// The declaration: Φ_1..Φ_m as written, the `manifold = …` value (for errors about the list as
/// a whole), the rates field (its name and type, for errors) and P as declared (0 when the length
/// is not a literal; the field check reports that).
pub struct MultiInput {
    pub manifolds: Vec<Expr>,
    pub manifold_value: Expr,
    pub rate: Ident,
    pub rates_ty: Option<Type>,
    pub order: usize,
}

impl Design for MultiInput {
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed> {
        let scope = Scope { symbols: &model.symbols, allow_input: false, context: "a manifold Φ_i" };
        let phi: Vec<Option<NodeId>> = self.manifolds.iter().map(|m| lower(cx, g, &scope, m)).collect();
        cx.check()?;
        let omega: Vec<_> = omega.into_iter().flatten().collect();
        let phi: Vec<NodeId> = phi.into_iter().flatten().collect();
        let laws = law::derive(cx, g, model, self, omega, phi);
        let laws = checked(cx, laws, "invalid several-input design")?;
        overflow_check(g)?;
        let emitted = items::multi_input(g, model, self, &laws);
        Ok(Designed { emitted, control: laws.regulation.controls[0], adapted: None })
    }
}
