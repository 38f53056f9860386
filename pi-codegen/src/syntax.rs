//! Reading the user's syn trees: invisible groups looked through, names, lists and literals
//! picked out, sub-expressions walked. Nothing here lowers or validates a declaration.

use proc_macro2::Span;
use syn::{Expr, Ident, Item, Lit, Type, UnOp};

use crate::ctxt::Ctxt;

/// `expr` without the invisible groups `macro_rules!` wraps `$x:expr` fragments in.
pub fn ungroup(expr: &Expr) -> &Expr {
    match expr {
        Expr::Group(g) => ungroup(&g.expr),
        other => other,
    }
}

/// `ty` without invisible groups and parentheses.
pub fn ungroup_type(ty: &Type) -> &Type {
    match ty {
        Type::Group(g) => ungroup_type(&g.elem),
        Type::Paren(p) => ungroup_type(&p.elem),
        other => other,
    }
}

/// The name, if `expr` is a plain one.
pub fn single_ident(expr: &Expr) -> Option<&Ident> {
    match ungroup(expr) {
        Expr::Path(p) if p.qself.is_none() && p.attrs.is_empty() => p.path.get_ident(),
        _ => None,
    }
}

/// `[a, b, …]` as names, or `None` after an error saying `key` takes a list like `example`.
pub fn ident_list(cx: &mut Ctxt, value: &Expr, key: &str, example: &str) -> Option<Vec<Ident>> {
    let Expr::Array(array) = ungroup(value) else {
        cx.error_spanned_by(value, format!("`{key}` must be a list of names, e.g. `{example}`"));
        return None;
    };
    let mut names = Vec::new();
    let mut ok = true;
    for elem in &array.elems {
        match single_ident(elem) {
            Some(i) => names.push(i.clone()),
            None => {
                cx.error_spanned_by(elem, format!("`{key}` entries must be plain names, e.g. `{example}`"));
                ok = false;
            }
        }
    }
    ok.then_some(names)
}

/// An integer literal, also inside the invisible groups `macro_rules!` wraps fragments in.
pub fn literal_usize(expr: &Expr) -> Option<usize> {
    match expr {
        Expr::Lit(syn::ExprLit { lit: Lit::Int(i), .. }) => i.base10_parse().ok(),
        Expr::Group(g) => literal_usize(&g.expr),
        Expr::Paren(p) => literal_usize(&p.expr),
        _ => None,
    }
}

/// A (possibly negated) integer literal that fits i32.
pub fn integer_literal(expr: &Expr) -> Option<i32> {
    match expr {
        Expr::Lit(syn::ExprLit { lit: Lit::Int(i), .. }) => i.base10_parse::<i32>().ok(),
        Expr::Unary(syn::ExprUnary { op: UnOp::Neg(_), expr, .. }) => integer_literal(expr).and_then(i32::checked_neg),
        Expr::Paren(p) => integer_literal(&p.expr),
        Expr::Group(p) => integer_literal(&p.expr),
        _ => None,
    }
}

/// Whether `ty` is the plain type `name` (`f64`).
pub fn is_type_named(ty: &Type, name: &str) -> bool {
    match ty {
        Type::Path(p) => p.qself.is_none() && p.path.is_ident(name),
        Type::Group(g) => is_type_named(&g.elem, name),
        Type::Paren(p) => is_type_named(&p.elem, name),
        _ => false,
    }
}

/// Whether `ty` is `[element; len]` with a literal length.
pub fn is_array_of(ty: &Type, element: &str, len: usize) -> bool {
    match ty {
        Type::Array(a) => is_type_named(&a.elem, element) && literal_usize(&a.len) == Some(len),
        Type::Group(g) => is_array_of(&g.elem, element, len),
        _ => false,
    }
}

/// What kind of item this is, and the span of its keyword, for the error on a non-struct.
pub fn describe_item(item: &Item) -> (&'static str, Span) {
    use syn::spanned::Spanned;
    match item {
        Item::Enum(e) => ("an enum", e.enum_token.span),
        Item::Union(u) => ("a union", u.union_token.span),
        Item::Fn(f) => ("a function", f.sig.fn_token.span),
        Item::Impl(i) => ("an impl block", i.impl_token.span),
        Item::Trait(t) => ("a trait", t.trait_token.span),
        other => ("this item", other.span()),
    }
}

/// `receiver` and k for `receiver.dot().dot()…` with k ≥ 1 `.dot()`s (parentheses looked through).
pub fn dot_chain(expr: &Expr) -> Option<(&Expr, usize)> {
    let mut depth = 0;
    let mut current = expr;
    loop {
        match current {
            Expr::MethodCall(call) if call.method == "dot" => {
                depth += 1;
                current = &call.receiver;
            }
            Expr::Paren(p) if depth > 0 => current = &p.expr,
            Expr::Group(p) if depth > 0 => current = &p.expr,
            _ => break,
        }
    }
    (depth > 0).then_some((current, depth))
}

/// The highest k such that `reference` followed by k `.dot()`s appears in `expr` (0 if only
/// the reference itself, or nothing, appears): the law then needs r_0..r_{k+1}.
pub fn reference_order(expr: &Expr, reference: &Ident) -> usize {
    if let Some((base, depth)) = dot_chain(expr) {
        let on_reference = matches!(base, Expr::Path(p) if p.path.is_ident(reference));
        return if on_reference { depth } else { reference_order(base, reference) };
    }
    sub_expressions(expr).into_iter().map(|e| reference_order(e, reference)).max().unwrap_or(0)
}

/// Direct sub-expressions of a supported expression (for locating the culprit of a structural
/// error: the smallest sub-expression that breaks a rule while its parts do not).
pub fn sub_expressions(expr: &Expr) -> Vec<&Expr> {
    match expr {
        Expr::Paren(p) => vec![&*p.expr],
        Expr::Group(p) => vec![&*p.expr],
        Expr::Unary(u) => vec![&*u.expr],
        Expr::Binary(b) => vec![&*b.left, &*b.right],
        Expr::MethodCall(c) => std::iter::once(&*c.receiver).chain(c.args.iter()).collect(),
        _ => Vec::new(),
    }
}

/// Every occurrence of the identifier `name` in `expr`, in source order.
pub fn occurrences<'e>(expr: &'e Expr, name: &str, out: &mut Vec<&'e Ident>) {
    if let Expr::Path(p) = expr {
        if let Some(i) = p.path.get_ident() {
            if i == name {
                out.push(i);
            }
        }
    }
    for sub in sub_expressions(expr) {
        occurrences(sub, name, out);
    }
}
