//! The engine does not explode with n (docs/method.md §3): op counts of `control` for chain-n.
//! Op counts are deterministic, so this is a behavioural bound, not a timing test; the
//! timings live in the benchmarks.

use proc_macro2::TokenStream;

/// The chain family of docs/method.md §3 as `#[pi_system]` tokens.
pub fn chain(n: usize) -> (TokenStream, TokenStream) {
    pi_codegen::chain_family(n)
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

#[test]
fn chain_design_grows_like_theorem1() {
    // The same chain family under `manifold = x1, rate = alpha: [f64; n]` (relative degree n,
    // docs/method.md §5): built with shared sums, like Theorem 1's recursion, it needs no more
    // operations (chain-8: 700 vs 755; the 1/ϑ_k factors are what Theorem 1 adds).
    let mut counts = Vec::new();
    for n in 1..=8 {
        let (attr, item) = chain(n);
        let attr: TokenStream = attr.to_string().replace("gains = alpha", "manifold = x1, rate = alpha").parse().unwrap();
        let d = pi_codegen::Derivation::from_tokens(attr, item).unwrap();
        let (t_attr, t_item) = chain(n);
        let theorem1 = pi_codegen::Derivation::from_tokens(t_attr, t_item).unwrap().control_op_count();
        println!("chain design, chain-{n}: {} ops (Theorem 1: {theorem1})", d.control_op_count());
        assert!(d.control_op_count() <= theorem1 + 5, "chain-{n}: {} ops, Theorem 1 {theorem1}", d.control_op_count());
        counts.push(d.control_op_count());
    }
    assert!(counts[7] <= 1000, "chain-8 has {} ops", counts[7]);
}

/// Tracking (docs/method.md §4) differentiates the reference too, through the same memoised Lie
/// derivative, so `track` grows like `control`: a bounded, shrinking overhead per n.
#[test]
fn tracking_adds_no_growth() {
    let mut ratios = Vec::new();
    for n in 1..=12 {
        let (attr, item) = chain(n);
        let attr: TokenStream = format!("{attr}, reference = r").parse().unwrap();
        let d = pi_codegen::Derivation::from_tokens(attr, item).unwrap();
        let (control, track) = (d.control_op_count(), d.track_op_count().unwrap());
        println!("chain-{n}: control {control} ops, track {track} ops, {} DAG nodes", d.dag_size());
        assert!(track >= control, "chain-{n}: track {track} < control {control}");
        ratios.push(track as f64 / control as f64);
    }
    // The reference adds O(n²) feed-forward terms to an O(n^p) law: at n = 12 under 5 %.
    assert!(ratios[11] <= 1.05, "chain-12 track/control = {}", ratios[11]);
    assert!(ratios.iter().all(|r| *r <= 2.0), "track/control ratios {ratios:?}");
}
