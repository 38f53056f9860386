//! The four steps on a designer's manifold Φ(x) = 0 (docs/method.md §2): `manifold = Φ, rate = alpha`
//! with a scalar α, the input acting on Φ directly.

/// Also the home of the items the chain design shares (`try_control`, `metric`, the trait impl).
mod declaration;
pub(super) mod items;
mod law;
mod steps;

pub use declaration::Entry;

use syn::{Expr, Ident};

use super::{checked, lowered_manifold, overflow_check, Design, Designed};
use crate::ctxt::Ctxt;
use crate::dag::{Graph, NodeId};
use crate::model::Model;

/// The declaration: Φ as written and the scalar field holding α.
pub struct Manifold {
    pub manifold: Expr,
    pub rate: Ident,
}

impl Design for Manifold {
    fn derive(&self, cx: &mut Ctxt, g: &mut Graph, model: &Model, omega: Vec<Option<NodeId>>) -> syn::Result<Designed> {
        let phi = lowered_manifold(cx, g, model, &self.manifold, "the manifold Φ")?;
        let omega: Vec<_> = omega.into_iter().flatten().collect();
        let laws = law::derive(cx, g, model, omega, phi, &self.manifold);
        let laws = checked(cx, laws, "invalid manifold design")?;
        overflow_check(g)?;
        Ok(Designed { emitted: items::manifold(g, model, &self.rate, &laws), control: laws.regulation.control, adapted: None })
    }
}
