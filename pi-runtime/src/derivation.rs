//! A generated derivation as LaTeX: [`Latex`], rendered at run time from the plain text of
//! `derivation()`, so the derivation is compiled into the program once.

use core::fmt::{self, Formatter, Write as _};

/// What a generated `derivation_latex()` returns: the derivation of `derivation()` as LaTeX for
/// the body of a document that loads `amsmath` (each heading a paragraph, each group of
/// definitions an `align*` block), written out by its [`Display`](fmt::Display) impl, without
/// allocating: `println!("{}", MagLev::derivation_latex())`, or `.to_string()` with `std`.
///
/// Only the headings and the system's names are stored in LaTeX; the formulas are translated
/// from the text as they are written (`a / b` as `\frac{a}{b}`, `x1²` as `x_{1}^{2}`, `w#12` as
/// `\mathsf{w}_{12}`, …).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Latex {
    text: &'static str,
    /// `(text name, LaTeX)` of each step and symbol the text mentions.
    names: &'static [(&'static str, &'static str)],
    /// The LaTeX of each heading of the text, in order.
    prose: &'static [&'static str],
}

impl Latex {
    /// The derivation `text` with the LaTeX of its `names` and headings (`prose`), as the macro
    /// writes them. Not a public API.
    #[doc(hidden)]
    pub const fn new(
        text: &'static str,
        names: &'static [(&'static str, &'static str)],
        prose: &'static [&'static str],
    ) -> Latex {
        Latex { text, names, prose }
    }
}

impl fmt::Display for Latex {
    fn fmt(&self, out: &mut Formatter<'_>) -> fmt::Result {
        Writer { names: self.names, out }.document(self.text, self.prose)
    }
}

/// Most rows of one `align*` block: a display does not break across pages.
const ROWS: usize = 24;

const MINUS: char = '−';

/// The LaTeX of each function the text calls (`sqrt` is `\sqrt{…}`).
const FUNCTIONS: [(&str, &str); 10] = [
    ("sin", "\\sin"),
    ("cos", "\\cos"),
    ("tan", "\\tan"),
    ("tanh", "\\tanh"),
    ("sinh", "\\sinh"),
    ("cosh", "\\cosh"),
    ("atan", "\\arctan"),
    ("exp", "\\exp"),
    ("ln", "\\ln"),
    ("sqrt", "\\sqrt"),
];

/// What an atom is printed at: `Lone` alone in a `\frac` part or an argument (no brackets),
/// `Factor` a factor of a product, `Base` the base of a power.
#[derive(Clone, Copy, PartialEq)]
enum At {
    Lone,
    Factor,
    Base,
}

struct Writer<'a, 'b> {
    names: &'static [(&'static str, &'static str)],
    out: &'a mut Formatter<'b>,
}

impl Writer<'_, '_> {
    fn put(&mut self, s: &str) -> fmt::Result {
        self.out.write_str(s)
    }

    /// The text's lines: a run of unindented lines is a heading (the next of `prose`), an
    /// indented `name = …` a definition, an indented `+ …`/`− …` the continuation of a sum.
    fn document(&mut self, text: &str, prose: &[&str]) -> fmt::Result {
        let mut prose = prose.iter();
        let mut lines = text.lines().peekable();
        let (mut in_block, mut rows, mut first_row) = (false, 0, true);
        // Whether anything is written, and whether it ends an `align*` block.
        let (mut written, mut after_block) = (false, false);
        while let Some(line) = lines.next() {
            if line.is_empty() {
                continue;
            }
            if !line.starts_with("  ") {
                while lines.peek().is_some_and(|l| !l.is_empty() && !l.starts_with("  ")) {
                    lines.next();
                }
                if in_block {
                    self.put("\n\\end{align*}\n")?;
                    (in_block, after_block) = (false, true);
                }
                if written && !after_block {
                    self.put("\n")?;
                }
                self.put(prose.next().copied().unwrap_or(""))?;
                self.put("\n")?;
                (written, after_block) = (true, false);
                continue;
            }
            let line = line.trim_start();
            if line.starts_with("+ ") || line.starts_with("− ") {
                self.next_row(&mut rows)?;
                self.put("  &\\quad ")?;
                self.sum(line, false)?;
            } else {
                let (name, formula) = line.split_once(" = ").unwrap_or((line, ""));
                if !in_block {
                    self.put("\\begin{align*}\n")?;
                    (in_block, first_row, rows) = (true, true, 1);
                }
                if !first_row {
                    self.next_row(&mut rows)?;
                }
                first_row = false;
                self.put("  ")?;
                self.name(name, At::Lone)?;
                self.put(" &= ")?;
                self.sum(formula, true)?;
            }
            (written, after_block) = (true, false);
        }
        if in_block {
            self.put("\n\\end{align*}\n")?;
        }
        Ok(())
    }

    fn next_row(&mut self, rows: &mut usize) -> fmt::Result {
        if *rows >= ROWS {
            self.put("\n\\end{align*}\n\\begin{align*}\n")?;
            *rows = 0;
        } else {
            self.put(" \\\\\n")?;
        }
        *rows += 1;
        Ok(())
    }

    /// An expression alone (no brackets around it): a sum, or a term.
    fn expression(&mut self, s: &str) -> fmt::Result {
        if is_sum(s) {
            self.sum(s, true)
        } else {
            self.product(s, At::Lone)
        }
    }

    /// Signed terms; `leading` when `s` starts with its first term (`−x + …`), not with an
    /// operator (`+ x …`, a continuation line).
    fn sum(&mut self, s: &str, leading: bool) -> fmt::Result {
        let mut rest = s;
        let mut first = leading;
        loop {
            if first {
                if let Some(body) = rest.strip_prefix(MINUS) {
                    self.put("-")?;
                    rest = body;
                }
            } else if let Some(body) = rest.strip_prefix("+ ") {
                self.put("+ ")?;
                rest = body;
            } else if let Some(body) = rest.strip_prefix("− ") {
                self.put("- ")?;
                rest = body;
            }
            let end = find_top(rest, &[" + ", " − "]).unwrap_or(rest.len());
            // A term's body alone is printed as a factor: `−(a + b)`, `−(a / b)` = `-\frac{a}{b}`.
            self.product(&rest[..end], At::Factor)?;
            if end == rest.len() {
                return Ok(());
            }
            self.put(" ")?;
            rest = &rest[end + 1..];
            first = false;
        }
    }

    /// A term without its sign: `N / D` as `\frac{N}{D}`, or factors; a single factor is
    /// printed at `lone`.
    fn product(&mut self, s: &str, lone: At) -> fmt::Result {
        match find_top(s, &[" / "]) {
            Some(slash) => {
                self.put("\\frac{")?;
                self.factors(&s[..slash], At::Lone)?;
                self.put("}{")?;
                // Several factors of a denominator are bracketed in the text: `a / (b·c)`.
                self.expression(unwrap(&s[slash + 3..]))?;
                self.put("}")
            }
            None => self.factors(s, lone),
        }
    }

    /// Factors joined by `·`, each with its power (`x²`, `x^y`).
    fn factors(&mut self, s: &str, lone: At) -> fmt::Result {
        if is_sum(s) {
            return self.sum(s, true);
        }
        let mut rest = s;
        let mut first = true;
        while !rest.is_empty() {
            if !first {
                self.put(" \\cdot ")?;
            }
            let atom = &rest[..self.atom_len(rest)];
            rest = &rest[atom.len()..];
            let power = rest.len() - rest.trim_start_matches(superscript).len();
            if power > 0 {
                self.atom(atom, At::Base)?;
                self.put("^{")?;
                for c in rest[..power].chars() {
                    self.out.write_char(ascii_digit(c))?;
                }
                self.put("}")?;
                rest = &rest[power..];
            } else if let Some(exponent) = rest.strip_prefix('^') {
                let exponent = &exponent[..self.atom_len(exponent)];
                self.atom(atom, At::Base)?;
                self.put("^{")?;
                self.atom(exponent, At::Lone)?;
                self.put("}")?;
                rest = &rest[1 + exponent.len()..];
            } else {
                let alone = first && rest.is_empty();
                self.atom(atom, if alone { lone } else { At::Factor })?;
            }
            rest = rest.strip_prefix('·').unwrap_or(rest);
            first = false;
        }
        Ok(())
    }

    /// The length in bytes of the atom `s` starts with: an intermediate, a name, a call, a
    /// bracket, a number (at least one character).
    fn atom_len(&self, s: &str) -> usize {
        if let Some(len) = intermediate_len(s) {
            return len;
        }
        if let Some((f, _)) = FUNCTIONS.iter().find(|(f, _)| s.starts_with(f) && s[f.len()..].starts_with('(')) {
            return f.len() + closing(&s[f.len()..]);
        }
        if let Some((name, _)) = self.longest_name(s) {
            return name.len();
        }
        if s.starts_with('(') {
            return closing(s);
        }
        if s.starts_with(|c: char| c.is_ascii_digit()) {
            // `2`, `0.25`, `1e-7`.
            return s.len()
                - s.trim_start_matches(|c: char| c.is_ascii_digit() || c == '.' || c == 'e' || c == '-' || c == '+').len();
        }
        if s.starts_with("NaN") || s.starts_with("inf") {
            return 3;
        }
        s.chars().next().map_or(0, char::len_utf8)
    }

    fn atom(&mut self, s: &str, at: At) -> fmt::Result {
        if intermediate_len(s).is_some() {
            return self.name(s, at);
        }
        if let Some((f, latex)) = FUNCTIONS.iter().find(|(f, _)| s.starts_with(f) && s[f.len()..].starts_with('(')) {
            let argument = &s[f.len() + 1..s.len() - 1];
            return if *f == "sqrt" {
                self.put("\\sqrt{")?;
                self.expression(argument)?;
                self.put("}")
            } else {
                self.put(latex)?;
                self.put("\\left(")?;
                self.expression(argument)?;
                self.put("\\right)")
            };
        }
        if self.longest_name(s).is_some() {
            return self.name(s, at);
        }
        if let Some(inner) = s.strip_prefix('(').and_then(|s| s.strip_suffix(')')) {
            // Brackets the LaTeX needs too: a power's base, a sum or a scaled term as a factor;
            // a quotient as a factor is a `\frac`.
            let bracket = at == At::Base || (at == At::Factor && (is_sum(inner) || find_top(inner, &[" / "]).is_none()));
            if bracket {
                self.put("\\left(")?;
                self.expression(inner)?;
                return self.put("\\right)");
            }
            return self.expression(inner);
        }
        match s {
            "NaN" => self.put("\\mathrm{NaN}"),
            "inf" => self.put("\\infty"),
            _ => match s.split_once('e') {
                Some((mantissa, exponent)) if s.starts_with(|c: char| c.is_ascii_digit()) => {
                    write!(self.out, "{mantissa} \\cdot 10^{{{exponent}}}")
                }
                _ => self.put(s),
            },
        }
    }

    /// A name: an intermediate `w#12` as `\mathsf{w}_{12}`, a step's or symbol's from the table,
    /// braced or bracketed as a power base when its LaTeX has a superscript or is a `\frac`.
    fn name(&mut self, s: &str, at: At) -> fmt::Result {
        if let (Some(number), true) = (s.strip_prefix("w#"), intermediate_len(s) == Some(s.len())) {
            self.put("\\mathsf{w}_{")?;
            self.put(number)?;
            return self.put("}");
        }
        let latex = self.names.iter().find(|(name, _)| *name == s).map_or(s, |(_, latex)| latex);
        match at {
            At::Base if latex.starts_with("\\frac") => {
                self.put("\\left(")?;
                self.put(latex)?;
                self.put("\\right)")
            }
            At::Base if latex.contains('^') => {
                self.put("{")?;
                self.put(latex)?;
                self.put("}")
            }
            _ => self.put(latex),
        }
    }

    /// The longest name of the table that `s` starts with.
    fn longest_name(&self, s: &str) -> Option<(&'static str, &'static str)> {
        self.names.iter().filter(|(name, _)| s.starts_with(name)).max_by_key(|(name, _)| name.len()).copied()
    }
}

/// Whether `s` is a sum: a leading minus, or a `+`/`−` between terms outside brackets.
fn is_sum(s: &str) -> bool {
    s.starts_with(MINUS) || find_top(s, &[" + ", " − "]).is_some()
}

/// The first position outside brackets where `s` has one of `operators`.
fn find_top(s: &str, operators: &[&str]) -> Option<usize> {
    let mut depth = 0usize;
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            ' ' if depth == 0 && operators.iter().any(|op| s[i..].starts_with(op)) => return Some(i),
            _ => {}
        }
    }
    None
}

/// The length of the bracket `s` starts with, `(…)` with what it holds.
fn closing(s: &str) -> usize {
    let mut depth = 0usize;
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
    }
    s.len()
}

/// `s` without the bracket around all of it, if there is one.
fn unwrap(s: &str) -> &str {
    match s.strip_prefix('(') {
        Some(inner) if closing(s) == s.len() => inner.strip_suffix(')').unwrap_or(inner),
        _ => s,
    }
}

/// The length of the intermediate `w#12` that `s` starts with: `w#` and digits, which no name
/// of a system can spell.
fn intermediate_len(s: &str) -> Option<usize> {
    let digits = s.strip_prefix("w#")?;
    let len = digits.len() - digits.trim_start_matches(|c: char| c.is_ascii_digit()).len();
    (len > 0).then_some(2 + len)
}

fn superscript(c: char) -> bool {
    matches!(c, '⁰' | '¹' | '²' | '³' | '⁴' | '⁵' | '⁶' | '⁷' | '⁸' | '⁹')
}

/// The digit of a superscript digit.
fn ascii_digit(c: char) -> char {
    match c {
        '¹' => '1',
        '²' => '2',
        '³' => '3',
        _ => char::from(b'0' + (c as u32 - '⁰' as u32) as u8),
    }
}

#[cfg(test)]
mod tests {
    use super::Latex;
    use std::string::ToString;

    const NAMES: &[(&str, &str)] = &[("x1", "x_{1}"), ("x1'", "\\dot{x}_{1}"), ("(α_1/2)", "\\frac{\\alpha_{1}}{2}"), ("m", "m")];

    fn render(text: &'static str) -> std::string::String {
        Latex::new(text, NAMES, &["Dynamics:"]).to_string()
    }

    #[test]
    fn formulas_become_latex() {
        let latex = render("Dynamics:\n  x1' = −x1 + (α_1/2)²·sin(x1)·(x1 + m) / (m·w#12) − (x1 / m) + 1e-7\n");
        let expected = "Dynamics:\n\\begin{align*}\n  \\dot{x}_{1} &= -x_{1} + \\frac{\\left(\\frac{\\alpha_{1}}{2}\\right)^{2} \\cdot \
                        \\sin\\left(x_{1}\\right) \\cdot \\left(x_{1} + m\\right)}{m \\cdot \\mathsf{w}_{12}} - \\frac{x_{1}}{m} \
                        + 1 \\cdot 10^{-7}\n\\end{align*}\n";
        assert_eq!(latex, expected);
    }

    #[test]
    fn a_changed_operator_changes_the_latex() {
        assert_ne!(render("Dynamics:\n  x1' = x1 / m\n"), render("Dynamics:\n  x1' = x1·m\n"));
        assert_eq!(render("Dynamics:\n  x1' = x1·m\n"), "Dynamics:\n\\begin{align*}\n  \\dot{x}_{1} &= x_{1} \\cdot m\n\\end{align*}\n");
    }
}
