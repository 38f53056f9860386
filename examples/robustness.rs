//! E2 (magnetic levitation) with the controller built for wrong plant parameters: m_b and c_c
//! off by ±10 % and ±30 %, the true plant keeping the paper's values. Reports, per case, where
//! the loop ends up (steady-state offset from the true x*), whether it settles, the peak |u|,
//! and any divergence. Writes `target/plots/robustness.svg`.
//!
//! `cargo run --release --example robustness`

use pi_runtime::plot::{Axis, Figure, Panel};
use pi_runtime::simulate::{distance, Sample};

use pi_control::gallery;
use pi_control::gallery::robustness::{TOL, X0, cases, plant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = plant();
    let x_star = p.equilibrium();
    let duration = 30.0;
    println!("E2 robustness: true plant m_b = 3, c_c = 2; controller built for wrong values.");
    println!(
        "x0 = {}, true x* = {}, RK4 dt = 1e-4, {duration} s\n",
        gallery::vec_str(&X0),
        gallery::vec_str(&x_star)
    );
    let cases = cases(duration);
    let radius = TOL * (1.0 + pi_runtime::simulate::norm(&x_star));
    let rows: Vec<Vec<String>> = cases
        .iter()
        .map(|c| {
            let r = &c.run;
            let verdict = match &r.error {
                Some(e) => format!("DIVERGED at t = {:.2} (see below)", e.t),
                None if r.settling_time.is_some() => "reaches x*".into(),
                None if c.drift_last_second <= radius => "settles with an offset".into(),
                None if r.final_distance > 10.0 * distance(&X0, &x_star) => "DIVERGING (unbounded)".into(),
                None => "still moving at T (slow)".into(),
            };
            let (pred_x1, pred_re) = match c.predicted {
                Some((xe, re)) => (format!("{:+.4}", xe[0]), format!("{re:+.3}")),
                None => ("none".into(), "-".into()),
            };
            vec![
                r.label.clone(),
                pred_x1,
                pred_re,
                format!("{:+.4e}", c.offset[0]),
                format!("{:+.4e}", c.offset[2]),
                format!("{:.2e}", c.drift_last_second),
                format!("{:.4e}", r.peak_abs_u),
                verdict,
            ]
        })
        .collect();
    print!(
        "{}",
        gallery::table(
            &[
                "controller",
                "x1_eq",
                "max Re(eig) at x_eq",
                "x1(T) - x1*",
                "x3(T) - x3*",
                "|x(T)-x(T-1)|",
                "peak |u|",
                "verdict"
            ],
            &rows
        )
    );
    println!("\nx_eq = (x1_eq, 0, 2 c_c m_b g): where the true plant comes to rest under the mismatched law;");
    println!("its linearisation eigenvalues (pi_runtime::check) say whether the loop can settle there.");
    for c in &cases {
        if let Some(e) = &c.run.error {
            println!("{}: {}", c.run.label, e);
        }
    }
    println!(
        "\n(settled means |x(T) - x(T-1)| <= {radius:.2e}; reaching x* means |x - x*| <= {radius:.2e} to the end)"
    );
    let runs: Vec<gallery::Run<3>> = cases.into_iter().map(|c| c.run).collect();
    let path = gallery::plot_path("robustness");
    // y ranges fitted to the runs that stay bounded; diverging curves leave through the edge.
    let [a1, a2, a3] = gallery::maglev_axes();
    let mut fig = Figure::new("E2 with a controller built for wrong m_b or c_c (y clipped to bounded runs)");
    for (i, axis) in [a1, a2, a3, Axis::new("u: input", "model units")].into_iter().enumerate() {
        let value = |s: &Sample<3>| if i < 3 { s.x[i] } else { s.u };
        let bounded = runs.iter().filter(|r| r.error.is_none() && r.final_distance < 100.0);
        let (lo, hi) = bounded
            .flat_map(|r| r.trajectory.samples.iter().map(value))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let pad = 0.1 * (hi - lo).max(1e-9);
        let panel = runs.iter().fold(Panel::new(axis), |p, r| p.curve(gallery::curve(r, duration, value)));
        fig = fig.panel(panel.range(lo - pad, hi + pad));
    }
    fig.write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
