//! [`CertifyOptions`]: the box a certificate samples and how it simulates from it.

use crate::integrate::{Integrator, Rk4};
use crate::simulate::Simulation;
use crate::Scalar;

/// Options of [`certify`](super::certify) (and the other certificates): the box of initial states and how to
/// simulate from them, in the system's scalar T (f64 by default).
///
/// By default the duration of each run is chosen from the slowest assigned rate
/// σ = min_m α_m/2: long enough for `e^{−σt}` to shrink the largest start distance d₀ below
/// the settling radius r twice over, `t = 2 ln(max(d₀/r, e))/σ` (the factor 2 leaves room for
/// transients: Jordan blocks of equal gains, couplings), capped at 1e5 steps.
/// Setting a [`simulation`](Self::simulation) fixes its duration instead; call
/// [`duration_from_rates`](Self::duration_from_rates) afterwards to keep the choice automatic.
#[derive(Debug, Clone, Copy)]
pub struct CertifyOptions<const N: usize, I = Rk4, T = f64> {
    /// Lower corner of the box of initial states.
    pub(super) lower: [T; N],
    /// Upper corner of the box of initial states.
    pub(super) upper: [T; N],
    /// Which initial states the sweep starts from.
    pub(super) sampling: Sampling,
    /// How each run is simulated.
    pub(super) simulation: Simulation<I, T>,
    /// Whether the run duration is chosen from the rates (see the type's documentation).
    pub(super) auto_duration: bool,
    /// Settling ball `‖x − x*‖ ≤ tolerance · (1 + ‖x*‖)`.
    pub(super) tolerance: f64,
    /// Q of the Lyapunov equation (identity by default).
    pub(super) q: [[f64; N]; N],
    /// Start of the equilibrium search for designs without `equilibrium()` (the box's centre
    /// by default).
    pub(super) equilibrium_guess: Option<[T; N]>,
}

impl<const N: usize, T: Scalar> CertifyOptions<N, Rk4, T> {
    /// [`DEFAULT_STARTS`] starts over `[lower, upper]` (corners in the system's scalar: f64, or
    /// f32 for a `scalar = f32` system) plus the box's corners when there are at most
    /// [`DEFAULT_STARTS`] of them, RK4 with dt = 1e-3 over a duration chosen from the
    /// rates, Q = I, and the settling tolerance `max(1e-6, 1e4 · ε)` (1.2e-3 for f32, whose
    /// rounding alone moves an equilibrium by ~ε times the size of its terms).
    pub fn new(lower: [T; N], upper: [T; N]) -> Self {
        CertifyOptions {
            lower,
            upper,
            sampling: Sampling::Starts(DEFAULT_STARTS),
            simulation: Simulation::<Rk4, T>::default().dt(T::narrow(1e-3)).duration(T::narrow(10.0)),
            auto_duration: true,
            tolerance: if 1e4 * T::EPS > 1e-6 { 1e4 * T::EPS } else { 1e-6 },
            q: core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 })),
            equilibrium_guess: None,
        }
    }

    /// [`CertifyOptions::new`], which takes the corners in any scalar.
    #[deprecated(note = "use `CertifyOptions::new`, which takes the corners in the system's scalar")]
    pub fn over(lower: [T; N], upper: [T; N]) -> Self {
        Self::new(lower, upper)
    }
}

impl<const N: usize, I: Integrator, T: Scalar> CertifyOptions<N, I, T> {
    /// Starts the sweep from `k` states of a low-discrepancy (Halton) design over the box, plus
    /// its 2^N corners when 2^N ≤ k: the cost does not grow with N.
    pub fn starts(mut self, k: usize) -> Self {
        self.sampling = Sampling::Starts(k);
        self
    }
    /// Starts the sweep from a full grid of `k` points per axis instead (`k^N` runs; 1 is the
    /// box's centre).
    pub fn grid(mut self, k: usize) -> Self {
        self.sampling = Sampling::Grid(k);
        self
    }
    /// Sets the simulation used for the sweep, including its duration.
    pub fn simulation<J: Integrator>(self, simulation: Simulation<J, T>) -> CertifyOptions<N, J, T> {
        CertifyOptions {
            lower: self.lower,
            upper: self.upper,
            sampling: self.sampling,
            simulation,
            auto_duration: false,
            tolerance: self.tolerance,
            q: self.q,
            equilibrium_guess: self.equilibrium_guess,
        }
    }
    /// Chooses the run duration from the rates (the default; see the type's documentation).
    pub fn duration_from_rates(mut self) -> Self {
        self.auto_duration = true;
        self
    }
    /// Sets the relative settling tolerance.
    pub fn tolerance(mut self, tol: f64) -> Self {
        self.tolerance = tol;
        self
    }
    /// Sets Q.
    pub fn q(mut self, q: [[f64; N]; N]) -> Self {
        self.q = q;
        self
    }
    /// Sets the start of the equilibrium search.
    pub fn equilibrium_guess(mut self, x: [T; N]) -> Self {
        self.equilibrium_guess = Some(x);
        self
    }

    /// Sweep start number `idx` (0 ≤ idx < [`Self::runs`]).
    pub(super) fn grid_point(&self, idx: usize) -> [T; N] {
        match self.sampling {
            Sampling::Grid(k) => {
                let k = k.max(1);
                let mut rest = idx;
                core::array::from_fn(|i| {
                    let d = rest % k;
                    rest /= k;
                    let (lo, hi) = (self.lower[i].widen(), self.upper[i].widen());
                    T::narrow(if k == 1 { 0.5 * (lo + hi) } else { lo + (hi - lo) * d as f64 / (k - 1) as f64 })
                })
            }
            Sampling::Starts(k) => {
                let corners = corners::<N>(k);
                if idx < corners {
                    core::array::from_fn(|i| if (idx >> i) & 1 == 0 { self.lower[i] } else { self.upper[i] })
                } else {
                    self.halton_point(idx - corners)
                }
            }
        }
    }

    /// Point `idx` of the Halton design over the box (index offset so that no point is the
    /// centre or a corner).
    pub(super) fn halton_point(&self, idx: usize) -> [T; N] {
        let mut prime = 1u64;
        core::array::from_fn(|i| {
            prime = next_prime(prime);
            let u = radical_inverse(idx as u64 + HALTON_OFFSET, prime);
            let (lo, hi) = (self.lower[i].widen(), self.upper[i].widen());
            T::narrow(lo + (hi - lo) * u)
        })
    }

    /// The number of sweep runs: k^N for a grid, k plus the corners for starts.
    pub(super) fn runs(&self) -> usize {
        match self.sampling {
            Sampling::Grid(k) => k.max(1).checked_pow(N as u32).unwrap_or(usize::MAX),
            Sampling::Starts(k) => k + corners::<N>(k),
        }
    }

    /// Points per axis of a full grid.
    pub(super) fn grid_size(&self) -> Option<usize> {
        match self.sampling {
            Sampling::Grid(k) => Some(k.max(1)),
            Sampling::Starts(_) => None,
        }
    }

    /// How many of the starts are the box's corners.
    pub(super) fn corner_count(&self) -> usize {
        match self.sampling {
            Sampling::Grid(_) => 0,
            Sampling::Starts(k) => corners::<N>(k),
        }
    }

    /// The box's widths `upper − lower`, in f64.
    pub(super) fn widths(&self) -> [f64; N] {
        core::array::from_fn(|i| self.upper[i].widen() - self.lower[i].widen())
    }

    /// The box's centre, or the configured guess.
    pub(super) fn guess(&self) -> [T; N] {
        self.equilibrium_guess
            .unwrap_or_else(|| core::array::from_fn(|i| T::narrow(0.5 * (self.lower[i].widen() + self.upper[i].widen()))))
    }
}

/// Sweep starts of the default options.
pub const DEFAULT_STARTS: usize = 16;

/// States of the Halton design at which the identities are checked besides the sweep starts.
pub const IDENTITY_STATES: usize = 32;

/// Index offset of the Halton design: skips its first points, which lie near the centre.
const HALTON_OFFSET: u64 = 11;

/// How the sweep picks its initial states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Sampling {
    /// k Halton states plus the corners when 2^N ≤ k.
    Starts(usize),
    /// k points per axis.
    Grid(usize),
}

/// 2^N when it is at most k, else 0.
fn corners<const N: usize>(k: usize) -> usize {
    if N < usize::BITS as usize && (1usize << N) <= k {
        1usize << N
    } else {
        0
    }
}

/// The smallest prime above p.
fn next_prime(p: u64) -> u64 {
    let mut c = p + 1;
    loop {
        if (2..c).take_while(|d| d * d <= c).all(|d| c % d != 0) {
            return c;
        }
        c += 1;
    }
}

/// The base-b radical inverse of i: its digits mirrored about the point, in [0, 1).
fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut inv, mut f) = (0.0, 1.0 / b as f64);
    while i > 0 {
        inv += (i % b) as f64 * f;
        i /= b;
        f /= b as f64;
    }
    inv
}
