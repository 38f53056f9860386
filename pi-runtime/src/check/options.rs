//! [`CertifyOptions`]: the box a certificate samples and how it simulates from it.

use crate::integrate::{Integrator, Rk4};
use crate::simulate::Simulation;
use crate::Scalar;

/// Options of [`certify`] (and the other certificates): the box of initial states and how to
/// simulate from them, in the system's scalar T (f64 by default).
///
/// By default the duration of each run is chosen from the slowest assigned rate
/// σ = min_m α_m/2: long enough for `e^{−σt}` to shrink the largest start distance d₀ below
/// the settling radius r twice over, `t = 2 ln(max(d₀/r, e))/σ` (the factor 2 leaves room for
/// transients: Jordan blocks of equal gains, couplings), capped at [`MAX_AUTO_STEPS`] steps.
/// Setting a [`simulation`](Self::simulation) fixes its duration instead; call
/// [`duration_from_rates`](Self::duration_from_rates) afterwards to keep the choice automatic.
#[derive(Debug, Clone, Copy)]
pub struct CertifyOptions<const N: usize, I = Rk4, T = f64> {
    /// Lower corner of the box of initial states.
    pub(super) lower: [T; N],
    /// Upper corner of the box of initial states.
    pub(super) upper: [T; N],
    /// Grid points per axis (≥ 1; 1 means the box's centre): grid^N runs.
    pub(super) grid: usize,
    /// How each run is simulated.
    pub(super) simulation: Simulation<I, T>,
    /// Whether the run duration is chosen from the rates (see the type's documentation).
    pub(super) auto_duration: bool,
    /// Settling ball `‖x − x*‖ ≤ tolerance · (1 + ‖x*‖)`.
    pub(super) tolerance: f64,
    /// Accepted relative residual of the closed-loop identity, and the Jacobian accuracy η
    /// assumed for the eigenvalue tolerances: `1e3 · ε^{4/5}` by default (ε the scalar's
    /// machine epsilon; 3.1e-10 for f64, 2.9e-3 for f32), the finite differences' accuracy
    /// with a thousandfold margin.
    pub(super) identity_tolerance: f64,
    /// Q of the Lyapunov equation (identity by default).
    pub(super) q: [[f64; N]; N],
    /// Start of the equilibrium search for designs without `equilibrium()` (the box's centre
    /// by default).
    pub(super) equilibrium_guess: Option<[T; N]>,
}

impl<const N: usize, T: Scalar> CertifyOptions<N, Rk4, T> {
    /// A 3-point-per-axis grid over `[lower, upper]` (corners in the system's scalar: f64, or
    /// f32 for a `scalar = f32` system), RK4 with dt = 1e-3 over a duration chosen from the
    /// rates, Q = I, and the settling tolerance `max(1e-6, 1e4 · ε)` (1.2e-3 for f32, whose
    /// rounding alone moves an equilibrium by ~ε times the size of its terms).
    pub fn new(lower: [T; N], upper: [T; N]) -> Self {
        CertifyOptions {
            lower,
            upper,
            grid: 3,
            simulation: Simulation::<Rk4, T>::default().dt(T::narrow(1e-3)).duration(T::narrow(10.0)),
            auto_duration: true,
            tolerance: if 1e4 * T::EPS > 1e-6 { 1e4 * T::EPS } else { 1e-6 },
            identity_tolerance: 1e3 * libm::pow(T::EPS, 0.8),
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
    /// Sets the grid points per axis.
    pub fn grid(mut self, k: usize) -> Self {
        self.grid = k;
        self
    }
    /// Sets the simulation used for the sweep, including its duration.
    pub fn simulation<J: Integrator>(self, simulation: Simulation<J, T>) -> CertifyOptions<N, J, T> {
        CertifyOptions {
            lower: self.lower,
            upper: self.upper,
            grid: self.grid,
            simulation,
            auto_duration: false,
            tolerance: self.tolerance,
            identity_tolerance: self.identity_tolerance,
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
    /// Sets the accepted identity residual and Jacobian accuracy η.
    pub fn identity_tolerance(mut self, tol: f64) -> Self {
        self.identity_tolerance = tol;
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

    /// Grid point number `idx` (0 ≤ idx < grid^N), first axis fastest.
    pub(super) fn grid_point(&self, mut idx: usize) -> [T; N] {
        let k = self.grid.max(1);
        core::array::from_fn(|i| {
            let d = idx % k;
            idx /= k;
            let (lo, hi) = (self.lower[i].widen(), self.upper[i].widen());
            T::narrow(if k == 1 { 0.5 * (lo + hi) } else { lo + (hi - lo) * d as f64 / (k - 1) as f64 })
        })
    }

    /// grid^N.
    pub(super) fn runs(&self) -> usize {
        self.grid.max(1).checked_pow(N as u32).unwrap_or(usize::MAX)
    }

    /// The box's centre, or the configured guess.
    pub(super) fn guess(&self) -> [T; N] {
        self.equilibrium_guess
            .unwrap_or_else(|| core::array::from_fn(|i| T::narrow(0.5 * (self.lower[i].widen() + self.upper[i].widen()))))
    }
}
