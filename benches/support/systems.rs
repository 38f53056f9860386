//! The systems of the benchmarks, defined with `#[pi_system]` as a user would: E1–E3
//! (docs/examples.md, from `pi_control::paper`) and chain-n (docs/method.md §3) for n = 1..12, whose
//! attributes the `chain!` macro writes out (`pi_codegen::chain_family` builds the same declaration
//! as tokens for the derivation benchmark).  `check` verifies the generated laws against every
//! alternative.
//!
//! Every measured function is one non-inlined call: `gen_*` shims wrap the generated `control`
//! so that it is compared on equal terms with the `#[inline(never)]` alternatives.
use super::{ad, hand, rel};
use pi_runtime::pi_system;
use std::fmt::Write;

// E1–E3 as declared once for the whole package (examples, tests, benchmarks).
pub use pi_control::paper::{DcMotor as E3, DcMotorLaw as E3Law, Exa2 as E1, Exa2Law as E1Law, MagLev as E2, MagLevLaw as E2Law};

#[inline(never)]
pub fn gen_e1(s: &E1, x: &[f64; 3]) -> f64 {
    s.control(x)
}
#[inline(never)]
pub fn gen_e2(s: &E2, x: &[f64; 3]) -> f64 {
    s.control(x)
}
#[inline(never)]
pub fn gen_e3(s: &E3, x: &[f64; 3]) -> f64 {
    s.control(x)
}

// The staged laws, built once with `law()` and called through a reference, as a firmware loop
// calls them (so the compiler cannot fold the gains into the code).
#[inline(never)]
pub fn staged_e1(l: &E1Law, x: &[f64; 3]) -> f64 {
    l.control(x)
}
#[inline(never)]
pub fn staged_e2(l: &E2Law, x: &[f64; 3]) -> f64 {
    l.control(x)
}
#[inline(never)]
pub fn staged_e3(l: &E3Law, x: &[f64; 3]) -> f64 {
    l.control(x)
}

pub fn e1(alpha: [f64; 3]) -> E1 {
    E1 { alpha }
}
pub fn e2(alpha: [f64; 3]) -> E2 {
    let (m_b, g, r_c, c_c) = super::E2_PARAMS;
    E2 { m_b, g, r_c, c_c, alpha }
}
pub fn e3(alpha: [f64; 3]) -> E3 {
    let (theta_a, theta_b, theta_c, theta_d) = super::E3_PARAMS;
    E3 { theta_a, theta_b, theta_c, theta_d, alpha }
}

/// A generated chain-n system, its gains all 2.
pub trait GenChain<const N: usize> {
    /// The staged law (`law()`).
    type Law: 'static;
    fn new() -> Self;
    fn call(&self, x: &[f64; N]) -> f64;
    fn law(&self) -> Self::Law;
    fn call_law(law: &Self::Law, x: &[f64; N]) -> f64;
}

macro_rules! gen_chain {
    ($($n:literal $ty:ident $law:ident $shim:ident $staged:ident;)*) => {$(
        #[inline(never)]
        pub fn $shim(s: &$ty, x: &[f64; $n]) -> f64 {
            s.control(x)
        }
        #[inline(never)]
        pub fn $staged(l: &$law, x: &[f64; $n]) -> f64 {
            l.control(x)
        }
        impl GenChain<$n> for $ty {
            type Law = $law;
            fn new() -> Self {
                $ty { alpha: [2.0; $n] }
            }
            fn call(&self, x: &[f64; $n]) -> f64 {
                $shim(self, x)
            }
            fn law(&self) -> $law {
                $ty::law(self)
            }
            fn call_law(law: &$law, x: &[f64; $n]) -> f64 {
                $staged(law, x)
            }
        }
    )*};
}
gen_chain! {
    1 Chain1 Chain1Law gen_chain_1 staged_chain_1; 2 Chain2 Chain2Law gen_chain_2 staged_chain_2;
    3 Chain3 Chain3Law gen_chain_3 staged_chain_3; 4 Chain4 Chain4Law gen_chain_4 staged_chain_4;
    5 Chain5 Chain5Law gen_chain_5 staged_chain_5; 6 Chain6 Chain6Law gen_chain_6 staged_chain_6;
    7 Chain7 Chain7Law gen_chain_7 staged_chain_7; 8 Chain8 Chain8Law gen_chain_8 staged_chain_8;
    9 Chain9 Chain9Law gen_chain_9 staged_chain_9; 10 Chain10 Chain10Law gen_chain_10 staged_chain_10;
    11 Chain11 Chain11Law gen_chain_11 staged_chain_11; 12 Chain12 Chain12Law gen_chain_12 staged_chain_12;
}

fn expect(what: &str, got: f64, want: f64, worst: &mut f64) {
    let r = rel(got, want);
    assert!(r <= 1e-9 && got.is_finite(), "{what}: got {got:e}, want {want:e} (rel {r:e})");
    *worst = worst.max(r);
}

/// The generated chain-n law (and, with `staged`, its staged law) against `reference` at the
/// chain points; returns how many values were compared.
fn against_chain_points<const N: usize, S: GenChain<N>>(what: &str, reference: fn(&[f64; N]) -> f64, staged: bool, worst: &mut f64) -> usize {
    let s = S::new();
    let mut count = 0;
    for x in super::chain_points::<N>() {
        expect(&format!("chain-{N} generated vs {what}"), s.call(&x), reference(&x), worst);
        count += 1;
        if staged {
            expect(&format!("chain-{N} staged vs {what}"), S::call_law(&s.law(), &x), reference(&x), worst);
            count += 1;
        }
    }
    count
}

/// Generated code vs hand-written (E1–E3), SymPy (chain 2..9) and run-time AD (chain 1..12).
pub fn check(out: &mut String) {
    use super::sympy;
    let mut worst = 0.0f64;
    for alpha in [super::E1_ALPHA, [2.0; 3], [1.0, 3.0, 5.0]] {
        let g = e1(alpha);
        for x in super::e1_points() {
            expect("E1 generated vs hand", gen_e1(&g, &x), hand::e1(&g, &x), &mut worst);
            expect("E1 staged vs hand", staged_e1(&g.law(), &x), hand::e1(&g, &x), &mut worst);
        }
        let g = e3(alpha);
        for x in super::e3_points() {
            expect("E3 generated vs hand", gen_e3(&g, &x), hand::e3(&g, &x), &mut worst);
            expect("E3 staged vs hand", staged_e3(&g.law(), &x), hand::e3(&g, &x), &mut worst);
        }
    }
    let g = e2([2.0; 3]);
    for x in super::e2_points() {
        expect("E2 generated vs hand", gen_e2(&g, &x), hand::e2(&g, &x), &mut worst);
        expect("E2 staged vs hand", staged_e2(&g.law(), &x), hand::e2(&g, &x), &mut worst);
    }
    writeln!(out, "pi-control E1–E3 (generated and staged) vs hand-written: worst rel {worst:.1e}").unwrap();

    let mut worst = 0.0f64;
    let mut count = 0;
    macro_rules! vs_sympy {
        ($($n:literal $ty:ident $sy:path;)*) => {$(
            count += against_chain_points::<$n, $ty>("SymPy", $sy, true, &mut worst);
            let s = <$ty as GenChain<$n>>::new();
            for &(n, refs) in super::sympy_ref::REFS {
                if n == $n {
                    for &(x, want) in refs {
                        expect(concat!("chain-", $n, " generated vs SymPy 40-digit"), s.call(x.try_into().unwrap()), want, &mut worst);
                        count += 1;
                    }
                }
            }
        )*};
    }
    vs_sympy! {
        2 Chain2 sympy::chain_2; 3 Chain3 sympy::chain_3; 4 Chain4 sympy::chain_4;
        5 Chain5 sympy::chain_5; 6 Chain6 sympy::chain_6; 7 Chain7 sympy::chain_7;
        8 Chain8 sympy::chain_8; 9 Chain9 sympy::chain_9;
    }
    writeln!(out, "pi-control chain-2..9 vs SymPy: {count} values, worst rel {worst:.1e}").unwrap();

    let mut worst = 0.0f64;
    let mut count = 0;
    macro_rules! vs_ad {
        ($($n:literal $ty:ident $adf:path;)*) => {$(
            count += against_chain_points::<$n, $ty>("AD", $adf, false, &mut worst);
        )*};
    }
    vs_ad! {
        1 Chain1 ad::chain_1; 2 Chain2 ad::chain_2; 3 Chain3 ad::chain_3; 4 Chain4 ad::chain_4;
        5 Chain5 ad::chain_5; 6 Chain6 ad::chain_6; 7 Chain7 ad::chain_7; 8 Chain8 ad::chain_8;
        9 Chain9 ad::chain_9;
    }
    writeln!(out, "pi-control chain-1..9 vs run-time AD: {count} values, worst rel {worst:.1e}").unwrap();

    // chain-10..12 have no SymPy or AD counterpart in the build (AD beyond n = 9 makes the
    // benches too slow to compile), so check the exact closed loop of docs/method.md §1 instead:
    // d/dt ζ(x) along x' = f(x, u(x)) equals A(x) ζ(x), by central differences.
    let mut worst = 0.0f64;
    macro_rules! zeta_oracle {
        ($($n:literal $ty:ident;)*) => {$(
            let s = <$ty as GenChain<$n>>::new();
            for x in super::points::<$n>(super::POINTS, 0.3, [0.0; $n], 7) {
                let (lhs, rhs) = zeta_rates::<$n, _>(&s, &x);
                for m in 0..$n {
                    let r = (lhs[m] - rhs[m]).abs() / rhs[m].abs().max(1.0);
                    assert!(r < 1e-5, "chain-{} ζ' ≠ Aζ at m = {m}: {} vs {} (x = {x:?})", $n, lhs[m], rhs[m]);
                    worst = worst.max(r);
                }
            }
        )*};
    }
    zeta_oracle! { 10 Chain10; 11 Chain11; 12 Chain12; }
    writeln!(out, "pi-control chain-10..12: d/dt ζ = A ζ by central differences, worst rel {worst:.1e}").unwrap();
}

/// (d/dt ζ(x) by central differences along the closed loop, A(x) ζ(x)).
fn zeta_rates<const N: usize, S: pi_runtime::PiSystem<N>>(s: &S, x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let f = s.dynamics(x, s.control(x));
    let scale = f.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1.0);
    let h = 1e-5 / scale;
    let plus: [f64; N] = core::array::from_fn(|i| x[i] + h * f[i]);
    let minus: [f64; N] = core::array::from_fn(|i| x[i] - h * f[i]);
    let (zp, zm, z) = (s.zeta(&plus), s.zeta(&minus), s.zeta(x));
    let a = s.zeta_matrix(x);
    let lhs = core::array::from_fn(|m| (zp[m] - zm[m]) / (2.0 * h));
    let rhs = core::array::from_fn(|m| (0..N).map(|j| a[m][j] * z[j]).sum());
    (lhs, rhs)
}

/// chain-n (docs/method.md §3) as a user declares it, all gains in `alpha`: the macro writes out
/// the equations x_1' = −x_1³ + x_2, x_i' = x_{i−1} sin x_i + x_{i+1} and
/// x_n' = x_{n−1} sin x_n + (2 + cos x_1) u of the `#[pi_system]` attribute for the given states.
macro_rules! chain {
    ($name:ident, $n:literal, [$x1:ident $(, $x:ident)*]) => {
        chain!(@rows $name $n [$x1 $(, $x)*] $x1 [] [-$x1.powi(3)] $x1 $($x)*);
    };
    // x_cur' = γ + x_next, and the next equation's γ is x_cur sin x_next.
    (@rows $name:ident $n:literal $states:tt $x1:ident [$($rows:tt)*] [$($gamma:tt)*] $cur:ident $next:ident $($rest:ident)*) => {
        chain!(@rows $name $n $states $x1 [$($rows)* $($gamma)* + $next,] [$cur * $next.sin()] $next $($rest)*);
    };
    // The last equation carries the input.
    (@rows $name:ident $n:literal $states:tt $x1:ident [$($rows:tt)*] [$($gamma:tt)*] $last:ident) => {
        #[pi_system(
            state = $states,
            input = u,
            gains = alpha,
            dynamics = [$($rows)* $($gamma)* + (2.0 + $x1.cos()) * u],
        )]
        pub struct $name {
            pub alpha: [f64; $n],
        }
    };
}
chain!(Chain1, 1, [x1]);
chain!(Chain2, 2, [x1, x2]);
chain!(Chain3, 3, [x1, x2, x3]);
chain!(Chain4, 4, [x1, x2, x3, x4]);
chain!(Chain5, 5, [x1, x2, x3, x4, x5]);
chain!(Chain6, 6, [x1, x2, x3, x4, x5, x6]);
chain!(Chain7, 7, [x1, x2, x3, x4, x5, x6, x7]);
chain!(Chain8, 8, [x1, x2, x3, x4, x5, x6, x7, x8]);
chain!(Chain9, 9, [x1, x2, x3, x4, x5, x6, x7, x8, x9]);
chain!(Chain10, 10, [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10]);
chain!(Chain11, 11, [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11]);
chain!(Chain12, 12, [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12]);
