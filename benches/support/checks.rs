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

/// Calls `$f` (a fn of `&[f64; n]`) on a slice of length n, for n = 2..=9.
macro_rules! with_n {
    ($n:expr, $x:expr, $f:ident) => {
        match $n {
            2 => $f::<2>($x),
            3 => $f::<3>($x),
            4 => $f::<4>($x),
            5 => $f::<5>($x),
            6 => $f::<6>($x),
            7 => $f::<7>($x),
            8 => $f::<8>($x),
            9 => $f::<9>($x),
            _ => unreachable!(),
        }
    };
}

fn sympy_at<const N: usize>(x: &[f64]) -> f64 {
    sympy_fn::<N>()(x.try_into().unwrap())
}
fn ad_at<const N: usize>(x: &[f64]) -> f64 {
    ad_fn::<N>()(x.try_into().unwrap())
}

/// The SymPy function for chain-N (N = 2..9).
pub fn sympy_fn<const N: usize>() -> fn(&[f64; N]) -> f64 {
    fn cast<const A: usize, const B: usize>(f: fn(&[f64; A]) -> f64) -> fn(&[f64; B]) -> f64 {
        assert_eq!(A, B);
        // SAFETY: A == B, so the two fn pointer types are the same type.
        unsafe { core::mem::transmute::<fn(&[f64; A]) -> f64, fn(&[f64; B]) -> f64>(f) }
    }
    match N {
        2 => cast(sympy::chain_2),
        3 => cast(sympy::chain_3),
        4 => cast(sympy::chain_4),
        5 => cast(sympy::chain_5),
        6 => cast(sympy::chain_6),
        7 => cast(sympy::chain_7),
        8 => cast(sympy::chain_8),
        9 => cast(sympy::chain_9),
        _ => panic!("no SymPy anchor for chain-{N}"),
    }
}

/// Run-time AD u(x) for chain-N.
pub fn ad_fn<const N: usize>() -> fn(&[f64; N]) -> f64 {
    fn go<L: ad::Level, const N: usize>(x: &[f64; N]) -> f64 {
        ad::control::<L, _, N>(&ad::Chain::<N>::new(), x)
    }
    match N {
        1 => go::<ad::L0, N>,
        2 => go::<ad::L1, N>,
        3 => go::<ad::L2, N>,
        4 => go::<ad::L3, N>,
        5 => go::<ad::L4, N>,
        6 => go::<ad::L5, N>,
        7 => go::<ad::L6, N>,
        8 => go::<ad::L7, N>,
        9 => go::<ad::L8, N>,
        _ => panic!("no AD instantiation for chain-{N}"),
    }
}

pub fn run_all() -> String {
    let mut out = String::new();
    // 1. compiled SymPy code vs SymPy's own 40-digit evaluation.
    let mut worst = 0.0f64;
    let mut count = 0;
    for &(n, refs) in sympy_ref::REFS {
        for &(x, want) in refs {
            let got = with_n!(n, x, sympy_at);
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
            expect(&format!("AD chain-{n} at {x:?}"), with_n!(n, x, ad_at), want, TOL, &mut worst);
            count += 1;
        }
    }
    macro_rules! ad_vs_sympy {
        ($($n:literal)*) => {$(
            for x in super::chain_points::<$n>() {
                let want = sympy_fn::<$n>()(&x);
                expect(&format!("AD chain-{} at {x:?}", $n), ad_fn::<$n>()(&x), want, TOL, &mut worst);
                count += 1;
            }
        )*};
    }
    ad_vs_sympy!(2 3 4 5 6 7 8 9);
    writeln!(out, "run-time AD vs SymPy: {count} values, worst rel {worst:.1e}").unwrap();

    // 3. hand-written E1–E3 vs run-time AD (an independent derivation of the same law).
    let mut worst = 0.0f64;
    let (m_b, g, r_c, c_c) = super::E2_PARAMS;
    let (ta, tb, tc, td) = super::E3_PARAMS;
    for alpha in [super::E1_ALPHA, [2.0; 3], [1.0, 3.0, 5.0]] {
        let (h, a) = (hand::E1 { alpha }, ad::E1 { alpha });
        for x in super::e1_points() {
            expect("E1 hand vs AD", h.control(&x), ad::control::<ad::L2, _, 3>(&a, &x), TOL, &mut worst);
        }
        let (h, a) = (hand::E3 { theta_a: ta, theta_b: tb, theta_c: tc, theta_d: td, alpha },
                      ad::E3 { theta_a: ta, theta_b: tb, theta_c: tc, theta_d: td, alpha });
        for x in super::e3_points() {
            expect("E3 hand vs AD", h.control(&x), ad::control::<ad::L2, _, 3>(&a, &x), TOL, &mut worst);
        }
    }
    let alpha = [2.0; 3]; // the paper prints E2's law for α = 2 only
    let (h, a) = (hand::E2 { m_b, g, r_c, c_c, alpha }, ad::E2 { m_b, g, r_c, c_c, alpha });
    for x in super::e2_points() {
        expect("E2 hand vs AD", h.control(&x), ad::control::<ad::L2, _, 3>(&a, &x), TOL, &mut worst);
    }
    writeln!(out, "hand-written E1–E3 vs run-time AD: worst rel {worst:.1e}").unwrap();

    // 4. pi-control generated code vs the others.
    systems::check(&mut out);
    out
}
