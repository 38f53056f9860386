//! The damping (forwarding) design on two strict-feedforward systems of the paper.
//!
//! **FF2** (Sepulchre's example), derived by `#[pi_system(storage = S, nominal = u0)]`:
//!
//! ```text
//! x1' = x2 − x2²·u,   x2' = u,   S = ½x2² + ½W²,  W = x1 + x2 + x2³/3,   u0 = −x2
//! u = u0 − L_gS = −2x2 − W,      S' = −x2² − (x2 + W)² ≤ 0
//! ```
//!
//! The closed loop is linear in (x2, W): x2' = −2x2 − W, W' = −x2 − W, with eigenvalues
//! (−3 ± √5)/2 ≈ −0.382, −2.618 at the origin, which the certificate recovers from the plant and
//! the generated law by finite differences.
//!
//! **FF3**, the paper's bottom-up design (its law (f10)), written by hand here:
//!
//! ```text
//! x1' = x2 + x3² + x2·u,   x2' = x3 − x3²·u,   x3' = u
//! u = −x3 − (x2 + x3 + x3³/3)(1 + x3²)      (the printed law)
//! ```
//!
//! The printed intermediate step has a typo (x2' = x3 + x3³ − x3²v2 is right), so the law's claim
//! S2' ≤ 0 for S2 = ½x3² + ½(x2 + x3 + x3³/3)² fails once x3² > 3, and x1 is never steered:
//! x2 = x3 = 0 is a whole line of equilibria, and x1 settles at a constant that depends on the
//! start. The damping certificate catches all three: S' > 0 on part of the box, a zero
//! eigenvalue at the equilibrium (marginal), and runs that do not return to x*.
//!
//! `cargo run --release --example forwarding` prints the tables and certificates and writes
//! `target/plots/forwarding.svg`.

#[path = "common/mod.rs"]
pub mod common;

use pi_runtime::check::{certify, design, Certify, CertifyOptions, DampingCertificate};
use pi_runtime::integrate::Integrator;
use pi_runtime::plot::{Axis, Figure, Panel};
use pi_runtime::simulate::Simulation;
use pi_runtime::{ControlError, Controller, DampedSystem, Plant};

pub use pi_control::paper::Sepulchre;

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
pub fn runs(duration: f64) -> (Vec<common::Run<2>>, Vec<common::Run<3>>) {
    let sim = Simulation::new().dt(DT).duration(duration);
    let ff2 = ff2_starts()
        .into_iter()
        .map(|x0| {
            common::run(
                common::short(&x0),
                &sim,
                &Sepulchre {},
                &Sepulchre {},
                x0,
                [0.0; 2],
                TOL,
                10,
            )
        })
        .collect();
    let ff3 = ff3_starts()
        .into_iter()
        .map(|x0| {
            common::run(
                common::short(&x0),
                &sim,
                &Ff3Printed,
                &Ff3Printed,
                x0,
                [0.0; 3],
                TOL,
                10,
            )
        })
        .collect();
    (ff2, ff3)
}

/// Whether S never increased along the recorded samples of `run` (up to rounding).
pub fn storage_decreasing<const N: usize>(run: &common::Run<N>, storage: impl Fn(&[f64; N]) -> f64) -> bool {
    run.trajectory
        .samples
        .windows(2)
        .all(|w| storage(&w[1].x) <= storage(&w[0].x) * (1.0 + 1e-12) + 1e-300)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let duration = 40.0;
    let (ff2, ff3) = runs(duration);
    let sys = Sepulchre {};
    println!("FF2: x1' = x2 - x2^2 u, x2' = u; S = x2^2/2 + W^2/2, W = x1 + x2 + x2^3/3, u0 = -x2; RK4 dt = {DT}, {duration} s\n");
    let rows: Vec<Vec<String>> = ff2
        .iter()
        .map(|r| {
            let last = r.trajectory.last();
            vec![
                common::vec_str(&r.x0),
                format!("{:.3e}", sys.storage(&r.x0)),
                last.map_or("-".into(), |s| format!("{:.2e}", sys.storage(&s.x))),
                if storage_decreasing(r, |x| sys.storage(x)) {
                    "yes".into()
                } else {
                    "NO".into()
                },
                r.settling_time.map_or("not within".into(), |t| format!("{t:.2}")),
            ]
        })
        .collect();
    print!(
        "{}",
        common::table(&["x0", "S(x0)", "S(T)", "S decreasing", "t: |x| <= 1e-6"], &rows)
    );
    let [slow, fast] = ff2_eigenvalues();
    println!("\npredicted eigenvalues at the origin: (-3 - sqrt 5)/2 = {slow:.6}, (-3 + sqrt 5)/2 = {fast:.6}\n");
    print!("{}", ff2_certificate());

    println!("\nFF3 under the paper's printed law (f10): x1 is not steered back\n");
    let rows: Vec<Vec<String>> = ff3
        .iter()
        .map(|r| {
            let last = r.trajectory.last().map_or([f64::NAN; 3], |s| s.x);
            vec![
                common::vec_str(&r.x0),
                common::vec_str(&last),
                if storage_decreasing(r, |x| Ff3Printed.storage(x)) {
                    "yes".into()
                } else {
                    "NO".into()
                },
            ]
        })
        .collect();
    print!("{}", common::table(&["x0", "x(T)", "S2 decreasing"], &rows));
    println!();
    print!("{}", ff3_certificate());

    let t_max = 20.0;
    let path = common::plot_path("forwarding");
    let mut s_panel = Panel::log(Axis::new("FF2: S(x)", "model units"));
    for r in &ff2 {
        s_panel = s_panel.curve(common::curve(r, t_max, |s| sys.storage(&s.x)));
    }
    let mut x1 = Panel::new(Axis::new("FF3 printed law: x1", "model units"));
    for r in &ff3 {
        x1 = x1.curve(common::curve(r, t_max, |s| s.x[0]));
    }
    let mut x23 = Panel::log(Axis::new("FF3 printed law: |(x2, x3)|", "model units"));
    for r in &ff3 {
        x23 = x23.curve(common::curve(r, t_max, |s| s.x[1].hypot(s.x[2])));
    }
    Figure::new("Damping: FF2's storage decreases to 0; FF3's printed law leaves x1 at a constant")
        .time_range(0.0, t_max)
        .size(960, 190)
        .panel(s_panel.floor(1e-20))
        .panel(x1)
        .panel(x23.floor(1e-12))
        .write_svg(&path)?;
    println!("\nwrote {}", path.display());
    Ok(())
}
