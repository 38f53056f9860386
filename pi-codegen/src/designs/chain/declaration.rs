//! The chain design's declaration: `manifold = Ψ_1, rate = alpha` with `alpha: [f64; R]`, R the
//! relative degree of Ψ_1. It shares the manifold design's keys and is selected by the rate
//! field's array type.

use syn::{Field, Ident, ItemStruct, Type};

use super::Chain;
use crate::ctxt::Ctxt;
use crate::designs::Design;
use crate::model::{Declared, Keys, Scalar};
use crate::symbols::Symbols;
use crate::syntax::{is_array_of, literal_usize, reference_order, single_ident, ungroup_type};

pub struct Entry;

impl Entry {
    /// The rate field's array type, when `manifold` is given and `rate` names an array field.
    fn rates_type<'a>(keys: &Keys, item: Option<&'a ItemStruct>) -> Option<&'a syn::TypeArray> {
        keys.get("manifold")?;
        let rate = single_ident(&keys.get("rate")?.1)?;
        let field = item?.fields.iter().find(|f| f.ident.as_ref() == Some(rate))?;
        match ungroup_type(&field.ty) {
            Type::Array(array) => Some(array),
            _ => None,
        }
    }
}

impl crate::designs::Entry for Entry {
    fn name(&self) -> &'static str {
        "chain"
    }

    fn keys(&self) -> &'static [&'static str] {
        &["manifold", "rate"]
    }

    fn selects(&self, keys: &Keys, item: Option<&ItemStruct>) -> bool {
        Entry::rates_type(keys, item).is_some()
    }

    fn declare(&self, _cx: &mut Ctxt, keys: &Keys, item: Option<&ItemStruct>) -> Option<Box<dyn Design>> {
        let array = Entry::rates_type(keys, item)?;
        let (_, manifold) = keys.get("manifold")?;
        let rate = single_ident(&keys.get("rate")?.1)?;
        Some(Box::new(Chain {
            manifold: manifold.clone(),
            rate: rate.clone(),
            rates_ty: Type::Array(array.clone()),
            // 0 when the length is not a literal; the field check reports that.
            order: literal_usize(&array.len).unwrap_or(0),
        }))
    }
}

impl Declared for Chain {
    fn fields(&self) -> Vec<&Ident> {
        vec![&self.rate]
    }

    fn check_field(&self, cx: &mut Ctxt, field: &Field, scalar: Scalar, _n: usize, symbols: &mut Symbols) {
        let name = &self.rate;
        // Not a parameter: using it in an expression gets the non-scalar-field error.
        symbols.other_fields.insert(name.to_string(), field.ty.clone());
        if self.order == 0 || !is_array_of(&field.ty, scalar.name(), self.order) {
            cx.error_spanned_by(
                &field.ty,
                format!("the rate field `{name}` must have type `[{0}; R]` with a literal R ≥ 1, one rate α_k > 0 per manifold Ψ_k of the chain (R = the relative degree of Ψ_1), or `{0}` for R = 1", scalar.name()),
            );
        }
    }

    fn missing_field(&self, _name: &Ident, item: &ItemStruct, scalar: Scalar, _n: usize, suggestion: &str) -> String {
        let rate = &self.rate;
        format!("`rate = {rate}` names no field of `{}`{suggestion}: add a field `{rate}: {}` holding α", item.ident, scalar.name())
    }

    fn gains(&self, _n: usize) -> Option<(&Ident, usize)> {
        Some((&self.rate, self.order))
    }

    /// Ψ_R' = −(α_R/2)Ψ_R involves R derivatives of Ψ_1, one more than the highest `.dot()` in
    /// each: r_0..r_{j+R} for j the highest `.dot()` order in Ψ_1.
    fn reference_values(&self, reference: &Ident, _n: usize) -> usize {
        reference_order(&self.manifold, reference) + self.order + 1
    }
}
