//! The derivation as a document: a design's named steps (γ_i, ϑ_i, λ, φ_m, b_m, u, or Φ, ∇Φ,
//! L_fΦ, L_gΦ, u, …) written out in full as plain text and as LaTeX, for the generated
//! `derivation()` and `derivation_latex()`.
//!
//! Nothing is cut and nothing is expanded into a tree: a node that is a step is printed by the
//! step's name wherever a later step uses it, and a sub-expression gets a name `w_k` of its own
//! (defined on its own line before its first use) when it is shared and not tiny, or too big to
//! sit inside another line ([`Plan`]). The text therefore stays proportional to the DAG, where
//! the expanded formula grows exponentially with the recursion depth (chain-12: see the tests).

use std::collections::HashMap;

use crate::dag::{Graph, Node, NodeId};
use crate::model::Symbols;
use crate::pretty::{Latex, Names, Text};

/// A shared sub-expression with at least this many operations gets a name.
const SHARED_MIN_OPS: usize = 3;
/// A sub-expression with at least this many operations gets a name even when used once, so a
/// line holds no more than about this much (long sums still wrap, see [`WIDTH`]).
const LONE_MAX_OPS: usize = 24;
/// Text lines longer than this are wrapped before a `+` or `−` of their top-level sum.
const WIDTH: usize = 100;

/// One entry of a design's derivation.
#[derive(Clone, Debug)]
pub enum Step {
    /// Prose introducing the definitions after it: plain text, and LaTeX text mode (ASCII, math
    /// in `$…$`).
    Heading { text: String, latex: String },
    /// `name = formula of node`, with the name in text and in LaTeX math.
    Define { text: String, latex: String, node: NodeId },
}

impl Step {
    pub fn heading(text: impl Into<String>, latex: impl Into<String>) -> Step {
        Step::Heading { text: text.into(), latex: latex.into() }
    }

    pub fn define(text: impl Into<String>, latex: impl Into<String>, node: NodeId) -> Step {
        Step::Define { text: text.into(), latex: latex.into(), node }
    }

    /// `symbol_index`, e.g. `γ_1` and `\gamma_{1}` from ("γ", "\gamma", 1).
    pub fn indexed(symbol: &str, latex_symbol: &str, index: usize, node: NodeId) -> Step {
        Step::define(format!("{symbol}_{index}"), format!("{latex_symbol}_{{{index}}}"), node)
    }
}

/// The derivation in both notations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Written {
    /// Plain Unicode text, one `name = formula` per line (long sums continue on lines starting
    /// with `+` or `−`), headings unindented.
    pub text: String,
    /// LaTeX for a document body (needs `amsmath`): each heading a paragraph, each group of
    /// definitions an `align*` block.
    pub latex: String,
}

/// Writes `steps` out, naming shared sub-expressions once.
pub fn write(g: &Graph, symbols: &Symbols, steps: &[Step]) -> Written {
    let roots: Vec<NodeId> = steps
        .iter()
        .filter_map(|s| match s {
            Step::Define { node, .. } => Some(*node),
            Step::Heading { .. } => None,
        })
        .collect();
    let plan = Plan::new(g, &roots);
    let prefix = shared_prefix(symbols, steps);
    let mut writer = Writer { g, symbols, plan, prefix, text_names: Names::new(), latex_names: Names::new(), next: 1, lines: Vec::new() };
    for step in steps {
        match step {
            Step::Heading { text, latex } => writer.lines.push(Line::Heading { text: text.clone(), latex: latex.clone() }),
            Step::Define { text, latex, node } => {
                // A node already named (another step's) is not written out twice.
                if let (Some(t), Some(l)) = (writer.text_names.get(node), writer.latex_names.get(node)) {
                    let line = Line::Definition { text_name: text.clone(), latex_name: latex.clone(), text: vec![t.clone()], latex: vec![l.clone()] };
                    writer.lines.push(line);
                    continue;
                }
                writer.define_references(*node);
                writer.push_definition(text.clone(), latex.clone(), *node);
                if !writer.plan.trivial(g, *node) && !writer.text_names.contains_key(node) {
                    writer.text_names.insert(*node, text.clone());
                    writer.latex_names.insert(*node, latex.clone());
                }
            }
        }
    }
    layout(&writer.lines)
}

/// Which nodes get a name: decided bottom-up (children have smaller ids than parents), counting
/// each sub-expression's operations with named children as single symbols.
pub struct Plan {
    named: HashMap<NodeId, bool>,
}

impl Plan {
    fn new(g: &Graph, roots: &[NodeId]) -> Plan {
        let mut uses: HashMap<NodeId, usize> = HashMap::new();
        let mut reachable: Vec<NodeId> = Vec::new();
        let mut stack: Vec<NodeId> = roots.to_vec();
        let mut seen: std::collections::HashSet<NodeId> = std::collections::HashSet::new();
        for &r in roots {
            *uses.entry(r).or_default() += 1;
        }
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            reachable.push(id);
            for c in children(g, id) {
                *uses.entry(c).or_default() += 1;
                stack.push(c);
            }
        }
        reachable.sort();
        let is_root: std::collections::HashSet<NodeId> = roots.iter().copied().collect();
        let mut ops: HashMap<NodeId, usize> = HashMap::new();
        let mut named: HashMap<NodeId, bool> = HashMap::new();
        for id in reachable {
            let inner: usize =
                children(g, id).iter().map(|c| if named[c] { 0 } else { ops[c] }).sum();
            let own = own_ops(g.node(id)) + inner;
            let trivial = matches!(g.node(id), Node::Const(_) | Node::Symbol(_));
            let shared = uses[&id] >= 2 && own >= SHARED_MIN_OPS;
            named.insert(id, !trivial && (is_root.contains(&id) || shared || own >= LONE_MAX_OPS));
            ops.insert(id, own);
        }
        Plan { named }
    }

    fn named(&self, id: NodeId) -> bool {
        self.named.get(&id).copied().unwrap_or(false)
    }

    fn trivial(&self, g: &Graph, id: NodeId) -> bool {
        matches!(g.node(id), Node::Const(_) | Node::Symbol(_))
    }
}

/// The distinct children of a node.
fn children(g: &Graph, id: NodeId) -> Vec<NodeId> {
    match g.node(id) {
        Node::Const(_) | Node::Symbol(_) => Vec::new(),
        Node::Sum { terms, .. } => terms.iter().map(|(t, _)| *t).collect(),
        Node::Product(factors) => factors.iter().map(|(f, _)| *f).collect(),
        Node::Call(_, a) => vec![*a],
        Node::Powf(a, b) if a == b => vec![*a],
        Node::Powf(a, b) => vec![*a, *b],
    }
}

/// Operations a node adds on top of its children, as printed.
fn own_ops(node: &Node) -> usize {
    match node {
        Node::Const(_) | Node::Symbol(_) => 0,
        Node::Sum { constant, terms } => {
            let scaled = terms.iter().filter(|(_, c)| c.get().abs() != 1.0).count();
            terms.len() - 1 + usize::from(constant.get() != 0.0) + scaled
        }
        Node::Product(factors) => factors.len() - 1 + factors.iter().filter(|(_, p)| p.abs() != 1).count(),
        Node::Call(..) | Node::Powf(..) => 1,
    }
}

/// The letter of the shared names: `w`, unless the model or a step already has names `w_…`.
fn shared_prefix(symbols: &Symbols, steps: &[Step]) -> &'static str {
    let taken = |p: &str| {
        let p = format!("{p}_");
        symbols.list.iter().any(|s| s.name.starts_with(&p))
            || steps.iter().any(|s| matches!(s, Step::Define { text, .. } if text.starts_with(&p)))
    };
    ["w", "v", "q", "s", "z"].into_iter().find(|p| !taken(p)).unwrap_or("w̃")
}

enum Line {
    Heading { text: String, latex: String },
    Definition { text_name: String, latex_name: String, text: Vec<String>, latex: Vec<String> },
}

struct Writer<'a> {
    g: &'a Graph,
    symbols: &'a Symbols,
    plan: Plan,
    prefix: &'static str,
    text_names: Names,
    latex_names: Names,
    next: usize,
    lines: Vec<Line>,
}

impl Writer<'_> {
    /// Defines, in order of first use, every named node the formula of `root` refers to.
    fn define_references(&mut self, root: NodeId) {
        let mut references = Vec::new();
        self.collect_references(root, &mut references);
        for id in references {
            if self.text_names.contains_key(&id) {
                continue;
            }
            self.define_references(id);
            let (text, latex) = (format!("{}_{}", self.prefix, self.next), format!("{}_{{{}}}", self.prefix, self.next));
            self.next += 1;
            self.push_definition(text.clone(), latex.clone(), id);
            self.text_names.insert(id, text);
            self.latex_names.insert(id, latex);
        }
    }

    /// The named nodes the printed formula of `id` mentions by name (children, and through
    /// unnamed children their descendants).
    fn collect_references(&self, id: NodeId, out: &mut Vec<NodeId>) {
        for c in children(self.g, id) {
            if self.text_names.contains_key(&c) || self.plan.named(c) {
                if !out.contains(&c) {
                    out.push(c);
                }
            } else {
                self.collect_references(c, out);
            }
        }
    }

    fn push_definition(&mut self, text_name: String, latex_name: String, id: NodeId) {
        let text = Text { g: self.g, symbols: self.symbols, names: &self.text_names, limit: usize::MAX };
        let latex = Latex { g: self.g, symbols: self.symbols, names: &self.latex_names };
        // Without a limit the text printer cannot fail.
        let text_parts = text.terms(id).unwrap_or_default();
        let latex_parts = latex.terms(id);
        self.lines.push(Line::Definition { text_name, latex_name, text: text_parts, latex: latex_parts });
    }
}

/// The two documents from the lines; long sums wrap at the same terms in both.
fn layout(lines: &[Line]) -> Written {
    let mut text = String::new();
    let mut latex = String::new();
    let mut in_block = false;
    let mut first_in_block = true;
    for line in lines {
        match line {
            Line::Heading { text: t, latex: l } => {
                if in_block {
                    latex.push_str("\n\\end{align*}\n");
                    in_block = false;
                }
                if !text.is_empty() {
                    text.push('\n');
                }
                text.push_str(t);
                text.push('\n');
                latex.push_str(l);
                latex.push('\n');
            }
            Line::Definition { text_name, latex_name, text: parts, latex: latex_parts } => {
                if !in_block {
                    latex.push_str("\\begin{align*}\n");
                    in_block = true;
                    first_in_block = true;
                }
                if !first_in_block {
                    latex.push_str(" \\\\\n");
                }
                first_in_block = false;
                let lead = format!("  {text_name} = ");
                let indent = " ".repeat(lead.chars().count());
                let breaks = wrap(lead.chars().count(), parts);
                text.push_str(&lead);
                latex.push_str(&format!("  {latex_name} &= "));
                for (i, (part, latex_part)) in parts.iter().zip(latex_parts).enumerate() {
                    if breaks.contains(&i) {
                        text.push('\n');
                        text.push_str(&indent);
                        latex.push_str(" \\\\\n  &\\quad ");
                    } else if i > 0 {
                        text.push(' ');
                        latex.push(' ');
                    }
                    text.push_str(part);
                    latex.push_str(latex_part);
                }
                text.push('\n');
            }
        }
    }
    if in_block {
        latex.push_str("\n\\end{align*}\n");
    }
    Written { text, latex }
}

/// Indices of the parts that start a new line, so text lines stay within [`WIDTH`] where the
/// parts allow.
fn wrap(lead: usize, parts: &[String]) -> Vec<usize> {
    let mut breaks = Vec::new();
    let mut column = lead;
    for (i, part) in parts.iter().enumerate() {
        let width = part.chars().count();
        if i > 0 && column + 1 + width > WIDTH {
            breaks.push(i);
            column = lead + width;
        } else {
            column += width + usize::from(i > 0);
        }
    }
    breaks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dag::{Flattening, Function, SymbolId};
    use crate::model::{Symbol, SymbolKind};

    fn symbols(names: &[&str]) -> Symbols {
        let mut s = Symbols::default();
        for (i, n) in names.iter().enumerate() {
            s.list.push(Symbol { name: n.to_string(), kind: SymbolKind::State(i) });
        }
        s
    }

    /// The lines `name = …` of a text derivation, continuation lines joined.
    pub(crate) fn definitions(text: &str) -> Vec<(String, String)> {
        let mut out: Vec<(String, String)> = Vec::new();
        for line in text.lines() {
            let trimmed = line.trim_start();
            if line.starts_with("  ") && (trimmed.starts_with('+') || trimmed.starts_with('−')) {
                if let Some(last) = out.last_mut() {
                    last.1.push(' ');
                    last.1.push_str(trimmed);
                }
            } else if let (true, Some((name, formula))) = (line.starts_with("  "), trimmed.split_once(" = ")) {
                out.push((name.to_string(), formula.to_string()));
            }
        }
        out
    }

    /// Every `w_k` used in a formula is defined on an earlier line, and defined once.
    fn assert_defined_before_use(text: &str) {
        let mut defined: Vec<String> = Vec::new();
        for (name, formula) in definitions(text) {
            for word in formula.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
                if word.starts_with("w_") {
                    assert!(defined.iter().any(|d| d == word), "{word} used before it is defined in\n{text}");
                }
            }
            assert!(!(name.starts_with("w_") && defined.contains(&name)), "{name} defined twice");
            defined.push(name);
        }
    }

    #[test]
    fn a_shared_sub_expression_is_named_once_and_steps_are_referenced_by_name() {
        let mut g = Graph::new();
        g.set_flattening(Flattening::Shared);
        let (x, y) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)));
        // s = 2·x + y·sin(x) + x·y (printed in DAG order): 4 operations, used by both a and b.
        let sx = g.call(Function::Sin, x);
        let sxy = g.mul(sx, y);
        let xy = g.mul(x, y);
        let s = g.sum(&[(1.0, sxy), (1.0, xy), (2.0, x)]);
        let a = g.mul(s, x);
        let b = g.sum(&[(1.0, s), (1.0, a)]);
        let steps = [Step::indexed("a", "a", 1, a), Step::indexed("b", "b", 1, b)];
        let written = write(&g, &symbols(&["x", "y"]), &steps);
        let defs = definitions(&written.text);
        assert_eq!(defs[0], ("w_1".to_string(), "2·x + y·sin(x) + x·y".to_string()), "{}", written.text);
        assert_eq!(defs[1].0, "a_1");
        assert!(defs[1].1 == "w_1·x" || defs[1].1 == "x·w_1", "{}", written.text);
        // b uses a by its name, and s by its shared name.
        assert!(defs[2].1.contains("a_1") && defs[2].1.contains("w_1"), "{}", written.text);
        assert_eq!(defs.len(), 3);
        assert_defined_before_use(&written.text);
        assert!(written.latex.contains("w_{1} &= 2 \\cdot x + y \\cdot \\sin\\left(x\\right) + x \\cdot y"), "{}", written.latex);
    }

    #[test]
    fn small_shared_and_trivial_nodes_stay_inline() {
        let mut g = Graph::new();
        let (x, y) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)));
        let sx = g.call(Function::Sin, x); // one operation: not worth a name
        let a = g.mul(sx, y);
        let b = g.add(sx, x);
        let zero = g.constant(0.0);
        let steps = [Step::indexed("γ", "\\gamma", 1, zero), Step::indexed("a", "a", 1, a), Step::indexed("b", "b", 1, b)];
        let written = write(&g, &symbols(&["x", "y"]), &steps);
        assert_eq!(
            definitions(&written.text),
            [("γ_1", "0"), ("a_1", "y·sin(x)"), ("b_1", "x + sin(x)")]
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .to_vec(),
            "{}",
            written.text
        );
    }

    #[test]
    fn long_sums_wrap_at_terms_in_both_notations() {
        let mut g = Graph::new();
        let names: Vec<String> = (1..=40).map(|i| format!("x{i}")).collect();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let terms: Vec<(f64, NodeId)> = (0..40).map(|i| (1.0 + i as f64, g.symbol(SymbolId(i)))).collect();
        let s = g.sum(&terms);
        let written = write(&g, &symbols(&refs), &[Step::define("u", "u", s)]);
        let lines: Vec<&str> = written.text.lines().collect();
        assert!(lines.len() > 2, "{}", written.text);
        assert!(lines.iter().all(|l| l.chars().count() <= WIDTH), "{}", written.text);
        assert_eq!(definitions(&written.text)[0].1, Text { g: &g, symbols: &symbols(&refs), names: &Names::new(), limit: usize::MAX }.root(s).unwrap());
        assert_eq!(written.latex.matches("&\\quad +").count(), lines.len() - 1, "{}", written.latex);
    }
}
