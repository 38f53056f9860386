//! Theorem 1's declaration: `gains = alpha`, naming the `[f64; n]` field of α_1..α_n; it is also
//! the design declared when no design's keys are given, so its check names the keys missing.

use syn::{Field, Ident, ItemStruct};

use super::Theorem1;
use crate::ctxt::Ctxt;
use crate::designs::Design;
use crate::model::{Declared, Keys, Scalar};
use crate::symbols::Symbols;
use crate::syntax::{is_array_of, single_ident};

pub struct Entry;

impl crate::designs::Entry for Entry {
    fn name(&self) -> &'static str {
        "theorem1"
    }

    fn keys(&self) -> &'static [&'static str] {
        &["gains"]
    }

    fn selects(&self, keys: &Keys, _item: Option<&ItemStruct>) -> bool {
        keys.contains_key("gains")
    }

    fn declare(&self, cx: &mut Ctxt, keys: &Keys, _item: Option<&ItemStruct>) -> Option<Box<dyn Design>> {
        let Some((gains_key, value)) = keys.get("gains") else {
            cx.error_at(
                proc_macro2::Span::call_site(),
                "missing key `gains`: name the `[f64; n]` field holding α_1..α_n, e.g. `gains = alpha` (or give `manifold = Φ(x)` and `rate` for the manifold design, or `storage = S(x)` and `nominal = u0(x)` for the damping design)",
            );
            return None;
        };
        if let Some((manifold_key, _)) = keys.get("manifold") {
            cx.error_with_other(manifold_key, "`manifold` and `gains` exclude each other: `gains` selects Theorem 1 (strict-feedback form), `manifold` the design on a chosen manifold Φ(x) = 0 with `rate`", gains_key, "`gains` given here");
            return None;
        }
        if let Some((rate_key, _)) = keys.get("rate") {
            cx.error_spanned_by(rate_key, "`rate` belongs to the manifold form (`manifold = …`); with `gains` each α_m comes from the gains array");
        }
        match single_ident(value) {
            Some(gains) => Some(Box::new(Theorem1 { gains: gains.clone() })),
            None => {
                cx.error_spanned_by(value, "`gains` must name a field of type `[f64; n]`, e.g. `gains = alpha`");
                None
            }
        }
    }
}

impl Declared for Theorem1 {
    fn fields(&self) -> Vec<&Ident> {
        vec![&self.gains]
    }

    fn check_field(&self, cx: &mut Ctxt, field: &Field, scalar: Scalar, n: usize, symbols: &mut Symbols) {
        let name = &self.gains;
        // Not a parameter: using it in an expression gets the non-scalar-field error.
        symbols.other_fields.insert(name.to_string(), field.ty.clone());
        if !is_array_of(&field.ty, scalar.name(), n) {
            cx.error_spanned_by(
                &field.ty,
                format!(
                    "the gains field `{name}` must have type `[{}; {n}]` (one gain α_m > 0 per state, n = {n}){}",
                    scalar.name(),
                    scalar.other_scalar_hint(&field.ty)
                ),
            );
        }
    }

    fn missing_field(&self, _name: &Ident, item: &ItemStruct, scalar: Scalar, n: usize, suggestion: &str) -> String {
        let gains = &self.gains;
        format!("`gains = {gains}` names no field of `{}`{suggestion}: add a field `{gains}: [{}; {n}]` holding α_1..α_n", item.ident, scalar.name())
    }

    fn gains(&self, n: usize) -> Option<(&Ident, usize)> {
        Some((&self.gains, n))
    }

    /// φ_0 = r_0, and the recursion differentiates it once per state: r_0..r_n.
    fn reference_values(&self, _reference: &Ident, n: usize) -> usize {
        n + 1
    }
}
