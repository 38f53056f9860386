//! The manifold design's declaration: `manifold = Φ, rate = alpha`, with α a scalar field (an
//! array-typed rate selects the chain design instead).

use syn::{Field, Ident, ItemStruct};

use super::Manifold;
use crate::ctxt::Ctxt;
use crate::designs::Design;
use crate::model::{Declared, Keys, Scalar};
use crate::symbols::{SymbolKind, Symbols};
use crate::syntax::{reference_order, single_ident};

pub struct Entry;

impl crate::designs::Entry for Entry {
    fn name(&self) -> &'static str {
        "manifold"
    }

    fn keys(&self) -> &'static [&'static str] {
        &["manifold", "rate"]
    }

    fn selects(&self, keys: &Keys, _item: Option<&ItemStruct>) -> bool {
        keys.contains_key("manifold")
    }

    fn declare(&self, cx: &mut Ctxt, keys: &Keys, _item: Option<&ItemStruct>) -> Option<Box<dyn Design>> {
        let (_, manifold) = keys.get("manifold")?;
        let Some((_, value)) = keys.get("rate") else {
            cx.error_at(proc_macro2::Span::call_site(), "missing key `rate`: the manifold form needs `rate = alpha`, naming a scalar field holding α > 0 (Φ' = −(α/2)Φ)");
            return None;
        };
        match single_ident(value) {
            Some(rate) => Some(Box::new(Manifold { manifold: manifold.clone(), rate: rate.clone() })),
            None => {
                cx.error_spanned_by(value, "`rate` must name a scalar field, e.g. `rate = alpha`");
                None
            }
        }
    }
}

impl Declared for Manifold {
    fn fields(&self) -> Vec<&Ident> {
        vec![&self.rate]
    }

    fn check_field(&self, cx: &mut Ctxt, field: &Field, scalar: Scalar, _n: usize, symbols: &mut Symbols) {
        let name = &self.rate;
        if !scalar.is(&field.ty) {
            cx.error_spanned_by(
                &field.ty,
                format!(
                    "the rate field `{name}` must have type `{0}` (α > 0 in Φ' = −(α/2)Φ), or `[{0}; R]` for a manifold of relative degree R{1}",
                    scalar.name(),
                    scalar.other_scalar_hint(&field.ty)
                ),
            );
        }
        symbols.add(name.to_string(), SymbolKind::Rate);
    }

    fn missing_field(&self, _name: &Ident, item: &ItemStruct, scalar: Scalar, _n: usize, suggestion: &str) -> String {
        let rate = &self.rate;
        format!("`rate = {rate}` names no field of `{}`{suggestion}: add a field `{rate}: {}` holding α", item.ident, scalar.name())
    }

    /// Φ' = −(α/2)Φ involves one derivative of Φ beyond the highest `.dot()` in it.
    fn reference_values(&self, reference: &Ident, _n: usize) -> usize {
        reference_order(&self.manifold, reference) + 2
    }
}
