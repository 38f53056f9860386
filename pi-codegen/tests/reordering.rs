//! The Theorem 1 structure errors advise a reordering of the states exactly when one exists.
//! The oracle is independent of the search behind the advice: every permutation of the
//! declaration is run through the whole derivation, and it exists when one is accepted.

use proc_macro2::TokenStream;

/// A declaration of `n` states `x1..xn`: equation i is `equations[i]`.
fn declaration(order: &[usize], equations: &[String]) -> (TokenStream, TokenStream) {
    let n = equations.len();
    let states: Vec<String> = order.iter().map(|i| format!("x{}", i + 1)).collect();
    let dynamics: Vec<&str> = order.iter().map(|&i| equations[i].as_str()).collect();
    let attr = format!("state = [{}], input = u, gains = alpha, dynamics = [{}]", states.join(", "), dynamics.join(", "));
    let item = format!("pub struct P {{ pub alpha: [f64; {n}] }}");
    (attr.parse().unwrap(), item.parse().unwrap())
}

fn accepted(order: &[usize], equations: &[String]) -> bool {
    let (attr, item) = declaration(order, equations);
    pi_codegen::Derivation::from_tokens(attr, item).is_ok()
}

fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut all = Vec::new();
    for p in permutations(n - 1) {
        for at in 0..=p.len() {
            let mut q = p.clone();
            q.insert(at, n - 1);
            all.push(q);
        }
    }
    all
}

/// The order in "`state = [x2, x1, x3]`" of the advice, as 0-based indices.
fn advised_order(message: &str) -> Option<Vec<usize>> {
    let start = message.find("reorder the states: `state = [")? + "reorder the states: `state = [".len();
    let end = start + message[start..].find(']')?;
    Some(message[start..end].split(", ").map(|s| s.trim_start_matches('x').parse::<usize>().unwrap() - 1).collect())
}

/// Systems of n states whose equations depend on pseudo-random subsets of the states
/// (sometimes through `sin`, which is not affine) and carry the input in one or two equations.
fn systems(n: usize, count: usize) -> Vec<Vec<String>> {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15 ^ n as u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (seed >> 33) as usize
    };
    (0..count)
        .map(|_| {
            let with_input = next() % n;
            let second_input = if next() % 8 == 0 { Some(next() % n) } else { None };
            (0..n)
                .map(|i| {
                    let mut terms = Vec::new();
                    for j in 0..n {
                        if next() % 3 == 0 {
                            terms.push(if next() % 6 == 0 { format!("x{}.sin()", j + 1) } else { format!("{}.5 * x{}", j, j + 1) });
                        }
                    }
                    if i == with_input || second_input == Some(i) {
                        terms.push("u".to_string());
                    }
                    if terms.is_empty() {
                        terms.push("0.0".to_string());
                    }
                    terms.join(" + ")
                })
                .collect()
        })
        .collect()
}

#[test]
fn a_reordering_is_advised_exactly_when_one_exists() {
    let (mut advised, mut impossible) = (0, 0);
    for n in 2..=4 {
        let identity: Vec<usize> = (0..n).collect();
        for equations in systems(n, 400) {
            let (attr, item) = declaration(&identity, &equations);
            let Err(error) = pi_codegen::Derivation::from_tokens(attr, item) else { continue };
            let message: String = error.into_iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n");
            let about_order = message.contains("may depend only on") || message.contains("may act only in the last equation");
            if !about_order {
                continue;
            }
            let exists = permutations(n).iter().any(|p| accepted(p, &equations));
            match advised_order(&message) {
                Some(order) => {
                    assert!(accepted(&order, &equations), "advised order {order:?} is not accepted: {equations:?}\n{message}");
                    advised += 1;
                }
                None => {
                    assert!(!exists, "an order exists but none was advised: {equations:?}\n{message}");
                    assert!(message.contains("no order of the states"), "{equations:?}\n{message}");
                    impossible += 1;
                }
            }
        }
    }
    // Both outcomes occur, so neither branch of the check is vacuous.
    assert!(advised >= 10 && impossible >= 10, "advised {advised}, impossible {impossible}");
}

#[test]
fn ball_and_beam_has_no_strict_feedback_order() {
    // r' = v, v' = B(r ω² − g sin θ), θ' = ω, ω' = u: v' reaches both θ and ω.
    let equations: Vec<String> =
        ["x2", "0.7 * (x1 * x4 * x4 - 9.81 * x3.sin())", "x4", "u"].iter().map(ToString::to_string).collect();
    assert!(!permutations(4).iter().any(|p| accepted(p, &equations)));
    let (attr, item) = declaration(&[0, 1, 2, 3], &equations);
    let message = pi_codegen::Derivation::from_tokens(attr, item).err().unwrap().to_string();
    assert!(message.contains("no order of the states") && message.contains("manifold"), "{message}");
}
