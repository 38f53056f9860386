//! The macro never panics, whatever it is given: random expressions from a grammar
//! that mixes supported and unsupported constructs (the reference and `.dot()` included), random
//! declarations around them (with good and bad `reference` keys), and random
//! token trees, all fed to the codegen library. Each must give tokens (the expansion or the
//! struct plus `compile_error!`), and every accepted input must expand to syntactically valid
//! Rust. That accepted expansions also *compile* and compute what the DAG computes is checked
//! on a sample in the root package's `tests/ui.rs` (`accepted_random_systems_compile`).
//!
//! Bounded for `cargo test` (a few seconds); a longer run:
//! `PROPTEST_CASES=20000 cargo test --release -p pi-codegen --test never_panics`.

use proc_macro2::TokenStream;
use proptest::prelude::*;

fn atom() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("x1".to_string()),
        Just("x2".to_string()),
        Just("x3".to_string()),
        Just("u".to_string()),
        Just("k".to_string()),
        Just("count".to_string()),
        Just("alpha".to_string()),
        Just("zz".to_string()),
        Just("self.k".to_string()),
        Just("alpha[0]".to_string()),
        Just("r".to_string()),
        Just("r.dot()".to_string()),
        Just("r.dot().dot()".to_string()),
        Just("x1.dot()".to_string()),
        Just("k.dot()".to_string()),
        Just("(x1 - r).dot()".to_string()),
        Just("r.dot(x1)".to_string()),
        Just("0".to_string()),
        Just("0.0".to_string()),
        Just("1e308".to_string()),
        Just("2".to_string()),
        Just("\"s\"".to_string()),
        (-1000i64..1000).prop_map(|v| v.to_string()),
        (-1e3f64..1e3).prop_map(|v| format!("{v:?}")),
    ]
}

const METHODS: &[&str] = &[
    "dot", "sin", "cos", "tan", "tanh", "sinh", "cosh", "atan", "exp", "ln", "sqrt", "recip", "abs", "signum",
    "floor", "log10", "max", "min", "powi", "powf", "clamp",
];

fn expression() -> impl Strategy<Value = String> {
    atom().prop_recursive(5, 48, 3, |inner| {
        prop_oneof![
            (inner.clone(), prop::sample::select(vec!["+", "-", "*", "/", "%", "&&", "<"]), inner.clone())
                .prop_map(|(a, op, b)| format!("{a} {op} {b}")),
            inner.clone().prop_map(|a| format!("({a})")),
            inner.clone().prop_map(|a| format!("-{a}")),
            inner.clone().prop_map(|a| format!("!{a}")),
            (inner.clone(), prop::sample::select(METHODS.to_vec())).prop_map(|(a, m)| format!("({a}).{m}()")),
            (inner.clone(), prop::sample::select(vec!["powi", "powf", "max"]), inner.clone())
                .prop_map(|(a, m, b)| format!("({a}).{m}({b})")),
            (inner.clone(), -40i32..40).prop_map(|(a, k)| format!("({a}).powi({k})")),
            (inner.clone(), prop::sample::select(vec!["1000", "-1025", "2147483647"]))
                .prop_map(|(a, k)| format!("({a}).powi({k})")),
            inner.clone().prop_map(|a| format!("sin({a})")),
            (inner.clone(), inner).prop_map(|(a, b)| format!("if {a} {{ {b} }} else {{ 0.0 }}")),
        ]
    })
}

/// A smooth expression of the first `states` states and the parameter `k`.
fn smooth(states: usize) -> impl Strategy<Value = String> {
    let names: Vec<String> = (1..=states).map(|i| format!("x{i}")).chain(["k".to_string()]).collect();
    let leaf = prop_oneof![prop::sample::select(names), (-5i32..6).prop_map(|v| format!("{v}.0"))];
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            (inner.clone(), prop::sample::select(vec!["+", "-", "*"]), inner.clone()).prop_map(|(a, op, b)| format!("({a} {op} {b})")),
            (inner.clone(), prop::sample::select(vec!["sin", "cos", "tanh", "atan"])).prop_map(|(a, f)| format!("({a}).{f}()")),
            (inner, 2i32..4).prop_map(|(a, p)| format!("({a}).powi({p})")),
        ]
    })
}

/// A strict-feedback system: x_i' = γ_i(x_1..x_i) + (2 + cos(·))·x_{i+1}, x_n' = γ_n + (2 + cos(·))·u,
/// with or without a reference to track.
fn valid_system() -> impl Strategy<Value = (String, String)> {
    (1usize..5, any::<bool>()).prop_flat_map(|(n, tracking)| {
        let equations: Vec<_> = (1..=n)
            .map(|i| {
                let next = if i < n { format!("x{}", i + 1) } else { "u".to_string() };
                (smooth(i), smooth(i)).prop_map(move |(g, t)| format!("{g} + (2.0 + ({t}).cos()) * {next}"))
            })
            .collect();
        equations.prop_map(move |eqs| {
            let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
            let reference = if tracking { "reference = r, " } else { "" };
            (
                format!("state = [{}], input = u, gains = alpha, {reference}dynamics = [{}]", states.join(", "), eqs.join(", ")),
                format!("pub struct P {{ pub k: f64, pub alpha: [f64; {n}] }}"),
            )
        })
    })
}

/// The same systems under the chain design (`manifold = x1`, `alpha: [f64; n]`: relative
/// degree n) and the damping design (S with a `x_n²` term, so L_gS ≢ 0).
fn valid_chain_or_damping() -> impl Strategy<Value = (String, String)> {
    (valid_system(), any::<bool>(), smooth(1), smooth(1)).prop_map(|((attr, item), chain, s, u0)| {
        // The chain keeps the reference when the system has one (Ψ_1 = x1 tracks nothing new,
        // but derives the tracking chain too).
        if chain {
            return (attr.replace("gains = alpha", "manifold = x1, rate = alpha"), item);
        }
        let n: usize = item.split("[f64; ").nth(1).and_then(|t| t.split(']').next()).and_then(|t| t.parse().ok()).unwrap_or(1);
        // The damping design tracks no reference.
        let attr = attr.replace("reference = r, ", "").replace("gains = alpha", &format!("storage = 0.5 * x{n} * x{n} + {s}, nominal = {u0}"));
        (attr, "pub struct P { pub k: f64 }".to_string())
    })
}

fn declaration() -> impl Strategy<Value = (String, String)> {
    prop_oneof![3 => any_declaration(), 1 => valid_system(), 1 => valid_chain_or_damping()]
}

fn any_declaration() -> impl Strategy<Value = (String, String)> {
    let n = 1usize..4;
    (n, prop::collection::vec(expression(), 0..5), any::<u8>(), any::<u8>(), 0u8..8).prop_map(|(n, exprs, keys, fields, design)| {
        let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        let mut parts = vec![format!("state = [{}]", states.join(", "))];
        if keys & 1 == 0 {
            parts.push("input = u".into());
        }
        let first = exprs.first().cloned().unwrap_or("x1".into());
        let last = exprs.last().cloned().unwrap_or("x2".into());
        match design {
            0 => parts.push("gains = alpha".into()),
            1 => parts.push(format!("manifold = {first}, rate = k")),
            2 => parts.push("gains = alpha, rate = k".into()),
            3 => parts.push("gains = beta".into()),
            // The chain when `alpha` is an array, the plain manifold design when it is a scalar.
            4 => parts.push(format!("manifold = {first}, rate = alpha")),
            5 => parts.push(format!("storage = {first}, nominal = {last}")),
            6 => parts.push(format!("storage = {first}, rate = k")),
            _ => parts.push(format!("nominal = {last}, manifold = {first}, storage = x1")),
        }
        if keys & 8 != 0 {
            parts.push("scalar = f32".into());
        }
        if keys & 16 != 0 {
            parts.push("bogus = 1".into());
        }
        match keys >> 5 {
            0 | 1 => parts.push("reference = r".into()),
            2 => parts.push("reference = x1".into()),
            3 => parts.push("reference = [r]".into()),
            4 => parts.push("reference = k".into()),
            _ => {}
        }
        parts.push(format!("dynamics = [{}]", exprs.join(", ")));
        let scalar = if keys & 8 != 0 { "f32" } else { "f64" };
        let alpha = match fields & 3 {
            0 => format!("[{scalar}; {n}]"),
            1 => format!("[{scalar}; {}]", n + 1),
            2 => scalar.to_string(),
            _ => "Vec<f64>".to_string(),
        };
        let extra = if fields & 4 != 0 { ", pub x1: f64" } else { "" };
        let item = if fields & 8 != 0 {
            format!("pub struct P<T> {{ pub k: {scalar}, pub count: usize, pub alpha: {alpha}, pub t: T {extra} }}")
        } else {
            format!("pub struct P {{ pub k: {scalar}, pub count: usize, pub alpha: {alpha} {extra} }}")
        };
        (parts.join(", "), item)
    })
}

/// Expands and checks the no-panic contract; returns whether the input was accepted.
fn run(attr: TokenStream, item: TokenStream) -> bool {
    let expanded = pi_codegen::expand(attr.clone(), item.clone());
    let accepted = pi_codegen::Derivation::from_tokens(attr, item).is_ok();
    if accepted {
        syn::parse2::<syn::File>(expanded.clone()).unwrap_or_else(|e| panic!("accepted input expanded to invalid Rust: {e}\n{expanded}"));
        assert!(!expanded.to_string().contains("compile_error"));
    } else {
        assert!(expanded.to_string().contains("compile_error"), "a rejected input must carry its error");
    }
    accepted
}

/// `cases` cases unless PROPTEST_CASES says otherwise (for long runs); no failure files.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(cases),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(600))]

    #[test]
    fn random_declarations_never_panic((attr, item) in declaration()) {
        // Some generated strings are not even token streams; those never reach a macro.
        if let (Ok(attr), Ok(item)) = (attr.parse::<TokenStream>(), item.parse::<TokenStream>()) {
            run(attr, item);
        }
    }

    #[test]
    fn random_token_trees_never_panic(attr in token_soup(), item in prop_oneof![token_soup(), Just("pub struct P { pub alpha: [f64; 2] }".to_string())]) {
        if let (Ok(attr), Ok(item)) = (attr.parse::<TokenStream>(), item.parse::<TokenStream>()) {
            run(attr, item);
        }
    }
}

proptest! {
    // Each accepted chain derives up to four symbolic steps: fewer cases keep this to seconds.
    #![proptest_config(config(96))]

    #[test]
    fn chain_and_damping_systems_are_accepted((attr, item) in valid_chain_or_damping()) {
        let accepted = run(attr.parse().unwrap(), item.parse().unwrap());
        prop_assert!(accepted, "rejected: {attr}");
    }
}

/// Random token sequences: keys, punctuation, literals, groups, in any order.
fn token_soup() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        prop::sample::select(vec![
            "state", "input", "gains", "dynamics", "manifold", "rate", "scalar", "storage", "nominal", "reference", "dot", "r", "=", ",", ":", ";", "[", "]",
            "x1", "x2", "u", "alpha", "f32", "1", "2.5", "-", "*", "/", "+", ".", "sin", "()", "(x1)", "{}",
            "pub", "struct", "enum", "P", "<T>", "#", "'a", "r#type", "\"str\"",
        ])
        .prop_map(str::to_string),
    ];
    prop::collection::vec(token, 0..30).prop_map(|t| t.join(" "))
}

#[test]
fn a_sample_of_random_declarations_is_mostly_rejected_and_some_accepted() {
    // The generator must exercise both paths, or the property above proves little.
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut accepted, mut rejected) = (0, 0);
    for _ in 0..400 {
        let (attr, item) = declaration().new_tree(&mut runner).unwrap().current();
        if let (Ok(attr), Ok(item)) = (attr.parse::<TokenStream>(), item.parse::<TokenStream>()) {
            if run(attr, item) {
                accepted += 1;
            } else {
                rejected += 1;
            }
        }
    }
    println!("accepted {accepted}, rejected {rejected}");
    assert!(accepted >= 5 && rejected >= 100, "accepted {accepted}, rejected {rejected}");
}
