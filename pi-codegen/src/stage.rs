//! Binding-time staging of a derived law: what depends only on the struct's fields (parameters,
//! gains, rate) is computed once, by the generated `law()`; what depends on the state is computed
//! per call, over those precomputed values.
//!
//! The law's DAG is rebuilt into a second graph in which every parameter-only value the per-call
//! code needs is one opaque *static symbol* (a field of the generated `<Name>Law`), so the
//! per-call code is an expression over the state and the static symbols only. Each node is
//! carried as a linear form `offset + Σ coefficient · rest` with parameter-only `offset` and
//! coefficients and state-dependent `rest` (see [`Lin`]); how far those forms are propagated is
//! the [`Level`]:
//!
//! - [`Level::Split`]: parameter-only sub-expressions, and the parameter-only factors of a product
//!   or terms of a sum, are grouped into one precomputed value each, so a division by a parameter
//!   becomes a multiplication by a precomputed reciprocal;
//! - [`Level::Cancel`]: a product also absorbs the parameter-only coefficients of its factors
//!   across shared nodes, so `m · ((x/m) · a)` is `a · x` — one precomputed coefficient, one
//!   multiplication; a sum folds its numeric coefficients into them;
//! - [`Level::Collect`]: a sum also merges the linear forms of its terms (collecting like terms of
//!   the state over precomputed coefficients), and a product distributes its coefficient over a
//!   sum used nowhere else; a sum used by several nodes stays one shared value (merging it would
//!   repeat its additions in every user).
//!
//! Exactness: every rewrite is an identity of real arithmetic that regroups sums and products of
//! finitely many terms (no cancellation is assumed that the canonical form did not prove
//! symbolically), so the staged law differs from the unstaged one by rounding only; a division
//! `x / m` becomes `x · (1/m)` with one extra rounding of at most half an ulp of `1/m`.
//! `tests/staged.rs` bounds the difference at random states.

use crate::dag::HashMap;
use std::rc::Rc;

use crate::dag::{Flattening, Graph, Node, NodeId, SymbolId, SymbolSet};
use crate::model::Model;
use crate::symbols::SymbolKind;

/// How far the staging goes (each level includes the ones before).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub enum Level {
    /// Parameter-only sub-expressions precomputed, grouped per sum and product.
    Split,
    /// Parameter-only coefficients carried through products and into sum coefficients.
    Cancel,
    /// Linear forms merged across sums (collection over precomputed coefficients).
    Collect,
}

/// A law split into precomputed values and per-call code.
pub struct Staged {
    /// The staged graph: parameter-only expressions, and per-call expressions over the state and
    /// the static symbols.
    pub graph: Graph,
    /// The precomputed values the per-call code uses: `(field index, expression over the
    /// struct's fields)`, by field index. Field k is the static symbol `base + k`.
    pub statics: Vec<(usize, NodeId)>,
    /// The symbol id of static field 0 (all model symbols are below it).
    pub base: u32,
    /// The per-call roots, one per requested root.
    pub roots: Vec<NodeId>,
    /// Parameter-only values the source law divides by. When one is zero the staged law may
    /// cancel the division that made the unstaged law non-finite, so `law()` records whether all
    /// are non-zero.
    pub denominators: Vec<NodeId>,
}

/// `offset + Σ coefficient · rest + Σ coefficient · shared`: `offset` and each coefficient are
/// parameter-only nodes of the staged graph, each `rest` a distinct state-dependent one, and each
/// `shared` a source sum used by several nodes, kept by reference until the form is emitted
/// (then merged where its terms collect with the others, else used whole).
#[derive(Clone, Default)]
struct Lin {
    offset: Option<NodeId>,
    terms: Vec<(NodeId, NodeId)>,
    shared: Vec<(NodeId, NodeId)>,
}

impl Lin {
    fn parameter_only(offset: NodeId) -> Lin {
        Lin { offset: Some(offset), ..Lin::default() }
    }
    fn term(rest: NodeId, coefficient: NodeId) -> Lin {
        Lin { terms: vec![(rest, coefficient)], ..Lin::default() }
    }
    /// One term and nothing else.
    fn single(&self) -> Option<(NodeId, NodeId)> {
        match (self.offset, self.terms.as_slice(), self.shared.is_empty()) {
            (None, [t], true) => Some(*t),
            _ => None,
        }
    }
    fn is_parameter_only(&self) -> bool {
        self.terms.is_empty() && self.shared.is_empty()
    }
    fn width(&self) -> usize {
        self.terms.len() + self.shared.len()
    }
}

/// Stages `roots` of `source` (a law of `model`) at `level`, emitted as one body.
pub fn stage(source: &Graph, model: &Model, roots: &[NodeId], level: Level) -> Staged {
    stage_bodies(source, model, &[roots], level)
}

/// Stages the roots of several bodies (`control` and `track`) together, over one set of static
/// fields; [`Staged::roots`] are the bodies' roots in order. Whether a sum is shared (kept whole
/// rather than merged into its user) is decided per body — the most users it has in any one —
/// since work repeated across two bodies is not repeated within a call.
pub fn stage_bodies(source: &Graph, model: &Model, bodies: &[&[NodeId]], level: Level) -> Staged {
    stage_bodies_counted(source, model, bodies, bodies.len(), level)
}

/// [`stage_bodies`], where only the first `counted` bodies decide which sums are shared: the
/// later ones are values some other method projects out of the same per-call code, which must
/// not change how the counted bodies are staged (their per-call cost).
pub fn stage_bodies_counted(source: &Graph, model: &Model, bodies: &[&[NodeId]], counted: usize, level: Level) -> Staged {
    let roots: Vec<NodeId> = bodies.concat();
    let roots = &roots[..];
    // Only the struct's fields are known when `law()` runs; every other symbol (states, the
    // input, and any per-call quantity a design adds, such as a reference) is per-call work.
    let mut dynamic = SymbolSet::default();
    for (i, symbol) in model.symbols.list.iter().enumerate() {
        if !matches!(symbol.kind, SymbolKind::Parameter | SymbolKind::Gain(_) | SymbolKind::Rate | SymbolKind::AdaptationGain(_)) {
            dynamic.insert(SymbolId(i as u32));
        }
    }
    let mut graph = Graph::new();
    // As in the derivation: flattening would copy shared sums into every user.
    graph.set_flattening(Flattening::Shared);
    let (zero, one) = (graph.constant(0.0), graph.constant(1.0));
    let mut s = Stager {
        src: source,
        level,
        g: graph,
        dynamic,
        zero,
        one,
        base: model.symbols.list.len() as u32,
        uses: HashMap::default(),
        imported: HashMap::default(),
        lin: HashMap::default(),
        materialized: HashMap::default(),
        statics: Vec::new(),
        static_of: HashMap::default(),
        denominators: Vec::new(),
        deferred: HashMap::default(),
    };
    for body in &bodies[..counted] {
        let uses = s.count_uses(body);
        for (id, n) in uses {
            let most = s.uses.entry(id).or_insert(0);
            *most = (*most).max(n);
        }
    }
    let staged_roots: Vec<NodeId> = roots.iter().map(|&r| s.materialize(r)).collect();
    let used = s.used_statics(&staged_roots);
    let statics = used.into_iter().map(|k| (k, s.statics[k])).collect();
    Staged { statics, base: s.base, roots: staged_roots, denominators: s.denominators, graph: s.g }
}

struct Stager<'a> {
    src: &'a Graph,
    level: Level,
    g: Graph,
    /// State (and input) symbols: a node is per-call work iff it depends on one.
    dynamic: SymbolSet,
    zero: NodeId,
    one: NodeId,
    base: u32,
    /// How many state-dependent source nodes (or roots) use each state-dependent source node.
    uses: HashMap<NodeId, usize>,
    /// Source node → the same expression in the staged graph.
    imported: HashMap<NodeId, NodeId>,
    lin: HashMap<NodeId, Rc<Lin>>,
    /// Source node → its per-call value in the staged graph.
    materialized: HashMap<NodeId, NodeId>,
    /// Static field k → its expression.
    statics: Vec<NodeId>,
    static_of: HashMap<NodeId, usize>,
    denominators: Vec<NodeId>,
    /// Per-call products `rest · sum` (each with one user) by the parts they were built from, so
    /// a user's scale factor can go into the sum's coefficients instead of costing a product.
    deferred: HashMap<NodeId, (NodeId, Lin)>,
}

impl Stager<'_> {
    fn is_dynamic(&self, id: NodeId) -> bool {
        self.src.deps(id).intersects(&self.dynamic)
    }

    /// The users of each per-call node within the DAG of `roots` (a root counts as one).
    fn count_uses(&self, roots: &[NodeId]) -> HashMap<NodeId, usize> {
        let mut uses: HashMap<NodeId, usize> = HashMap::default();
        let mut stack: Vec<NodeId> = Vec::new();
        for &r in roots {
            if self.is_dynamic(r) {
                *uses.entry(r).or_insert(0) += 1;
                stack.push(r);
            }
        }
        let mut visited = crate::dag::HashSet::default();
        while let Some(id) = stack.pop() {
            if !visited.insert(id) {
                continue;
            }
            for child in children(self.src.node(id)) {
                if self.is_dynamic(child) {
                    *uses.entry(child).or_insert(0) += 1;
                    stack.push(child);
                }
            }
        }
        uses
    }

    fn uses(&self, id: NodeId) -> usize {
        self.uses.get(&id).copied().unwrap_or(0)
    }

    /// The source expression `id`, rebuilt in the staged graph.
    fn import(&mut self, id: NodeId) -> NodeId {
        if let Some(&n) = self.imported.get(&id) {
            return n;
        }
        let src = self.src;
        let n = match src.node(id) {
            Node::Const(c) => self.g.constant(c.get()),
            Node::Symbol(s) => self.g.symbol(*s),
            Node::Sum { constant, terms } => {
                let mut items: Vec<(f64, NodeId)> = terms.iter().map(|&(t, c)| (c.get(), self.import(t))).collect();
                items.push((constant.get(), self.one));
                self.g.sum(&items)
            }
            Node::Product(factors) => {
                let items: Vec<(NodeId, i32)> = factors.iter().map(|&(f, p)| (self.import(f), p)).collect();
                self.g.product(&items)
            }
            Node::Call(function, a) => {
                let a = self.import(*a);
                self.g.call(*function, a)
            }
            Node::Powf(a, b) => {
                let (a, b) = (self.import(*a), self.import(*b));
                self.g.powf(a, b)
            }
        };
        self.imported.insert(id, n);
        n
    }

    /// A parameter-only expression of the staged graph as a per-call leaf: a constant stays a
    /// literal, a negation is folded into the user, anything else becomes a static field.
    fn hoist(&mut self, e: NodeId) -> NodeId {
        if self.g.as_const(e).is_some() {
            return e;
        }
        if let Node::Sum { constant, terms } = self.g.node(e) {
            if constant.get() == 0.0 && terms.len() == 1 && terms[0].1.get() == -1.0 {
                let inner = terms[0].0;
                let h = self.hoist(inner);
                return self.g.neg(h);
            }
        }
        let k = match self.static_of.get(&e) {
            Some(&k) => k,
            None => {
                self.statics.push(e);
                self.static_of.insert(e, self.statics.len() - 1);
                self.statics.len() - 1
            }
        };
        self.g.symbol(SymbolId(self.base + k as u32))
    }

    fn note_denominator(&mut self, e: NodeId) {
        if self.g.as_const(e).is_none() && !self.denominators.contains(&e) {
            self.denominators.push(e);
        }
    }

    /// The parameter-only expression of source node `id`, if it has one: `id` does not depend on
    /// the state, or its dependence cancelled in staging. Per-call nodes never enter it (they
    /// would make `law()` read the state).
    fn parameter_only(&mut self, id: NodeId) -> Option<NodeId> {
        if !self.is_dynamic(id) {
            return Some(self.import(id));
        }
        let lin = self.lin(id);
        lin.is_parameter_only().then(|| lin.offset.unwrap_or(self.zero))
    }

    /// The per-call value of source node `id`.
    fn materialize(&mut self, id: NodeId) -> NodeId {
        if let Some(&n) = self.materialized.get(&id) {
            return n;
        }
        let lin = self.lin(id);
        let n = self.emit(&lin);
        self.materialized.insert(id, n);
        n
    }

    /// A linear form as one per-call node: `offset + Σ coefficient · rest`, numeric coefficients
    /// as literals, the others as static fields. A shared sum is merged when at most one of its
    /// terms is new here (merging then costs no more than using it whole, and the sum itself
    /// may not be needed at all), else used whole.
    fn emit(&mut self, lin: &Lin) -> NodeId {
        let mut acc = Accumulator::default();
        let mut offset: Vec<(f64, NodeId)> = lin.offset.iter().map(|&o| (1.0, o)).collect();
        for &(rest, k) in &lin.terms {
            acc.add(rest, 1.0, k);
        }
        let mut pending: Vec<(NodeId, NodeId)> = lin.shared.clone();
        let mut used_whole: Vec<(NodeId, Vec<(f64, NodeId)>)> = Vec::new();
        while let Some((sum, k)) = pending.pop() {
            let inner = self.lin(sum);
            let new = inner.terms.iter().filter(|(rest, _)| !acc.parts.contains_key(rest)).count();
            if new + inner.shared.len() <= 1 {
                if let Some(o) = inner.offset {
                    offset.push((1.0, self.g.mul(k, o)));
                }
                for &(rest, c) in &inner.terms {
                    let c = self.g.mul(k, c);
                    acc.add(rest, 1.0, c);
                }
                for &(s, c) in &inner.shared {
                    pending.push((s, self.g.mul(k, c)));
                }
            } else {
                match used_whole.iter_mut().find(|(s, _)| *s == sum) {
                    Some((_, ks)) => ks.push((1.0, k)),
                    None => used_whole.push((sum, vec![(1.0, k)])),
                }
            }
        }
        for (sum, ks) in used_whole {
            let m = self.materialize(sum);
            let k = self.g.sum(&ks);
            acc.add(m, 1.0, k);
        }
        let mut items: Vec<(f64, NodeId)> = Vec::new();
        let offset = self.g.sum(&offset);
        if offset != self.zero {
            let h = self.hoist(offset);
            items.push((1.0, h));
        }
        for rest in acc.order.clone() {
            let coefficient = self.g.sum(&acc.parts[&rest]);
            let value = self.g.as_const(coefficient);
            if value == Some(0.0) {
                continue;
            }
            let unit = matches!(value, Some(c) if c.abs() == 1.0);
            if let (false, Some((factor, sum))) = (unit, self.deferred.get(&rest).cloned()) {
                let scaled = self.scaled(&sum, coefficient);
                let sum = self.emit(&scaled);
                let product = self.g.mul(factor, sum);
                items.push((1.0, product));
                continue;
            }
            match value {
                Some(c) => items.push((c, rest)),
                None => {
                    let h = self.hoist(coefficient);
                    let term = self.g.mul(h, rest);
                    items.push((1.0, term));
                }
            }
        }
        self.g.sum(&items)
    }

    /// `coefficient · lin`.
    fn scaled(&mut self, lin: &Lin, coefficient: NodeId) -> Lin {
        Lin {
            offset: lin.offset.map(|o| self.g.mul(coefficient, o)),
            terms: lin.terms.iter().map(|&(r, k)| (r, self.g.mul(coefficient, k))).collect(),
            shared: lin.shared.iter().map(|&(s, k)| (s, self.g.mul(coefficient, k))).collect(),
        }
    }

    /// `rest` as `c · rest'` with a numeric c taken out of a scaled single term.
    fn unscale(&self, rest: NodeId) -> (f64, NodeId) {
        match self.g.node(rest) {
            Node::Sum { constant, terms } if constant.get() == 0.0 && terms.len() == 1 => {
                (terms[0].1.get(), terms[0].0)
            }
            _ => (1.0, rest),
        }
    }

    /// The linear form of `rest · coefficient`, with a numeric factor of `rest` moved into the
    /// coefficient and a numeric `rest` into the offset.
    fn monomial(&mut self, coefficient: NodeId, rest: NodeId) -> Lin {
        let (c, rest) = self.unscale(rest);
        let coefficient = self.g.scale(c, coefficient);
        if self.g.as_const(coefficient) == Some(0.0) {
            return Lin::default();
        }
        // Per-call factors that cancelled: `rest` is a number.
        if let Some(value) = self.g.as_const(rest) {
            return Lin::parameter_only(self.g.scale(value, coefficient));
        }
        Lin::term(rest, coefficient)
    }

    // Shared, not cloned: a linear form is read many times (each user, each parameter_only test).
    fn lin(&mut self, id: NodeId) -> Rc<Lin> {
        if let Some(l) = self.lin.get(&id) {
            return Rc::clone(l);
        }
        let lin = if !self.is_dynamic(id) {
            Lin::parameter_only(self.import(id))
        } else {
            let src = self.src;
            match src.node(id) {
                Node::Symbol(s) => {
                    let x = self.g.symbol(*s);
                    Lin::term(x, self.one)
                }
                Node::Sum { constant, terms } => self.sum(constant.get(), terms),
                Node::Product(factors) => self.product(id, factors),
                Node::Call(function, a) => match self.parameter_only(*a) {
                    Some(a) => Lin::parameter_only(self.g.call(*function, a)),
                    None => {
                        let a = self.materialize(*a);
                        let call = self.g.call(*function, a);
                        self.monomial(self.one, call)
                    }
                },
                Node::Powf(a, b) => match (self.parameter_only(*a), self.parameter_only(*b)) {
                    (Some(a), Some(b)) => Lin::parameter_only(self.g.powf(a, b)),
                    _ => {
                        let (a, b) = (self.materialize(*a), self.materialize(*b));
                        let p = self.g.powf(a, b);
                        self.monomial(self.one, p)
                    }
                },
                // Constants are parameter-only (handled above).
                Node::Const(c) => Lin::parameter_only(self.g.constant(c.get())),
            }
        };
        let lin = Rc::new(lin);
        self.lin.insert(id, Rc::clone(&lin));
        lin
    }

    /// Whether the linear form of source node `t` may be copied into its users without
    /// repeating work: it has at most one part, or `t` has one user.
    fn owned(&self, t: NodeId, lin: &Lin) -> bool {
        lin.width() <= 1 || self.uses(t) == 1
    }

    fn sum(&mut self, constant: f64, terms: &[(NodeId, crate::dag::Real)]) -> Lin {
        let mut offset: Vec<(f64, NodeId)> = vec![(constant, self.one)];
        let mut acc = Accumulator::default();
        let mut shared: Vec<(NodeId, Vec<(f64, NodeId)>)> = Vec::new();
        let mut share = |sum: NodeId, c: f64, k: NodeId| match shared.iter_mut().find(|(s, _)| *s == sum) {
            Some((_, ks)) => ks.push((c, k)),
            None => shared.push((sum, vec![(c, k)])),
        };
        for &(t, c) in terms {
            let c = c.get();
            if let Some(e) = self.parameter_only(t) {
                offset.push((c, e));
                continue;
            }
            let lin = self.lin(t);
            let merge = match self.level {
                Level::Split => false,
                Level::Cancel => lin.single().is_some(),
                Level::Collect => self.owned(t, &lin),
            };
            if merge {
                if let Some(o) = lin.offset {
                    offset.push((c, o));
                }
                for &(rest, k) in &lin.terms {
                    acc.add(rest, c, k);
                }
                for &(s, k) in &lin.shared {
                    share(s, c, k);
                }
            } else if self.level >= Level::Collect {
                share(t, c, self.one);
            } else {
                let m = self.materialize(t);
                acc.add(m, c, self.one);
            }
        }
        let offset = self.g.sum(&offset);
        let mut out = Lin { offset: (offset != self.zero).then_some(offset), ..Lin::default() };
        for rest in acc.order {
            let k = self.g.sum(&acc.parts[&rest]);
            if self.g.as_const(k) != Some(0.0) {
                out.terms.push((rest, k));
            }
        }
        for (s, ks) in shared {
            let k = self.g.sum(&ks);
            if self.g.as_const(k) != Some(0.0) {
                out.shared.push((s, k));
            }
        }
        out
    }

    fn product(&mut self, id: NodeId, factors: &[(NodeId, i32)]) -> Lin {
        let mut coefficient: Vec<(NodeId, i32)> = Vec::new();
        let mut rests: Vec<(NodeId, i32)> = Vec::new();
        // A sum factor (power 1) the coefficient may be distributed over.
        let mut spread: Option<(NodeId, Rc<Lin>)> = None;
        for &(f, p) in factors {
            if let Some(e) = self.parameter_only(f) {
                if p < 0 {
                    self.note_denominator(e);
                }
                coefficient.push((e, p));
                continue;
            }
            if self.level >= Level::Cancel {
                let lin = self.lin(f);
                if let Some((rest, k)) = lin.single() {
                    if p < 0 {
                        self.note_denominator(k);
                    }
                    coefficient.push((k, p));
                    rests.push((rest, p));
                    continue;
                }
                if self.level >= Level::Collect && p == 1 && spread.is_none() {
                    spread = Some((f, lin));
                    continue;
                }
            }
            let m = self.materialize(f);
            rests.push((m, p));
        }
        let coefficient = self.g.product(&coefficient);
        let rest = self.g.product(&rests);
        let Some((f, spread)) = spread else {
            return self.monomial(coefficient, rest);
        };
        let (c, rest) = self.unscale(rest);
        let coefficient = self.g.scale(c, coefficient);
        if !self.owned(f, &spread) {
            if rest == self.one {
                // A scaled shared sum: resolved by whoever emits it.
                return Lin { shared: vec![(f, coefficient)], ..Lin::default() };
            }
            // A shared sum times a per-call factor: used whole.
            let m = self.materialize(f);
            let rest = self.g.mul(rest, m);
            return self.monomial(coefficient, rest);
        }
        // coefficient · rest · (offset + Σ k·r): the coefficient goes into the sum's.
        let scaled = self.scaled(&spread, coefficient);
        if rest == self.one {
            return scaled;
        }
        if scaled.width() <= 1 && scaled.shared.is_empty() {
            // rest · (o + k·r) = o·rest + k·(rest·r): one more product, but the terms can
            // collect with their likes in the user (γ_3 = c·(1 − x1)·x3 of E2 against b_3's x3).
            let mut terms: Vec<(NodeId, NodeId)> = scaled.offset.map(|o| (rest, o)).into_iter().collect();
            for &(r, k) in &scaled.terms {
                terms.push((self.g.mul(rest, r), k));
            }
            return Lin { terms, ..Lin::default() };
        }
        let sum = self.emit(&scaled);
        let product = self.g.mul(rest, sum);
        if self.uses(id) == 1 {
            // Its one user may scale it: then the scale goes into the sum's coefficients.
            self.deferred.insert(product, (rest, scaled));
        }
        self.monomial(self.one, product)
    }

    /// The static fields reachable from `roots`, ascending.
    fn used_statics(&self, roots: &[NodeId]) -> Vec<usize> {
        let mut seen = crate::dag::HashSet::default();
        let mut stack: Vec<NodeId> = roots.to_vec();
        let mut used = Vec::new();
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            if let Node::Symbol(s) = self.g.node(id) {
                if s.0 >= self.base {
                    used.push((s.0 - self.base) as usize);
                }
            }
            stack.extend(children(self.g.node(id)));
        }
        used.sort_unstable();
        used
    }
}

/// Coefficients per per-call node, in first-seen order (so the output is deterministic).
#[derive(Default)]
struct Accumulator {
    order: Vec<NodeId>,
    parts: HashMap<NodeId, Vec<(f64, NodeId)>>,
}

impl Accumulator {
    fn add(&mut self, rest: NodeId, c: f64, k: NodeId) {
        let order = &mut self.order;
        self.parts
            .entry(rest)
            .or_insert_with(|| {
                order.push(rest);
                Vec::new()
            })
            .push((c, k));
    }
}

fn children(node: &Node) -> Vec<NodeId> {
    match node {
        Node::Const(_) | Node::Symbol(_) => Vec::new(),
        Node::Sum { terms, .. } => terms.iter().map(|(t, _)| *t).collect(),
        Node::Product(factors) => factors.iter().map(|(f, _)| *f).collect(),
        Node::Call(_, a) => vec![*a],
        Node::Powf(a, b) => vec![*a, *b],
    }
}

#[cfg(test)]
mod tests {
    use quote::quote;

    use crate::Derivation;

    fn maglev() -> Derivation {
        maglev_with(quote!())
    }

    /// E2, with `extra` attribute arguments (each followed by a comma).
    fn maglev_with(extra: proc_macro2::TokenStream) -> Derivation {
        let attr = quote!(
            state = [x1, x2, x3],
            input = u,
            gains = alpha,
            #extra
            dynamics = [x2 / m_b, x3 / (2.0 * c_c) - m_b * g, -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u]
        );
        let item = quote!(
            pub struct MagLev {
                pub m_b: f64,
                pub g: f64,
                pub r_c: f64,
                pub c_c: f64,
                pub alpha: [f64; 3],
            }
        );
        Derivation::from_tokens(attr, item).expect("maglev derives")
    }

    #[test]
    fn each_level_removes_per_call_work_from_maglev() {
        let d = maglev();
        let [split, cancel, collect] = d.staged_op_counts();
        // Unstaged: 38. Collected over precomputed coefficients, E2's law is
        // (k0 + k1·x1 + k2·x2 + k3·x3 + k4·x1·x3) / √x3: 5 products, 4 sums, a quotient and a root.
        assert!(split < d.control_op_count() && cancel < split && collect < cancel, "{split} {cancel} {collect}");
        assert!(collect <= 11, "collected E2 law: {collect} operations");
    }

    #[test]
    fn the_staged_track_does_less_per_call_work_than_track() {
        let d = maglev_with(quote!(reference = r,));
        let (track, staged) = (d.track_op_count().unwrap(), d.staged_track_op_count().unwrap());
        println!("E2 track: {track} operations unstaged, {staged} staged");
        assert!(staged < track, "staged track {staged} vs track {track}");
        assert_eq!(maglev().staged_track_op_count(), None, "no reference, no staged track");
    }

    #[test]
    fn staging_track_with_control_costs_control_nothing() {
        // E3: a sum used once by `control` and once by `track` must still be merged into
        // `control`'s collected form (per-body use counts; joint counts gave 17 operations).
        let attr = "state = [x1, x2, x3], input = u, gains = alpha, \
                    dynamics = [x2, x3 - theta_a * x1.sin() - theta_b * x2, -theta_c * x2 - theta_d * x3 + u]";
        let item = "pub struct E3 { pub theta_a: f64, pub theta_b: f64, pub theta_c: f64, pub theta_d: f64, pub alpha: [f64; 3] }";
        let derive = |attr: String| Derivation::from_tokens(attr.parse().unwrap(), item.parse().unwrap()).unwrap();
        let (alone, tracking) = (derive(attr.to_string()), derive(format!("{attr}, reference = r")));
        assert_eq!(tracking.staged_op_count(), alone.staged_op_count());
        assert_eq!(tracking.staged_op_count(), tracking.staged_op_counts()[2]);
        let e2 = maglev_with(quote!(reference = r,));
        assert_eq!(e2.staged_op_count(), maglev().staged_op_count());
    }
}
