//! Readable math: a DAG node printed as an infix formula, as Unicode text (doc comments and
//! [`crate::derivation`]) or as LaTeX, with named sub-expressions printed by name.
//!
//! Doc formulas are cut at [`MAX_LEN`]; [`doc_line`] then says where the full text is (the
//! generated `derivation()`).

use crate::dag::HashMap;
use std::fmt::Write as _;

use crate::dag::{Function, Graph, Node, NodeId};
use crate::symbols::{Symbol, SymbolKind, Symbols};

/// Longest formula printed in full in a doc comment, in characters.
pub const MAX_LEN: usize = 700;

/// Names of sub-expressions, in the notation of the printer they are given to.
pub type Names = HashMap<NodeId, String>;

/// `id` as a formula for a doc comment (inside a code span), or a note on where to find it when
/// longer than [`MAX_LEN`].
pub fn formula(g: &Graph, symbols: &Symbols, id: NodeId) -> String {
    let names = Names::default();
    Text { g, symbols, names: &names, limit: MAX_LEN }
        .root(id)
        .unwrap_or_else(|TooLong| "(too long for this page: the whole derivation is in Self::derivation())".to_string())
}

/// A markdown line `` `name = formula` `` for a doc comment; when the formula is longer than
/// [`MAX_LEN`], a sentence linking to the full derivation instead.
pub fn doc_line(name: &str, g: &Graph, symbols: &Symbols, id: NodeId) -> String {
    let names = Names::default();
    match (Text { g, symbols, names: &names, limit: MAX_LEN }).root(id) {
        Ok(f) => format!("`{name} = {f}`"),
        Err(TooLong) => format!(
            "`{name}` is longer than {MAX_LEN} characters written out: [`derivation()`](Self::derivation) \
             has it in full, with shared sub-expressions named"
        ),
    }
}

/// The printed text passed the printer's length limit.
#[derive(Debug)]
pub struct TooLong;

/// The Unicode text printer: `·`, `−`, superscript integer powers, `a / b`.
pub struct Text<'a> {
    pub g: &'a Graph,
    pub symbols: &'a Symbols,
    /// Nodes printed by name (except at the root).
    pub names: &'a Names,
    /// Characters after which printing stops with [`TooLong`].
    pub limit: usize,
}

// Precedence: 0 sum context, 1 product operand, 2 power base / unary operand.
impl Text<'_> {
    /// The formula of `id` itself (a name of `id` is not used).
    pub fn root(&self, id: NodeId) -> Result<String, TooLong> {
        let mut out = String::new();
        self.node(id, 0, &mut out)?;
        Ok(out)
    }

    /// When `id` is a sum of several terms, each signed term (`"x1"`, `"− 2·x2"`, …) for
    /// wrapping a long line; otherwise the whole formula as one part.
    pub fn terms(&self, id: NodeId) -> Result<Vec<String>, TooLong> {
        let Node::Sum { constant, terms } = self.g.node(id) else { return Ok(vec![self.root(id)?]) };
        let (constant, terms) = flat_terms(self.g, self.names, constant.get(), terms);
        if terms.is_empty() {
            return Ok(vec![signed_number(constant)]);
        }
        let mut parts = Vec::new();
        for (i, &(t, c)) in terms.iter().enumerate() {
            let mut out = String::new();
            self.term(t, c, i == 0, &mut out)?;
            parts.push(out);
        }
        if let Some(k) = nonzero(constant) {
            parts.push(format!("{} {}", if k < 0.0 { '−' } else { '+' }, number(k.abs())));
        }
        Ok(parts)
    }

    fn child(&self, id: NodeId, prec: u8, out: &mut String) -> Result<(), TooLong> {
        match self.names.get(&id) {
            Some(name) => {
                out.push_str(name);
                Ok(())
            }
            None => self.node(id, prec, out),
        }
    }

    fn term(&self, t: NodeId, c: f64, first: bool, out: &mut String) -> Result<(), TooLong> {
        if first {
            if c < 0.0 {
                out.push('−');
            }
        } else {
            out.push_str(if c < 0.0 { "− " } else { "+ " });
        }
        if let (true, Some(denominator)) = (c.abs() != 1.0, reciprocal(self.g, self.names, t)) {
            // `0.5 / c`, not `0.5·(1 / c)`.
            out.push_str(&number(c.abs()));
            out.push_str(" / ");
            let wrap = denominator.len() > 1;
            if wrap {
                out.push('(');
            }
            self.factors(&denominator, out)?;
            if wrap {
                out.push(')');
            }
            Ok(())
        } else if let Some(k) = integer_reciprocal(c.abs()) {
            // `x³ / 3`, not `0.3333333333333333·x³`.
            self.child(t, 1, out)?;
            out.push_str(&format!(" / {k}"));
            Ok(())
        } else if c.abs() != 1.0 {
            out.push_str(&number(c.abs()));
            out.push('·');
            self.child(t, 1, out)
        } else {
            self.child(t, negated_prec(self.g, self.names, t, c, first), out)
        }
    }

    fn node(&self, id: NodeId, prec: u8, out: &mut String) -> Result<(), TooLong> {
        if out.len() > self.limit {
            return Err(TooLong);
        }
        match self.g.node(id) {
            Node::Const(c) => {
                let v = c.get();
                let text = signed_number(v);
                if v < 0.0 && prec > 0 {
                    out.push_str(&format!("({text})"));
                } else {
                    out.push_str(&text);
                }
            }
            Node::Symbol(s) => out.push_str(&self.symbols.get(*s).name),
            Node::Sum { constant, terms } => {
                let (constant, terms) = flat_terms(self.g, self.names, constant.get(), terms);
                if terms.is_empty() {
                    let text = signed_number(constant);
                    out.push_str(&if constant < 0.0 && prec > 0 { format!("({text})") } else { text });
                    return Ok(());
                }
                let paren = prec > 0;
                if paren {
                    out.push('(');
                }
                for (i, &(t, c)) in terms.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    self.term(t, c, i == 0, out)?;
                }
                if let Some(k) = nonzero(constant) {
                    out.push_str(if k < 0.0 { " − " } else { " + " });
                    out.push_str(&number(k.abs()));
                }
                if paren {
                    out.push(')');
                }
            }
            Node::Product(factors) => {
                let (numerator, denominator) = split_powers(factors);
                // A quotient inside a product needs parentheses: `a·(b / c)·d`, not `a·b / c·d`.
                let paren = prec > 1 || (prec == 1 && !denominator.is_empty());
                if paren {
                    out.push('(');
                }
                if numerator.is_empty() {
                    out.push('1');
                }
                self.factors(&numerator, out)?;
                if !denominator.is_empty() {
                    out.push_str(" / ");
                    let wrap = denominator.len() > 1;
                    if wrap {
                        out.push('(');
                    }
                    self.factors(&denominator, out)?;
                    if wrap {
                        out.push(')');
                    }
                }
                if paren {
                    out.push(')');
                }
            }
            Node::Call(function, a) => {
                out.push_str(function.name());
                out.push('(');
                self.child(*a, 0, out)?;
                out.push(')');
            }
            Node::Powf(a, b) => {
                // `(a^b)²`, not `a^b²`, which reads as a^(b²).
                if prec > 1 {
                    out.push('(');
                }
                self.child(*a, 2, out)?;
                out.push('^');
                self.child(*b, 2, out)?;
                if prec > 1 {
                    out.push(')');
                }
            }
        }
        Ok(())
    }

    fn factors(&self, factors: &[(NodeId, u32)], out: &mut String) -> Result<(), TooLong> {
        for (i, &(f, p)) in factors.iter().enumerate() {
            if i > 0 {
                out.push('·');
            }
            if p == 1 {
                self.child(f, 1, out)?;
            } else {
                self.child(f, 2, out)?;
                out.push_str(&superscript(p));
            }
        }
        Ok(())
    }
}

/// The LaTeX math printer: `\frac`, `\cdot`, `^{p}`, `\sin\left(…\right)`, subscripted names.
pub struct Latex<'a> {
    pub g: &'a Graph,
    pub symbols: &'a Symbols,
    /// Nodes printed by name (except at the root), names in LaTeX.
    pub names: &'a Names,
}

// Precedence as for `Text`; a `\frac` is atomic in a product but bracketed as a power base.
impl Latex<'_> {
    /// The formula of `id` itself (a name of `id` is not used).
    pub fn root(&self, id: NodeId) -> String {
        let mut out = String::new();
        self.node(id, 0, &mut out);
        out
    }

    /// As [`Text::terms`], in the same order.
    pub fn terms(&self, id: NodeId) -> Vec<String> {
        let Node::Sum { constant, terms } = self.g.node(id) else { return vec![self.root(id)] };
        let (constant, terms) = flat_terms(self.g, self.names, constant.get(), terms);
        if terms.is_empty() {
            let text = if constant < 0.0 { format!("-{}", latex_number(-constant)) } else { latex_number(constant) };
            return vec![text];
        }
        let mut parts: Vec<String> = terms
            .iter()
            .enumerate()
            .map(|(i, &(t, c))| {
                let mut out = String::new();
                self.term(t, c, i == 0, &mut out);
                out
            })
            .collect();
        if let Some(k) = nonzero(constant) {
            parts.push(format!("{} {}", if k < 0.0 { '-' } else { '+' }, latex_number(k.abs())));
        }
        parts
    }

    fn child(&self, id: NodeId, prec: u8, out: &mut String) {
        match self.names.get(&id) {
            Some(name) => push_base(name, prec, out),
            None => self.node(id, prec, out),
        }
    }

    fn term(&self, t: NodeId, c: f64, first: bool, out: &mut String) {
        if first {
            if c < 0.0 {
                out.push('-');
            }
        } else {
            out.push_str(if c < 0.0 { "- " } else { "+ " });
        }
        if let (true, Some(denominator)) = (c.abs() != 1.0, reciprocal(self.g, self.names, t)) {
            let _ = write!(out, "\\frac{{{}}}{{", latex_number(c.abs()));
            self.factors(&denominator, out);
            out.push('}');
        } else if let Some(k) = integer_reciprocal(c.abs()) {
            out.push_str("\\frac{");
            self.child(t, 0, out);
            let _ = write!(out, "}}{{{k}}}");
        } else if c.abs() != 1.0 {
            out.push_str(&latex_number(c.abs()));
            out.push_str(" \\cdot ");
            self.child(t, 1, out);
        } else {
            self.child(t, negated_prec(self.g, self.names, t, c, first), out);
        }
    }

    /// Whether the term `c·t` of a sum prints as a `\\frac` at its top (see [`Self::term`]).
    fn fraction(&self, t: NodeId, c: f64) -> bool {
        let quotient = || match self.g.node(t) {
            Node::Product(factors) if !self.names.contains_key(&t) => factors.iter().any(|(_, p)| *p < 0),
            _ => false,
        };
        c > 0.0
            && ((c != 1.0 && reciprocal(self.g, self.names, t).is_some())
                || integer_reciprocal(c).is_some()
                || (c == 1.0 && quotient()))
    }

    fn node(&self, id: NodeId, prec: u8, out: &mut String) {
        match self.g.node(id) {
            Node::Const(c) => {
                let v = c.get();
                let text = if v < 0.0 { format!("-{}", latex_number(-v)) } else { latex_number(v) };
                if v < 0.0 && prec > 0 {
                    let _ = write!(out, "\\left({text}\\right)");
                } else {
                    out.push_str(&text);
                }
            }
            Node::Symbol(s) => {
                let name = latex_symbol(self.symbols.get(*s));
                // A half gain is a `\frac`: bracketed as a power base.
                if prec > 1 && name.starts_with("\\frac") {
                    let _ = write!(out, "\\left({name}\\right)");
                } else {
                    push_base(&name, prec, out);
                }
            }
            Node::Sum { constant, terms } => {
                let (constant, terms) = flat_terms(self.g, self.names, constant.get(), terms);
                if terms.is_empty() {
                    let text = if constant < 0.0 { format!("-{}", latex_number(-constant)) } else { latex_number(constant) };
                    if constant < 0.0 && prec > 0 {
                        let _ = write!(out, "\\left({text}\\right)");
                    } else {
                        out.push_str(&text);
                    }
                    return;
                }
                // A lone positive fraction, `a·(0.5 / x)` in the text, is a `\\frac` like any
                // quotient in a product: unbracketed, so the text's brackets decide the LaTeX's.
                let fraction = prec == 1 && constant == 0.0 && terms.len() == 1 && self.fraction(terms[0].0, terms[0].1);
                let paren = prec > 0 && !fraction;
                if paren {
                    out.push_str("\\left(");
                }
                for (i, &(t, c)) in terms.iter().enumerate() {
                    if i > 0 {
                        out.push(' ');
                    }
                    self.term(t, c, i == 0, out);
                }
                if let Some(k) = nonzero(constant) {
                    out.push_str(if k < 0.0 { " - " } else { " + " });
                    out.push_str(&latex_number(k.abs()));
                }
                if paren {
                    out.push_str("\\right)");
                }
            }
            Node::Product(factors) => {
                let (numerator, denominator) = split_powers(factors);
                let paren = prec > 1;
                if paren {
                    out.push_str("\\left(");
                }
                if denominator.is_empty() {
                    self.factors(&numerator, out);
                } else {
                    out.push_str("\\frac{");
                    if numerator.is_empty() {
                        out.push('1');
                    }
                    self.factors(&numerator, out);
                    out.push_str("}{");
                    self.factors(&denominator, out);
                    out.push('}');
                }
                if paren {
                    out.push_str("\\right)");
                }
            }
            Node::Call(function, a) => {
                if *function == Function::Sqrt {
                    out.push_str("\\sqrt{");
                    self.child(*a, 0, out);
                    out.push('}');
                } else {
                    out.push_str(latex_function(*function));
                    out.push_str("\\left(");
                    self.child(*a, 0, out);
                    out.push_str("\\right)");
                }
            }
            Node::Powf(a, b) => {
                // Bracketed as a power base, as in the text: no double superscript `a^{b}^{2}`.
                if prec > 1 {
                    out.push_str("\\left(");
                }
                self.child(*a, 2, out);
                out.push_str("^{");
                self.child(*b, 0, out);
                out.push('}');
                if prec > 1 {
                    out.push_str("\\right)");
                }
            }
        }
    }

    /// Factors joined by `\cdot`; a lone factor needs no brackets (the `\frac` braces delimit it).
    fn factors(&self, factors: &[(NodeId, u32)], out: &mut String) {
        let alone = factors.len() == 1;
        for (i, &(f, p)) in factors.iter().enumerate() {
            if i > 0 {
                out.push_str(" \\cdot ");
            }
            if p == 1 {
                self.child(f, if alone { 0 } else { 1 }, out);
            } else {
                self.child(f, 2, out);
                let _ = write!(out, "^{{{p}}}");
            }
        }
    }
}

/// The terms a sum is printed with, `(constant, [(term, coefficient)])`: an unnamed sum among
/// them with coefficient 1 is merged in (it would print as its terms anyway), so like terms
/// across the nesting are collected (`w#5 + w#5` is `2·w#5`) and no term reads `+ −…`; a
/// subtracted sum stays bracketed, `a − (b + c)`. Zero terms are dropped; first-seen order.
fn flat_terms(g: &Graph, names: &Names, constant: f64, terms: &[(NodeId, crate::dag::Real)]) -> (f64, Vec<(NodeId, f64)>) {
    fn add(g: &Graph, names: &Names, scale: f64, constant: f64, terms: &[(NodeId, crate::dag::Real)], k: &mut f64, out: &mut Vec<(NodeId, f64)>) {
        *k += scale * constant;
        for &(t, c) in terms {
            let c = scale * c.get();
            match g.node(t) {
                Node::Sum { constant, terms } if c == 1.0 && !names.contains_key(&t) => {
                    add(g, names, c, constant.get(), terms, k, out)
                }
                _ => match out.iter_mut().find(|(u, _)| *u == t) {
                    Some((_, d)) => *d += c,
                    None => out.push((t, c)),
                },
            }
        }
    }
    let (mut k, mut out) = (0.0, Vec::new());
    add(g, names, 1.0, constant, terms, &mut k, &mut out);
    out.retain(|(_, c)| *c != 0.0);
    (k, out)
}

/// The precedence a term `±t` of a sum is printed at: a subtracted sum needs brackets
/// (`a − (b + c)`), and so does anything after a leading minus (`−(a / b)`, `−(b + c)`).
fn negated_prec(g: &Graph, names: &Names, t: NodeId, c: f64, first: bool) -> u8 {
    let sum = matches!(g.node(t), Node::Sum { .. }) && !names.contains_key(&t);
    u8::from(c < 0.0 && (first || sum))
}

/// `k` when `v` is exactly the double nearest 1/k for an integer k ≥ 3 whose decimal is long
/// (1/3, 1/6, 1/7, …): such a coefficient reads better as a division.
fn integer_reciprocal(v: f64) -> Option<i64> {
    let k = (1.0 / v).round();
    ((3.0..=1e6).contains(&k) && 1.0 / k == v && number(v).len() > 6).then_some(k as i64)
}

/// The factors of `id` when it is printed in full as `1 / (…)`: an unnamed product of negative
/// powers only.
fn reciprocal(g: &Graph, names: &Names, id: NodeId) -> Option<Vec<(NodeId, u32)>> {
    match g.node(id) {
        Node::Product(factors) if !names.contains_key(&id) => {
            let (numerator, denominator) = split_powers(factors);
            numerator.is_empty().then_some(denominator)
        }
        _ => None,
    }
}

/// Factors with their (positive) powers.
type Powers = Vec<(NodeId, u32)>;

/// A name, braced as a power base when it has a superscript of its own (`{b^{r}_{1}}^{2}`, not
/// the double superscript `b^{r}_{1}^{2}`).
fn push_base(name: &str, prec: u8, out: &mut String) {
    if prec > 1 && name.contains('^') {
        let _ = write!(out, "{{{name}}}");
    } else {
        out.push_str(name);
    }
}

/// The factors with positive powers and those with negative powers (as positive powers).
fn split_powers(factors: &[(NodeId, i32)]) -> (Powers, Powers) {
    let numerator = factors.iter().filter(|(_, p)| *p > 0).map(|&(f, p)| (f, p.unsigned_abs())).collect();
    let denominator = factors.iter().filter(|(_, p)| *p < 0).map(|&(f, p)| (f, p.unsigned_abs())).collect();
    (numerator, denominator)
}

fn nonzero(v: f64) -> Option<f64> {
    (v != 0.0).then_some(v)
}

fn latex_function(function: Function) -> &'static str {
    match function {
        Function::Sin => "\\sin",
        Function::Cos => "\\cos",
        Function::Tan => "\\tan",
        Function::Tanh => "\\tanh",
        Function::Sinh => "\\sinh",
        Function::Cosh => "\\cosh",
        Function::Atan => "\\arctan",
        Function::Exp => "\\exp",
        Function::Ln => "\\ln",
        Function::Sqrt => "\\sqrt",
    }
}

/// A symbol of the model in LaTeX: the half gain α_m/2 as `\frac{\alpha_{m}}{2}`, other names
/// through [`latex_identifier`].
pub fn latex_symbol(symbol: &Symbol) -> String {
    match symbol.kind {
        SymbolKind::Gain(m) => format!("\\frac{{\\alpha_{{{}}}}}{{2}}", m + 1),
        // `r''` is the reference's second derivative: r^{(2)}.
        SymbolKind::Reference(_, k) if k > 0 => {
            format!("{}^{{({k})}}", latex_identifier(symbol.name.trim_end_matches('\'')))
        }
        // θ̂ of the unknown `d` is named `d̂`: the hat on the LaTeX name.
        SymbolKind::Estimate(_) => format!("\\hat{{{}}}", latex_identifier(symbol.name.trim_end_matches('\u{302}'))),
        SymbolKind::AdaptationGain(k) => format!("\\Gamma_{{{}}}", k + 1),
        _ => latex_identifier(&symbol.name),
    }
}

const GREEK: [&str; 35] = [
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda", "mu", "nu", "xi",
    "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi",
    "Pi", "Sigma", "Upsilon", "Phi", "Psi", "Omega", "varphi",
];

/// A Rust identifier as a LaTeX math name: `m_b` → `m_{b}`, `x12` → `x_{12}`, `theta_a` →
/// `\theta_{a}`, `mass` → `\mathit{mass}`, Greek letters (spelled out or Unicode) as commands.
pub fn latex_identifier(name: &str) -> String {
    let name = name.strip_prefix("r#").unwrap_or(name);
    let (base, sub) = match name.find('_') {
        Some(i) if i > 0 && i + 1 < name.len() => (&name[..i], Some(&name[i + 1..])),
        Some(_) => (name, None),
        None => {
            let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
            if digits > 0 && digits < name.len() {
                (&name[..name.len() - digits], Some(&name[name.len() - digits..]))
            } else {
                (name, None)
            }
        }
    };
    let base = latex_word(base);
    match sub {
        Some(sub) => format!("{base}_{{{}}}", sub.split('_').map(latex_word).collect::<Vec<_>>().join(",")),
        None => base,
    }
}

fn latex_word(word: &str) -> String {
    if GREEK.contains(&word) {
        return format!("\\{word}");
    }
    let mut chars = word.chars();
    if let (Some(c), None) = (chars.next(), chars.next()) {
        if let Some(command) = greek_char(c) {
            return command.to_string();
        }
        if c.is_ascii_alphanumeric() {
            return c.to_string();
        }
    }
    if word.chars().all(|c| c.is_ascii_digit()) {
        return word.to_string();
    }
    let mut out = String::from("\\mathit{");
    for c in word.chars() {
        match (c, greek_char(c)) {
            ('_', _) => out.push_str("\\_"),
            (_, Some(command)) => {
                out.push_str(command);
                out.push(' ');
            }
            _ => out.push(c),
        }
    }
    out.push('}');
    out
}

/// The LaTeX command of a Unicode Greek letter.
pub fn greek_char(c: char) -> Option<&'static str> {
    const TABLE: [(char, &str); 36] = [
        ('α', "\\alpha"),
        ('β', "\\beta"),
        ('γ', "\\gamma"),
        ('δ', "\\delta"),
        ('ε', "\\varepsilon"),
        ('ζ', "\\zeta"),
        ('η', "\\eta"),
        ('θ', "\\theta"),
        ('ϑ', "\\vartheta"),
        ('ι', "\\iota"),
        ('κ', "\\kappa"),
        ('λ', "\\lambda"),
        ('μ', "\\mu"),
        ('ν', "\\nu"),
        ('ξ', "\\xi"),
        ('π', "\\pi"),
        ('ρ', "\\rho"),
        ('σ', "\\sigma"),
        ('τ', "\\tau"),
        ('υ', "\\upsilon"),
        ('φ', "\\varphi"),
        ('ϕ', "\\phi"),
        ('χ', "\\chi"),
        ('ψ', "\\psi"),
        ('ω', "\\omega"),
        ('Γ', "\\Gamma"),
        ('Δ', "\\Delta"),
        ('Θ', "\\Theta"),
        ('Λ', "\\Lambda"),
        ('Ξ', "\\Xi"),
        ('Π', "\\Pi"),
        ('Σ', "\\Sigma"),
        ('Φ', "\\Phi"),
        ('Ψ', "\\Psi"),
        ('Ω', "\\Omega"),
        ('∇', "\\nabla"),
    ];
    TABLE.iter().find(|(g, _)| *g == c).map(|(_, command)| *command)
}

fn superscript(p: u32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    p.to_string().chars().map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize]).collect()
}

/// `|v|`-style decimal for text: integers without a point, extreme magnitudes in `e` notation.
fn number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else if v != 0.0 && (v.abs() < 1e-4 || v.abs() >= 1e15) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// [`number`] with a `−` for negative values.
fn signed_number(v: f64) -> String {
    if v < 0.0 {
        format!("−{}", number(-v))
    } else {
        number(v)
    }
}

/// A non-negative number in LaTeX: `e` notation as `\cdot 10^{k}`, non-finite values spelled.
fn latex_number(v: f64) -> String {
    if v.is_nan() {
        return "\\mathrm{NaN}".to_string();
    }
    if v.is_infinite() {
        return "\\infty".to_string();
    }
    let text = number(v);
    match text.split_once('e') {
        Some((mantissa, exponent)) => format!("{mantissa} \\cdot 10^{{{exponent}}}"),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dag::{Flattening, SymbolId};
    use crate::symbols::{SymbolKind, Symbols};

    fn symbols() -> Symbols {
        let mut s = Symbols::default();
        s.list.push(crate::symbols::Symbol { name: "x".into(), kind: SymbolKind::State(0) });
        s.list.push(crate::symbols::Symbol { name: "m".into(), kind: SymbolKind::Parameter });
        s.list.push(crate::symbols::Symbol { name: "k".into(), kind: SymbolKind::Parameter });
        s.list.push(crate::symbols::Symbol { name: "(α_1/2)".into(), kind: SymbolKind::Gain(0) });
        s
    }

    #[test]
    fn a_quotient_inside_a_product_is_bracketed() {
        let mut g = Graph::new();
        g.set_flattening(Flattening::Shared);
        let (x, m, k) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)), g.symbol(SymbolId(2)));
        let x_over_m = g.div(x, m);
        let x_over_m_times_k = g.mul(x_over_m, k);
        let e = g.mul(m, x_over_m_times_k);
        // Factors print in DAG order; what matters is the bracket around the quotient.
        assert_eq!(formula(&g, &symbols(), e), "m·k·(x / m)");
        let names = Names::default();
        assert_eq!(Latex { g: &g, symbols: &symbols(), names: &names }.root(e), "m \\cdot k \\cdot \\frac{x}{m}");
    }

    #[test]
    fn a_subtracted_sum_is_bracketed() {
        // k − (x³ − m + k), the inner sum kept nested as in the Theorem 1 recursion (ζ_2 = x_2 − φ_1
        // with φ_1 shared): without brackets it would read k − x³ − m + k, a different value.
        let mut g = Graph::new();
        g.set_flattening(Flattening::Shared);
        let (x, m, k) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)), g.symbol(SymbolId(2)));
        let x3 = g.powi(x, 3);
        let inner = g.sum(&[(1.0, x3), (-1.0, m), (1.0, k)]);
        let shared_elsewhere = g.mul(inner, x);
        let e = g.sum(&[(1.0, k), (-1.0, inner), (1.0, shared_elsewhere)]);
        assert_eq!(formula(&g, &symbols(), e), "k − (−m + k + x³) + x·(−m + k + x³)");
    }

    #[test]
    fn sums_signs_and_powers() {
        let mut g = Graph::new();
        let (x, m) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)));
        let x3 = g.powi(x, 3);
        let one = g.constant(1.0);
        let e = g.sum(&[(-1.0, x3), (2.5, m), (1.0, one)]);
        assert_eq!(formula(&g, &symbols(), e), "2.5·m − x³ + 1");
        let names = Names::default();
        assert_eq!(Latex { g: &g, symbols: &symbols(), names: &names }.root(e), "2.5 \\cdot m - x^{3} + 1");
    }

    #[test]
    fn latex_quotients_functions_and_half_gains() {
        let mut g = Graph::new();
        let (x, m, k, half) =
            (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)), g.symbol(SymbolId(2)), g.symbol(SymbolId(3)));
        let sum = g.add(x, k);
        let s = g.call(Function::Sin, x);
        let q = g.product(&[(s, 1), (sum, 1), (m, -2)]);
        let r = g.call(Function::Sqrt, q);
        let h2 = g.powi(half, 2);
        let e = g.mul(r, h2);
        let names = Names::default();
        let latex = Latex { g: &g, symbols: &symbols(), names: &names }.root(e);
        assert!(latex.contains("\\sqrt{\\frac{\\left(x + k\\right) \\cdot \\sin\\left(x\\right)}{m^{2}}}"), "{latex}");
        assert!(latex.contains("\\left(\\frac{\\alpha_{1}}{2}\\right)^{2}"), "{latex}");
    }

    #[test]
    fn names_replace_sub_expressions_but_not_the_root() {
        let mut g = Graph::new();
        let (x, k) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(2)));
        let sum = g.add(x, k);
        let e = g.mul(sum, x);
        let names: Names = [(sum, "w#1".to_string())].into_iter().collect();
        let text = Text { g: &g, symbols: &symbols(), names: &names, limit: usize::MAX };
        assert_eq!(text.root(e).unwrap(), "x·w#1");
        assert_eq!(text.root(sum).unwrap(), "x + k");
    }

    #[test]
    fn a_subtracted_sum_is_bracketed_in_latex_too() {
        let mut g = Graph::new();
        g.set_flattening(Flattening::Shared);
        let (x, m, k) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)), g.symbol(SymbolId(2)));
        let inner = g.add(m, k);
        let e = g.sub(x, inner);
        assert_eq!(formula(&g, &symbols(), e), "x − (m + k)");
        let names = Names::default();
        assert_eq!(Latex { g: &g, symbols: &symbols(), names: &names }.root(e), "x - \\left(m + k\\right)");
    }

    #[test]
    fn a_third_prints_as_a_division() {
        let mut g = Graph::new();
        let (x, m) = (g.symbol(SymbolId(0)), g.symbol(SymbolId(1)));
        let x3 = g.powi(x, 3);
        let e = g.sum(&[(1.0 / 3.0, x3), (1.0, m)]);
        assert_eq!(formula(&g, &symbols(), e), "m + x³ / 3");
        let names = Names::default();
        assert_eq!(Latex { g: &g, symbols: &symbols(), names: &names }.root(e), "m + \\frac{x^{3}}{3}");
        let quarter = g.sum(&[(0.25, x3)]);
        assert_eq!(formula(&g, &symbols(), quarter), "0.25·x³");
    }

    #[test]
    fn identifiers_in_latex() {
        assert_eq!(latex_identifier("m_b"), "m_{b}");
        assert_eq!(latex_identifier("x12"), "x_{12}");
        assert_eq!(latex_identifier("theta_a"), "\\theta_{a}");
        assert_eq!(latex_identifier("alpha"), "\\alpha");
        assert_eq!(latex_identifier("mass"), "\\mathit{mass}");
        assert_eq!(latex_identifier("k_p_max"), "k_{p,\\mathit{max}}");
        assert_eq!(latex_identifier("_x"), "\\mathit{\\_x}");
        assert_eq!(latex_identifier("θ"), "\\theta");
    }

    #[test]
    fn extreme_numbers_use_exponents() {
        assert_eq!(number(1e-7), "1e-7");
        assert_eq!(latex_number(1.5e-7), "1.5 \\cdot 10^{-7}");
        assert_eq!(number(3110.0), "3110");
        assert_eq!(signed_number(-0.25), "−0.25");
    }
}
