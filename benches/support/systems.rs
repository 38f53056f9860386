//! The systems of the benchmarks, defined with `#[pi_system]` exactly as a user would: E1–E3
//! (docs/examples.md, from `pi_control::paper`) and chain-n (docs/method.md §3) for n = 1..12, written out (an attribute
//! cannot be produced by a loop; `pi_codegen::chain_family` builds the same declaration as tokens for the
//! derivation benchmark).  `check` verifies the generated laws against every alternative.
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

pub fn e1(alpha: [f64; 3]) -> (E1, hand::E1) {
    (E1 { alpha }, hand::E1 { alpha })
}
pub fn e2(alpha: [f64; 3]) -> (E2, hand::E2) {
    let (m_b, g, r_c, c_c) = super::E2_PARAMS;
    (E2 { m_b, g, r_c, c_c, alpha }, hand::E2 { m_b, g, r_c, c_c, alpha })
}
pub fn e3(alpha: [f64; 3]) -> (E3, hand::E3) {
    let (theta_a, theta_b, theta_c, theta_d) = super::E3_PARAMS;
    (
        E3 { theta_a, theta_b, theta_c, theta_d, alpha },
        hand::E3 { theta_a, theta_b, theta_c, theta_d, alpha },
    )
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

/// Generated code vs hand-written (E1–E3), SymPy (chain 2..9) and run-time AD (chain 1..12).
pub fn check(out: &mut String) {
    use super::sympy;
    let mut worst = 0.0f64;
    for alpha in [super::E1_ALPHA, [2.0; 3], [1.0, 3.0, 5.0]] {
        let (g, h) = e1(alpha);
        for x in super::e1_points() {
            expect("E1 generated vs hand", gen_e1(&g, &x), h.control(&x), &mut worst);
            expect("E1 staged vs hand", staged_e1(&g.law(), &x), h.control(&x), &mut worst);
        }
        let (g, h) = e3(alpha);
        for x in super::e3_points() {
            expect("E3 generated vs hand", gen_e3(&g, &x), h.control(&x), &mut worst);
            expect("E3 staged vs hand", staged_e3(&g.law(), &x), h.control(&x), &mut worst);
        }
    }
    let (g, h) = e2([2.0; 3]);
    for x in super::e2_points() {
        expect("E2 generated vs hand", gen_e2(&g, &x), h.control(&x), &mut worst);
        expect("E2 staged vs hand", staged_e2(&g.law(), &x), h.control(&x), &mut worst);
    }
    writeln!(out, "pi-control E1–E3 (generated and staged) vs hand-written: worst rel {worst:.1e}").unwrap();

    let mut worst = 0.0f64;
    let mut count = 0;
    macro_rules! vs_sympy {
        ($($n:literal $ty:ident $sy:path;)*) => {$(
            let s = <$ty as GenChain<$n>>::new();
            for x in super::chain_points::<$n>() {
                expect(concat!("chain-", $n, " generated vs SymPy"), s.call(&x), $sy(&x), &mut worst);
                expect(concat!("chain-", $n, " staged vs SymPy"), <$ty as GenChain<$n>>::call_law(&s.law(), &x), $sy(&x), &mut worst);
                count += 2;
            }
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
            let s = <$ty as GenChain<$n>>::new();
            let pts = super::chain_points::<$n>();
            for x in pts.iter() {
                let want = $adf(x);
                expect(concat!("chain-", $n, " generated vs AD"), s.call(x), want, &mut worst);
                count += 1;
            }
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


#[pi_system(
    state = [x1],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain1 {
    pub alpha: [f64; 1],
}

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain2 {
    pub alpha: [f64; 2],
}

#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain3 {
    pub alpha: [f64; 3],
}

#[pi_system(
    state = [x1, x2, x3, x4],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain4 {
    pub alpha: [f64; 4],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain5 {
    pub alpha: [f64; 5],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + x6,
        x5 * x6.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain6 {
    pub alpha: [f64; 6],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + x6,
        x5 * x6.sin() + x7,
        x6 * x7.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain7 {
    pub alpha: [f64; 7],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7, x8],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + x6,
        x5 * x6.sin() + x7,
        x6 * x7.sin() + x8,
        x7 * x8.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain8 {
    pub alpha: [f64; 8],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7, x8, x9],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + x6,
        x5 * x6.sin() + x7,
        x6 * x7.sin() + x8,
        x7 * x8.sin() + x9,
        x8 * x9.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain9 {
    pub alpha: [f64; 9],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + x6,
        x5 * x6.sin() + x7,
        x6 * x7.sin() + x8,
        x7 * x8.sin() + x9,
        x8 * x9.sin() + x10,
        x9 * x10.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain10 {
    pub alpha: [f64; 10],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + x6,
        x5 * x6.sin() + x7,
        x6 * x7.sin() + x8,
        x7 * x8.sin() + x9,
        x8 * x9.sin() + x10,
        x9 * x10.sin() + x11,
        x10 * x11.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain11 {
    pub alpha: [f64; 11],
}

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12],
    input = u,
    gains = alpha,
    dynamics = [
        -x1.powi(3) + x2,
        x1 * x2.sin() + x3,
        x2 * x3.sin() + x4,
        x3 * x4.sin() + x5,
        x4 * x5.sin() + x6,
        x5 * x6.sin() + x7,
        x6 * x7.sin() + x8,
        x7 * x8.sin() + x9,
        x8 * x9.sin() + x10,
        x9 * x10.sin() + x11,
        x10 * x11.sin() + x12,
        x11 * x12.sin() + (2.0 + x1.cos()) * u,
    ],
)]
pub struct Chain12 {
    pub alpha: [f64; 12],
}
