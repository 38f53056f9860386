//! The derivation as a document: a design's named steps (γ_i, ϑ_i, λ, φ_m, b_m, u, or Φ, ∇Φ,
//! L_fΦ, L_gΦ, u, …) written out in full as plain text and as LaTeX, for the generated
//! `derivation()` and `derivation_latex()`.
//!
//! Nothing is cut and nothing is expanded into a tree: a node that is a step is printed by the
//! step's name wherever a later step uses it, and a sub-expression gets a name `w_k` of its own
//! (defined on its own line before its first use) when it is shared and not tiny, or too big to
//! sit inside another line ([`Plan`]). The text therefore stays proportional to the DAG, where
//! the expanded formula grows exponentially with the recursion depth (chain-12: 52 kB of text,
//! where u written out as a tree has 9·10⁹ nodes).

use crate::dag::HashMap;

use crate::dag::{Graph, Node, NodeId};
use crate::model::Model;
use crate::symbols::{SymbolKind, Symbols};
use crate::pretty::{latex_identifier, latex_symbol, Latex, Names, Text};

/// A shared sub-expression with at least this many operations gets a name.
const SHARED_MIN_OPS: usize = 3;
/// A sub-expression with at least this many operations gets a name even when used once, so a
/// line holds no more than about this much (long sums still wrap, see [`WIDTH`]).
const LONE_MAX_OPS: usize = 24;
/// Text lines longer than this are wrapped before a `+` or `−` of their top-level sum.
const WIDTH: usize = 100;
/// Most rows of one LaTeX `align*` block (about half a page).
const LATEX_ROWS: usize = 24;
/// A derivation of at least this many lines starts with a summary (`Writer::summary`).
const SUMMARY_FROM_LINES: usize = 150;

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

/// The heading and the lines `x1' = Ω_1`, … of the dynamics as written, which every design's
/// derivation starts from.
pub fn dynamics_steps(model: &Model, omega: &[NodeId]) -> Vec<Step> {
    let names: Vec<String> = model.inputs.iter().map(ToString::to_string).collect();
    let latex_names: Vec<String> = names.iter().map(|n| latex_identifier(n)).collect();
    let mut steps = vec![Step::heading(
        format!("Dynamics as written, x' = f(x, {}):", names.join(", ")),
        format!("Dynamics as written, $\\dot{{x}} = f(x, {})$:", latex_names.join(", ")),
    )];
    for (state, &o) in model.states.iter().zip(omega) {
        let state = state.to_string();
        // `\dot{x}_{1}`: the dot on the letter, not on the subscript.
        let latex = latex_identifier(&state);
        let dotted = match latex.split_once("_{") {
            Some((base, sub)) => format!("\\dot{{{base}}}_{{{sub}"),
            None => format!("\\dot{{{latex}}}"),
        };
        steps.push(Step::define(format!("{state}'"), dotted, o));
    }
    steps
}

/// The input's name in text and in LaTeX, for headings and the law's line.
pub fn input_names(model: &Model) -> (String, String) {
    let u = model.input().to_string();
    let latex = latex_identifier(&u);
    (u, latex)
}

/// The reference's name (`r`, the r_0 of `reference = r`) in text and in LaTeX; empty when the
/// model tracks nothing.
pub fn reference_names(model: &Model) -> (String, String) {
    match model.symbols.reference(0) {
        Some(r) => (model.symbols.get(r).name.clone(), latex_symbol(model.symbols.get(r))),
        None => (String::new(), String::new()),
    }
}

/// The last step of every design: the law, named after the input.
pub fn law_step(model: &Model, control: NodeId) -> Step {
    let (u, latex) = input_names(model);
    Step::define(u, latex, control)
}

/// `text` for LaTeX text mode: the characters that are special there escaped.
pub fn latex_text(text: &str) -> String {
    let mut out = String::new();
    for c in text.chars() {
        match c {
            '_' | '&' | '%' | '$' | '#' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '\\' => out.push_str("\\textbackslash{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '~' => out.push_str("\\textasciitilde{}"),
            _ => out.push(c),
        }
    }
    out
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
    /// What the generated `derivation_latex()` renders `text` into `latex` with
    /// (`pi_runtime::derivation::Latex`): the LaTeX of each heading, the summary first.
    pub prose: Vec<String>,
    /// The same: each step's and symbol's name that `text` uses, with its LaTeX.
    pub names: Vec<(String, String)>,
}

/// Writes `steps` out, naming shared sub-expressions once.
pub fn write(g: &Graph, symbols: &Symbols, steps: &[Step]) -> Written {
    let steps = &distinct_from_symbols(symbols, steps);
    let roots: Vec<NodeId> = steps
        .iter()
        .filter_map(|s| match s {
            Step::Define { node, .. } => Some(*node),
            Step::Heading { .. } => None,
        })
        .collect();
    let plan = Plan::new(g, &roots);
    let mut writer = Writer {
        g,
        symbols,
        plan,
        text_names: Names::default(),
        latex_names: Names::default(),
        next: 1,
        lines: Vec::new(),
        intermediates: Vec::new(),
        intermediate_index: HashMap::default(),
    };
    for step in steps {
        match step {
            Step::Heading { text, latex } => {
                writer.lines.push(Line::Heading { text: text.clone(), latex: latex.clone() })
            }
            Step::Define { text, latex, node } => {
                // A node already named (another step's) is not written out twice, unless it is
                // tiny (`Φ_x3 = −k` reads better than `Φ_x3 = Φ_x1`).
                let small = writer.plan.ops(*node) < SHARED_MIN_OPS;
                if let (false, Some(t), Some(l)) = (small, writer.text_names.get(node), writer.latex_names.get(node)) {
                    let line = Line::Definition {
                        text_name: text.clone(),
                        latex_name: latex.clone(),
                        text: vec![t.clone()],
                        latex: vec![l.clone()],
                    };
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
    let body = layout(&writer.lines);
    // The summary is a heading of its own, before the first.
    let (text, latex) = match writer.summary(&body.0) {
        Some(summary) => {
            writer.lines.insert(0, summary);
            layout(&writer.lines)
        }
        None => body,
    };
    let prose = writer
        .lines
        .iter()
        .filter_map(|line| match line {
            Line::Heading { latex, .. } => Some(latex.clone()),
            Line::Definition { .. } => None,
        })
        .collect();
    Written { names: name_table(symbols, steps, &text), text, latex, prose }
}

/// Each step's and symbol's text name that `text` mentions, with its LaTeX (the first, for a
/// name given twice: the input's, which is also the law's).
fn name_table(symbols: &Symbols, steps: &[Step], text: &str) -> Vec<(String, String)> {
    let steps = steps.iter().filter_map(|s| match s {
        Step::Define { text, latex, .. } => Some((text.clone(), latex.clone())),
        Step::Heading { .. } => None,
    });
    let symbols = symbols.list.iter().map(|s| (s.name.clone(), latex_symbol(s)));
    let mut names: Vec<(String, String)> = Vec::new();
    for (name, latex) in steps.chain(symbols) {
        if text.contains(name.as_str()) && !names.iter().any(|(n, _)| *n == name) {
            names.push((name, latex));
        }
    }
    names
}

/// The steps, with a step whose name is also a field or state of the model (a parameter `b_1`
/// next to Theorem 1's b_1) renamed `b_1_step`, so every name in the text means one thing. The
/// input's name is left alone: the last step is the law for it.
fn distinct_from_symbols(symbols: &Symbols, steps: &[Step]) -> Vec<Step> {
    let taken = |name: &str| symbols.list.iter().any(|s| s.name == name && !matches!(s.kind, SymbolKind::Input(_)));
    steps
        .iter()
        .map(|step| match step {
            Step::Define { text, latex, node } if taken(text) => {
                Step::Define { text: format!("{text}_step"), latex: format!("{latex}^{{\\star}}"), node: *node }
            }
            other => other.clone(),
        })
        .collect()
}

/// Which nodes get a name: decided bottom-up (children have smaller ids than parents), counting
/// each sub-expression's operations with named children as single symbols.
pub struct Plan {
    /// Nodes that get a `w_k` when a formula uses them before any step defines them: shared and
    /// not tiny, or big (a tiny step used early, `sin(x1)` in x1' before γ_1, stays inline).
    own_name: crate::dag::HashSet<NodeId>,
    /// Operations of each node's formula, named children counted as symbols.
    ops: HashMap<NodeId, usize>,
}

impl Plan {
    fn new(g: &Graph, roots: &[NodeId]) -> Plan {
        let mut uses: HashMap<NodeId, usize> = HashMap::default();
        let mut reachable: Vec<NodeId> = Vec::new();
        let mut stack: Vec<NodeId> = roots.to_vec();
        let mut seen: crate::dag::HashSet<NodeId> = crate::dag::HashSet::default();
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
        let is_root: crate::dag::HashSet<NodeId> = roots.iter().copied().collect();
        let mut ops: HashMap<NodeId, usize> = HashMap::default();
        let mut named: HashMap<NodeId, bool> = HashMap::default();
        let mut own_name = crate::dag::HashSet::default();
        for id in reachable {
            let inner: usize = children(g, id).iter().map(|c| if named[c] { 0 } else { ops[c] }).sum();
            let own = own_ops(g.node(id)) + inner;
            let trivial = matches!(g.node(id), Node::Const(_) | Node::Symbol(_));
            let shared = uses[&id] >= 2 && own >= SHARED_MIN_OPS;
            let worth_a_name = !trivial && (shared || own >= LONE_MAX_OPS);
            if worth_a_name {
                own_name.insert(id);
            }
            named.insert(id, worth_a_name || (!trivial && is_root.contains(&id)));
            ops.insert(id, own);
        }
        Plan { own_name, ops }
    }

    fn ops(&self, id: NodeId) -> usize {
        self.ops.get(&id).copied().unwrap_or(0)
    }

    fn own_name(&self, id: NodeId) -> bool {
        self.own_name.contains(&id)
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

/// The text name of intermediate k, `w#12`, which no Rust identifier (a state, parameter or
/// gain) can spell: `#` is not an identifier character, and a raw identifier `r#…` is not
/// followed by digits. ASCII digits keep the text short (a subscript digit is three bytes).
pub fn intermediate_text(k: usize) -> String {
    format!("w#{k}")
}

/// The LaTeX name of intermediate k: a sans-serif `\mathsf{w}_{12}`, which the user's names
/// (italic letters, `\mathit{…}` words and Greek letters, `crate::pretty::latex_identifier`)
/// never render as.
pub fn intermediate_latex(k: usize) -> String {
    format!("\\mathsf{{w}}_{{{k}}}")
}

enum Line {
    Heading { text: String, latex: String },
    Definition { text_name: String, latex_name: String, text: Vec<String>, latex: Vec<String> },
}

struct Writer<'a> {
    g: &'a Graph,
    symbols: &'a Symbols,
    plan: Plan,
    text_names: Names,
    latex_names: Names,
    next: usize,
    lines: Vec<Line>,
    /// Each intermediate, in order of definition, with the number of lines mentioning it.
    intermediates: Vec<(NodeId, usize)>,
    /// Where each intermediate stands in `intermediates` (a derivation has thousands).
    intermediate_index: HashMap<NodeId, usize>,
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
            let (text, latex) = (intermediate_text(self.next), intermediate_latex(self.next));
            self.next += 1;
            self.push_definition(text.clone(), latex.clone(), id);
            self.text_names.insert(id, text);
            self.latex_names.insert(id, latex);
            self.intermediate_index.insert(id, self.intermediates.len());
            self.intermediates.push((id, 0));
        }
    }

    /// The named nodes the printed formula of `id` mentions by name (children, and through
    /// unnamed children their descendants).
    fn collect_references(&self, id: NodeId, out: &mut Vec<NodeId>) {
        for c in children(self.g, id) {
            if self.text_names.contains_key(&c) || self.plan.own_name(c) {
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
        let mut mentioned = Vec::new();
        self.collect_references(id, &mut mentioned);
        for w in mentioned {
            if let Some(&k) = self.intermediate_index.get(&w) {
                self.intermediates[k].1 += 1;
            }
        }
    }

    /// For a long derivation, a heading of a few lines to navigate it by: its size, where each
    /// part starts, and which intermediates are shared and the most used. `body` is the text of
    /// the laid-out derivation.
    fn summary(&self, body: &str) -> Option<Line> {
        let lines: Vec<&str> = body.lines().collect();
        if lines.len() < SUMMARY_FROM_LINES {
            return None;
        }
        let n = self.intermediates.len();
        let shared = self.intermediates.iter().filter(|(_, uses)| *uses > 1).count();
        let steps = self.lines.iter().filter(|l| matches!(l, Line::Definition { .. })).count() - n;
        let mut most: Vec<(usize, usize)> =
            self.intermediates.iter().enumerate().map(|(k, (_, uses))| (k + 1, *uses)).collect();
        most.sort_by_key(|&(k, uses)| (std::cmp::Reverse(uses), k));
        most.truncate(5);
        let most_text: Vec<String> = most.iter().map(|&(k, uses)| format!("{} ({uses} lines)", intermediate_text(k))).collect();
        let most_latex: Vec<String> = most.iter().map(|&(k, uses)| format!("${}$ ({uses} lines)", intermediate_latex(k))).collect();
        let range = |first: String, last: String| if n > 1 { format!("{first}…{last}") } else { first };
        let mut sections: Vec<(usize, String, usize)> = Vec::new();
        // A heading may run over several unindented lines (the recursion's formula line): one part.
        let mut in_heading = false;
        for (i, line) in lines.iter().enumerate() {
            if line.is_empty() {
                in_heading = false;
                continue;
            }
            let heading = !line.starts_with("  ");
            if heading && !in_heading {
                let title: String = line.split([':', ',', '(']).next().unwrap_or(line).trim().chars().take(70).collect();
                sections.push((i, title, 0));
            } else if let (false, Some(last), false) = (heading, sections.last_mut(), line.trim_start().starts_with(['+', '−'])) {
                last.2 += 1;
            }
            in_heading = heading;
        }
        let mut head = vec![
            format!(
                "Summary: {} lines; {steps} steps of the design and {n} intermediates {}, each defined once, on its own \
                 line, before the first line that uses it. {shared} of them are shared (used on several lines), the others \
                 split long formulas. The most used: {}.",
                lines.len(),
                range(intermediate_text(1), intermediate_text(n)),
                most_text.join(", ")
            ),
            "Parts:".to_string(),
        ];
        // The parts' line numbers count the summary itself and the blank line after it.
        let offset = head.len() + sections.len() + 1;
        for (i, title, definitions) in &sections {
            let count = match definitions {
                0 => String::new(),
                1 => " (1 definition)".to_string(),
                k => format!(" ({k} definitions)"),
            };
            head.push(format!("- line {}: {title}{count}", i + 1 + offset));
        }
        let text = head.join("\n");
        let latex = format!(
            "Summary: {steps} steps of the design and {n} intermediates ${}$, each defined once, before the first \
             line that uses it; {shared} of them are shared (used on several lines), the others split long formulas. \
             The most used: {}.",
            if n > 1 { format!("{}, \\dots, {}", intermediate_latex(1), intermediate_latex(n)) } else { intermediate_latex(1) },
            most_latex.join(", ")
        );
        Some(Line::Heading { text, latex })
    }
}

/// The two documents from the lines, text and LaTeX; long sums wrap at the same terms in both.
fn layout(lines: &[Line]) -> (String, String) {
    let mut text = String::new();
    let mut latex = String::new();
    let mut in_block = false;
    let mut first_in_block = true;
    // Rows of the open `align*` block: a display does not break across pages, so a long run of
    // definitions is cut into blocks of at most LATEX_ROWS rows.
    let mut rows = 0;
    let next_row = |latex: &mut String, rows: &mut usize| {
        if *rows >= LATEX_ROWS {
            latex.push_str("\n\\end{align*}\n\\begin{align*}\n");
            *rows = 0;
        } else {
            latex.push_str(" \\\\\n");
        }
        *rows += 1;
    };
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
                // Consecutive headings are separate paragraphs.
                if !latex.is_empty() && !latex.ends_with("\\end{align*}\n") {
                    latex.push('\n');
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
                    rows = 1;
                }
                if !first_in_block {
                    next_row(&mut latex, &mut rows);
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
                        next_row(&mut latex, &mut rows);
                        latex.push_str("  &\\quad ");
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
    (text, latex)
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
    use crate::symbols::{Symbol, SymbolKind};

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

    /// Whether `name` is an intermediate's: `w#` and digits.
    fn is_intermediate(name: &str) -> bool {
        name.strip_prefix("w#").is_some_and(|k| !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()))
    }

    /// Every intermediate used in a formula is defined on an earlier line, and defined once.
    fn assert_defined_before_use(text: &str) {
        let mut defined: Vec<String> = Vec::new();
        for (name, formula) in definitions(text) {
            let word = |c: char| c.is_alphabetic() || c.is_ascii_digit() || c == '_' || c == '#';
            for word in formula.split(|c: char| !word(c)) {
                if is_intermediate(word) {
                    assert!(defined.iter().any(|d| d == word), "{word} used before it is defined in\n{text}");
                }
            }
            assert!(!(is_intermediate(&name) && defined.contains(&name)), "{name} defined twice");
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
        assert_eq!(defs[0], ("w#1".to_string(), "2·x + y·sin(x) + x·y".to_string()), "{}", written.text);
        assert_eq!(defs[1].0, "a_1");
        assert!(defs[1].1 == "w#1·x" || defs[1].1 == "x·w#1", "{}", written.text);
        // b uses a by its name, and s by its shared name.
        assert!(defs[2].1.contains("a_1") && defs[2].1.contains("w#1"), "{}", written.text);
        assert_eq!(defs.len(), 3);
        assert_defined_before_use(&written.text);
        assert!(
            written.latex.contains("\\mathsf{w}_{1} &= 2 \\cdot x + y \\cdot \\sin\\left(x\\right) + x \\cdot y"),
            "{}",
            written.latex
        );
    }

    #[test]
    fn small_shared_and_trivial_nodes_stay_inline() {
        let mut g = Graph::new();
        let (x, y) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)));
        let sx = g.call(Function::Sin, x); // one operation: not worth a name
        let a = g.mul(sx, y);
        let b = g.add(sx, x);
        let zero = g.constant(0.0);
        let steps =
            [Step::indexed("γ", "\\gamma", 1, zero), Step::indexed("a", "a", 1, a), Step::indexed("b", "b", 1, b)];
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
        assert_eq!(
            definitions(&written.text)[0].1,
            Text { g: &g, symbols: &symbols(&refs), names: &Names::default(), limit: usize::MAX }.root(s).unwrap()
        );
        assert_eq!(written.latex.matches("&\\quad +").count(), lines.len() - 1, "{}", written.latex);
    }

    /// The chain family of docs/method.md §3 (`chain-n`), through the whole pipeline.
    fn chain(n: usize) -> crate::Derivation {
        let (attr, item) = crate::chain_family(n);
        crate::Derivation::from_tokens(attr, item).unwrap()
    }

    /// Nodes of `id` written out as a tree (every shared node copied at each use).
    fn tree_size(g: &Graph, id: NodeId, memo: &mut HashMap<NodeId, f64>) -> f64 {
        if let Some(&s) = memo.get(&id) {
            return s;
        }
        let s = 1.0 + children(g, id).into_iter().map(|c| tree_size(g, c, memo)).sum::<f64>();
        memo.insert(id, s);
        s
    }

    #[test]
    fn the_text_grows_with_the_dag_not_with_the_expanded_tree() {
        let mut sizes = Vec::new();
        for n in [3, 4, 5, 6, 8, 10, 12] {
            let d = chain(n);
            let text = d.derivation_text();
            assert_defined_before_use(text);
            let defs = definitions(text);
            assert_eq!(defs.last().map(|(name, _)| name.as_str()), Some("u"), "{text}");
            for m in 1..n {
                assert!(defs.iter().any(|(name, _)| *name == format!("φ_{m}")), "chain-{n}: no φ_{m}");
                assert!(defs.iter().any(|(name, _)| *name == format!("b_{m}")), "chain-{n}: no b_{m}");
            }
            let tree = tree_size(&d.graph, d.control, &mut HashMap::default());
            // The expanded formula itself is printable only for small n.
            let expanded = (n <= 5).then(|| {
                let names = Names::default();
                Text { g: &d.graph, symbols: &d.model.symbols, names: &names, limit: usize::MAX }
                    .root(d.control)
                    .unwrap()
                    .len()
            });
            let shared = defs.iter().filter(|(name, _)| is_intermediate(name)).count();
            println!(
                "chain-{n}: derivation {} bytes, {} lines ({shared} shared names), LaTeX {} bytes; u expanded: {tree:.3e} tree nodes{}",
                text.len(),
                text.lines().count(),
                d.derivation_latex().len(),
                expanded.map_or(String::new(), |e| format!(", {e} bytes"))
            );
            sizes.push((n, text.len(), tree));
        }
        let (_, text6, tree6) = sizes[3];
        let (_, text12, tree12) = sizes[6];
        // Measured: chain-6 4.1 kB, chain-12 52 kB of text (1,008 lines, 854 shared names), where u
        // written out as a tree has 1.9e4 and 9.1e9 nodes (≈ 3.4 bytes per node printed: ~31 GB).
        assert!(text12 <= 200_000, "chain-12 derivation is {text12} bytes");
        assert!((text12 as f64) <= 20.0 * text6 as f64, "chain-12 / chain-6 = {}", text12 as f64 / text6 as f64);
        assert!(tree12 / tree6 > 1000.0 * (text12 as f64 / text6 as f64), "the expanded tree should dwarf the text");
    }

    #[test]
    fn docs_that_cut_a_formula_point_at_the_derivation_and_define_b() {
        let tokens = chain(12).to_tokens().to_string();
        assert!(!tokens.contains("see the generated code"), "the dead-end note \"see the generated code\" is back");
        // u and the deep φ_m are too long for a doc page: their docs say where the full text is.
        assert!(tokens.contains("(too long for this page: the whole derivation is in Self::derivation())"));
        assert!(tokens.contains("[`derivation()`](Self::derivation) has it in full"));
        // b_n is named only next to its definition.
        assert!(tokens.contains("where `b_m = (α_m/2)·(x_m − φ_{m−1}) − φ_{m−1}'`"));
        assert!(tokens.contains("pub fn derivation () -> & 'static str"), "no derivation() item");
        assert!(
            tokens.contains("pub fn derivation_latex () -> :: pi_runtime :: derivation :: Latex"),
            "no derivation_latex() item"
        );
        // A short law is shown in full.
        let tokens = chain(2).to_tokens().to_string();
        assert!(!tokens.contains("too long"), "chain-2's law fits on the page");
    }

    #[test]
    fn a_step_named_like_a_parameter_is_renamed() {
        let attr = "state = [x1, x2], input = v, gains = alpha, dynamics = [b_1 * x2, v]";
        let item = "pub struct P { pub b_1: f64, pub alpha: [f64; 2] }";
        let d = crate::Derivation::from_tokens(attr.parse().unwrap(), item.parse().unwrap()).unwrap();
        let defs = definitions(d.derivation_text());
        let names: Vec<&str> = defs.iter().map(|(n, _)| n.as_str()).collect();
        assert!(names.contains(&"b_1_step") && !names.contains(&"b_1"), "{}", d.derivation_text());
        assert!(defs.iter().any(|(n, f)| n == "ϑ_1" && f == "b_1"), "{}", d.derivation_text());
        // The law is named after the input.
        assert_eq!(names.last(), Some(&"v"));
        assert!(d.derivation_latex().contains("b_{1}^{\\star} &= "), "{}", d.derivation_latex());
    }
}
