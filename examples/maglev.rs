//! E2, magnetic levitation with the paper's parameters (m_b = 3, g = 9.81, R_c = 10, c_c = 2,
//! all α = 2): RK4 at dt = 1e-4 from several initial states, the time until
//! ‖x − x*‖ ≤ 1e-6·(1 + ‖x*‖), the peak |u|, and the stability certificate. Writes
//! `target/plots/maglev.svg`.
//!
//! `cargo run --release --example maglev`

use pi_runtime::check::{certify, CertifyOptions};
use pi_runtime::simulate::Simulation;

use pi_control::gallery;
use pi_control::gallery::maglev::{DT, TOL, runs, system};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sys = system();
    let runs = runs(30.0);
    println!(
        "E2 (magnetic levitation), paper parameters, alpha = {:?}, RK4 dt = {DT:e}, 30 s",
        sys.alpha
    );
    println!("x* = {}\n", gallery::vec_str(&sys.equilibrium()));
    print!("{}", gallery::runs_table(&runs, &sys.equilibrium(), TOL));
    let cert = certify(
        &sys,
        &CertifyOptions::new([-0.3, -1.0, 60.0], [0.3, 1.0, 150.0])
            .grid(3)
            .simulation(Simulation::new().dt(1e-3).duration(30.0)),
    );
    println!("\n{cert}");
    let path = gallery::plot_path("maglev");
    gallery::state_figure(
        "E2: magnetic levitation, paper parameters, alpha = 2",
        &gallery::maglev_axes(),
        gallery::input_axis(),
        &runs,
        20.0,
    )
    .write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
