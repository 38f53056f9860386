//! Certificates of the generated laws, and the numerics they are built from: one call,
//! [`certify`] (or [`certify_with`] for a separate controller such as the staged law), for
//! every design, dispatched by the [`Certify`] trait that `#[pi_system]` implements; every
//! certificate implements [`Verdict`] (docs/method.md §1, §5–§9).
//!
//! The parts, one file each: linear algebra (eigenvalues, the Lyapunov equation, polynomials,
//! the assignment of computed to assigned eigenvalues), finite differences, the closed-loop
//! linearisation, the equilibrium search, the sweep of closed-loop runs, one file per
//! certificate (Theorem 1, manifold and chain, damping, several inputs, the adaptive design,
//! and the tracking identities), and the table printer.
//!
//! Everything works on fixed-size arrays (no allocation, `no_std`). Derivatives are taken by
//! finite differences: these are *checks* of the generated code, independent of it, not part
//! of the controller. Central differences at steps h and h/2 combined by Richardson
//! extrapolation, `(8(f(x+h/2) − f(x−h/2)) − (f(x+h) − f(x−h))) / (6h)`, have truncation
//! error O(h⁴) and rounding error ≈ 3ε|f|/h (ε = f64 machine epsilon); they balance at
//! h ≈ ε^{1/5} ≈ 7e-4 (relative to `max(1, |x_j|)`), which gives derivatives to about
//! `ε^{4/5} ≈ 3e-13` relative to the problem's scale. The step is rounded to a power of two
//! so that `x ± h` and `x ± h/2` are exact.
//!
//! # f32 systems
//!
//! Every check takes the system in its own scalar (`PiSystem<N, f32>` for a `scalar = f32`
//! design), evaluates the system's functions in that scalar, and computes with the results
//! widened to f64: finite differences, eigenvalues (nalgebra) and the Lyapunov equation are
//! f64. The finite-difference step follows the system's precision, `h ≈ ε^{1/5}` with ε the
//! *system's* machine epsilon (2^{-5} for f32), so an f32 law's derivatives are good to about
//! `ε_f32^{4/5} ≈ 3e-6`, and the tolerances below scale with ε accordingly. The sweep
//! simulates in the system's scalar: it runs the exact f32 law with f32 arithmetic.
//!
//! The eigenvalue functions need nalgebra's real Schur decomposition, which exists for every
//! dimension nalgebra can name at compile time; the bound `Const<N>: Spectrum<N>` says so
//! and holds for any concrete N from 1 to 127.
//!
//! ```
//! use pi_runtime::check::lyapunov;
//! // A = diag(-1, -2), Q = I: P = diag(1/2, 1/4).
//! let p = lyapunov(&[[-1.0, 0.0], [0.0, -2.0]], &[[1.0, 0.0], [0.0, 1.0]]).unwrap();
//! assert!((p[0][0] - 0.5).abs() < 1e-12 && (p[1][1] - 0.25).abs() < 1e-12);
//! assert!(p[0][1].abs() < 1e-12);
//! ```

// NaN must fail range checks, hence `!(a <= b)`; `%` rather than `is_multiple_of` and
// `map_or` rather than `is_none_or` for the crate's rust-version (1.80).
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::manual_is_multiple_of, clippy::unnecessary_map_or)]

mod adaptive;
mod chain;
mod damping;
mod diff;
mod equilibrium;
mod identity;
mod linalg;
mod linearisation;
mod multi_input;
mod options;
mod sweep;
mod table;
mod theorem1;
mod tracking;

use core::fmt;

use crate::integrate::Integrator;
use crate::{ControlError, Controller, Plant, Scalar};

pub use adaptive::AdaptiveCertificate;
pub use chain::{manifold_residual, ChainCertificate};
pub use identity::{Decision, IdentityResidual, MIN_RESOLVED};
pub use damping::{DampingCertificate, StorageAlongRuns};
pub use equilibrium::{find_equilibrium, EquilibriumError};
pub use linalg::{
    characteristic_polynomial, eigenvalues, lyapunov, LyapunovCertificate, MatchedEigenvalue,
    Spectrum,
};
pub use linearisation::{
    closed_loop, closed_loop_eigenvalues, linearize, split_linearisation, ResidualStability, SplitLinearisation,
};
pub use multi_input::{DecouplingAlongRuns, MultiInputCertificate};
pub use options::{CertifyOptions, DEFAULT_STARTS, IDENTITY_STATES};
pub use sweep::{RunRecord, RunVerdict, SweepReport};
pub use theorem1::{zeta_residual, Certificate, Similarity};
pub use tracking::{tracking_manifold_residual, tracking_zeta_residual};

/// What a certificate says: which items failed, and, printed, a table ending in one verdict
/// line (`verdict: CERTIFIED`, or `verdict: NOT certified: …` naming each failed item with its
/// figure). Every certificate implements it.
pub trait Verdict: fmt::Display {
    /// The items that failed; empty when certified.
    fn failures(&self) -> Failures;
    /// Whether every item passed.
    fn is_certified(&self) -> bool {
        self.failures().is_empty()
    }
}

/// A system whose design can be certified: `#[pi_system]` implements it for every design, at
/// the system's scalar, with the design's certificate. [`certify`] and [`certify_with`] call it.
///
/// A hand-written system implements it by calling its design's certificate in [`design`]:
///
/// ```
/// use pi_runtime::check::{design, Certificate, Certify, CertifyOptions};
/// use pi_runtime::integrate::Integrator;
/// use pi_runtime::{ControlError, Controller, PiSystem, Plant};
/// # struct Mine;
/// # impl Plant<1> for Mine { fn dynamics(&self, x: &[f64; 1], u: f64) -> [f64; 1] { [u + 0.0 * x[0]] } }
/// # impl Controller<1> for Mine {
/// #     fn control(&self, x: &[f64; 1]) -> f64 { -x[0] }
/// #     fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> { Ok(-x[0]) }
/// # }
/// # impl PiSystem<1> for Mine {
/// #     fn virtual_controls(&self, _: &[f64; 1]) -> [f64; 1] { [0.0] }
/// #     fn zeta(&self, x: &[f64; 1]) -> [f64; 1] { *x }
/// #     fn storage(&self, x: &[f64; 1]) -> f64 { 0.5 * x[0] * x[0] }
/// #     fn equilibrium(&self) -> [f64; 1] { [0.0] }
/// #     fn zeta_matrix(&self, _: &[f64; 1]) -> [[f64; 1]; 1] { [[-1.0]] }
/// # }
/// impl Certify<1> for Mine {
///     type Certificate = Certificate<1>;
///     fn certificate<C, I>(&self, controller: &C, options: &CertifyOptions<1, I>) -> Certificate<1>
///     where
///         C: Controller<1> + ?Sized,
///         I: Integrator,
///     {
///         design::theorem1(self, controller, options)
///     }
/// }
/// let cert = pi_runtime::check::certify(&Mine, &CertifyOptions::new([-1.0], [1.0]));
/// assert!(cert.is_certified(), "{cert}");
/// ```
pub trait Certify<const N: usize, S: Scalar = f64, U = S>: Plant<N, S, U> {
    /// The design's certificate.
    type Certificate: Verdict;
    /// Certifies `controller` against this system's design: the system supplies the plant and
    /// the design's objects (x*, ζ and A(x), Ψ and A, S and S'), `controller` every
    /// closed-loop quantity (u*, the linearisation, rates along the flow, the sweep).
    fn certificate<C, I>(&self, controller: &C, options: &CertifyOptions<N, I, S>) -> Self::Certificate
    where
        C: Controller<N, S, U> + ?Sized,
        I: Integrator;
}

/// Certifies a system's own law against its design (whatever the design): see [`Certify`] and
/// the certificate types ([`Certificate`] for Theorem 1, [`ChainCertificate`] for the manifold
/// and chain designs, [`DampingCertificate`] for damping, [`MultiInputCertificate`] for several
/// inputs, and for a system with `unknown = [..]` an [`AdaptiveCertificate`] holding its form's
/// certificate of the law with the fields' values and the checks of the adaptive law). An f32 system is evaluated in f32,
/// simulated in f32, and checked in f64.
///
/// ```
/// use pi_runtime::check::{certify, CertifyOptions};
/// use pi_runtime::pi_system;
/// use pi_runtime::simulate::Simulation;
///
/// #[pi_system(state = [x1, x2], input = u, gains = alpha,
///     dynamics = [-x1.powi(3) + x2, (2.0 + x1.cos()) * u])]
/// pub struct Cubic { pub alpha: [f64; 2] }
///
/// let sys = Cubic { alpha: [2.0, 6.0] };
/// let cert = certify(
///     &sys,
///     &CertifyOptions::new([-1.0, -1.0], [1.0, 1.0])
///         .grid(3)
///         .simulation(Simulation::new().dt(1e-3).duration(15.0)),
/// );
/// assert_eq!(cert.equilibrium, [0.0, 0.0]);
/// assert!(cert.zeta.max < 1e-10);                      // ζ' = A(x)ζ holds
/// assert_eq!(cert.expected_eigenvalues, [-3.0, -1.0]); // −α_m/2
/// let ev = cert.eigenvalues.unwrap();
/// assert!((ev[0].re + 3.0).abs() < 1e-8 && (ev[1].re + 1.0).abs() < 1e-8);
/// assert!(cert.lyapunov.unwrap().decay_rate > 0.0);
/// assert_eq!(cert.sweep.converged, 9);
/// assert!(cert.is_certified(), "{cert}");
/// println!("{cert}"); // a table ending with the verdict
/// ```
pub fn certify<const N: usize, S, U, Sys, I>(system: &Sys, options: &CertifyOptions<N, I, S>) -> Sys::Certificate
where
    S: Scalar,
    Sys: Certify<N, S, U> + Controller<N, S, U> + ?Sized,
    I: Integrator,
{
    system.certificate(system, options)
}

/// [`certify`] with the input from a separate `controller`, e.g. the staged law `system.law()`:
/// `system` supplies the plant and the design's objects, and every closed-loop quantity uses
/// `controller`. So the certificate says whether `controller` realises the system's design.
pub fn certify_with<const N: usize, S, U, Sys, C, I>(
    system: &Sys,
    controller: &C,
    options: &CertifyOptions<N, I, S>,
) -> Sys::Certificate
where
    S: Scalar,
    Sys: Certify<N, S, U> + ?Sized,
    C: Controller<N, S, U> + ?Sized,
    I: Integrator,
{
    system.certificate(controller, options)
}

/// The certificate of each design, as a [`Certify`] implementation calls it (the generated
/// ones and hand-written ones alike). Users call [`certify`] or [`certify_with`].
pub mod design {
    pub use super::adaptive::adaptive;
    pub use super::chain::{chain, manifold};
    pub use super::damping::damping;
    pub use super::multi_input::multi_input;
    pub use super::theorem1::theorem1;
}

/// Why a check could not be carried out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CheckError {
    /// An input matrix holds NaN or an infinity.
    NonFinite,
    /// Q is not symmetric (to 1e-12 relative) or not positive definite.
    QNotSymmetricPositiveDefinite,
    /// A is not Hurwitz: the Lyapunov equation has no positive definite solution.
    NotHurwitz,
    /// The computed P does not satisfy the equation to the required accuracy.
    NotConverged {
        /// ‖AᵀP + PA + Q‖_max / (‖Q‖_max + 2‖A‖_max‖P‖_max), max-abs entry norms.
        residual: f64,
    },
    /// nalgebra's eigenvalue iteration did not converge.
    EigenNotConverged,
    /// The controller refused a state the check needed.
    Control(ControlError),
}

impl fmt::Display for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckError::NonFinite => write!(f, "a matrix entry is not finite"),
            CheckError::QNotSymmetricPositiveDefinite => {
                write!(f, "Q is not symmetric positive definite")
            }
            CheckError::NotHurwitz => write!(f, "A is not Hurwitz (no P > 0 solves AᵀP + PA = -Q)"),
            CheckError::NotConverged { residual } => {
                write!(f, "the Lyapunov solution has relative residual {residual:e}")
            }
            CheckError::EigenNotConverged => write!(f, "the eigenvalue iteration did not converge"),
            CheckError::Control(e) => write!(f, "controller failed: {e}"),
        }
    }
}

impl core::error::Error for CheckError {}

impl From<ControlError> for CheckError {
    fn from(e: ControlError) -> Self {
        CheckError::Control(e)
    }
}

/// One item a certificate checks; [`Failures`] holds those that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Item {
    /// x* is not an equilibrium of the closed loop (or the law refuses it).
    Equilibrium,
    /// A gain or rate is not > 0.
    Gains,
    /// The design's closed-loop identity (ζ' = A(x)ζ, Ψ' = AΨ, Φ' = −(α/2)Φ) is violated.
    Identity,
    /// An assigned eigenvalue is not matched within its tolerance.
    AssignedEigenvalues,
    /// A residual (unassigned) eigenvalue is not in the open left half plane.
    ResidualEigenvalues,
    /// No Lyapunov P ≻ 0 (the assigned matrix is not Hurwitz).
    Lyapunov,
    /// The storage function increases somewhere (S' > 0).
    StorageRate,
    /// A sweep run did not converge.
    Sweep,
    /// The decoupling matrix D(x) of a several-input law comes near singular (|det D| small
    /// against its value at x*) in the box or along a run.
    Decoupling,
    /// An adaptive law's estimate θ̂ left the bound V ≤ V(0) gives it.
    EstimateBound,
}

impl Item {
    const ALL: [Item; 10] = [
        Item::Equilibrium,
        Item::Gains,
        Item::Identity,
        Item::AssignedEigenvalues,
        Item::ResidualEigenvalues,
        Item::Lyapunov,
        Item::StorageRate,
        Item::Sweep,
        Item::Decoupling,
        Item::EstimateBound,
    ];
    /// Short name, for the verdict line.
    pub fn name(self) -> &'static str {
        match self {
            Item::Equilibrium => "equilibrium",
            Item::Gains => "gains",
            Item::Identity => "closed-loop identity",
            Item::AssignedEigenvalues => "assigned eigenvalues",
            Item::ResidualEigenvalues => "residual eigenvalues",
            Item::Lyapunov => "Lyapunov P",
            Item::StorageRate => "storage rate S' <= 0",
            Item::Sweep => "sweep",
            Item::Decoupling => "decoupling matrix",
            Item::EstimateBound => "estimate bound",
        }
    }
}

/// The items of a certificate that failed (a set of [`Item`]s); empty means certified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Failures {
    failed: u16,
    inconclusive: u16,
}

impl Failures {
    /// Adds `item` as failed if `failed`.
    pub(crate) fn note(&mut self, item: Item, failed: bool) {
        if failed {
            self.failed |= 1 << item as u16;
        }
    }
    /// Adds `item` as failed or inconclusive, by its decision.
    pub(crate) fn decide(&mut self, item: Item, decision: Decision) {
        match decision {
            Decision::Pass => {}
            Decision::Fail => self.failed |= 1 << item as u16,
            Decision::Inconclusive => self.inconclusive |= 1 << item as u16,
        }
    }
    /// Whether `item` stands in the way of the certificate: it failed or was inconclusive.
    pub fn contains(&self, item: Item) -> bool {
        (self.failed | self.inconclusive) & (1 << item as u16) != 0
    }
    /// Whether `item` was measured to be violated.
    pub fn failed(&self, item: Item) -> bool {
        self.failed & (1 << item as u16) != 0
    }
    /// Whether `item` could not be decided at the resolution of its measurement (and did not fail).
    pub fn inconclusive(&self, item: Item) -> bool {
        !self.failed(item) && self.inconclusive & (1 << item as u16) != 0
    }
    /// Whether nothing failed and nothing was inconclusive.
    pub fn is_empty(&self) -> bool {
        self.failed | self.inconclusive == 0
    }
    /// The items that failed or were inconclusive, in a fixed order.
    pub fn iter(&self) -> impl Iterator<Item = Item> + '_ {
        Item::ALL.into_iter().filter(move |i| self.contains(*i))
    }
}

impl fmt::Display for Failures {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, item) in self.iter().enumerate() {
            if k > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{}", item.name())?;
            if self.inconclusive(item) {
                write!(f, " (inconclusive)")?;
            }
        }
        Ok(())
    }
}
