//! Phase 6a, emission of expressions: DAG roots into straight-line `let` bindings, each shared
//! node computed once, math through `::pi_runtime::__private` (libm underneath without std).

use crate::dag::{HashMap, HashSet};

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::dag::{Function, Graph, Node, NodeId};
use crate::model::{Model, Scalar};
use crate::symbols::SymbolKind;

/// Emits the bindings one method body needs; counts the arithmetic it emits.
struct Emitter<'a> {
    g: &'a Graph,
    model: &'a Model,
    bound: HashMap<NodeId, Signed>,
    /// Bound negations `-t` of negated nodes whose true value was needed.
    negations: HashMap<NodeId, TokenStream>,
    /// Bound integer powers of nodes.
    powers: HashMap<(NodeId, u32), TokenStream>,
    /// `let name = expr;` in emission order (children before parents).
    statements: Vec<(Ident, TokenStream)>,
    next: usize,
    /// Arithmetic operations and function calls emitted so far.
    ops: usize,
    /// Symbols from this id up are the precomputed fields `pre<k>` of a staged law (`crate::stage`).
    statics_base: Option<u32>,
    /// Arguments whose sine and cosine the body both needs: computed by one `sincos` call.
    sincos_arguments: HashSet<NodeId>,
    /// Math functions as `math::f`, through a `use` the body starts with (see [`Body`]), rather
    /// than by their absolute path.
    short_math: bool,
    /// The bound `(sin a, cos a)` pair of each such argument.
    sincos: HashMap<NodeId, TokenStream>,
}

impl<'a> Emitter<'a> {
    fn new(g: &'a Graph, model: &'a Model) -> Emitter<'a> {
        Emitter {
            g,
            model,
            bound: HashMap::default(),
            negations: HashMap::default(),
            powers: HashMap::default(),
            statements: Vec::new(),
            next: 0,
            ops: 0,
            statics_base: None,
            sincos_arguments: HashSet::default(),
            sincos: HashMap::default(),
            short_math: false,
        }
    }

    /// An emitter for a body computing `roots`.
    fn for_roots(g: &'a Graph, model: &'a Model, roots: &[NodeId]) -> Emitter<'a> {
        let mut e = Emitter::new(g, model);
        e.sincos_arguments = sincos_arguments(g, roots);
        e
    }

    /// The statements to put before `tail`, the expressions returned by [`Self::value`] that the
    /// body goes on to use.
    /// One `let` per value, in emission order. Writing single-use values into their use would
    /// save `let`s but changes the order the values are computed in, and with it what LLVM's
    /// register allocator spills: measured on benches/expansion.sh's systems it cost up to
    /// +2.6 % instructions per call on one law and saved some on another, so the order stays.
    fn finish(self, tail: &[TokenStream]) -> Vec<TokenStream> {
        chunked(self.statements, tail)
    }

    fn math(&self) -> TokenStream {
        if self.short_math {
            return quote!(math);
        }
        math_path(self.model.scalar)
    }

    /// A literal of the scalar type (parenthesised when negative).
    fn literal(&self, value: f64) -> TokenStream {
        literal(self.model.scalar, value)
    }

    fn bind(&mut self, expr: TokenStream) -> TokenStream {
        let name = format_ident!("t{}", self.next);
        self.next += 1;
        self.statements.push((name.clone(), expr));
        quote!(#name)
    }

    /// An expression (a name, a literal or a field) holding the value of `id`, emitting the
    /// bindings it needs first.
    fn value(&mut self, id: NodeId) -> TokenStream {
        let signed = self.signed(id);
        if !signed.negated {
            return signed.tokens;
        }
        if let Some(tokens) = self.negations.get(&id) {
            return tokens.clone();
        }
        self.ops += 1;
        let magnitude = signed.tokens;
        let tokens = self.bind(quote!(-#magnitude));
        self.negations.insert(id, tokens.clone());
        tokens
    }

    /// `±value(id)`: a sum whose parts are all negative is emitted negated (`a + b` for
    /// `−a − b`) and the sign is absorbed by whoever uses it — a parent sum flips the
    /// coefficient, a product counts the parity, an odd function passes it through, an even
    /// one drops it — so no operation is spent on a negation that can be folded.
    fn signed(&mut self, id: NodeId) -> Signed {
        if let Some(signed) = self.bound.get(&id) {
            return signed.clone();
        }
        let signed = match self.g.node(id).clone() {
            Node::Const(c) => Signed { tokens: self.literal(c.get().abs()), negated: c.get() < 0.0 },
            Node::Symbol(s) => Signed { tokens: self.leaf(s), negated: false },
            Node::Sum { constant, terms } => {
                let mut parts: Vec<(f64, TokenStream)> = terms
                    .iter()
                    .map(|&(t, c)| {
                        let v = self.signed(t);
                        (if v.negated { -c.get() } else { c.get() }, v.tokens)
                    })
                    .collect();
                if constant.get() != 0.0 {
                    parts.push((constant.get(), quote!()));
                }
                // `±t` alone (e.g. −b_n when γ_n = 0) is `t` with a sign, not a new binding.
                if let [(c, v)] = parts.as_slice() {
                    if c.abs() == 1.0 && !v.is_empty() {
                        let signed = Signed { tokens: v.clone(), negated: *c < 0.0 };
                        self.bound.insert(id, signed.clone());
                        return signed;
                    }
                }
                // Emit −sum when every part is negative, so no leading negation is needed.
                let negated = parts.iter().all(|(c, _)| *c < 0.0);
                if negated {
                    parts.iter_mut().for_each(|(c, _)| *c = -*c);
                }
                // Positive parts first, so the sum needs no leading negation.
                parts.sort_by_key(|(c, _)| *c < 0.0);
                let mut expr: Option<TokenStream> = None;
                for (c, v) in parts {
                    let magnitude = if v.is_empty() {
                        self.literal(c.abs())
                    } else if c.abs() == 1.0 {
                        v
                    } else {
                        self.ops += 1;
                        let k = self.literal(c.abs());
                        quote!(#k * #v)
                    };
                    self.ops += usize::from(expr.is_some());
                    expr = Some(match (expr, c < 0.0) {
                        (None, _) => magnitude,
                        (Some(e), false) => quote!(#e + #magnitude),
                        (Some(e), true) => quote!(#e - #magnitude),
                    });
                }
                let expr = expr.unwrap_or_else(|| self.literal(0.0));
                Signed { tokens: self.bind(expr), negated }
            }
            Node::Product(factors) => {
                let mut numerator = Vec::new();
                let mut denominator = Vec::new();
                let mut negated = false;
                for &(f, p) in factors.iter() {
                    let v = self.signed(f);
                    negated ^= v.negated && p % 2 != 0;
                    let power = self.power(f, v.tokens, p.unsigned_abs());
                    if p > 0 {
                        numerator.push(power);
                    } else {
                        denominator.push(power);
                    }
                }
                if denominator.is_empty() && numerator.len() == 1 {
                    // A lone power is already bound by `power`.
                    let tokens = numerator.pop().unwrap_or_else(|| self.literal(1.0));
                    let signed = Signed { tokens, negated };
                    self.bound.insert(id, signed.clone());
                    return signed;
                }
                let numerator = self.multiply(numerator);
                let several = denominator.len() > 1;
                let denominator = self.multiply(denominator).map(|d| if several { quote!((#d)) } else { d });
                let expr = match denominator {
                    None => numerator.unwrap_or_else(|| self.literal(1.0)),
                    Some(den) => {
                        self.ops += 1;
                        let num = numerator.unwrap_or_else(|| self.literal(1.0));
                        quote!(#num / #den)
                    }
                };
                Signed { tokens: self.bind(expr), negated }
            }
            Node::Call(function @ (Function::Sin | Function::Cos), a) if self.sincos_arguments.contains(&a) => {
                // sin(−a) = −sin a and cos(−a) = cos a, so the pair of a's magnitude serves both.
                let v = self.signed(a);
                let pair = match self.sincos.get(&a) {
                    Some(pair) => pair.clone(),
                    None => {
                        self.ops += 1;
                        let (math, argument) = (self.math(), v.tokens);
                        let name = format_ident!("t{}", self.next);
                        self.next += 1;
                        self.statements.push((name.clone(), quote!(#math::sincos(#argument))));
                        self.sincos.insert(a, quote!(#name));
                        quote!(#name)
                    }
                };
                match function {
                    Function::Sin => Signed { tokens: quote!(#pair.0), negated: v.negated },
                    _ => Signed { tokens: quote!(#pair.1), negated: false },
                }
            }
            Node::Call(function, a) => {
                let (argument, negated) = match parity(function) {
                    Parity::Odd => {
                        let v = self.signed(a);
                        (v.tokens, v.negated)
                    }
                    Parity::Even => (self.signed(a).tokens, false),
                    Parity::Neither => (self.value(a), false),
                };
                let math = self.math();
                let f = format_ident!("{}", function.name());
                self.ops += 1;
                Signed { tokens: self.bind(quote!(#math::#f(#argument))), negated }
            }
            Node::Powf(a, b) => {
                let a = self.value(a);
                let b = self.value(b);
                let math = self.math();
                self.ops += 1;
                Signed { tokens: self.bind(quote!(#math::powf(#a, #b))), negated: false }
            }
        };
        self.bound.insert(id, signed.clone());
        signed
    }

    fn multiply(&mut self, parts: Vec<TokenStream>) -> Option<TokenStream> {
        let mut iter = parts.into_iter();
        let first = iter.next()?;
        Some(iter.fold(first, |acc, p| {
            self.ops += 1;
            quote!(#acc * #p)
        }))
    }

    /// `base^p` by repeated squaring, with named intermediate squares; each power of a node
    /// is computed once per body.
    fn power(&mut self, node: NodeId, base: TokenStream, p: u32) -> TokenStream {
        if p <= 1 {
            return base;
        }
        if let Some(tokens) = self.powers.get(&(node, p)) {
            return tokens.clone();
        }
        let mut result: Option<TokenStream> = None;
        let mut square = base;
        let mut step = 1u32;
        let mut rest = p;
        while rest > 0 {
            if rest & 1 == 1 {
                result = Some(match result {
                    None => square.clone(),
                    Some(r) => {
                        self.ops += 1;
                        self.bind(quote!(#r * #square))
                    }
                });
            }
            rest >>= 1;
            if rest > 0 {
                step *= 2;
                square = match self.powers.get(&(node, step)) {
                    Some(known) => known.clone(),
                    None => {
                        self.ops += 1;
                        let bound = self.bind(quote!(#square * #square));
                        self.powers.insert((node, step), bound.clone());
                        bound
                    }
                };
            }
        }
        let tokens = result.unwrap_or_else(|| self.literal(1.0));
        self.powers.insert((node, p), tokens.clone());
        tokens
    }

    fn leaf(&mut self, symbol: crate::dag::SymbolId) -> TokenStream {
        if let Some(base) = self.statics_base.filter(|&base| symbol.0 >= base) {
            let field = static_field(symbol.0 - base);
            return quote!(self.#field);
        }
        let sym = self.model.symbols.get(symbol);
        match &sym.kind {
            SymbolKind::State(j) => {
                let j = Literal::usize_unsuffixed(*j);
                quote!(x[#j])
            }
            // The several-input design takes `u: &[_; M]` and `r: &[[_; K]; L]`.
            SymbolKind::Input(j) if self.model.vector_input() => {
                let j = Literal::usize_unsuffixed(*j);
                quote!(u[#j])
            }
            SymbolKind::Input(_) => quote!(u),
            SymbolKind::Reference(l, k) if self.model.vector_input() => {
                let (l, k) = (Literal::usize_unsuffixed(*l), Literal::usize_unsuffixed(*k));
                quote!(r[#l][#k])
            }
            // The tracking methods take the reference values as `r: &[_; K]`.
            SymbolKind::Reference(_, k) => {
                let k = Literal::usize_unsuffixed(*k);
                quote!(r[#k])
            }
            SymbolKind::Parameter | SymbolKind::Rate => {
                let field = format_ident!("{}", sym.name);
                quote!(self.#field)
            }
            // The adaptive methods take the estimate as `theta: &[_; P]`.
            SymbolKind::Estimate(k) => {
                let k = Literal::usize_unsuffixed(*k);
                quote!(theta[#k])
            }
            // Named `field[k]`: the adaptation field's entry k.
            SymbolKind::AdaptationGain(k) => {
                let field = format_ident!("{}", sym.name.split('[').next().unwrap_or_default());
                let k = Literal::usize_unsuffixed(*k);
                quote!(self.#field[#k])
            }
            // The symbol is α_m/2: bound once per body, where first needed.
            SymbolKind::Gain(m) => {
                let m = Literal::usize_unsuffixed(*m);
                let half = self.literal(0.5);
                match self.model.gains_field() {
                    Some(gains) => {
                        self.ops += 1;
                        self.bind(quote!(#half * self.#gains[#m]))
                    }
                    // Gain symbols exist only in designs with a gains array.
                    None => self.literal(f64::NAN),
                }
            }
        }
    }
}

/// `tokens` holds `value` when `negated` is false and `−value` when it is true.
#[derive(Clone)]
struct Signed {
    tokens: TokenStream,
    negated: bool,
}

enum Parity {
    /// f(−a) = −f(a).
    Odd,
    /// f(−a) = f(a).
    Even,
    Neither,
}

fn parity(function: Function) -> Parity {
    match function {
        Function::Sin | Function::Tan | Function::Tanh | Function::Sinh | Function::Atan => Parity::Odd,
        Function::Cos | Function::Cosh => Parity::Even,
        Function::Exp | Function::Ln | Function::Sqrt => Parity::Neither,
    }
}

/// A literal of `scalar` type, parenthesised when negative, named constants when not finite.
pub fn literal(scalar: Scalar, value: f64) -> TokenStream {
    let ty = scalar.ty();
    if value.is_nan() {
        return quote!(#ty::NAN);
    }
    if value.is_infinite() {
        return if value > 0.0 { quote!(#ty::INFINITY) } else { quote!(#ty::NEG_INFINITY) };
    }
    let lit = match scalar {
        Scalar::F64 => Literal::f64_suffixed(value.abs()),
        Scalar::F32 => Literal::f32_suffixed(value.abs() as f32),
    };
    if value < 0.0 {
        quote!((-#lit))
    } else {
        quote!(#lit)
    }
}

/// Emits `roots` into one block body: `(statements, value expressions, op count)`.
pub fn straight_line(g: &Graph, model: &Model, roots: &[NodeId]) -> (Vec<TokenStream>, Vec<TokenStream>, usize) {
    let mut e = Emitter::for_roots(g, model, roots);
    let values: Vec<TokenStream> = roots.iter().map(|&r| e.value(r)).collect();
    let ops = e.ops;
    (e.finish(&values), values, ops)
}

/// One straight line computing several values, for the private method that every generated
/// method needing them calls: `statements` start with the `use` of the scalar's math module
/// (so calls read `math::sin`), `values` are the roots' expressions, in order.
pub struct Body {
    pub statements: Vec<TokenStream>,
    pub values: Vec<TokenStream>,
    /// The operations of the first root alone: emitted first, it is what a body computing only
    /// that root costs (the op count `control` and `track` report).
    pub first_ops: usize,
    /// The operations of all roots.
    pub ops: usize,
}

/// Emits `roots` as a [`Body`]; symbols from `statics_base` up (a staged law) are its
/// precomputed fields.
pub fn body(g: &Graph, model: &Model, roots: &[NodeId], statics_base: Option<u32>) -> Body {
    let mut e = Emitter::for_roots(g, model, roots);
    e.statics_base = statics_base;
    e.short_math = true;
    let mut first_ops = 0;
    let values: Vec<TokenStream> = roots
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            let v = e.value(r);
            if i == 0 {
                first_ops = e.ops;
            }
            v
        })
        .collect();
    let path = math_path(model.scalar);
    let mut statements = vec![quote!(#[allow(unused_imports)] use #path as math;)];
    let ops = e.ops;
    statements.extend(e.finish(&values));
    Body { statements, values, first_ops, ops }
}

/// The operations `roots` cost when emitted as one body (`crate::stage` fields from
/// `statics_base` up).
pub fn op_count(g: &Graph, model: &Model, roots: &[NodeId], statics_base: Option<u32>) -> usize {
    let mut e = Emitter::for_roots(g, model, roots);
    e.statics_base = statics_base;
    for &r in roots {
        e.value(r);
    }
    e.ops
}

/// The absolute path of the scalar's math functions.
fn math_path(scalar: Scalar) -> TokenStream {
    match scalar {
        Scalar::F64 => quote!(::pi_runtime::__private::math),
        Scalar::F32 => quote!(::pi_runtime::__private::math32),
    }
}

/// Arguments of both a sine and a cosine among the nodes `roots` need.
fn sincos_arguments(g: &Graph, roots: &[NodeId]) -> HashSet<NodeId> {
    let (mut sines, mut cosines) = (HashSet::default(), HashSet::default());
    let mut seen = HashSet::default();
    let mut stack: Vec<NodeId> = roots.to_vec();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        match g.node(id) {
            Node::Const(_) | Node::Symbol(_) => {}
            Node::Sum { terms, .. } => stack.extend(terms.iter().map(|(t, _)| *t)),
            Node::Product(factors) => stack.extend(factors.iter().map(|(f, _)| *f)),
            Node::Call(function, a) => {
                match function {
                    Function::Sin => sines.insert(*a),
                    Function::Cos => cosines.insert(*a),
                    _ => false,
                };
                stack.push(*a);
            }
            Node::Powf(a, b) => stack.extend([*a, *b]),
        }
    }
    sines.intersection(&cosines).copied().collect()
}

/// Emits the per-call `roots` of a staged law (`crate::stage`): symbols from `statics_base` up
/// are the law's precomputed fields, read as `self.pre<k>`.
pub fn straight_line_staged(
    g: &Graph,
    model: &Model,
    roots: &[NodeId],
    statics_base: u32,
) -> (Vec<TokenStream>, Vec<TokenStream>, usize) {
    let mut e = Emitter::for_roots(g, model, roots);
    e.statics_base = Some(statics_base);
    let values: Vec<TokenStream> = roots.iter().map(|&r| e.value(r)).collect();
    let ops = e.ops;
    (e.finish(&values), values, ops)
}

/// The name of a staged law's precomputed field k.
pub fn static_field(k: u32) -> Ident {
    format_ident!("pre{}", k)
}

/// Most `let`s emitted in one block. Every `let` opens a lexical scope nested in the previous
/// one, and with debuginfo rustc/LLVM recurse over that nesting: a few thousand sequential lets
/// overflow rustc's stack (rust-lang/rust#93908). Longer sequences are cut into blocks of this
/// many lets that hand on, as one tuple, the values used later, so the nesting stays shallow.
const LETS_PER_BLOCK: usize = 128;

fn chunked(statements: Vec<(Ident, TokenStream)>, tail: &[TokenStream]) -> Vec<TokenStream> {
    type Statement = (Ident, TokenStream);
    let lets = |chunk: &[Statement]| -> Vec<TokenStream> {
        chunk.iter().map(|(name, expr)| quote!(let #name = #expr;)).collect()
    };
    if statements.len() <= LETS_PER_BLOCK {
        return lets(&statements);
    }
    let chunks: Vec<&[Statement]> = statements.chunks(LETS_PER_BLOCK).collect();
    // last_use[k]: the last chunk that mentions binding `t<k>` (chunks.len() for the tail).
    let size = statements.iter().filter_map(|(n, _)| binding_index(&n.to_string())).max().map_or(0, |m| m + 1);
    let mut last_use = vec![0usize; size];
    for (c, chunk) in chunks.iter().enumerate() {
        for (_, expr) in chunk.iter() {
            // A field named like a binding (`self.t3`) only makes that binding exported.
            visit_bindings(expr, &mut |k| {
                if let Some(last) = last_use.get_mut(k) {
                    *last = (*last).max(c);
                }
            });
        }
    }
    for t in tail {
        visit_bindings(t, &mut |k| {
            if let Some(last) = last_use.get_mut(k) {
                *last = chunks.len();
            }
        });
    }
    chunks
        .iter()
        .enumerate()
        .map(|(c, chunk)| {
            let exports: Vec<&Statement> = chunk
                .iter()
                .filter(|(n, _)| binding_index(&n.to_string()).is_some_and(|k| last_use[k] > c))
                .collect();
            let body = lets(chunk);
            let names = exports.iter().map(|(n, _)| n);
            let names2 = names.clone();
            quote!(let (#(#names,)*) = { #(#body)* (#(#names2,)*) };)
        })
        .collect()
}

/// k of a binding's name `t<k>`.
fn binding_index(name: &str) -> Option<usize> {
    name.strip_prefix('t').and_then(|k| k.parse().ok())
}

/// Calls `f(k)` for each mention of a binding `t<k>` in `tokens`: each identifier `t<digits>`
/// of its printed form. One conversion to text per statement, rather than a walk over its
/// tokens, which inside the compiler is a round trip through the proc-macro bridge per token.
fn visit_bindings(tokens: &TokenStream, f: &mut dyn FnMut(usize)) {
    let text = tokens.to_string();
    let bytes = text.as_bytes();
    let word = |b: u8| b.is_ascii_alphanumeric() || b == b'_' || b >= 0x80;
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b't' && (i == 0 || !word(bytes[i - 1])) {
            let digits = bytes[i + 1..].iter().take_while(|b| b.is_ascii_digit()).count();
            let end = i + 1 + digits;
            if digits > 0 && (end == bytes.len() || !word(bytes[end])) {
                if let Ok(k) = text[i + 1..end].parse() {
                    f(k);
                }
            }
            i = end.max(i + 1);
        } else {
            i += 1;
        }
    }
}


#[cfg(test)]
mod tests {
    #[test]
    fn a_field_named_like_a_binding_does_not_upset_the_blocks() {
        // chain-6 with a parameter `t100000`: its body is cut into blocks, and the field's name
        // reads like binding 100000, beyond every binding there is.
        let (attr, item) = crate::chain_family(6);
        let attr = attr.to_string().replace("- x1 . powi (3)", "- t100000 * x1 . powi (3)");
        assert!(attr.contains("t100000"), "{attr}");
        let item = item.to_string().replace("pub alpha", "pub t100000 : f64 , pub alpha");
        let d = crate::Derivation::from_tokens(attr.parse().unwrap(), item.parse().unwrap()).unwrap();
        let tokens = d.to_tokens().to_string();
        assert!(tokens.contains("self . t100000") && tokens.matches("let (").count() > 1, "not cut into blocks");
    }
}
