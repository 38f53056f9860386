//! E2, magnetic levitation with the paper's parameters (m_b = 3, g = 9.81, R_c = 10, c_c = 2,
//! all α = 2): RK4 at dt = 1e-4 from several initial states, the time until
//! ‖x − x*‖ ≤ 1e-6·(1 + ‖x*‖), the peak |u|, and the stability certificate. Writes
//! `target/plots/maglev.svg`.
//!
//! `cargo run --release --example maglev`

#[path = "common/mod.rs"]
pub mod common;

use pi_runtime::check::{certify, CertifyOptions};
use pi_runtime::simulate::Simulation;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use pi_control::paper::MagLev;

/// The paper's parameters and gains.
pub fn system() -> MagLev {
    MagLev::paper()
}

/// Ball position, momentum, squared flux linkage (x3 > 0: λ = 2√x3).
pub fn initial_states() -> Vec<[f64; 3]> {
    vec![
        [0.2, 0.0, 117.72],
        [-0.2, 0.5, 100.0],
        [0.1, -1.0, 150.0],
        [0.0, 0.0, 60.0],
        [0.3, 0.3, 130.0],
    ]
}

/// Relative settling tolerance: ‖x − x*‖ ≤ TOL·(1 + ‖x*‖).
pub const TOL: f64 = 1e-6;

/// The integration step of the paper-parameter runs.
pub const DT: f64 = 1e-4;

/// All runs over `duration`.
pub fn runs(duration: f64) -> Vec<common::Run<3>> {
    let sys = system();
    let sim = Simulation::new().dt(DT).duration(duration);
    initial_states()
        .into_iter()
        .map(|x0| common::run(common::short(&x0), &sim, &sys, &sys, x0, sys.equilibrium(), TOL, 20))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(30.0);
    println!(
        "E2 (magnetic levitation), paper parameters, alpha = {:?}, RK4 dt = {DT:e}, 30 s",
        sys.alpha
    );
    println!("x* = {}\n", common::vec_str(&sys.equilibrium()));
    print!("{}", common::runs_table(&runs, &sys.equilibrium(), TOL));
    let cert = certify(
        &sys,
        &CertifyOptions::new([-0.3, -1.0, 60.0], [0.3, 1.0, 150.0])
            .grid(3)
            .simulation(Simulation::new().dt(1e-3).duration(30.0)),
    );
    println!("\n{cert}");
    let path = common::plot_path("maglev");
    common::state_figure(
        "E2: magnetic levitation, paper parameters, alpha = 2",
        &common::maglev_axes(),
        common::input_axis(),
        &runs,
        20.0,
    )
    .write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
