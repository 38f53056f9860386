//! What `examples/forwarding.rs` runs and checks (its systems, starts, runs and helpers); the example
//! prints and plots them, the tests assert what it claims.

use std::prelude::rust_2021::*;

use pi_runtime::check::{certify, design, Certify, CertifyOptions, DampingCertificate};
use pi_runtime::integrate::Integrator;
use pi_runtime::simulate::Simulation;
use pi_runtime::{ControlError, Controller, DampedSystem, Plant};

use crate::gallery;

pub use crate::paper::Sepulchre;

/// Integration step (RK4, u at every stage).
pub const DT: f64 = 1e-3;
/// Settling tolerance: ‖x − x*‖ ≤ TOL.
pub const TOL: f64 = 1e-6;

/// The eigenvalues (−3 ± √5)/2 of FF2's closed loop at the origin.
pub fn ff2_eigenvalues() -> [f64; 2] {
    [(-3.0 - 5f64.sqrt()) / 2.0, (-3.0 + 5f64.sqrt()) / 2.0]
}

/// FF3 under the paper's printed law (f10), with the paper's S2 as its storage.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ff3Printed;

impl Ff3Printed {
    fn w(x: &[f64; 3]) -> f64 {
        x[1] + x[2] + x[2].powi(3) / 3.0
    }
}

impl Plant<3> for Ff3Printed {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        [x[1] + x[2] * x[2] + x[1] * u, x[2] - x[2] * x[2] * u, u]
    }
}

impl Controller<3> for Ff3Printed {
    fn control(&self, x: &[f64; 3]) -> f64 {
        -x[2] - Self::w(x) * (1.0 + x[2] * x[2])
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        Ok(self.control(x))
    }
}

impl DampedSystem<3> for Ff3Printed {
    /// The paper's S2 = ½x3² + ½(x2 + x3 + x3³/3)².
    fn storage(&self, x: &[f64; 3]) -> f64 {
        0.5 * x[2] * x[2] + 0.5 * Self::w(x).powi(2)
    }
    /// S2' along the closed loop, by hand: with W = x2 + x3 + x3³/3, W' = x2' + (1 + x3²)x3' =
    /// x3 + u, so S2' = x3·u + W(x3 + u) = −x3² − x3W − W² − W·x3³ − W²x3² (the certificate checks
    /// this against finite differences of S2 along the flow).
    fn storage_rate(&self, x: &[f64; 3]) -> f64 {
        let (x3, w) = (x[2], Self::w(x));
        -x3 * x3 - x3 * w - w * w - w * x3.powi(3) - w * w * x3 * x3
    }
}

impl Certify<3> for Ff3Printed {
    type Certificate = DampingCertificate<3>;
    fn certificate<C, I>(&self, controller: &C, options: &CertifyOptions<3, I>) -> DampingCertificate<3>
    where
        C: Controller<3> + ?Sized,
        I: Integrator,
    {
        design::damping(self, controller, options)
    }
}

/// FF2's certificate over (−1, −1)..(1, 1).
pub fn ff2_certificate() -> DampingCertificate<2> {
    certify(&Sepulchre {}, &CertifyOptions::new([-1.0; 2], [1.0; 2]))
}

/// FF3's certificate over (−2, −2, −2)..(2, 2, 2), a box that reaches x3² > 3; the equilibrium
/// search starts at the origin. The sweep is 40 s (the line of equilibria gives no rate to
/// choose a duration from).
pub fn ff3_certificate() -> DampingCertificate<3> {
    let options = CertifyOptions::new([-2.0; 3], [2.0; 3])
        .equilibrium_guess([0.0; 3])
        .simulation(Simulation::new().dt(DT).duration(40.0));
    certify(&Ff3Printed, &options)
}

/// FF2 starts.
pub fn ff2_starts() -> Vec<[f64; 2]> {
    vec![[1.0, 1.0], [-2.0, 0.5], [3.0, -1.0], [0.0, 2.0]]
}

/// FF3 starts.
pub fn ff3_starts() -> Vec<[f64; 3]> {
    vec![[1.0, 0.5, -0.5], [-1.0, 1.0, 1.0], [2.0, -1.0, 0.5], [0.0, 1.0, -1.0]]
}

/// Runs of FF2 (with S along each) and of FF3 under the printed law.
pub fn runs(duration: f64) -> (Vec<gallery::Run<2>>, Vec<gallery::Run<3>>) {
    let sim = Simulation::new().dt(DT).duration(duration);
    let ff2 = gallery::run_each(&sim, &Sepulchre {}, ff2_starts(), [0.0; 2], TOL, 10);
    let ff3 = gallery::run_each(&sim, &Ff3Printed, ff3_starts(), [0.0; 3], TOL, 10);
    (ff2, ff3)
}

/// Whether S never increased along the recorded samples of `run` (up to rounding).
pub fn storage_decreasing<const N: usize>(run: &gallery::Run<N>, storage: impl Fn(&[f64; N]) -> f64) -> bool {
    run.trajectory
        .samples
        .windows(2)
        .all(|w| storage(&w[1].x) <= storage(&w[0].x) * (1.0 + 1e-12) + 1e-300)
}
