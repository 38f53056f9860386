//! Every state-dependent method generated for the 10-state system with a reference
//! (`benches/fixtures/ten_state.rs`) against an independent evaluation of the same law: the
//! codegen library's interpreter of the derivation's DAG (`pi_codegen::Derivation::evaluate_method`),
//! which shares none of the emitted code, at random states and references. The methods are
//! projections of one private straight line per law (`control`, `try_control`, `virtual_controls`,
//! `zeta`, `storage`, `zeta_matrix` of the regulation law; `track`, `try_track`,
//! `tracking_virtual_controls`, `tracking_zeta` of the tracking law; the staged law's `control`,
//! `try_control`, `track` and `try_track`), so a projection that picks the wrong value, or a
//! shared value computed for the wrong caller, shows here.
//!
//! Tolerance. Both evaluate the same DAG in f64, the emitted code in another order of its sums
//! and with some divisions by parameters turned into products by reciprocals (the staged law), so
//! they differ by rounding only: measured, at most 2e-15 of (1 + max |value| over the sample)
//! for every method. 1e-12 of that bounds it with a margin of ~500, while a law of a parameter off
//! by one part in 10⁹ is off by more (`a_law_of_other_parameters_fails_the_comparison`).

mod ten_state {
    include!("../benches/fixtures/ten_state.rs");
}

use pi_runtime::{Controller, PiSystem, Tracker};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use ten_state::TenState;

const TOLERANCE: f64 = 1e-12;
const N: usize = 10;
const K: usize = N + 1;

fn system() -> TenState {
    TenState { k: 0.5, c: 0.3, alpha: [2.0, 3.0, 2.5, 4.0, 3.0, 2.0, 3.5, 2.0, 3.0, 4.0] }
}

/// The fixture's declaration through the codegen library.
fn derivation() -> pi_codegen::Derivation {
    let file: syn::File = syn::parse_str(include_str!("../benches/fixtures/ten_state.rs")).unwrap();
    for item in file.items {
        if let syn::Item::Struct(mut s) = item {
            if let Some(at) = s.attrs.iter().position(|a| a.path().is_ident("pi_system")) {
                let attr = s.attrs.remove(at);
                let syn::Meta::List(list) = attr.meta else { panic!("#[pi_system(…)] takes a list") };
                return pi_codegen::Derivation::from_tokens(list.tokens, quote::ToTokens::to_token_stream(&s)).unwrap();
            }
        }
    }
    panic!("no #[pi_system] struct in the fixture")
}

/// Each generated method's values at (x, r), by the name the DAG interpreter knows them by.
fn generated(sys: &TenState, x: &[f64; N], r: &[f64; K]) -> Vec<(&'static str, Vec<f64>)> {
    let law = sys.law();
    let a = sys.zeta_matrix(x);
    let mut zeta_matrix: Vec<f64> = (0..N).map(|m| a[m][m]).collect();
    zeta_matrix.extend((0..N - 1).map(|m| a[m][m + 1]));
    // The rest of A is zero.
    for (i, row) in a.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            assert!(j == i || j == i + 1 || *v == 0.0, "A[{i}][{j}] = {v}");
        }
    }
    vec![
        ("control", vec![sys.control(x)]),
        ("control", vec![sys.try_control(x).unwrap()]),
        ("control", vec![Controller::control(sys, x)]),
        ("control", vec![law.control(x)]),
        ("control", vec![law.try_control(x).unwrap()]),
        ("virtual_controls", sys.virtual_controls(x).to_vec()),
        ("zeta", sys.zeta(x).to_vec()),
        ("zeta", PiSystem::zeta(sys, x).to_vec()),
        ("storage", vec![sys.storage(x)]),
        ("zeta_matrix", zeta_matrix),
        ("equilibrium", sys.equilibrium().to_vec()),
        ("track", vec![sys.track(x, r)]),
        ("track", vec![sys.try_track(x, r).unwrap()]),
        ("track", vec![Tracker::track(sys, x, r)]),
        ("track", vec![law.track(x, r)]),
        ("track", vec![law.try_track(x, r).unwrap()]),
        ("tracking_virtual_controls", sys.tracking_virtual_controls(x, r).to_vec()),
        ("tracking_zeta", sys.tracking_zeta(x, r).to_vec()),
        ("reference_state", sys.reference_state(r).to_vec()),
    ]
}

/// Per method, (largest |generated − DAG|, largest |DAG value|) over random (x, r), the DAG
/// evaluated with the parameters `k` and `c` given.
fn gaps(sys: &TenState, k: f64, c: f64, seed: u64) -> Vec<(&'static str, f64, f64)> {
    let d = derivation();
    let parameter = move |name: &str| match name {
        "k" => k,
        "c" => c,
        _ => f64::NAN,
    };
    let mut out: Vec<(&'static str, f64, f64)> = Vec::new();
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..32 {
        let x: [f64; N] = std::array::from_fn(|_| rng.random_range(-0.5..0.5));
        let r: [f64; K] = std::array::from_fn(|_| rng.random_range(-0.5..0.5));
        for (method, values) in generated(sys, &x, &r) {
            let want = d.evaluate_method(method, &x, &r, &parameter, &sys.alpha).unwrap_or_else(|| panic!("no {method}"));
            assert_eq!(values.len(), want.len(), "{method}");
            let (mut gap, mut scale) = (0.0f64, 0.0f64);
            for (v, w) in values.iter().zip(&want) {
                assert!(v.is_finite() && w.is_finite(), "{method} at {x:?}: {v} vs {w}");
                gap = gap.max((v - w).abs());
                scale = scale.max(w.abs());
            }
            match out.iter_mut().find(|(m, _, _)| *m == method) {
                Some((_, g, s)) => {
                    *g = g.max(gap);
                    *s = s.max(scale);
                }
                None => out.push((method, gap, scale)),
            }
        }
    }
    out
}

#[test]
fn every_generated_method_agrees_with_the_dag() {
    let sys = system();
    let d = derivation();
    let listed = d.methods();
    let gaps = gaps(&sys, sys.k, sys.c, 51);
    for method in &listed {
        assert!(gaps.iter().any(|(m, _, _)| m == method), "{method} is not checked");
    }
    for (method, gap, scale) in gaps {
        eprintln!("{method}: max |generated − DAG| = {gap:.1e}, max |value| = {scale:.1e}");
        assert!(gap <= TOLERANCE * (1.0 + scale), "{method}: {gap:e} over {TOLERANCE:e} · (1 + {scale:e})");
    }
}

#[test]
fn a_law_of_other_parameters_fails_the_comparison() {
    // The companion: the DAG of k off by one part in 10⁹ must be told apart by every law's check.
    let sys = system();
    let gaps = gaps(&sys, sys.k * (1.0 + 1e-9), sys.c, 51);
    for method in ["control", "virtual_controls", "zeta", "track", "tracking_virtual_controls", "reference_state"] {
        let (_, gap, scale) = gaps.iter().find(|(m, _, _)| *m == method).copied().unwrap();
        assert!(gap > TOLERANCE * (1.0 + scale), "{method}: a law of another k passed ({gap:e})");
    }
}
