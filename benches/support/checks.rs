//! Numerical cross-checks of all implementations (panics on a mismatch).
use super::{ad, hand, rel, sympy, sympy_ref, systems};
use std::fmt::Write;

const TOL: f64 = 1e-9;

fn expect(what: &str, got: f64, want: f64, tol: f64, worst: &mut f64) {
    let r = rel(got, want);
    assert!(r <= tol && got.is_finite(), "{what}: got {got:e}, want {want:e} (rel {r:e})");
    if r > *worst {
        *worst = r;
    }
}

/// Calls `$m!(n, sympy::chain_n, ad::chain_n)` for the n matching `$n` (2..=9).
macro_rules! with_n {
    ($n:expr, $x:expr) => {
        match $n {
            2 => (sympy::chain_2($x.try_into().unwrap()), ad::chain_2($x.try_into().unwrap())),
            3 => (sympy::chain_3($x.try_into().unwrap()), ad::chain_3($x.try_into().unwrap())),
            4 => (sympy::chain_4($x.try_into().unwrap()), ad::chain_4($x.try_into().unwrap())),
            5 => (sympy::chain_5($x.try_into().unwrap()), ad::chain_5($x.try_into().unwrap())),
            6 => (sympy::chain_6($x.try_into().unwrap()), ad::chain_6($x.try_into().unwrap())),
            7 => (sympy::chain_7($x.try_into().unwrap()), ad::chain_7($x.try_into().unwrap())),
            8 => (sympy::chain_8($x.try_into().unwrap()), ad::chain_8($x.try_into().unwrap())),
            9 => (sympy::chain_9($x.try_into().unwrap()), ad::chain_9($x.try_into().unwrap())),
            _ => unreachable!(),
        }
    };
}

fn ad_e<S: ad::StrictFeedback<3>>(s: &S, x: &[f64; 3]) -> f64 {
    ad::control::<ad::L2, S, 3>(s, x)
}

pub fn run_all() -> String {
    let mut out = String::new();
    // 1. compiled SymPy code vs SymPy's own 40-digit evaluation.
    let mut worst = 0.0f64;
    let mut count = 0;
    for &(n, refs) in sympy_ref::REFS {
        for &(x, want) in refs {
            let got = with_n!(n, x).0;
            expect(&format!("SymPy chain-{n} at {x:?}"), got, want, TOL, &mut worst);
            count += 1;
        }
    }
    writeln!(out, "SymPy code vs SymPy 40-digit reference: {count} values, worst rel {worst:.1e}").unwrap();

    // 2. run-time AD vs SymPy reference values and SymPy code.
    let mut worst = 0.0f64;
    let mut count = 0;
    for &(n, refs) in sympy_ref::REFS {
        for &(x, want) in refs {
            expect(&format!("AD chain-{n} at {x:?}"), with_n!(n, x).1, want, TOL, &mut worst);
            count += 1;
        }
    }
    macro_rules! ad_vs_sympy {
        ($($n:literal)*) => {$(
            for x in super::chain_points::<$n>() {
                let (want, got) = with_n!($n, &x[..]);
                expect(&format!("AD chain-{} at {x:?}", $n), got, want, TOL, &mut worst);
                count += 1;
            }
        )*};
    }
    ad_vs_sympy!(2 3 4 5 6 7 8 9);
    writeln!(out, "run-time AD vs SymPy: {count} values, worst rel {worst:.1e}").unwrap();

    // 3. hand-written E1–E3 vs run-time AD (an independent derivation of the same law).
    let mut worst = 0.0f64;
    for alpha in [super::E1_ALPHA, [2.0; 3], [1.0, 3.0, 5.0]] {
        let s = systems::e1(alpha);
        for x in super::e1_points() {
            expect("E1 hand vs AD", hand::e1(&s, &x), ad_e(&s, &x), TOL, &mut worst);
        }
        let s = systems::e3(alpha);
        for x in super::e3_points() {
            expect("E3 hand vs AD", hand::e3(&s, &x), ad_e(&s, &x), TOL, &mut worst);
        }
    }
    let s = systems::e2([2.0; 3]); // the paper prints E2's law for α = 2 only
    for x in super::e2_points() {
        expect("E2 hand vs AD", hand::e2(&s, &x), ad_e(&s, &x), TOL, &mut worst);
    }
    writeln!(out, "hand-written E1–E3 vs run-time AD: worst rel {worst:.1e}").unwrap();

    // 4. pi-control generated code vs the others.
    systems::check(&mut out);
    out
}
