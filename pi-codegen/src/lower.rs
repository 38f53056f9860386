//! Phase 3, lowering: the user's expressions (syn nodes) into the DAG, rejecting every construct
//! the method cannot differentiate, with a spanned error that says what is supported.

use syn::{BinOp, Expr, Lit, UnOp};

use crate::ctxt::{suggestion, Ctxt};
use crate::dag::{Function, Graph, NodeId};
use crate::symbols::{SymbolKind, Symbols};
use crate::syntax::{dot_chain, integer_literal};

/// Functions that exist on f64 but are not smooth, so the method (which differentiates the
/// dynamics up to n times) cannot use them.
const NON_SMOOTH: [&str; 12] =
    ["abs", "signum", "max", "min", "floor", "ceil", "round", "trunc", "fract", "clamp", "rem_euclid", "copysign"];

/// The methods besides [`Function::ALL`], with how they are written.
const OTHER_METHODS: [(&str, &str); 3] = [("recip", "recip"), ("powi", "powi(<integer literal>)"), ("powf", "powf(<expr>)")];

/// Everything a dynamics expression may call, for messages.
pub fn supported_methods() -> String {
    let names: Vec<&str> = Function::ALL.iter().map(|(n, _)| *n).chain(OTHER_METHODS.iter().map(|(_, usage)| *usage)).collect();
    names.join(", ")
}

fn method_names() -> Vec<&'static str> {
    Function::ALL.iter().map(|(n, _)| *n).chain(OTHER_METHODS.iter().map(|(n, _)| *n)).collect()
}

/// Why field `name` of type `ty` cannot appear in an expression, and the fix for the usual cases:
/// the other float type (the `scalar` key decides which one is the parameters') and integers.
fn non_scalar_field_message(name: &str, ty: &str) -> String {
    const INTEGERS: [&str; 12] = ["i8", "i16", "i32", "i64", "i128", "isize", "u8", "u16", "u32", "u64", "u128", "usize"];
    match ty {
        "f32" => format!("field `{name}` has type `f32`, but this system computes in f64: add `scalar = f32` to the attribute (the state, every field and the generated law are then f32), or declare `{name}: f64`"),
        "f64" => format!("field `{name}` has type `f64`, but this system computes in f32 (`scalar = f32`): declare `{name}: f32`, or remove `scalar = f32`"),
        _ if INTEGERS.contains(&ty) => format!("field `{name}` has type `{ty}`, but parameters are real numbers: declare `{name}` with the system's scalar type (`{name}: f64`, or `f32` with `scalar = f32`) and convert where you build the struct"),
        _ => format!("field `{name}` has type `{ty}`, but only scalar fields can appear in expressions (they are the plant's parameters); give it the scalar type or compute it outside"),
    }
}

/// `a ^ k` meant as a power. `^` binds looser than `+ - * /`, so `x1 + x2^2` parses as
/// `(x1 + x2) ^ 2` and `x1^2 + x2` as `x1 ^ (2 + x2)`: the operands the user meant are the
/// innermost ones next to the `^`.
fn xor_as_power_message(left: &Expr, right: &Expr) -> String {
    let (mut base, mut exponent) = (left, right);
    while let Expr::Binary(b) = base {
        base = &b.right;
    }
    while let Expr::Binary(b) = exponent {
        exponent = &b.left;
    }
    let text = |e: &Expr| quote::ToTokens::to_token_stream(e).to_string().replace(' ', "");
    let base_text = match base {
        Expr::Path(_) | Expr::Paren(_) | Expr::MethodCall(_) | Expr::Lit(_) => text(base),
        _ => format!("({})", text(base)),
    };
    let fix = match integer_literal(exponent) {
        Some(k) => format!("`{base_text}.powi({k})`"),
        None => format!("`{base_text}.powf({})` (or `powi` with an integer literal)", text(exponent)),
    };
    let note = if std::ptr::eq(base, left) && std::ptr::eq(exponent, right) {
        String::new()
    } else {
        let operand = |e: &Expr| match e {
            Expr::Binary(_) => format!("({})", quote::ToTokens::to_token_stream(e)),
            _ => quote::ToTokens::to_token_stream(e).to_string(),
        };
        format!("; note that `^` binds looser than `+ - * /`, so as written it reads `{} ^ {}`", operand(left), operand(right))
    };
    format!("`^` is bitwise XOR in Rust, not a power: write {fix}{note}")
}

/// The constants of `core::f64::consts` (and `f32::consts`), by name, with their f64 and f32
/// values.
const CONSTS: [(&str, f64, f32); 18] = {
    use core::{f32::consts as s, f64::consts as d};
    [
        ("PI", d::PI, s::PI),
        ("TAU", d::TAU, s::TAU),
        ("E", d::E, s::E),
        ("FRAC_PI_2", d::FRAC_PI_2, s::FRAC_PI_2),
        ("FRAC_PI_3", d::FRAC_PI_3, s::FRAC_PI_3),
        ("FRAC_PI_4", d::FRAC_PI_4, s::FRAC_PI_4),
        ("FRAC_PI_6", d::FRAC_PI_6, s::FRAC_PI_6),
        ("FRAC_PI_8", d::FRAC_PI_8, s::FRAC_PI_8),
        ("FRAC_1_PI", d::FRAC_1_PI, s::FRAC_1_PI),
        ("FRAC_2_PI", d::FRAC_2_PI, s::FRAC_2_PI),
        ("FRAC_2_SQRT_PI", d::FRAC_2_SQRT_PI, s::FRAC_2_SQRT_PI),
        ("SQRT_2", d::SQRT_2, s::SQRT_2),
        ("FRAC_1_SQRT_2", d::FRAC_1_SQRT_2, s::FRAC_1_SQRT_2),
        ("LN_2", d::LN_2, s::LN_2),
        ("LN_10", d::LN_10, s::LN_10),
        ("LOG2_E", d::LOG2_E, s::LOG2_E),
        ("LOG10_E", d::LOG10_E, s::LOG10_E),
        ("LOG2_10", d::LOG2_10, s::LOG2_10),
    ]
};

/// A path to one of [`CONSTS`]: `[::]{std|core}::{f64|f32}::consts::NAME` or
/// `{f64|f32}::consts::NAME`, lowered to its value; any other path gets an error that says what
/// to write instead.
fn float_constant(cx: &mut Ctxt, g: &mut Graph, path: &syn::ExprPath) -> Option<NodeId> {
    let segments: Vec<String> = path.path.segments.iter().map(|s| s.ident.to_string()).collect();
    let plain = path.qself.is_none() && path.path.segments.iter().all(|s| s.arguments.is_none());
    let tail = match segments.as_slice() {
        [krate, rest @ ..] if plain && (krate == "std" || krate == "core") => rest,
        rest if plain && path.path.leading_colon.is_none() => rest,
        _ => &[],
    };
    if let [ty, consts, name] = tail {
        if consts == "consts" && (ty == "f64" || ty == "f32") {
            if let Some((_, double, single)) = CONSTS.iter().find(|(c, _, _)| c == name) {
                return Some(g.constant(if ty == "f64" { *double } else { f64::from(*single) }));
            }
        }
    }
    let written = quote::ToTokens::to_token_stream(path).to_string().replace(' ', "");
    cx.error_spanned_by(
        path,
        format!("`{written}` is not a name the derivation knows: an expression may use the states, the input and the scalar fields by name, numeric literals, and the constants of `std::f64::consts` (`std::f64::consts::PI`); for another value add a scalar field to the struct or write it as a literal"),
    );
    None
}

/// Why `base[i]` cannot appear, and what to write: the state's own name when `base` is not a
/// name of the system (the user meant the state vector), a scalar field for an array field.
fn index_message(scope: &Scope, index: &syn::ExprIndex) -> String {
    let base = match &*index.expr {
        Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
        _ => None,
    };
    let states: Vec<&str> = scope.symbols.list.iter().filter(|s| matches!(s.kind, SymbolKind::State(_))).map(|s| s.name.as_str()).collect();
    let known = base.as_deref().is_some_and(|b| scope.symbols.lookup(b).is_some() || scope.symbols.other_fields.contains_key(b));
    match base {
        Some(base) if !known => {
            let listed = states.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ");
            let example = crate::syntax::literal_usize(&index.index).and_then(|k| states.get(k).map(|s| (k, s)));
            let example = match example {
                Some((k, s)) => format!(" (`{base}[{k}]` counting from 0 is `{s}`)"),
                None => String::new(),
            };
            format!("indexing is not supported in expressions, and `{base}` is not a name of this system: the states have names of their own, so write the state's name{example}; the states are {listed}")
        }
        _ => "indexing is not supported in expressions: give each gain or parameter its own scalar field".to_string(),
    }
}

/// What an expression may refer to.
pub struct Scope<'a> {
    pub symbols: &'a Symbols,
    /// Whether the input may appear (not in a manifold Φ).
    pub allow_input: bool,
    /// What the expression is, for messages ("the dynamics", "the manifold Φ").
    pub context: &'static str,
}

impl Scope<'_> {
    /// Whether the reference and its derivatives may appear: in the controller's expressions
    /// (Φ), never in the plant's, which are the ones that may use the input.
    fn allows_reference(&self) -> bool {
        !self.allow_input
    }
}

/// Lowers `call` = `receiver.dot()…`: a derivative r_k of the reference, where one is allowed.
fn reference_derivative(cx: &mut Ctxt, g: &mut Graph, scope: &Scope, call: &syn::ExprMethodCall) -> Option<NodeId> {
    let whole = Expr::MethodCall(call.clone());
    let (base, depth) = dot_chain(&whole)?;
    let mut link = &whole;
    while let Expr::MethodCall(c) = link {
        if !c.args.is_empty() || c.turbofish.is_some() {
            cx.error_spanned_by(&c.method, "`dot` takes no arguments: `r.dot()` is the time derivative of the reference `r`");
            return None;
        }
        link = &c.receiver;
    }
    let reference = scope.symbols.list.iter().find(|s| s.kind == SymbolKind::Reference(0)).map(|s| s.name.clone());
    let base_name = match base {
        Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
        _ => None,
    };
    let what = base_name.as_deref().and_then(|n| scope.symbols.lookup(n)).map(|id| scope.symbols.get(id).kind.clone());
    let message = match (&reference, &base_name, &what) {
        (None, _, _) => "`.dot()` is the time derivative of the reference, but this system declares none: add `reference = r` to the attribute and write `r.dot()`; the derivatives of the states come from the dynamics".to_string(),
        (Some(r), _, _) if !scope.allows_reference() => {
            format!("`.dot()` cannot appear in {}: the plant does not depend on the reference; the derivatives `{r}.dot()`, … of the reference may appear only in the manifold Φ (the Theorem 1 form uses them by itself)", scope.context)
        }
        (Some(_), Some(_), Some(SymbolKind::Reference(0))) => {
            return match scope.symbols.reference(depth) {
                Some(id) => Some(g.symbol(id)),
                None => {
                    cx.error_spanned_by(call, "this derivative of the reference is not available here");
                    None
                }
            };
        }
        (Some(r), Some(name), Some(SymbolKind::State(_))) => format!(
            "`.dot()` applies only to the reference `{r}`: `{name}` is a state, and the law takes its derivative from the dynamics; write the state's derivative out, or use `{r}.dot()` for the reference's"
        ),
        (Some(r), Some(name), Some(SymbolKind::Parameter | SymbolKind::Rate)) => format!(
            "`.dot()` applies only to the reference `{r}`: `{name}` is a parameter, a constant whose time derivative is 0; remove the `.dot()`"
        ),
        (Some(r), _, _) => format!(
            "`.dot()` applies only to the reference name itself, e.g. `{r}.dot()` or `{r}.dot().dot()`; write the time derivative of an expression out by hand"
        ),
    };
    cx.error_spanned_by(call, message);
    None
}

/// Lowers `expr`; on failure the errors are in `cx` and the result is `None`. All errors of the
/// expression are reported, not just the first.
pub fn lower(cx: &mut Ctxt, g: &mut Graph, scope: &Scope, expr: &Expr) -> Option<NodeId> {
    match expr {
        Expr::Lit(lit) => match &lit.lit {
            Lit::Float(f) => number(cx, g, f.base10_parse::<f64>(), f.suffix(), lit),
            Lit::Int(i) => number(cx, g, i.base10_parse::<f64>(), i.suffix(), lit),
            other => {
                cx.error_spanned_by(other, "only numeric literals can appear in the dynamics");
                None
            }
        },
        Expr::Path(path) => {
            let Some(ident) = path.path.get_ident() else {
                return float_constant(cx, g, path);
            };
            let name = ident.to_string();
            match scope.symbols.lookup(&name) {
                Some(id) => {
                    if matches!(scope.symbols.get(id).kind, SymbolKind::Input(_)) && !scope.allow_input {
                        cx.error_spanned_by(ident, format!("the input `{name}` cannot appear in {}, which must be a function of the state only", scope.context));
                        return None;
                    }
                    if matches!(scope.symbols.get(id).kind, SymbolKind::Reference(_)) && !scope.allows_reference() {
                        cx.error_spanned_by(
                            ident,
                            format!("the reference `{name}` cannot appear in {}: the plant does not depend on the reference; it enters only the controller (as φ_0 = {name} in the Theorem 1 form, through the manifold Φ in the manifold form)", scope.context),
                        );
                        return None;
                    }
                    Some(g.symbol(id))
                }
                None => {
                    if let Some(ty) = scope.symbols.other_fields.get(&name) {
                        let ty = quote::ToTokens::to_token_stream(ty).to_string().replace(' ', "");
                        cx.error_spanned_by(ident, non_scalar_field_message(&name, &ty));
                    } else if CONSTS.iter().any(|(c, _, _)| *c == name) {
                        cx.error_spanned_by(
                            ident,
                            format!("unknown name `{name}`: for the constant write its path, `std::f64::consts::{name}` (a `use` of it does not reach the attribute)"),
                        );
                    } else {
                        let names = scope.symbols.names();
                        cx.error_spanned_by(
                            ident,
                            format!(
                                "unknown name `{name}`{}; an expression may use the states, the input and the scalar fields: {}",
                                suggestion(&name, names.iter().copied()),
                                names.join(", ")
                            ),
                        );
                    }
                    None
                }
            }
        }
        Expr::Paren(p) => lower(cx, g, scope, &p.expr),
        Expr::Group(p) => lower(cx, g, scope, &p.expr),
        Expr::Unary(u) => match u.op {
            UnOp::Neg(_) => lower(cx, g, scope, &u.expr).map(|a| g.neg(a)),
            _ => {
                cx.error_spanned_by(u, "only unary `-` is supported in expressions");
                None
            }
        },
        Expr::Binary(b) => {
            let left = lower(cx, g, scope, &b.left);
            let right = lower(cx, g, scope, &b.right);
            let op = match b.op {
                BinOp::Add(_) => Some(Graph::add as fn(&mut Graph, NodeId, NodeId) -> NodeId),
                BinOp::Sub(_) => Some(Graph::sub as fn(&mut Graph, NodeId, NodeId) -> NodeId),
                BinOp::Mul(_) => Some(Graph::mul as fn(&mut Graph, NodeId, NodeId) -> NodeId),
                BinOp::Div(_) => Some(Graph::div as fn(&mut Graph, NodeId, NodeId) -> NodeId),
                _ => None,
            };
            let Some(op) = op else {
                let message = match b.op {
                    BinOp::BitXor(_) => xor_as_power_message(&b.left, &b.right),
                    _ => "unsupported operator: expressions use `+ - * /` (and methods such as `powi` for powers)".to_string(),
                };
                cx.error_spanned_by(b.op, message);
                return None;
            };
            let (left, right) = (left?, right?);
            if matches!(b.op, BinOp::Div(_)) && g.as_const(right) == Some(0.0) {
                cx.error_spanned_by(&b.right, "division by zero");
                return None;
            }
            Some(op(g, left, right))
        }
        Expr::MethodCall(call) if call.method == "dot" => reference_derivative(cx, g, scope, call),
        Expr::MethodCall(call) => {
            let receiver = lower(cx, g, scope, &call.receiver);
            let method = call.method.to_string();
            if call.turbofish.is_some() {
                cx.error_spanned_by(&call.turbofish, "turbofish arguments are not supported here");
                return None;
            }
            if let Some(function) = Function::from_name(&method) {
                if !call.args.is_empty() {
                    cx.error_spanned_by(&call.args, format!("`{method}` takes no arguments: write `x.{method}()`"));
                    return None;
                }
                return receiver.map(|r| g.call(function, r));
            }
            match method.as_str() {
                "recip" if call.args.is_empty() => receiver.map(|r| g.powi(r, -1)),
                "powi" if call.args.len() == 1 => {
                    let exponent = integer_literal(&call.args[0]);
                    match exponent {
                        Some(k) if k.unsigned_abs() <= 1024 => receiver.map(|r| g.powi(r, k)),
                        Some(_) => {
                            cx.error_spanned_by(&call.args[0], "`powi` exponent out of range: use |k| ≤ 1024");
                            None
                        }
                        None => {
                            cx.error_spanned_by(&call.args[0], "`powi` needs an integer literal exponent, e.g. `x.powi(3)`; for a variable exponent use `powf(<expr>)`");
                            None
                        }
                    }
                }
                "powf" if call.args.len() == 1 => {
                    let exponent = lower(cx, g, scope, &call.args[0]);
                    let (r, e) = (receiver?, exponent?);
                    Some(g.powf(r, e))
                }
                "recip" | "powi" | "powf" => {
                    let arity = if method == "recip" { "no arguments" } else { "one argument" };
                    cx.error_spanned_by(&call.method, format!("`{method}` takes {arity}"));
                    None
                }
                _ if NON_SMOOTH.contains(&method.as_str()) => {
                    cx.error_spanned_by(
                        &call.method,
                        format!("`{method}` is not smooth: the P&I derivation differentiates the dynamics up to n times, so every function must be differentiable everywhere it is used; use a smooth model (e.g. `tanh(k·x)` for a sign, `sqrt(x² + ε)` for |x|). Supported: {}", supported_methods()),
                    );
                    None
                }
                _ => {
                    cx.error_spanned_by(
                        &call.method,
                        format!("unsupported method `{method}`{}; supported: {}", suggestion(&method, method_names()), supported_methods()),
                    );
                    None
                }
            }
        }
        Expr::Call(call) => {
            let name = match &*call.func {
                Expr::Path(p) => p.path.segments.last().map(|s| s.ident.to_string()),
                _ => None,
            };
            let hint = match name {
                Some(n) if Function::from_name(&n).is_some() || n == "powi" || n == "powf" => {
                    format!("write `{n}` as a method: `x.{n}()`")
                }
                _ => format!("function calls are not supported; use the f64 methods {}", supported_methods()),
            };
            cx.error_spanned_by(&call.func, hint);
            None
        }
        Expr::Field(field) => {
            let hint = match &field.member {
                syn::Member::Named(n) => format!("write the field name alone: `{n}`, not `self.{n}`"),
                syn::Member::Unnamed(_) => "tuple fields cannot appear in expressions".to_string(),
            };
            cx.error_spanned_by(field, hint);
            None
        }
        Expr::Index(index) => {
            cx.error_spanned_by(index, index_message(scope, index));
            None
        }
        Expr::Cast(cast) => {
            let field = match &*cast.expr {
                Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()).filter(|n| scope.symbols.other_fields.contains_key(n)),
                _ => None,
            };
            let message = match field {
                Some(n) => format!("casts are not supported in expressions: declare the field as `{n}: f64` (or `f32` with `scalar = f32`), convert where you build the struct, and write `{n}` here"),
                None => "casts are not supported in expressions: every state, input and parameter already has the system's scalar type; write the expression without `as`".to_string(),
            };
            cx.error_spanned_by(cast, message);
            None
        }
        other => {
            cx.error_spanned_by(other, "unsupported expression: use numbers, names, `+ - * /`, unary `-`, parentheses and the f64 methods");
            None
        }
    }
}

fn number(cx: &mut Ctxt, g: &mut Graph, value: syn::Result<f64>, suffix: &str, lit: &syn::ExprLit) -> Option<NodeId> {
    if !matches!(suffix, "" | "f64" | "f32" | "i32" | "i64" | "u32" | "u64" | "usize" | "isize") {
        cx.error_spanned_by(lit, format!("unsupported literal suffix `{suffix}`"));
        return None;
    }
    match value {
        Ok(v) if v.is_finite() => Some(g.constant(v)),
        _ => {
            cx.error_spanned_by(lit, "this number is not a finite f64");
            None
        }
    }
}
