//! E2 (magnetic levitation) with the controller built for wrong plant parameters: m_b and c_c
//! off by ±10 % and ±30 %, the true plant keeping the paper's values. Reports, per case, where
//! the loop ends up (steady-state offset from the true x*), whether it settles, the peak |u|,
//! and any divergence. Writes `target/plots/robustness.svg`.
//!
//! `cargo run --release --example robustness`

#[path = "common/mod.rs"]
mod common;

use pi_runtime::check::closed_loop_eigenvalues;
use pi_runtime::plot::{Axis, Figure, Panel};
use pi_runtime::simulate::{distance, Sample, Simulation};

/// Declared once for the gallery, tests and benchmarks: see `pi_control::paper`.
pub use pi_control::paper::MagLev;

/// The true plant: the paper's parameters.
pub fn plant() -> MagLev {
    MagLev::paper()
}

/// (label, factor on m_b, factor on c_c) used to build each controller.
pub const CASES: [(&str, f64, f64); 9] = [
    ("nominal", 1.0, 1.0),
    ("m_b -30%", 0.7, 1.0),
    ("m_b -10%", 0.9, 1.0),
    ("m_b +10%", 1.1, 1.0),
    ("m_b +30%", 1.3, 1.0),
    ("c_c -30%", 1.0, 0.7),
    ("c_c -10%", 1.0, 0.9),
    ("c_c +10%", 1.0, 1.1),
    ("c_c +30%", 1.0, 1.3),
];

/// Initial state of every case: near x*, with a position and flux error.
pub const X0: [f64; 3] = [0.1, 0.0, 110.0];

/// Relative tolerance of "settled" and of "reaches x*".
pub const TOL: f64 = 1e-6;

/// The controller of case `(m_factor, c_factor)`.
pub fn controller(m_factor: f64, c_factor: f64) -> MagLev {
    let p = plant();
    MagLev {
        m_b: p.m_b * m_factor,
        c_c: p.c_c * c_factor,
        ..p
    }
}

/// The equilibrium of the true plant under a mismatched controller. x1' = 0 and x2' = 0 force
/// x2 = 0 and x3 = 2 c_c m_b g (true values); x3' = 0 is then one equation in x1, affine for
/// this law, solved by the secant method. `None` if it has no finite root.
pub fn mismatched_equilibrium(ctrl: &MagLev) -> Option<[f64; 3]> {
    let p = plant();
    let x3 = 2.0 * p.c_c * p.m_b * p.g;
    let h = |x1: f64| {
        let x = [x1, 0.0, x3];
        ctrl.try_control(&x).ok().map(|u| p.dynamics(&x, u)[2])
    };
    let (mut a, mut b) = (0.0, 1.0);
    let (mut ha, mut hb) = (h(a)?, h(b)?);
    for _ in 0..20 {
        if hb == 0.0 || (b - a).abs() < 1e-14 * (1.0 + b.abs()) {
            break;
        }
        let c = b - hb * (b - a) / (hb - ha);
        if !c.is_finite() {
            return None;
        }
        (a, ha) = (b, hb);
        b = c;
        hb = h(b)?;
    }
    (hb.abs() < 1e-8 * (1.0 + x3)).then_some([b, 0.0, x3])
}

/// What one case did.
pub struct Case {
    /// The run, measured against the true x*.
    pub run: common::Run<3>,
    /// ‖x(T) − x(T − 1)‖: small when the loop has come to rest (wherever that is).
    pub drift_last_second: f64,
    /// x(T) − x*(true).
    pub offset: [f64; 3],
    /// The mismatched loop's own equilibrium, and the largest real part of its linearisation's
    /// eigenvalues (negative: locally attractive).
    pub predicted: Option<([f64; 3], f64)>,
}

/// All cases over `duration` (RK4 dt = 1e-4, u at every stage).
pub fn cases(duration: f64) -> Vec<Case> {
    let p = plant();
    let x_star = p.equilibrium();
    let sim = Simulation::new().dt(1e-4).duration(duration);
    CASES
        .iter()
        .map(|&(label, fm, fc)| {
            let ctrl = controller(fm, fc);
            let run = common::run(label, &sim, &p, &ctrl, X0, x_star, TOL, 20);
            let predicted = mismatched_equilibrium(&ctrl).and_then(|xe| {
                let ev = closed_loop_eigenvalues(&p, &ctrl, &xe).ok()?;
                Some((xe, ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)))
            });
            let s = &run.trajectory.samples;
            let last = s.last().unwrap();
            let before = s.iter().rev().find(|q| q.t <= last.t - 1.0).unwrap_or(&s[0]);
            let drift_last_second = distance(&last.x, &before.x);
            let offset = core::array::from_fn(|i| last.x[i] - x_star[i]);
            Case {
                run,
                drift_last_second,
                offset,
                predicted,
            }
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = plant();
    let x_star = p.equilibrium();
    let duration = 30.0;
    println!("E2 robustness: true plant m_b = 3, c_c = 2; controller built for wrong values.");
    println!(
        "x0 = {}, true x* = {}, RK4 dt = 1e-4, {duration} s\n",
        common::vec_str(&X0),
        common::vec_str(&x_star)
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
        common::table(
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
    let runs: Vec<common::Run<3>> = cases.into_iter().map(|c| c.run).collect();
    let path = common::plot_path("robustness");
    // y ranges fitted to the runs that stay bounded; diverging curves leave through the edge.
    let [a1, a2, a3] = common::maglev_axes();
    let mut fig = Figure::new("E2 with a controller built for wrong m_b or c_c (y clipped to bounded runs)");
    for (i, axis) in [a1, a2, a3, Axis::new("u: input", "model units")].into_iter().enumerate() {
        let value = |s: &Sample<3>| if i < 3 { s.x[i] } else { s.u };
        let bounded = runs.iter().filter(|r| r.error.is_none() && r.final_distance < 100.0);
        let (lo, hi) = bounded
            .flat_map(|r| r.trajectory.samples.iter().map(value))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let pad = 0.1 * (hi - lo).max(1e-9);
        let panel = runs.iter().fold(Panel::new(axis), |p, r| p.curve(common::curve(r, duration, value)));
        fig = fig.panel(panel.range(lo - pad, hi + pad));
    }
    fig.write_svg(&path)?;
    println!("wrote {}", path.display());
    Ok(())
}
