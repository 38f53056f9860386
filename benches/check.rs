//! Cross-checks every implementation the benchmarks compare, before any timing is trusted:
//! SymPy code vs SymPy's 40-digit reference values, run-time AD vs SymPy, hand-written E1–E3
//! vs run-time AD, pi-control vs all of them.  `cargo bench --bench check` (exits non-zero on
//! any mismatch); `compare` runs the same checks before it measures.
mod support;

fn main() {
    let report = support::checks::run_all();
    println!("{report}");
}
