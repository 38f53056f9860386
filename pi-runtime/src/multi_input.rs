//! Systems with several inputs (docs/method.md §8): the trait `#[pi_system(input = [u1, …],
//! manifold = [Φ_1, …], …)]` implements besides `Plant<N, S, [S; M]>` and
//! `Controller<N, S, [S; M]>`, and what runs with M inputs need: a saturation per input
//! ([`Saturated`]) and the references stacked into the one array a tracker reads ([`Joint`]).
//! Their certificate is [`check::MultiInputCertificate`](crate::check::MultiInputCertificate).

use crate::law::Law;
use crate::reference::Reference;
use crate::{ControlError, Controller, Plant, Scalar};

/// A plant with m inputs and the several-input P&I law: m chains of manifolds, P = ΣR_i in
/// all, with `Ψ' = AΨ` exactly under the law, A = `manifold_matrix()`.
pub trait MultiInputSystem<const N: usize, const M: usize, const P: usize, S = f64>:
    Plant<N, S, [S; M]> + Controller<N, S, [S; M]>
{
    /// The vector relative degree (R_1, …, R_m).
    const RELATIVE_DEGREES: [usize; M];
    /// Every Ψ_(i,k), output by output.
    fn manifolds(&self, x: &[S; N]) -> [S; P];
    /// A of Ψ' = AΨ: block diagonal, −α/2 on the diagonal, 1 above it within each block.
    fn manifold_matrix(&self) -> [[S; P]; P];
    /// D(x): row i is output i, column j input j.
    fn decoupling_matrix(&self, x: &[S; N]) -> [[S; M]; M];
    /// det D(x), as the law computes it.
    fn decoupling_determinant(&self, x: &[S; N]) -> S;
}

/// A law with each input clamped to its own range `[low_j, high_j]`: motor voltages, joint
/// torques. The run's samples show the clamped input, the one the plant receives.
///
/// ```
/// use pi_runtime::multi_input::Saturated;
/// use pi_runtime::simulate::Simulation;
/// use pi_runtime::{ControlError, Controller, Plant};
///
/// // Two decoupled integrators x_j' = u_j under u = −10x, torques limited to ±1 and ±2.
/// struct Pair;
/// impl Plant<2, f64, [f64; 2]> for Pair {
///     fn dynamics(&self, _x: &[f64; 2], u: [f64; 2]) -> [f64; 2] { u }
/// }
/// impl Controller<2, f64, [f64; 2]> for Pair {
///     fn control(&self, x: &[f64; 2]) -> [f64; 2] { [-10.0 * x[0], -10.0 * x[1]] }
///     fn try_control(&self, x: &[f64; 2]) -> Result<[f64; 2], ControlError> { Ok(self.control(x)) }
/// }
/// let law = Saturated::new(&Pair, [(-1.0, 1.0), (-2.0, 2.0)]);
/// let mut peak = [0.0f64; 2];
/// Simulation::new().dt(1e-3).duration(3.0).run(&Pair, &law, [1.0, 1.0], |s| {
///     peak = [peak[0].max(s.u[0].abs()), peak[1].max(s.u[1].abs())];
/// })?;
/// assert_eq!(peak, [1.0, 2.0]);
/// # Ok::<(), pi_runtime::simulate::SimError<2>>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Saturated<'a, L: ?Sized, S, const M: usize> {
    law: &'a L,
    limits: [(S, S); M],
}

impl<'a, L: ?Sized, S: Scalar, const M: usize> Saturated<'a, L, S, M> {
    /// `law` with input j clamped to `[limits[j].0, limits[j].1]` (NaN passes through, so a
    /// non-finite input still ends the run).
    pub fn new(law: &'a L, limits: [(S, S); M]) -> Self {
        Saturated { law, limits }
    }

    fn clamp(&self, u: [S; M]) -> [S; M] {
        core::array::from_fn(|j| {
            let (low, high) = self.limits[j];
            if u[j] < low {
                low
            } else if u[j] > high {
                high
            } else {
                u[j]
            }
        })
    }
}

// One impl per scalar, as for `law::Tracking`: a generic one could overlap the blanket impl of
// `Law` for controllers.
macro_rules! saturated_law {
    ($($s:ty),*) => {$(
        impl<const N: usize, const M: usize, L: Law<N, $s, [$s; M]> + ?Sized> Law<N, $s, [$s; M]> for Saturated<'_, L, $s, M> {
            type State = L::State;
            type Reference = L::Reference;
            fn initial_state(&self) -> L::State {
                self.law.initial_state()
            }
            fn reference(&self, t: $s) -> L::Reference {
                self.law.reference(t)
            }
            fn try_input(&self, x: &[$s; N], xi: &L::State, r: &L::Reference) -> Result<[$s; M], ControlError> {
                self.law.try_input(x, xi, r).map(|u| self.clamp(u))
            }
            fn state_rate(&self, x: &[$s; N], xi: &L::State, r: &L::Reference) -> L::State {
                self.law.state_rate(x, xi, r)
            }
        }
    )*};
}

saturated_law!(f64, f32);

/// L references of K values each, as the one array `[r_1, r_1', …, r_2, …]` of K·L values a
/// several-input tracker reads (`Tracker<N, KL, S, [S; M]>`, reference l's values at
/// `[l·K, (l + 1)·K)`). An entry past K·L is NaN, which ends a run with an error.
///
/// ```
/// use pi_runtime::multi_input::Joint;
/// use pi_runtime::reference::{Constant, Reference, Sine};
/// let (a, b) = (Sine::new(1.0, 2.0, 0.0, 0.0), Constant::new(0.5));
/// let both = Joint::<3, 2>::new([&a, &b]);
/// let r: [f64; 6] = both.at(0.0);
/// assert_eq!(r, [0.0, 2.0, 0.0, 0.5, 0.0, 0.0]);
/// ```
pub struct Joint<'a, const K: usize, const L: usize> {
    parts: [&'a dyn Reference<K>; L],
}

impl<'a, const K: usize, const L: usize> Joint<'a, K, L> {
    /// The references in the order of the system's `reference = [r1, …, rL]`.
    pub fn new(parts: [&'a dyn Reference<K>; L]) -> Self {
        Joint { parts }
    }
}

impl<const K: usize, const L: usize, const KL: usize> Reference<KL> for Joint<'_, K, L> {
    fn at(&self, t: f64) -> [f64; KL] {
        let values: [[f64; K]; L] = core::array::from_fn(|l| self.parts[l].at(t));
        core::array::from_fn(|i| if K > 0 && i / K < L { values[i / K][i % K] } else { f64::NAN })
    }
}
