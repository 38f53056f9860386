//! The adaptive design at run time (docs/method.md §9): the trait `#[pi_system(unknown = [..],
//! adaptation = gamma)]` implements, and its law as a [`Law`] with the estimate θ̂ as its state,
//! so [`Simulation::run`] runs the plant with its true θ and the law from a chosen θ̂(0).
//! [`check::certify`](crate::check::certify) of such a system returns an
//! [`AdaptiveCertificate`](crate::check::AdaptiveCertificate): its form's certificate of the law
//! with the fields' values, and the checks of V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃ along the adaptive law.
//!
//! ```
//! use pi_runtime::pi_system;
//! use pi_runtime::adaptive::{Adaptive, AdaptiveSystem};
//! use pi_runtime::simulate::Simulation;
//!
//! // x1' = x2, x2' = -d·x2 + u with the damping d unknown to the law.
//! #[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [d], adaptation = gamma,
//!             dynamics = [x2, -d * x2 + u])]
//! pub struct Cart { pub d: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }
//!
//! let cart = Cart { d: 0.7, alpha: [2.0, 2.0], gamma: [1.0] };
//! // The plant runs with the true d, the law from the estimate θ̂(0) = 0.
//! let law = Adaptive::new(&cart, [0.0]);
//! let end = Simulation::new().dt(1e-3).duration(20.0).run(&cart, &law, [1.0, 0.0], |_| {})?.last;
//! assert!(end.x[0].abs() < 1e-3);
//! // V = ½Σz² + ½θ̃²/γ never increases (V' = −Σ c_m z_m²).
//! assert!(cart.lyapunov(&end.x, &end.xi, &[]) < cart.lyapunov(&[1.0, 0.0], &[0.0], &[]));
//!
//! // One certify for every design: the form's certificate of the law with the fields' values,
//! // and the adaptive law's checks along its own runs from θ̂(0) = 0.
//! use pi_runtime::check::{certify, CertifyOptions, Verdict};
//! let cert = certify(&cart, &CertifyOptions::new([-1.0, -1.0], [1.0, 1.0]));
//! assert!(cert.known.is_certified() && cert.is_certified(), "{cert}");
//! # Ok::<(), pi_runtime::simulate::SimError<2>>(())
//! ```

use crate::law::Law;
use crate::reference::Reference;
#[allow(unused_imports)]
use crate::simulate::Simulation;
use crate::{ControlError, Plant, Scalar};

/// A plant with an adaptive P&I law: N states, P unknowns, K reference values (0 without a
/// reference; with one, the methods are the tracking law's, which at r = 0 is the regulation
/// law). The estimate `theta` = θ̂ is the law's own state.
pub trait AdaptiveSystem<const N: usize, const P: usize, const K: usize, S = f64>: Plant<N, S> {
    /// The unknowns' true values (the struct's fields), which the plant's dynamics use.
    fn unknowns(&self) -> [S; P];
    /// γ_1..γ_P of Γ = diag(γ).
    fn adaptation_gains(&self) -> [S; P];
    /// u(x, θ̂, r).
    fn control_with(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> S;
    /// u(x, θ̂, r), or why there is none.
    fn try_control_with(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> Result<S, ControlError>;
    /// θ̂' = Γτ(x, θ̂, r).
    fn estimate_rate(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> [S; P];
    /// The error coordinates z_1..z_n (the manifold form: [Φ, 0, …]).
    fn errors(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> [S; N];
    /// V = ½Σz_m² + ½Σ(θ_k − θ̂_k)²/γ_k.
    fn lyapunov(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> S;
    /// Σ c_m z_m², so that V' = −dissipation along the loop.
    fn dissipation(&self, x: &[S; N], theta: &[S; P], r: &[S; K]) -> S;
}

/// The adaptive law as a [`Law`] with θ̂ as its state, for [`Simulation::run`]: the plant runs
/// with its true θ, the law from the chosen θ̂(0), integrated together in the same integrator
/// stages or, under a zero-order hold, with θ̂ stepped once per control period. [`Adaptive::new`]
/// regulates (the law at r ≡ 0); [`Adaptive::tracking`] follows a [`Reference`].
pub struct Adaptive<'a, A: ?Sized, const P: usize, const K: usize, S = f64> {
    system: &'a A,
    estimate: [S; P],
    reference: Option<&'a dyn Reference<K>>,
}

impl<'a, A: ?Sized, const P: usize, const K: usize, S: Scalar> Adaptive<'a, A, P, K, S> {
    /// `system`'s adaptive regulation law from θ̂(0) = `estimate`.
    pub fn new(system: &'a A, estimate: [S; P]) -> Self {
        Adaptive { system, estimate, reference: None }
    }
    /// `system`'s adaptive tracking law from θ̂(0) = `estimate`, following `reference`.
    pub fn tracking(system: &'a A, estimate: [S; P], reference: &'a dyn Reference<K>) -> Self {
        Adaptive { system, estimate, reference: Some(reference) }
    }
}

// One impl per scalar, as for `law::Tracking`: a generic one could overlap the blanket impl of
// `Law` for every `Controller`.
macro_rules! adaptive_law {
    ($($s:ty),*) => {$(
        impl<const N: usize, const P: usize, const K: usize, A> Law<N, $s, $s> for Adaptive<'_, A, P, K, $s>
        where
            A: AdaptiveSystem<N, P, K, $s> + ?Sized,
        {
            type State = [$s; P];
            type Reference = [$s; K];
            #[inline(always)]
            fn initial_state(&self) -> [$s; P] {
                self.estimate
            }
            #[inline(always)]
            fn reference(&self, t: $s) -> [$s; K] {
                match self.reference {
                    Some(r) => crate::scalar::narrow(&r.at(t.widen())),
                    None => [0.0; K],
                }
            }
            #[inline(always)]
            fn try_input(&self, x: &[$s; N], xi: &[$s; P], r: &[$s; K]) -> Result<$s, ControlError> {
                self.system.try_control_with(x, xi, r)
            }
            #[inline(always)]
            fn state_rate(&self, x: &[$s; N], xi: &[$s; P], r: &[$s; K]) -> [$s; P] {
                self.system.estimate_rate(x, xi, r)
            }
        }
    )*};
}
adaptive_law!(f64, f32);
