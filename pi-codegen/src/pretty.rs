//! Readable math for doc comments: a DAG node printed as an infix formula, so `cargo doc` shows
//! users the law they got. Long formulas are cut with a note (the code has them in full).

use crate::dag::{Graph, Node, NodeId};
use crate::model::Symbols;

/// Longest formula printed in full, in characters.
pub const MAX_LEN: usize = 700;

/// `id` as a formula, or a note on its size when longer than [`MAX_LEN`].
pub fn formula(g: &Graph, symbols: &Symbols, id: NodeId) -> String {
    let mut out = String::new();
    if write(g, symbols, id, 0, &mut out).is_err() {
        return "(too long to print: see the generated code)".to_string();
    }
    out
}

#[derive(Debug)]
struct TooLong;

// Precedence: 0 sum context, 1 product operand, 2 power base / unary operand.
fn write(g: &Graph, symbols: &Symbols, id: NodeId, prec: u8, out: &mut String) -> Result<(), TooLong> {
    if out.len() > MAX_LEN {
        return Err(TooLong);
    }
    match g.node(id) {
        Node::Const(c) => {
            let v = c.get();
            let text = number(v);
            if v < 0.0 && prec > 0 {
                out.push_str(&format!("({text})"));
            } else {
                out.push_str(&text);
            }
        }
        Node::Symbol(s) => out.push_str(&symbols.get(*s).name),
        Node::Sum { constant, terms } => {
            let paren = prec > 0;
            if paren {
                out.push('(');
            }
            let mut first = true;
            for &(t, c) in terms.iter() {
                let c = c.get();
                if first {
                    if c < 0.0 {
                        out.push('−');
                    }
                } else {
                    out.push_str(if c < 0.0 { " − " } else { " + " });
                }
                if c.abs() != 1.0 {
                    out.push_str(&number(c.abs()));
                    out.push('·');
                    write(g, symbols, t, 1, out)?;
                } else {
                    // A term after the first that is itself a sum is bracketed: `a − (b − c)`,
                    // never `a − b − c`; a negated first term binds like a product operand.
                    let nested_sum = matches!(g.node(t), Node::Sum { .. });
                    let bracket = (first && c < 0.0) || (!first && nested_sum);
                    write(g, symbols, t, u8::from(bracket), out)?;
                }
                first = false;
            }
            let k = constant.get();
            if k != 0.0 {
                out.push_str(if k < 0.0 { " − " } else { " + " });
                out.push_str(&number(k.abs()));
            }
            if paren {
                out.push(')');
            }
        }
        Node::Product(factors) => {
            let numerator: Vec<_> = factors.iter().filter(|(_, p)| *p > 0).collect();
            let denominator: Vec<_> = factors.iter().filter(|(_, p)| *p < 0).collect();
            // A quotient inside a product needs parentheses: `a·(b / c)·d`, not `a·b / c·d`.
            let paren = prec > 1 || (prec == 1 && !denominator.is_empty());
            if paren {
                out.push('(');
            }
            if numerator.is_empty() {
                out.push('1');
            }
            for (i, &&(f, p)) in numerator.iter().enumerate() {
                if i > 0 {
                    out.push('·');
                }
                power(g, symbols, f, p, out)?;
            }
            if !denominator.is_empty() {
                out.push_str(" / ");
                let wrap = denominator.len() > 1;
                if wrap {
                    out.push('(');
                }
                for (i, &&(f, p)) in denominator.iter().enumerate() {
                    if i > 0 {
                        out.push('·');
                    }
                    power(g, symbols, f, -p, out)?;
                }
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
            write(g, symbols, *a, 0, out)?;
            out.push(')');
        }
        Node::Powf(a, b) => {
            write(g, symbols, *a, 2, out)?;
            out.push('^');
            write(g, symbols, *b, 2, out)?;
        }
    }
    Ok(())
}

fn power(g: &Graph, symbols: &Symbols, f: NodeId, p: i32, out: &mut String) -> Result<(), TooLong> {
    if p == 1 {
        return write(g, symbols, f, 1, out);
    }
    write(g, symbols, f, 2, out)?;
    out.push_str(&superscript(p));
    Ok(())
}

fn superscript(p: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if p < 0 {
        s.push('⁻');
    }
    for c in p.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

fn number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dag::{Flattening, SymbolId};
    use crate::model::{SymbolKind, Symbols};

    fn symbols() -> Symbols {
        let mut s = Symbols::default();
        s.list.push(crate::model::Symbol { name: "x".into(), kind: SymbolKind::State(0) });
        s.list.push(crate::model::Symbol { name: "m".into(), kind: SymbolKind::Parameter });
        s.list.push(crate::model::Symbol { name: "k".into(), kind: SymbolKind::Parameter });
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
    }
}
