//! One test per gallery example: runs the example's own system, parameters and initial
//! states (its module is included as is), over a shorter horizon where that suffices, and
//! asserts convergence to the equilibrium with the tolerance stated in each test.
// Each example brings its own copy of examples/common: that is what the examples compile too.
#![allow(clippy::duplicate_mod)]

#[allow(dead_code)]
#[path = "../examples/exa2.rs"]
mod exa2;

#[allow(dead_code)]
#[path = "../examples/maglev.rs"]
mod maglev;

#[allow(dead_code)]
#[path = "../examples/dc_motor.rs"]
mod dc_motor;

#[allow(dead_code)]
#[path = "../examples/robustness.rs"]
mod robustness;

use pi_runtime::simulate::norm;

#[test]
fn gallery_exa2_converges() {
    // Slowest mode α3/2 = 2 and the largest start (2, −2, 1): ‖x − x*‖ ≤ 1e-6 by t ≈ 8.5 s
    // (the example prints 8.43); 10 s leaves margin.
    let x_star = exa2::system().equilibrium();
    assert_eq!(x_star, [0.0; 3]);
    let runs = exa2::runs(10.0);
    assert_eq!(runs.len(), 9);
    for r in &runs {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(
            r.final_distance <= exa2::TOL,
            "{}: |x(T) - x*| = {:e}",
            r.label,
            r.final_distance
        );
        assert!(r.settling_time.is_some());
    }
}

#[test]
fn gallery_maglev_converges() {
    // All α = 2: a triple eigenvalue −1 (Jordan block), so convergence is like t²e^{−t};
    // ‖x − x*‖ ≤ 1e-6·(1 + ‖x*‖) ≈ 1.2e-4 takes up to 18 s from these starts (example: 17.98).
    let sys = maglev::system();
    let x_star = sys.equilibrium();
    assert!((x_star[2] - 2.0 * 2.0 * 3.0 * 9.81).abs() < 1e-12);
    let runs = maglev::runs(20.0);
    assert!(runs.len() >= 4);
    let radius = maglev::TOL * (1.0 + norm(&x_star));
    for r in &runs {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(
            r.final_distance <= radius,
            "{}: |x(T) - x*| = {:e} > {radius:e}",
            r.label,
            r.final_distance
        );
        // u(x*) = m_b g-balancing input 54.249..., never below it in magnitude
        assert!(r.peak_abs_u >= 54.0);
    }
}

#[test]
fn gallery_dc_motor_converges() {
    // α = 10: eigenvalue −5 (triple); ‖x‖ ≤ 1e-6 by t ≈ 5 s from the largest start.
    let runs = dc_motor::runs(6.0);
    for r in &runs {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(
            r.final_distance <= dc_motor::TOL,
            "{}: |x(T)| = {:e}",
            r.label,
            r.final_distance
        );
    }
    // The sweep: α ≥ 4 reaches 1e-6 within 15 s (α = 4 needs 12.5 s). α = 2 (triple
    // eigenvalue −1, ~t²e^{−t} with a large coefficient from θ_a) is at 3.6e-2 after 15 s: it
    // is only required to be within 0.1 and behind α = 4.
    let sweep = dc_motor::sweep(15.0);
    assert_eq!(sweep.len(), dc_motor::ALPHA_SWEEP.len());
    for (r, a) in sweep.iter().zip(dc_motor::ALPHA_SWEEP) {
        assert!(r.error.is_none());
        let tol = if a >= 4.0 { dc_motor::TOL } else { 0.1 };
        assert!(r.final_distance <= tol, "alpha = {a}: {:e}", r.final_distance);
    }
    assert!(sweep[0].final_distance > sweep[1].final_distance);
    // larger gains settle faster
    let times: Vec<f64> = sweep[1..].iter().map(|r| r.settling_time.unwrap()).collect();
    assert!(times.windows(2).all(|w| w[1] < w[0]), "{times:?}");
}

#[test]
fn gallery_robustness_reports_what_happens() {
    let cases = robustness::cases(20.0);
    let by = |label: &str| cases.iter().find(|c| c.run.label == label).unwrap();
    let x_star = robustness::plant().equilibrium();
    let radius = robustness::TOL * (1.0 + norm(&x_star));
    // The nominal controller reaches x*.
    assert!(by("nominal").run.final_distance <= radius);
    // m_b ±10 %: the loop settles, at the mismatched law's own equilibrium (offset in x1,
    // exact x3), which the linearisation says is attractive. Tolerance 1e-3 on x1 (20 s
    // leaves ~e^{-0.5·20}-sized remainders of the slowest mode, about 1e-4).
    for label in ["m_b -10%", "m_b +10%"] {
        let c = by(label);
        let (xe, re) = c.predicted.expect("an equilibrium exists");
        assert!(re < 0.0, "{label}: max Re = {re}");
        assert!(xe[0].abs() > 1.0, "{label}: a real offset, x1_eq = {}", xe[0]);
        let last = c.run.trajectory.last().unwrap();
        assert!(
            (last.x[0] - xe[0]).abs() < 1e-3,
            "{label}: x1(T) = {} vs x1_eq = {}",
            last.x[0],
            xe[0]
        );
        assert!(c.run.error.is_none());
    }
    // c_c −30 %: the equilibrium is unstable and the run fails with a typed error (x3 → 0,
    // where λ = 2√x3 vanishes) instead of producing NaNs.
    let c = by("c_c -30%");
    assert!(c.predicted.unwrap().1 > 0.0);
    let e = c.run.error.expect("diverges");
    assert!(e.t < 10.0);
    assert!(c
        .run
        .trajectory
        .samples
        .iter()
        .all(|s| s.x.iter().all(|v| v.is_finite())));
}

#[test]
fn gallery_plots_are_svg_with_text_and_need_no_font_files() {
    // plotters without its `ttf` feature: text goes out as SVG <text> elements laid out with a
    // built-in size estimate, so no font file is read.
    let runs = exa2::runs(1.0);
    let path = std::env::temp_dir().join(format!("pi-control-gallery-{}.svg", std::process::id()));
    exa2::common::plot_runs(&path, "gallery smoke title", &["x1", "x2", "x3"], &runs, 1.0).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("gallery smoke title"));
    assert!(svg.matches("<polyline").count() >= 4 * runs.len(), "one curve per run in each of 4 panels");
    assert!(svg.contains("<text"));
}

#[allow(dead_code)]
#[path = "../examples/w2.rs"]
mod w2;

#[test]
fn gallery_w2_designs_follow_psi_and_w2b_fails_typed_on_its_singular_plane() {
    use pi_runtime::simulate::SimErrorKind;
    use pi_runtime::ControlError;
    // RK4 at dt = 1e-3: Ψ within ~4e-12 of e^{At}Ψ(0) (the example prints it), so 1e-9 leaves
    // margin; every run that is not stopped settles to ‖x‖ ≤ 1e-6 within 20 s (slowest 14.7 s).
    let (a, b, c) = (w2::w2a(), w2::w2b(), w2::w2c());
    for r in &w2::runs("W2a", &a, 20.0) {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(r.final_distance <= w2::TOL, "{}: |x(T)| = {:e}", r.label, r.final_distance);
        assert!(w2::psi_deviation(&a, a.alpha, r) <= 1e-9, "{}", r.label);
    }
    for r in &w2::runs("W2c", &c, 20.0) {
        assert!(r.error.is_none() && r.final_distance <= w2::TOL, "{}: {:?}, {:e}", r.label, r.error, r.final_distance);
    }
    for r in &w2::runs("W2b", &b, 20.0) {
        assert!(w2::psi_deviation(&b, b.alpha, r) <= 1e-9, "{}", r.label);
        match &r.error {
            None => assert!(r.final_distance <= w2::TOL, "{}: |x(T)| = {:e}", r.label, r.final_distance),
            // Only on the singular plane x1 = 0: the start (0, 0.3, −0.2), or the equilibrium's
            // neighbourhood a converging run reaches.
            Some(e) => {
                assert!(matches!(e.kind, SimErrorKind::Control(ControlError::SingularManifoldGain { .. })), "{}: {e}", r.label);
                // (e.x is the state at the start of the failing step: within a step of 1e-9.)
                assert!(e.x[0].abs() <= 2e-9, "{}: stopped off x1 = 0: {e}", r.label);
                assert!(r.x0[0] == 0.0 || pi_runtime::simulate::norm(&e.x) <= w2::TOL, "{}: {e}", r.label);
            }
        }
    }
}
