//! E1 (paper example "exa2"): x1' = −x1³ + x2, x2' = x3, x3' = u, with α = (12, 12, 4),
//! from several initial states. Prints a table and the certificate, writes
//! `target/plots/exa2.svg`.
//!
//! `cargo run --release --example exa2`

use pi_runtime::check::{certify, CertifyOptions};
use pi_runtime::simulate::Simulation;

use pi_control::gallery;
use pi_control::gallery::exa2::{TOL, runs, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(15.0);
    println!("E1 (exa2), alpha = {:?}, RK4 dt = 1e-3, 15 s\n", sys.alpha);
    print!("{}", gallery::runs_table(&runs, &sys.equilibrium(), TOL));
    let cert = certify(
        &sys,
        &CertifyOptions::new([-2.0; 3], [2.0; 3])
            .grid(3)
            .simulation(Simulation::new().dt(1e-3).duration(15.0)),
    );
    println!("\n{cert}");
    let path = gallery::plot_path("exa2");
    let axes = gallery::model_axes(&["x1", "x2", "x3"]);
    gallery::state_figure("E1 (exa2): alpha = (12, 12, 4)", &axes, gallery::input_axis(), &runs, 5.0).write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
