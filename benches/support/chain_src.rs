//! The `#[pi_system]` attribute arguments of chain-n (docs/method.md §3) as source text, for the
//! derivation benchmark (the same text `systems.rs` spells out by hand for n = 1..12).

/// The dynamics of chain-n, one Rust expression per state.
pub fn dynamics(n: usize) -> Vec<String> {
    assert!(n >= 1);
    let lam = "(2.0 + x1.cos()) * u";
    if n == 1 {
        return vec![format!("-x1.powi(3) + {lam}")];
    }
    let mut d = vec!["-x1.powi(3) + x2".to_string()];
    for i in 2..n {
        d.push(format!("x{} * x{}.sin() + x{}", i - 1, i, i + 1));
    }
    d.push(format!("x{} * x{}.sin() + {lam}", n - 1, n));
    d
}

/// (attr, item) token streams of `#[pi_system(attr)] item` for chain-n.
pub fn tokens(n: usize) -> (proc_macro2::TokenStream, proc_macro2::TokenStream) {
    let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let attr = format!(
        "state = [{}], input = u, gains = alpha, dynamics = [{}]",
        states.join(", "),
        dynamics(n).join(", ")
    );
    let item = format!("pub struct Chain{n} {{ pub alpha: [f64; {n}] }}");
    (attr.parse().unwrap(), item.parse().unwrap())
}
