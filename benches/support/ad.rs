//! Run-time AD: Theorem 1's recursion (docs/method.md §1) evaluated at run time with nested
//! forward-mode dual numbers (`num-dual`), generic over the plant and over n.  This is what a
//! Rust user without the macro would write.
//!
//! Each level needs φ_{m−1}(x) and its Lie derivative L_Ω φ_{m−1} = Σ_j ∂φ_{m−1}/∂x_j Ω_j(x).
//! Both come from ONE evaluation of φ_{m−1} at the dual point x + ε Ω(x) (real part = value,
//! ε part = directional derivative).  φ_{m−1} itself contains L_Ω φ_{m−2}, so evaluating it in
//! `Dual<T>` evaluates φ_{m−2} in `Dual<Dual<T>>`, and so on: u(x) of an n-state plant evaluates
//! φ_1 in an (n−1)-fold nested dual.  The nesting depth is a type, so the recursion is spelled
//! with Peano levels (`L0`, `Succ<L>`), which the compiler monomorphises for each n.
use core::marker::PhantomData;
use num_dual::{Dual, DualNum};

use super::systems::{E1, E2, E3};

/// A scalar the plant functions can be evaluated in: f64 or any nesting of `Dual`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// A plant in strict-feedback form, written generically so it can be evaluated in duals.
/// Indices are 0-based: equation i reads x_i' = γ_i + ϑ_i x_{i+1} (i < N−1), x_{N−1}' = γ + λ u.
pub trait StrictFeedback<const N: usize> {
    /// The gains α_1..α_N.
    fn alpha(&self) -> &[f64; N];
    /// γ_i(x).
    fn gamma<T: Scalar>(&self, i: usize, x: &[T; N]) -> T;
    /// ϑ_i(x), i < N−1.
    fn theta<T: Scalar>(&self, i: usize, x: &[T; N]) -> T;
    /// λ(x).
    fn lambda<T: Scalar>(&self, x: &[T; N]) -> T;
}

/// φ_M as a type-level recursion on M.
pub trait Level {
    /// The index m of φ_m this level evaluates.
    const M: usize;
    /// φ_M(x).
    fn phi<S: StrictFeedback<N>, T: Scalar, const N: usize>(sys: &S, x: &[T; N]) -> T;
}

/// φ_0 ≡ 0.
pub struct L0;
/// φ_{M+1}, built from φ_M.
pub struct Succ<P>(PhantomData<P>);

impl Level for L0 {
    const M: usize = 0;
    #[inline]
    fn phi<S: StrictFeedback<N>, T: Scalar, const N: usize>(_: &S, _: &[T; N]) -> T {
        T::zero()
    }
}

impl<P: Level> Level for Succ<P> {
    const M: usize = P::M + 1;
    #[inline]
    fn phi<S: StrictFeedback<N>, T: Scalar, const N: usize>(sys: &S, x: &[T; N]) -> T {
        let m = Self::M - 1; // 0-based index of this level's equation
        let b = b_m::<P, S, T, N>(sys, x);
        -(sys.gamma(m, x) + b) / sys.theta(m, x)
    }
}

/// Ω_j(x) = γ_j + ϑ_j x_{j+1}, j < N−1 (no u).
#[inline]
fn omega<S: StrictFeedback<N>, T: Scalar, const N: usize>(sys: &S, j: usize, x: &[T; N]) -> T {
    sys.gamma(j, x) + sys.theta(j, x) * x[j + 1]
}

/// b_{P::M+1}(x) = (α/2)(x_m − φ_{m−1}) − L_Ω φ_{m−1}, with φ_{m−1} = P.
#[inline]
fn b_m<P: Level, S: StrictFeedback<N>, T: Scalar, const N: usize>(sys: &S, x: &[T; N]) -> T {
    let k = P::M; // φ_k depends on x_0..x_{k-1}; its Lie derivative runs over j < k
    let (phi, lie) = if k == 0 {
        (T::zero(), T::zero())
    } else {
        let xd: [Dual<T>; N] = core::array::from_fn(|j| {
            Dual::new(x[j], if j < k { omega(sys, j, x) } else { T::zero() })
        });
        let d = P::phi::<S, Dual<T>, N>(sys, &xd);
        (d.re, d.eps)
    };
    (x[k] - phi) * (sys.alpha()[k] * 0.5) - lie
}

/// u(x) = −(γ_n + b_n)/λ, with `L` the level of φ_{N−1}.
#[inline]
pub fn control<L: Level, S: StrictFeedback<N>, const N: usize>(sys: &S, x: &[f64; N]) -> f64 {
    assert!(L::M + 1 == N, "level type must be φ_(N-1)");
    let b = b_m::<L, S, f64, N>(sys, x);
    -(sys.gamma(N - 1, x) + b) / sys.lambda(x)
}

/// Level aliases: `Lv<k>` is φ_k.
pub type L1 = Succ<L0>;
pub type L2 = Succ<L1>;
pub type L3 = Succ<L2>;
pub type L4 = Succ<L3>;
pub type L5 = Succ<L4>;
pub type L6 = Succ<L5>;
pub type L7 = Succ<L6>;
pub type L8 = Succ<L7>;
pub type L9 = Succ<L8>;
pub type L10 = Succ<L9>;
pub type L11 = Succ<L10>;

/// chain-n of docs/method.md §3 (all α = 2 unless changed), as a user would type it for AD.
pub struct Chain<const N: usize> {
    pub alpha: [f64; N],
}

impl<const N: usize> Chain<N> {
    pub fn new() -> Self {
        Chain { alpha: [2.0; N] }
    }
}

impl<const N: usize> StrictFeedback<N> for Chain<N> {
    fn alpha(&self) -> &[f64; N] {
        &self.alpha
    }
    #[inline]
    fn gamma<T: Scalar>(&self, i: usize, x: &[T; N]) -> T {
        if i == 0 {
            -x[0].powi(3)
        } else {
            x[i - 1] * x[i].sin()
        }
    }
    #[inline]
    fn theta<T: Scalar>(&self, _: usize, _: &[T; N]) -> T {
        T::one()
    }
    #[inline]
    fn lambda<T: Scalar>(&self, x: &[T; N]) -> T {
        x[0].cos() + 2.0
    }
}

// The paper's E1–E3 (`pi_control::paper`), for cross-checking the hand-written laws (not
// benchmarked).
impl StrictFeedback<3> for E1 {
    fn alpha(&self) -> &[f64; 3] {
        &self.alpha
    }
    fn gamma<T: Scalar>(&self, i: usize, x: &[T; 3]) -> T {
        if i == 0 { -x[0].powi(3) } else { T::zero() }
    }
    fn theta<T: Scalar>(&self, _: usize, _: &[T; 3]) -> T {
        T::one()
    }
    fn lambda<T: Scalar>(&self, _: &[T; 3]) -> T {
        T::one()
    }
}

impl StrictFeedback<3> for E2 {
    fn alpha(&self) -> &[f64; 3] {
        &self.alpha
    }
    fn gamma<T: Scalar>(&self, i: usize, x: &[T; 3]) -> T {
        match i {
            0 => T::zero(),
            1 => T::from(-self.m_b * self.g),
            _ => (-x[0] + 1.0) * x[2] * (-2.0 * self.r_c / self.c_c),
        }
    }
    fn theta<T: Scalar>(&self, i: usize, _: &[T; 3]) -> T {
        T::from(if i == 0 { 1.0 / self.m_b } else { 1.0 / (2.0 * self.c_c) })
    }
    fn lambda<T: Scalar>(&self, x: &[T; 3]) -> T {
        x[2].sqrt() * 2.0
    }
}

impl StrictFeedback<3> for E3 {
    fn alpha(&self) -> &[f64; 3] {
        &self.alpha
    }
    fn gamma<T: Scalar>(&self, i: usize, x: &[T; 3]) -> T {
        match i {
            0 => T::zero(),
            1 => -(x[0].sin() * self.theta_a) - x[1] * self.theta_b,
            _ => -(x[1] * self.theta_c) - x[2] * self.theta_d,
        }
    }
    fn theta<T: Scalar>(&self, _: usize, _: &[T; 3]) -> T {
        T::one()
    }
    fn lambda<T: Scalar>(&self, _: &[T; 3]) -> T {
        T::one()
    }
}

macro_rules! ad_chain {
    ($($n:literal $l:ty => $name:ident;)*) => {$(
        /// Run-time AD u(x) of chain-n, all α = 2 (one non-inlined call, like the others).
        #[inline(never)]
        pub fn $name(x: &[f64; $n]) -> f64 {
            control::<$l, _, $n>(&Chain::<$n> { alpha: [2.0; $n] }, x)
        }
    )*};
}
ad_chain! {
    1 L0 => chain_1; 2 L1 => chain_2; 3 L2 => chain_3; 4 L3 => chain_4; 5 L4 => chain_5;
    6 L5 => chain_6; 7 L6 => chain_7; 8 L7 => chain_8; 9 L8 => chain_9; 10 L9 => chain_10;
    11 L10 => chain_11; 12 L11 => chain_12;
}
