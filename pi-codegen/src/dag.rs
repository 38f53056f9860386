//! The expression DAG: hash-consed nodes in canonical form, so equal expressions are one node.
//!
//! Canonical form (docs/method.md §3): n-ary sums with like terms collected and one folded constant,
//! n-ary products with powers collected (a product never carries a numeric factor: `3·x·y` is the
//! sum term `(x·y, 3)`), constants folded. Products of sums are never expanded, which is what keeps
//! the Theorem 1 recursion polynomial in the number of states.

use std::collections::{HashMap as StdMap, HashSet as StdSet};
use std::hash::{BuildHasherDefault, Hasher};

/// The hasher of the derivation's maps, whose keys are node ids, symbols and nodes (a few words
/// each): one rotate, xor and multiply per word (the scheme of rustc's FxHash). Cargo builds proc
/// macros without optimisation, where SipHash was a tenth of the macro's time; the keys are the
/// macro's own, so there is no hostile input for a keyed hash to defend against.
#[derive(Clone, Copy, Default)]
pub(crate) struct WordHasher(u64);

impl WordHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for WordHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]));
        }
        for &b in chunks.remainder() {
            self.add(b as u64);
        }
    }
    fn write_u8(&mut self, v: u8) {
        self.add(v as u64)
    }
    fn write_u32(&mut self, v: u32) {
        self.add(v as u64)
    }
    fn write_u64(&mut self, v: u64) {
        self.add(v)
    }
    fn write_usize(&mut self, v: usize) {
        self.add(v as u64)
    }
}

/// A map with [`WordHasher`].
pub(crate) type HashMap<K, V> = StdMap<K, V, BuildHasherDefault<WordHasher>>;
/// A set with [`WordHasher`].
pub(crate) type HashSet<K> = StdSet<K, BuildHasherDefault<WordHasher>>;

/// Index of a node in a [`Graph`]. Ids of equal expressions are equal.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct NodeId(u32);

/// Index of a symbol (state, input, parameter, gain) in the model's symbol table.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct SymbolId(pub u32);

/// An f64 compared and hashed by bits, with `-0.0` folded into `0.0`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Real(u64);

impl Real {
    pub fn new(value: f64) -> Real {
        let value = if value == 0.0 { 0.0 } else { value };
        let value = if value.is_nan() { f64::NAN } else { value };
        Real(value.to_bits())
    }
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

/// The smooth elementary functions the engine differentiates.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Function {
    Sin,
    Cos,
    Tan,
    Tanh,
    Sinh,
    Cosh,
    Atan,
    Exp,
    Ln,
    Sqrt,
}

impl Function {
    /// All functions, with the method names users write.
    pub const ALL: [(&'static str, Function); 10] = [
        ("sin", Function::Sin),
        ("cos", Function::Cos),
        ("tan", Function::Tan),
        ("tanh", Function::Tanh),
        ("sinh", Function::Sinh),
        ("cosh", Function::Cosh),
        ("atan", Function::Atan),
        ("exp", Function::Exp),
        ("ln", Function::Ln),
        ("sqrt", Function::Sqrt),
    ];

    pub fn from_name(name: &str) -> Option<Function> {
        Function::ALL.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
    }

    pub fn name(self) -> &'static str {
        Function::ALL.iter().find(|(_, f)| *f == self).map(|(n, _)| *n).unwrap_or("?")
    }

    pub fn eval(self, x: f64) -> f64 {
        match self {
            Function::Sin => x.sin(),
            Function::Cos => x.cos(),
            Function::Tan => x.tan(),
            Function::Tanh => x.tanh(),
            Function::Sinh => x.sinh(),
            Function::Cosh => x.cosh(),
            Function::Atan => x.atan(),
            Function::Exp => x.exp(),
            Function::Ln => x.ln(),
            Function::Sqrt => x.sqrt(),
        }
    }
}

/// One node. Children always have smaller ids than their parent.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    Const(Real),
    Symbol(SymbolId),
    /// `constant + Σ coefficient · term`, terms sorted by id, no zero coefficient, no constant term,
    /// never a lone term with coefficient 1 and constant 0.
    Sum { constant: Real, terms: Box<[(NodeId, Real)]> },
    /// `Π factor^power`, factors sorted by id, at least two factors or one with power ≠ 1, no
    /// constant factor, no zero power.
    Product(Box<[(NodeId, i32)]>),
    Call(Function, NodeId),
    /// `base^exponent` for a non-integer or non-constant exponent.
    Powf(NodeId, NodeId),
}

/// A set of symbols, as a bit set (models rarely have more than 64 symbols, but may).
#[derive(Clone, Default, PartialEq, Eq, Debug)]
pub struct SymbolSet(Vec<u64>);

impl SymbolSet {
    pub fn insert(&mut self, symbol: SymbolId) {
        let (word, bit) = (symbol.0 as usize / 64, symbol.0 % 64);
        if self.0.len() <= word {
            self.0.resize(word + 1, 0);
        }
        self.0[word] |= 1 << bit;
    }
    pub fn contains(&self, symbol: SymbolId) -> bool {
        let (word, bit) = (symbol.0 as usize / 64, symbol.0 % 64);
        self.0.get(word).is_some_and(|w| w & (1 << bit) != 0)
    }
    pub fn union_with(&mut self, other: &SymbolSet) {
        if self.0.len() < other.0.len() {
            self.0.resize(other.0.len(), 0);
        }
        for (a, b) in self.0.iter_mut().zip(&other.0) {
            *a |= *b;
        }
    }
    pub fn intersects(&self, other: &SymbolSet) -> bool {
        self.0.iter().zip(&other.0).any(|(a, b)| a & b != 0)
    }
}

/// The hash-consing arena.
#[derive(Default)]
pub struct Graph {
    nodes: Vec<Node>,
    deps: Vec<SymbolSet>,
    index: HashMap<Node, NodeId>,
    /// Set when an integer power overflowed i32 (see [`Graph::overflowed`]).
    overflow: std::cell::Cell<bool>,
    /// Whether nested sums and products are merged into their parents (see [`Flattening`]).
    flattening: Flattening,
}

/// How far [`Graph::sum`] and [`Graph::product`] merge nested sums and products.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum Flattening {
    /// Merge every nested sum into its parent sum and every nested product into its parent
    /// product: a canonical form, so cancellations such as `x2 − x2` are found exactly. Used for
    /// the user's expressions and the structure checks.
    #[default]
    Full,
    /// Merge only scaled single terms `c·t` and pure powers `t^k`; larger sums and products stay
    /// one shared node. Used for the derivation: flattening there would copy each level's
    /// virtual law into every expression built on it, re-computing shared sub-expressions
    /// (chain-12: about 25,000 operations with `Full`, 3,300 with `Shared`).
    Shared,
}

impl Graph {
    /// Whether some integer power overflowed, making a result inexact. Callers must reject the
    /// input when this is set.
    pub fn overflowed(&self) -> bool {
        self.overflow.get()
    }

    pub(crate) fn flag_overflow(&self) {
        self.overflow.set(true);
    }

    pub fn new() -> Graph {
        Graph::default()
    }

    /// Sets how nodes built from now on merge nested sums and products.
    pub fn set_flattening(&mut self, flattening: Flattening) {
        self.flattening = flattening;
    }

    fn merges(&self, parts: usize) -> bool {
        self.flattening == Flattening::Full || parts <= 1
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn node(&self, id: NodeId) -> &Node {
        &self.nodes[id.0 as usize]
    }

    /// The symbols `id` depends on (structurally: after canonical simplification).
    pub fn deps(&self, id: NodeId) -> &SymbolSet {
        &self.deps[id.0 as usize]
    }

    pub fn depends_on(&self, id: NodeId, symbol: SymbolId) -> bool {
        self.deps(id).contains(symbol)
    }

    pub fn as_const(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c.get()),
            _ => None,
        }
    }

    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let mut deps = SymbolSet::default();
        match &node {
            Node::Const(_) => {}
            Node::Symbol(s) => deps.insert(*s),
            Node::Sum { terms, .. } => terms.iter().for_each(|(t, _)| deps.union_with(&self.deps[t.0 as usize])),
            Node::Product(factors) => {
                factors.iter().for_each(|(f, _)| deps.union_with(&self.deps[f.0 as usize]))
            }
            Node::Call(_, a) => deps.union_with(&self.deps[a.0 as usize]),
            Node::Powf(a, b) => {
                deps.union_with(&self.deps[a.0 as usize]);
                deps.union_with(&self.deps[b.0 as usize]);
            }
        }
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(node.clone());
        self.deps.push(deps);
        self.index.insert(node, id);
        id
    }

    pub fn constant(&mut self, value: f64) -> NodeId {
        self.intern(Node::Const(Real::new(value)))
    }

    pub fn symbol(&mut self, symbol: SymbolId) -> NodeId {
        self.intern(Node::Symbol(symbol))
    }

    /// `Σ coefficient · node`, in canonical form.
    pub fn sum(&mut self, items: &[(f64, NodeId)]) -> NodeId {
        let mut constant = 0.0;
        let mut acc: HashMap<NodeId, f64> = HashMap::default();
        for &(coefficient, id) in items {
            self.collect_term(coefficient, id, &mut constant, &mut acc);
        }
        let mut terms: Vec<(NodeId, Real)> =
            acc.into_iter().filter(|(_, c)| *c != 0.0).map(|(id, c)| (id, Real::new(c))).collect();
        terms.sort_by_key(|(id, _)| *id);
        if terms.is_empty() {
            return self.constant(constant);
        }
        if constant == 0.0 && terms.len() == 1 && terms[0].1.get() == 1.0 {
            return terms[0].0;
        }
        self.intern(Node::Sum { constant: Real::new(constant), terms: terms.into_boxed_slice() })
    }

    fn collect_term(&self, coefficient: f64, id: NodeId, constant: &mut f64, acc: &mut HashMap<NodeId, f64>) {
        if coefficient == 0.0 {
            return;
        }
        match self.node(id) {
            Node::Const(c) => *constant += coefficient * c.get(),
            Node::Sum { constant: k, terms } if self.merges(terms.len()) => {
                *constant += coefficient * k.get();
                for &(t, c) in terms.iter() {
                    *acc.entry(t).or_insert(0.0) += coefficient * c.get();
                }
            }
            _ => *acc.entry(id).or_insert(0.0) += coefficient,
        }
    }

    /// `Π node^power`, in canonical form (a numeric factor becomes a sum coefficient).
    pub fn product(&mut self, items: &[(NodeId, i32)]) -> NodeId {
        let mut coefficient = 1.0;
        let mut acc: HashMap<NodeId, i32> = HashMap::default();
        for &(id, power) in items {
            self.collect_factor(id, power, &mut coefficient, &mut acc);
        }
        if coefficient == 0.0 {
            return self.constant(0.0);
        }
        let mut factors: Vec<(NodeId, i32)> = acc.into_iter().filter(|(_, p)| *p != 0).collect();
        factors.sort_by_key(|(id, _)| *id);
        let core = match factors.as_slice() {
            [] => return self.constant(coefficient),
            [(id, 1)] => *id,
            _ => self.intern(Node::Product(factors.into_boxed_slice())),
        };
        if coefficient == 1.0 {
            core
        } else {
            self.intern(Node::Sum { constant: Real::new(0.0), terms: Box::new([(core, Real::new(coefficient))]) })
        }
    }

    fn collect_factor(&self, id: NodeId, power: i32, coefficient: &mut f64, acc: &mut HashMap<NodeId, i32>) {
        if power == 0 {
            return;
        }
        let put = |acc: &mut HashMap<NodeId, i32>, id: NodeId, power: i32| {
            let entry = acc.entry(id).or_insert(0);
            match entry.checked_add(power) {
                Some(p) => *entry = p,
                // Only adversarial input gets here; the result would be wrong, so flag it and
                // let the caller turn it into an error.
                None => self.overflow.set(true),
            }
        };
        match self.node(id) {
            Node::Const(c) => *coefficient *= c.get().powi(power),
            // A scaled single term `c·t`: pull c into the coefficient.
            Node::Sum { constant, terms } if constant.get() == 0.0 && terms.len() == 1 => {
                let (t, c) = terms[0];
                *coefficient *= c.get().powi(power);
                self.collect_factor(t, power, coefficient, acc);
            }
            Node::Product(factors) if self.merges(factors.len()) => {
                for &(f, p) in factors.iter() {
                    match p.checked_mul(power) {
                        Some(q) => put(acc, f, q),
                        None => self.overflow.set(true),
                    }
                }
            }
            _ => put(acc, id, power),
        }
    }

    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.sum(&[(1.0, a), (1.0, b)])
    }
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.sum(&[(1.0, a), (-1.0, b)])
    }
    pub fn scale(&mut self, coefficient: f64, a: NodeId) -> NodeId {
        self.sum(&[(coefficient, a)])
    }
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.scale(-1.0, a)
    }
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.product(&[(a, 1), (b, 1)])
    }
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.product(&[(a, 1), (b, -1)])
    }
    pub fn powi(&mut self, a: NodeId, power: i32) -> NodeId {
        self.product(&[(a, power)])
    }

    pub fn call(&mut self, function: Function, a: NodeId) -> NodeId {
        if let Some(c) = self.as_const(a) {
            return self.constant(function.eval(c));
        }
        self.intern(Node::Call(function, a))
    }

    pub fn powf(&mut self, base: NodeId, exponent: NodeId) -> NodeId {
        if let Some(e) = self.as_const(exponent) {
            if e == e.trunc() && e.abs() <= 1024.0 {
                return self.powi(base, e as i32);
            }
            if e == 0.5 {
                return self.call(Function::Sqrt, base);
            }
            if let Some(b) = self.as_const(base) {
                return self.constant(b.powf(e));
            }
        }
        self.intern(Node::Powf(base, exponent))
    }

    /// Evaluates `id` with `value` for each symbol (for tests and constant checks).
    #[cfg(test)]
    pub fn eval(&self, id: NodeId, value: &dyn Fn(SymbolId) -> f64) -> f64 {
        let mut memo: HashMap<NodeId, f64> = HashMap::default();
        self.eval_memo(id, value, &mut memo)
    }

    /// Evaluates several nodes with one memo, so what they share is evaluated once.
    pub fn eval_all(&self, ids: &[NodeId], value: &dyn Fn(SymbolId) -> f64) -> Vec<f64> {
        let mut memo: HashMap<NodeId, f64> = HashMap::default();
        ids.iter().map(|&id| self.eval_memo(id, value, &mut memo)).collect()
    }

    fn eval_memo(&self, id: NodeId, value: &dyn Fn(SymbolId) -> f64, memo: &mut HashMap<NodeId, f64>) -> f64 {
        if let Some(v) = memo.get(&id) {
            return *v;
        }
        let v = match self.node(id) {
            Node::Const(c) => c.get(),
            Node::Symbol(s) => value(*s),
            Node::Sum { constant, terms } => terms
                .iter()
                .fold(constant.get(), |acc, (t, c)| acc + c.get() * self.eval_memo(*t, value, memo)),
            Node::Product(factors) => {
                factors.iter().fold(1.0, |acc, (f, p)| acc * self.eval_memo(*f, value, memo).powi(*p))
            }
            Node::Call(function, a) => function.eval(self.eval_memo(*a, value, memo)),
            Node::Powf(a, b) => self.eval_memo(*a, value, memo).powf(self.eval_memo(*b, value, memo)),
        };
        memo.insert(id, v);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn like_terms_collect_and_cancel() {
        let mut g = Graph::new();
        let x = g.symbol(SymbolId(0));
        let y = g.symbol(SymbolId(1));
        let a = g.sum(&[(2.0, x), (3.0, y)]);
        let b = g.sum(&[(1.0, a), (-2.0, x)]);
        assert_eq!(b, g.scale(3.0, y));
        assert_eq!(g.sub(x, x), g.constant(0.0));
    }

    #[test]
    fn powers_collect_and_scaled_factors_lift() {
        let mut g = Graph::new();
        let x = g.symbol(SymbolId(0));
        let two_x = g.scale(2.0, x);
        let p = g.mul(two_x, x); // 2x·x = 2·x²
        let x2 = g.powi(x, 2);
        assert_eq!(p, g.scale(2.0, x2));
        let q = g.div(p, x2);
        assert_eq!(q, g.constant(2.0));
        let recip = g.powi(x, -1);
        assert_eq!(g.mul(x, recip), g.constant(1.0));
    }

    #[test]
    fn hash_consing_shares_equal_expressions() {
        let mut g = Graph::new();
        let x = g.symbol(SymbolId(0));
        let s1 = g.call(Function::Sin, x);
        let s2 = g.call(Function::Sin, x);
        assert_eq!(s1, s2);
        let before = g.len();
        let _ = g.add(s1, x);
        let _ = g.add(x, s2);
        assert_eq!(g.len(), before + 1);
    }

    #[test]
    fn constants_fold() {
        let mut g = Graph::new();
        let two = g.constant(2.0);
        let s = g.call(Function::Sqrt, two);
        assert_eq!(g.as_const(s), Some(2f64.sqrt()));
        let p = g.powf(two, two);
        assert_eq!(g.as_const(p), Some(4.0));
    }
}
