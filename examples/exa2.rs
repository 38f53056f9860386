//! E1 (paper example "exa2"): x1' = −x1³ + x2, x2' = x3, x3' = u, with α = (12, 12, 4),
//! from several initial states. Prints a table and the certificate, writes
//! `target/plots/exa2.svg`.
//!
//! `cargo run --release --example exa2`

#[path = "common/mod.rs"]
pub mod common;

use pi_runtime::check::{certify, CertifyOptions};
use pi_runtime::simulate::Simulation;

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use pi_control::paper::Exa2;

/// The paper's figure gains.
pub fn system() -> Exa2 {
    Exa2::paper()
}

/// The corners of the cube (±1, ±1, ±1) and (2, −2, 1).
pub fn initial_states() -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for s in 0..8 {
        let sign = |b: usize| if s >> b & 1 == 1 { -1.0 } else { 1.0 };
        v.push([sign(0), sign(1), sign(2)]);
    }
    v.push([2.0, -2.0, 1.0]);
    v
}

/// Relative settling tolerance of the table: ‖x − x*‖ ≤ TOL·(1 + ‖x*‖).
pub const TOL: f64 = 1e-6;

/// All runs over `duration` (RK4, dt = 1e-3, u at every stage).
pub fn runs(duration: f64) -> Vec<common::Run<3>> {
    let sys = system();
    let sim = Simulation::new().dt(1e-3).duration(duration);
    initial_states()
        .into_iter()
        .map(|x0| common::run(common::short(&x0), &sim, &sys, &sys, x0, sys.equilibrium(), TOL, 10))
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(15.0);
    println!("E1 (exa2), alpha = {:?}, RK4 dt = 1e-3, 15 s\n", sys.alpha);
    print!("{}", common::runs_table(&runs, &sys.equilibrium(), TOL));
    let cert = certify(
        &sys,
        &CertifyOptions::new([-2.0; 3], [2.0; 3])
            .grid(3)
            .simulation(Simulation::new().dt(1e-3).duration(15.0)),
    );
    println!("\n{cert}");
    let path = common::plot_path("exa2");
    let axes = common::model_axes(&["x1", "x2", "x3"]);
    common::state_figure("E1 (exa2): alpha = (12, 12, 4)", &axes, common::input_axis(), &runs, 5.0).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
