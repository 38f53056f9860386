//! The symbol table: every name an expression may use (states, inputs, parameters, the rate, the
//! reference and its derivatives) and the internal gain symbols, each with its [`SymbolKind`].

use std::collections::HashMap;

use syn::Type;

use crate::dag::SymbolId;

#[derive(Clone, Debug, PartialEq)]
pub enum SymbolKind {
    /// 0-based state index.
    State(usize),
    /// 0-based input index: a single-input design has `Input(0)` only.
    Input(usize),
    /// A scalar field of the struct: a constant for differentiation.
    Parameter,
    /// α_m/2 for the entry α_m, 0-based, of the gains array (`Model::gains_field`): the
    /// recursions only ever use half gains.
    Gain(usize),
    /// α of the manifold form.
    Rate,
    /// r_{l,k}: reference signal l (0-based; 0 for `reference = r`) and its k-th time derivative
    /// (docs/method.md §4): r_{l,0} is the name the user gave in `reference = r` (or the l-th of
    /// `reference = [r1, r2]`), r_{l,k} (k ≥ 1) is written `r.dot()…` with k `.dot()`s.
    Reference(usize, usize),
    /// θ̂_k, the adaptive law's estimate of the k-th unknown (0-based, `designs::adaptive`): a
    /// per-call input `theta[k]`.
    Estimate(usize),
    /// γ_k of Γ = diag(γ): entry k of the adaptation field, named `field[k]`.
    AdaptationGain(usize),
}

#[derive(Clone, Debug)]
pub struct Symbol {
    pub name: String,
    pub kind: SymbolKind,
}

/// Every name an expression may use, and the internal gain symbols.
#[derive(Default)]
pub struct Symbols {
    pub list: Vec<Symbol>,
    by_name: HashMap<String, SymbolId>,
    /// Fields that exist but are not scalars (for a precise error when one is used).
    pub other_fields: HashMap<String, Type>,
}

impl Symbols {
    pub fn add(&mut self, name: String, kind: SymbolKind) -> SymbolId {
        let id = SymbolId(self.list.len() as u32);
        // Gains and the reference's derivatives have no name of their own in expressions.
        if !matches!(kind, SymbolKind::Gain(_) | SymbolKind::Reference(_, 1..) | SymbolKind::Estimate(_) | SymbolKind::AdaptationGain(_)) {
            self.by_name.insert(name.clone(), id);
        }
        self.list.push(Symbol { name, kind });
        id
    }
    pub fn lookup(&self, name: &str) -> Option<SymbolId> {
        self.by_name.get(name).copied()
    }
    pub fn get(&self, id: SymbolId) -> &Symbol {
        &self.list[id.0 as usize]
    }
    pub fn state(&self, index: usize) -> SymbolId {
        SymbolId(index as u32)
    }
    /// Names usable in expressions, in declaration order.
    pub fn names(&self) -> Vec<&str> {
        self.list
            .iter()
            .filter(|s| {
                !matches!(
                    s.kind,
                    SymbolKind::Gain(_) | SymbolKind::Rate | SymbolKind::Reference(_, 1..) | SymbolKind::Estimate(_) | SymbolKind::AdaptationGain(_)
                )
            })
            .map(|s| s.name.as_str())
            .collect()
    }
    fn find_kind(&self, kind: &SymbolKind) -> Option<SymbolId> {
        self.list.iter().position(|s| &s.kind == kind).map(|i| SymbolId(i as u32))
    }
    /// The input of a single-input design (the first of several).
    pub fn input(&self) -> SymbolId {
        self.find_kind(&SymbolKind::Input(0)).unwrap_or(SymbolId(u32::MAX))
    }
    /// Input j (0-based).
    pub fn input_at(&self, j: usize) -> SymbolId {
        self.find_kind(&SymbolKind::Input(j)).unwrap_or(SymbolId(u32::MAX))
    }
    pub fn gain(&self, index: usize) -> SymbolId {
        self.find_kind(&SymbolKind::Gain(index)).unwrap_or(SymbolId(u32::MAX))
    }
    pub fn rate(&self) -> SymbolId {
        self.find_kind(&SymbolKind::Rate).unwrap_or(SymbolId(u32::MAX))
    }
    /// r_k, if the model has a reference with at least k + 1 values.
    pub fn reference(&self, k: usize) -> Option<SymbolId> {
        self.signal(0, k)
    }
    /// r_{l,k}: the k-th derivative of reference signal l, if the model has it.
    pub fn signal(&self, l: usize, k: usize) -> Option<SymbolId> {
        self.find_kind(&SymbolKind::Reference(l, k))
    }
}
