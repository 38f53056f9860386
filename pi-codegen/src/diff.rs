//! Exact differentiation on the DAG: memoised directional (Lie) derivatives and substitution.
//!
//! A [`Derivative`] differentiates along a vector field given as one seed per symbol
//! (`d symbol = seed`); a partial derivative is the field `{s: 1}`, the Lie derivative along the
//! open-loop dynamics is `{x_j: Ω_j}`. The memo lives as long as the `Derivative`, so every
//! level of the Theorem 1 recursion reuses the derivatives of the levels before it. Exogenous
//! signals (tracking references, docs/method.md §4) are just more seeds: `{r^(k): r^(k+1)}`.

use crate::dag::HashMap;

use crate::dag::{Function, Graph, Node, NodeId, SymbolId, SymbolSet};
use crate::symbols::Symbols;

pub struct Derivative {
    seeds: HashMap<SymbolId, NodeId>,
    seeded: SymbolSet,
    memo: HashMap<NodeId, NodeId>,
}

impl Derivative {
    /// The derivative along the field `symbol ↦ seed` (symbols not listed have derivative 0).
    pub fn along(seeds: impl IntoIterator<Item = (SymbolId, NodeId)>) -> Derivative {
        let seeds: HashMap<SymbolId, NodeId> = seeds.into_iter().collect();
        let mut seeded = SymbolSet::default();
        seeds.keys().for_each(|s| seeded.insert(*s));
        Derivative { seeds, seeded, memo: HashMap::default() }
    }

    /// d/dt of the controller's expressions: along `states` (`x_j ↦ ẋ_j`, as the design
    /// chooses which states to seed) and along the reference (`r_k ↦ r_{k+1}` for every r_k
    /// whose successor the model has, docs/method.md §4). One such `Derivative` serves a whole
    /// recursion, so tracking shares the memo, and the growth, of regulation. Every design that
    /// accepts `reference = r` differentiates in time through this.
    pub fn in_time(g: &mut Graph, symbols: &Symbols, states: impl IntoIterator<Item = (SymbolId, NodeId)>) -> Derivative {
        let mut seeds: Vec<(SymbolId, NodeId)> = states.into_iter().collect();
        for (l, k, r_k) in references(symbols) {
            if let Some(r_next) = symbols.signal(l, k + 1) {
                seeds.push((r_k, g.symbol(r_next)));
            }
        }
        Derivative::along(seeds)
    }

    /// ∂/∂symbol.
    pub fn partial(graph: &mut Graph, symbol: SymbolId) -> Derivative {
        let one = graph.constant(1.0);
        Derivative::along([(symbol, one)])
    }

    /// The derivative of `id`.
    pub fn of(&mut self, g: &mut Graph, id: NodeId) -> NodeId {
        if !g.deps(id).intersects(&self.seeded) {
            return g.constant(0.0);
        }
        if let Some(&d) = self.memo.get(&id) {
            return d;
        }
        let d = match g.node(id).clone() {
            Node::Const(_) => g.constant(0.0),
            Node::Symbol(s) => match self.seeds.get(&s) {
                Some(&seed) => seed,
                None => g.constant(0.0),
            },
            Node::Sum { terms, .. } => {
                let parts: Vec<(f64, NodeId)> =
                    terms.iter().map(|&(t, c)| (c.get(), self.of(g, t))).collect();
                g.sum(&parts)
            }
            Node::Product(factors) => {
                // Σ_i p_i f_i^(p_i − 1) f_i' Π_{j≠i} f_j^(p_j)
                let mut parts = Vec::new();
                for (i, &(f, p)) in factors.iter().enumerate() {
                    let df = self.of(g, f);
                    let Some(lowered) = p.checked_sub(1) else {
                        g.flag_overflow();
                        continue;
                    };
                    if g.as_const(df) == Some(0.0) {
                        continue;
                    }
                    let mut items: Vec<(NodeId, i32)> = factors
                        .iter()
                        .enumerate()
                        .map(|(j, &(fj, pj))| if i == j { (fj, lowered) } else { (fj, pj) })
                        .collect();
                    items.push((df, 1));
                    parts.push((f64::from(p), g.product(&items)));
                }
                g.sum(&parts)
            }
            Node::Call(function, a) => {
                let da = self.of(g, a);
                let outer = outer_derivative(g, function, a, id);
                g.mul(outer, da)
            }
            Node::Powf(a, b) => {
                // (a^b)' = a^b · (b' ln a + b a' / a)
                let da = self.of(g, a);
                let db = self.of(g, b);
                let ln_a = g.call(Function::Ln, a);
                let t1 = g.mul(db, ln_a);
                let t2 = g.product(&[(b, 1), (da, 1), (a, -1)]);
                let inner = g.add(t1, t2);
                g.mul(id, inner)
            }
        };
        self.memo.insert(id, d);
        d
    }
}

/// f'(a) for `node = f(a)`.
fn outer_derivative(g: &mut Graph, function: Function, a: NodeId, node: NodeId) -> NodeId {
    match function {
        Function::Sin => g.call(Function::Cos, a),
        Function::Cos => {
            let s = g.call(Function::Sin, a);
            g.neg(s)
        }
        // 1 + tan²a, in terms of the node itself so it shares the tan.
        Function::Tan => {
            let sq = g.powi(node, 2);
            let one = g.constant(1.0);
            g.add(one, sq)
        }
        Function::Tanh => {
            let sq = g.powi(node, 2);
            let one = g.constant(1.0);
            g.sub(one, sq)
        }
        Function::Sinh => g.call(Function::Cosh, a),
        Function::Cosh => g.call(Function::Sinh, a),
        Function::Atan => {
            let sq = g.powi(a, 2);
            let one = g.constant(1.0);
            let den = g.add(one, sq);
            g.powi(den, -1)
        }
        Function::Exp => node,
        Function::Ln => g.powi(a, -1),
        // 1 / (2 √a)
        Function::Sqrt => {
            let r = g.powi(node, -1);
            g.scale(0.5, r)
        }
    }
}

/// `id` at r ≡ 0: every reference value r_k replaced by 0 (the regulation counterpart of a
/// tracking expression, docs/method.md §4).
pub fn at_zero_reference(g: &mut Graph, symbols: &Symbols, id: NodeId) -> NodeId {
    let zero = g.constant(0.0);
    let mut substitution = Substitution::default();
    for (_, _, r_k) in references(symbols) {
        substitution.set(g, r_k, zero);
    }
    substitution.of(g, id)
}

/// Every reference value r_{l,k} of the model: `(l, k, symbol)`.
fn references(symbols: &Symbols) -> Vec<(usize, usize, SymbolId)> {
    symbols
        .list
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match s.kind {
            crate::symbols::SymbolKind::Reference(l, k) => Some((l, k, SymbolId(i as u32))),
            _ => None,
        })
        .collect()
}

/// `id` with `symbol` replaced by `value` everywhere, re-canonicalised.
pub fn substitute(g: &mut Graph, id: NodeId, symbol: SymbolId, value: NodeId) -> NodeId {
    let mut substitution = Substitution::default();
    substitution.set(g, symbol, value);
    substitution.of(g, id)
}

/// A memoised substitution of several symbols at once, re-canonicalising as it rebuilds, so
/// constants fold (a product with a factor 0 is the constant 0). Symbols can be added between
/// uses ([`set`](Self::set)): the memo keeps what does not depend on the new symbol, so a
/// forward substitution `x_{m+1} = φ_m(x*)` reuses the work of the earlier steps.
#[derive(Default)]
pub struct Substitution {
    values: HashMap<SymbolId, NodeId>,
    substituted: SymbolSet,
    memo: HashMap<NodeId, NodeId>,
}

impl Substitution {
    /// Replaces `symbol` by `value` from now on (`value` is inserted as is, not substituted).
    pub fn set(&mut self, g: &Graph, symbol: SymbolId, value: NodeId) {
        self.values.insert(symbol, value);
        self.substituted.insert(symbol);
        self.memo.retain(|&id, _| !g.depends_on(id, symbol));
    }

    /// `id` with every symbol set replaced by its value.
    pub fn of(&mut self, g: &mut Graph, id: NodeId) -> NodeId {
        if !g.deps(id).intersects(&self.substituted) {
            return id;
        }
        if let Some(&r) = self.memo.get(&id) {
            return r;
        }
        let r = match g.node(id).clone() {
            Node::Const(_) => id,
            Node::Symbol(s) => self.values.get(&s).copied().unwrap_or(id),
            Node::Sum { constant, terms } => {
                let mut parts: Vec<(f64, NodeId)> = terms.iter().map(|&(t, c)| (c.get(), self.of(g, t))).collect();
                let k = g.constant(constant.get());
                parts.push((1.0, k));
                g.sum(&parts)
            }
            Node::Product(factors) => {
                let parts: Vec<(NodeId, i32)> = factors.iter().map(|&(f, p)| (self.of(g, f), p)).collect();
                g.product(&parts)
            }
            Node::Call(function, a) => {
                let a = self.of(g, a);
                g.call(function, a)
            }
            Node::Powf(a, b) => {
                let a = self.of(g, a);
                let b = self.of(g, b);
                g.powf(a, b)
            }
        };
        self.memo.insert(id, r);
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference of a graph function of one symbol, as an independent reference.
    fn numeric(g: &Graph, id: NodeId, x: f64) -> f64 {
        let h = 1e-6 * (1.0 + x.abs());
        (g.eval(id, &|_| x + h) - g.eval(id, &|_| x - h)) / (2.0 * h)
    }

    #[test]
    fn derivatives_of_every_function_match_central_differences() {
        let x_sym = SymbolId(0);
        for (name, function) in Function::ALL {
            let mut g = Graph::new();
            let x = g.symbol(x_sym);
            let x2 = g.powi(x, 2);
            let one = g.constant(1.0);
            let arg = g.add(x2, one); // x² + 1 > 0 keeps ln and sqrt defined
            let arg = g.scale(0.3, arg);
            let e = g.call(function, arg);
            let e = g.mul(e, x);
            let d = Derivative::partial(&mut g, x_sym).of(&mut g, e);
            for &at in &[-1.3, -0.2, 0.4, 1.1] {
                let exact = g.eval(d, &|_| at);
                let approx = numeric(&g, e, at);
                // central difference truncation ~h² f''' plus rounding ~eps/h: 1e-7 relative is safe
                assert!((exact - approx).abs() <= 1e-7 * (1.0 + exact.abs()), "{name} at {at}: {exact} vs {approx}");
            }
        }
    }

    #[test]
    fn powf_and_negative_powers() {
        let x_sym = SymbolId(0);
        let mut g = Graph::new();
        let x = g.symbol(x_sym);
        let e = g.powf(x, x); // x^x
        let inv = g.powi(x, -3);
        let e = g.add(e, inv);
        let d = Derivative::partial(&mut g, x_sym).of(&mut g, e);
        for &at in &[0.5, 1.0, 2.5] {
            let exact = g.eval(d, &|_| at);
            let reference = at.powf(at) * (at.ln() + 1.0) - 3.0 * at.powi(-4);
            assert!((exact - reference).abs() <= 1e-13 * reference.abs().max(1.0));
        }
    }

    #[test]
    fn substitution_recanonicalises() {
        let (x_sym, y_sym) = (SymbolId(0), SymbolId(1));
        let mut g = Graph::new();
        let x = g.symbol(x_sym);
        let y = g.symbol(y_sym);
        let xy = g.mul(x, y);
        let s = g.call(Function::Sin, x);
        let e = g.add(s, xy);
        let zero = g.constant(0.0);
        assert_eq!(substitute(&mut g, e, y_sym, zero), s);
    }

    #[test]
    fn forward_substitution_folds_exact_zeros_and_keeps_a_valid_memo() {
        // φ_1 = −k·x, φ_2 = sin(y) + x·y + k: with x ↦ 0, then y ↦ φ_1(0) = 0, φ_2 is k.
        let (x_sym, y_sym, k_sym) = (SymbolId(0), SymbolId(1), SymbolId(2));
        let mut g = Graph::new();
        let (x, y, k) = (g.symbol(x_sym), g.symbol(y_sym), g.symbol(k_sym));
        let kx = g.mul(k, x);
        let phi_1 = g.neg(kx);
        let sin_y = g.call(Function::Sin, y);
        let xy = g.mul(x, y);
        let phi_2 = g.sum(&[(1.0, sin_y), (1.0, xy), (1.0, k)]);
        let zero = g.constant(0.0);
        let mut s = Substitution::default();
        s.set(&g, x_sym, zero);
        // Before y is set, y stays: x·y folds to 0, sin(y) + k remains (and is memoised).
        let partial = s.of(&mut g, phi_2);
        let expected = g.add(sin_y, k);
        assert_eq!(partial, expected);
        let y_star = s.of(&mut g, phi_1);
        assert_eq!(y_star, zero, "−k·0 is the constant 0, not a product evaluated to −0.0");
        s.set(&g, y_sym, y_star);
        // The memo entries that depend on y were dropped: sin(0) + k is k.
        assert_eq!(s.of(&mut g, phi_2), k);
        // Nodes not depending on a set symbol are returned as they are.
        assert_eq!(s.of(&mut g, k), k);
        assert_eq!(g.eval(phi_2, &|sym| if sym == k_sym { 2.5 } else { 0.0 }), 2.5);
    }
}
