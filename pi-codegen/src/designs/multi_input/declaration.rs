//! The several-input design's declaration: `input = [u1, …, um]` and `manifold = [Φ_1, …, Φ_m]`
//! (one per input; either list selects the design), `rate = alpha` with `alpha: [f64; P]`,
//! P = ΣR_i, and optionally `reference = r` or `reference = [r1, …, rL]`. The relative degrees,
//! and so whether P is right, are decided in `law`.

use proc_macro2::Span;
use syn::{Expr, Field, Ident, ItemStruct, Type};

use super::MultiInput;
use crate::ctxt::Ctxt;
use crate::designs::Design;
use crate::model::{Declared, Keys, Scalar};
use crate::symbols::Symbols;
use crate::syntax::{is_array_of, literal_usize, reference_order, single_ident, ungroup, ungroup_type};

pub struct Entry;

/// The number of entries of a key's value: the length of a list, 1 for anything else.
fn count(keys: &Keys, key: &str) -> Option<usize> {
    keys.get(key).map(|(_, value)| match ungroup(value) {
        Expr::Array(list) => list.elems.len(),
        _ => 1,
    })
}

fn is_list(keys: &Keys, key: &str) -> bool {
    keys.get(key).is_some_and(|(_, value)| matches!(ungroup(value), Expr::Array(_)))
}

impl crate::designs::Entry for Entry {
    fn name(&self) -> &'static str {
        "multi_input"
    }

    fn keys(&self) -> &'static [&'static str] {
        &["manifold", "rate"]
    }

    fn selects(&self, keys: &Keys, _item: Option<&ItemStruct>) -> bool {
        is_list(keys, "input") || is_list(keys, "manifold")
    }

    fn several_inputs(&self) -> bool {
        true
    }

    fn declare(&self, cx: &mut Ctxt, keys: &Keys, item: Option<&ItemStruct>) -> Option<Box<dyn Design>> {
        // `gains` and `storage` select their designs first (`designs::ALL`), which refuse a list of
        // inputs themselves.
        let mut ok = true;
        let Some((_, manifold_value)) = keys.get("manifold") else {
            cx.error_at(Span::call_site(), "missing key `manifold`: with several inputs give one manifold per input, e.g. `manifold = [q1 - c1, q2 - c2]` (docs/method.md §8)");
            return None;
        };
        let manifolds: Vec<Expr> = match ungroup(manifold_value) {
            Expr::Array(list) => list.elems.iter().cloned().collect(),
            single => vec![single.clone()],
        };
        if let Some(inputs) = count(keys, "input") {
            if manifolds.len() != inputs {
                cx.error_spanned_by(
                    manifold_value,
                    format!(
                        "{} manifold{} for {inputs} input{}: the several-input design needs one manifold Φ_i per input, so that D(x)u = −b(x) is square; give exactly {inputs} manifolds",
                        manifolds.len(),
                        if manifolds.len() == 1 { "" } else { "s" },
                        if inputs == 1 { "" } else { "s" },
                    ),
                );
                ok = false;
            } else if inputs > 3 {
                cx.error_spanned_by(
                    manifold_value,
                    format!("{inputs} inputs: the several-input design solves D(x)u = −b(x) in closed form, for at most 3 inputs; split the plant into loops of at most 3 inputs"),
                );
                ok = false;
            }
        }
        let rate = match keys.get("rate") {
            None => {
                cx.error_at(Span::call_site(), "missing key `rate`: name a `[f64; P]` field holding the rates α_(i,k), P = R_1 + … + R_m, output 1's chain first, e.g. `rate = alpha`");
                None
            }
            Some((_, value)) => match single_ident(value) {
                Some(r) => Some(r.clone()),
                None => {
                    cx.error_spanned_by(value, "`rate` must name a field of type `[f64; P]`, e.g. `rate = alpha`");
                    None
                }
            },
        }?;
        let rates_ty = item
            .and_then(|item| item.fields.iter().find(|f| f.ident.as_ref() == Some(&rate)))
            .map(|f| ungroup_type(&f.ty).clone());
        let order = match &rates_ty {
            Some(Type::Array(array)) => literal_usize(&array.len).unwrap_or(0),
            _ => 0,
        };
        ok.then(|| Box::new(MultiInput { manifolds, manifold_value: manifold_value.clone(), rate, rates_ty, order }) as Box<dyn Design>)
    }
}

impl Declared for MultiInput {
    fn fields(&self) -> Vec<&Ident> {
        vec![&self.rate]
    }

    /// The rates field must be `[S; P]` with a literal P ≥ 1.
    fn check_field(&self, cx: &mut Ctxt, field: &Field, scalar: Scalar, _n: usize, symbols: &mut Symbols) {
        // Not a parameter: using it in an expression gets the non-scalar-field error.
        symbols.other_fields.insert(self.rate.to_string(), field.ty.clone());
        if self.order == 0 || !is_array_of(&field.ty, scalar.name(), self.order) {
            cx.error_spanned_by(
                &field.ty,
                format!(
                    "the rate field `{}` must have type `[{}; P]` with a literal P ≥ 1: one rate α_(i,k) > 0 per manifold Ψ_(i,k), P = R_1 + … + R_m (the relative degrees of Φ_1..Φ_m), output 1's chain first",
                    self.rate,
                    scalar.name()
                ),
            );
        }
    }

    fn missing_field(&self, _name: &Ident, item: &ItemStruct, scalar: Scalar, _n: usize, suggestion: &str) -> String {
        format!(
            "`rate = {0}` names no field of `{1}`{suggestion}: add a field `{0}: [{2}; P]` holding the rates α_(i,k), P = R_1 + … + R_m, output 1's chain first",
            self.rate,
            item.ident,
            scalar.name()
        )
    }

    fn gains(&self, _n: usize) -> Option<(&Ident, usize)> {
        Some((&self.rate, self.order))
    }

    /// Enough values for any relative degree R_i ≤ n: the law uses r_(l,0..o+R_i), o the highest
    /// `.dot()` of the reference in any Φ_i, and one more gives the last a time derivative. The
    /// count `track` takes is decided from the R_i found ([`super::law::MultiLaws::reference_values`]).
    fn reference_values(&self, reference: &Ident, n: usize) -> usize {
        self.manifolds.iter().map(|phi| reference_order(phi, reference)).max().unwrap_or(0) + n + 2
    }
}
