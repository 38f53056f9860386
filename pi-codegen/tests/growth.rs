//! The engine does not explode with n (docs/method.md §3): op counts of `control` for chain-n.
//! Op counts are deterministic, so this is a behavioural bound, not a timing test; the
//! timings live in the benchmarks.

use proc_macro2::TokenStream;

/// The chain family of docs/method.md §3 as `#[pi_system]` tokens.
pub fn chain(n: usize) -> (TokenStream, TokenStream) {
    let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let mut dynamics = Vec::new();
    for i in 1..=n {
        let next = if i < n { format!("x{}", i + 1) } else { "(2.0 + x1.cos()) * u".to_string() };
        if i == 1 {
            dynamics.push(format!("-x1.powi(3) + {next}"));
        } else {
            dynamics.push(format!("x{} * x{i}.sin() + {next}", i - 1));
        }
    }
    let attr = format!("state = [{}], input = u, gains = alpha, dynamics = [{}]", states.join(", "), dynamics.join(", "));
    let item = format!("pub struct Chain{n} {{ pub alpha: [f64; {n}] }}");
    (attr.parse().unwrap(), item.parse().unwrap())
}

#[test]
fn op_count_grows_polynomially() {
    let mut counts = Vec::new();
    for n in 1..=12 {
        let (attr, item) = chain(n);
        let d = pi_codegen::Derivation::from_tokens(attr, item).unwrap();
        counts.push(d.control_op_count());
        println!("chain-{n}: {} ops, {} DAG nodes", d.control_op_count(), d.dag_size());
    }
    // docs/method.md §3: a canonical hash-consed DAG stays under 8,000 operations at n = 12,
    // where SymPy's tree grows ×2.3 per order.
    assert!(counts[11] <= 8000, "chain-12 has {} ops", counts[11]);
    assert!(counts[11] <= 25 * counts[5], "chain-12 / chain-6 = {}", counts[11] as f64 / counts[5] as f64);
    for w in counts.windows(2) {
        assert!(w[1] > w[0], "op count must grow with n: {counts:?}");
    }
}
