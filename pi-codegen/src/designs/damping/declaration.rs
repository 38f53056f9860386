//! The damping design's declaration: `storage = S, nominal = u0`, which no other design's keys
//! may join.

use syn::{Ident, ItemStruct};

use super::Damping;
use crate::ctxt::Ctxt;
use crate::designs::Design;
use crate::model::{Declared, Keys};

pub struct Entry;

impl crate::designs::Entry for Entry {
    fn name(&self) -> &'static str {
        "damping"
    }

    fn keys(&self) -> &'static [&'static str] {
        &["storage", "nominal"]
    }

    fn selects(&self, keys: &Keys, _item: Option<&ItemStruct>) -> bool {
        keys.contains_key("storage")
    }

    fn declare(&self, cx: &mut Ctxt, keys: &Keys, _item: Option<&ItemStruct>) -> Option<Box<dyn Design>> {
        let (storage_key, storage) = keys.get("storage")?;
        let mut ok = true;
        for other in ["gains", "manifold"] {
            if let Some((key, _)) = keys.get(other) {
                cx.error_with_other(key, format!("`{other}` and `storage` exclude each other: `storage` selects the damping design u = u0 − L_gS on a storage function S, `{other}` another design"), storage_key, "`storage` given here");
                ok = false;
            }
        }
        if let Some((rate_key, _)) = keys.get("rate") {
            cx.error_spanned_by(rate_key, "`rate` belongs to the manifold form; the damping design has no rate: its damping term −L_gS is set by S (scale S to change it)");
            ok = false;
        }
        let nominal = match keys.get("nominal") {
            Some((_, nominal)) => Some(nominal.clone()),
            None => {
                cx.error_at(proc_macro2::Span::call_site(), "missing key `nominal`: the damping design needs `nominal = u0(x)`, the law it adds the damping −L_gS to (`nominal = 0.0` for none)");
                None
            }
        };
        let nominal = nominal.filter(|_| ok)?;
        Some(Box::new(Damping { storage: storage.clone(), nominal }))
    }

    fn stray(&self, cx: &mut Ctxt, keys: &Keys) {
        if let Some((nominal_key, _)) = keys.get("nominal") {
            cx.error_spanned_by(nominal_key, "`nominal` belongs to the damping design: give it together with `storage = S(x)` (u = u0 − L_gS)");
        }
    }
}

impl Declared for Damping {
    /// Nothing is derived with a reference (it is refused), so this only sizes its symbols.
    fn reference_values(&self, _reference: &Ident, n: usize) -> usize {
        n + 1
    }

    fn refuses_reference(&self) -> Option<&'static str> {
        Some("the damping design does not track a reference: `reference` works with Theorem 1 (`gains`) and the manifold designs (`manifold`, with a scalar or `[f64; R]` rate); remove it, or design on a manifold")
    }
}
