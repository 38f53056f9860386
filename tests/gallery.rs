//! One test per gallery example: runs the example's own system, parameters and initial
//! states (`pi_control::gallery::<example>`, what the example prints), over a shorter horizon where that suffices, and
//! asserts convergence to the equilibrium with the tolerance stated in each test.

use pi_control::gallery::{self, dc_motor, exa2, maglev, robustness, slotine_tracking, track_arm, track_maglev};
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
    gallery::plot_runs(&path, "gallery smoke title", &["x1", "x2", "x3"], &runs, 1.0).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("gallery smoke title"));
    assert!(svg.matches("<polyline").count() >= 4 * runs.len(), "one curve per run in each of 4 panels");
    assert!(svg.contains("<text"));
}

#[test]
fn gallery_figures_carry_units_and_the_sweep_shows_all_of_it_with_its_legend_clear() {
    use pi_runtime::plot::Legend;
    // The sweep's figure covers the whole SWEEP_DURATION the table reports (not a cut-off
    // first part), whatever the runs' length, with the legend in a column right of the
    // panels (never over a curve).
    assert_eq!(dc_motor::SWEEP_DURATION, 25.0);
    let sweep = dc_motor::sweep(0.5);
    let x_star = dc_motor::system(dc_motor::ALPHA).equilibrium();
    let fig = dc_motor::sweep_figure(&sweep, x_star);
    assert_eq!(fig.time_range, Some((0.0, dc_motor::SWEEP_DURATION)));
    assert_eq!(fig.legend, Legend::Right);
    let svg = fig.to_svg().unwrap();
    let labels = ["x1: arm angle (rad)", "x2: angular velocity (rad/s)", "x3: motor current (A)", "time (s)", "alpha = 2"];
    for label in labels {
        assert!(svg.contains(label), "{label}");
    }
    assert!(svg.matches("<polyline").count() >= 4 * sweep.len(), "one curve per run in each of 4 panels");
    // The unit-less helper labels what it cannot know as model units, still with time in s.
    let runs = exa2::runs(0.5);
    let path = std::env::temp_dir().join(format!("pi-control-gallery-units-{}.svg", std::process::id()));
    gallery::plot_runs(&path, "units", &["x1", "x2", "x3"], &runs, 0.5).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    for label in ["x1 (model units)", "u: input (model units)", "time (s)"] {
        assert!(svg.contains(label), "{label}");
    }
    // E2's states are in SI units where the model has them.
    let axes = gallery::maglev_axes().map(|a| a.label());
    assert_eq!(axes[0], "x1: ball position (m)");
    assert_eq!(axes[1], "x2: ball momentum (kg m/s)");
}

#[test]
fn gallery_track_maglev_follows_the_profile() {
    // 12 s: the statistics window starts at 10 s and the transient envelope decreases, so its
    // maximum over [10, 12] is the one over [10, 20] the example prints.
    use pi_runtime::reference::Reference;
    let runs = track_maglev::runs(12.0);
    assert_eq!(runs.len(), 4);
    for r in &runs {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        // the model's domain: λ = 2√x3 needs x3 > 0; the profile keeps x3_d near 117.72
        assert!(
            track_maglev::min_flux(r) > 50.0,
            "{}: min x3 = {}",
            r.label,
            track_maglev::min_flux(r)
        );
    }
    // ζ' = A(x)ζ along the continuous-input runs: finite-difference noise only (≈ 1e-12, the
    // residual of tracking_zeta_residual is relative to 1 + |ζ'| + |Aζ|); 1e-9 is far above it
    // and far below what a missing reference term leaves (|r_k| ~ 1e-2 and more).
    for r in &runs[..3] {
        assert!(r.identity_residual < 1e-9, "{}: {:e}", r.label, r.identity_residual);
    }
    let bounds = [
        // α = 2: a triple pole at −1, ζ ~ t²e^{−t}ζ(0); at t = 10 that is ≈ 5e-3·|ζ(0)| (ζ(0) ≈ 0.1
        // from x*, ≈ 1 from (0.1, 0, 100) where ζ_3 carries the flux deficit): 1e-3 and 1e-2.
        1e-3,
        1e-2,
        // α = 6: poles at −3, t²e^{−3t} ≈ 1e-11 at t = 10: 1e-9.
        1e-9,
        // 1 kHz hold: the held input lags the law by up to one period T_s = 1e-3 while the
        // reference still moves at |r'| ≤ 0.1 (the sine), an error of order T_s·|r'| = 1e-4
        // (measured 1.2e-4); bound 5e-4, the firmware's.
        5e-4,
    ];
    for (r, bound) in runs.iter().zip(bounds) {
        let error = r.summary.max_abs_error();
        assert!(error < bound, "{}: {error:e}", r.label);
    }
    assert!(runs[3].summary.max_abs_error() > runs[2].summary.max_abs_error());
    // The desired trajectory: reference_state has ζ = 0 and x3_d = 2 c_c m_b (g + r'').
    let sys = track_maglev::system([2.0; 3]);
    for t in [0.0, 3.0, 4.0, 7.5] {
        let r = track_maglev::reference().at(t);
        let x_d = sys.reference_state(&r);
        let z = sys.tracking_zeta(&x_d, &r);
        assert!(z.iter().all(|v| v.abs() < 1e-12), "t = {t}: zeta = {z:?}");
        let x3 = 2.0 * sys.c_c * sys.m_b * (sys.g + r[2]);
        assert!((x_d[2] - x3).abs() < 1e-12 * x3, "t = {t}: {} vs {x3}", x_d[2]);
    }
}

#[test]
fn gallery_track_arm_follows_the_move_and_back() {
    let runs = track_arm::runs(8.0);
    assert_eq!(runs.len(), 3);
    for r in &runs {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
    }
    // ζ' = A(x)ζ: the stencil's rounding is ≈ 3ε·1024·|ζ's terms|/max(1, ‖(x, r)‖) times the
    // closed-loop speed ‖(x', r')‖, which reaches ~1e2 during the moves (the current x3 slews to
    // θ_a ≈ 35 in about a second): ≈ 1e-10 (measured 1.4e-10). 1e-8 allows speeds up to ~1e4.
    for r in &runs[..2] {
        assert!(r.identity_residual < 1e-8, "{}: {:e}", r.label, r.identity_residual);
    }
    // From rest on the reference, ζ(0) = 0 and ζ stays at rounding level: 1e-12 rad over the
    // whole run (measured 8e-15 during the moves).
    let from_rest = &runs[0];
    assert!(track_arm::max_error_during_moves(from_rest) < 1e-12);
    assert!(from_rest.summary.max_abs_error() < 1e-12);
    // From x1 = 0.3: a triple pole at −5, ζ ~ t²e^{−5t}·O(ζ(0)) ≈ 3e-14·O(1) at t = 7:
    // below 1e-10; the 1e-6 tube is entered before the second move starts (4 s).
    let offset = &runs[1];
    assert!(
        offset.summary.max_abs_error() < 1e-10,
        "{:e}",
        offset.summary.max_abs_error()
    );
    assert!(offset.summary.tube_entry_time().unwrap() < 4.0);
    // 1 kHz hold on the stiff plant (h·θ_d = 3.1 per period, so the held input is far from the
    // law it samples): the move is followed to 0.1 rad (measured 8.2e-2) and the error decays
    // after it, below 5e-3 after 7 s (measured 1.4e-3).
    let held = &runs[2];
    assert!(track_arm::max_error_during_moves(held) < 0.1);
    assert!(
        held.summary.max_abs_error() < 5e-3,
        "{:e}",
        held.summary.max_abs_error()
    );
    // The move itself: the arm reaches π/2 and comes back (the reference is exact there).
    let at = |t: f64| from_rest.trajectory.samples.iter().find(|s| s.t >= t).unwrap().x[0];
    assert!((at(3.0) - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!(at(7.0).abs() < 1e-12);
}

#[test]
fn gallery_slotine_tracking_error_is_order_one_over_alpha1() {
    use slotine_tracking::{law_by_hand, PrintedLaw, A1_SWEEP, THETA};
    // The paper's window [10, 20] needs the full 20 s.
    let sweep = slotine_tracking::sweep(20.0);
    for (r, a1) in sweep.iter().zip(A1_SWEEP) {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        // Φ' = −(α/2)Φ pointwise along the run: finite-difference noise (measured ≤ 6e-11).
        assert!(r.identity_residual < 1e-8, "{}: {:e}", r.label, r.identity_residual);
        // O(1/α1): on Φ = 0, e1' = −(α1 + θ_a)e1 − (x1² − α2 x2), so (α1 + θ_a)·max|e1| is about
        // max|x1² − α2 x2| ≈ 1 (measured 1.19, 0.97, 0.96; α1 = 10 is not yet quasi-static).
        let scaled = slotine_tracking::scaled_error(r, a1);
        assert!((0.8..1.3).contains(&scaled), "alpha1 = {a1}: {scaled}");
        // The generated law against docs/examples.md's closed form, at the recorded samples.
        let sys = slotine_tracking::system(THETA, a1);
        for s in r.trajectory.samples.iter().step_by(50) {
            let (got, want) = (
                pi_runtime::Tracker::track(&sys, &s.x, &s.r),
                law_by_hand(&sys, &s.x, &s.r),
            );
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "t = {}: {got} vs {want}",
                s.t
            );
        }
    }
    // docs/examples.md: max|e1| on [10, 20] is 0.005 at α1 = 200 (measured 4.8e-3).
    assert!(
        sweep[2].summary.max_abs_error() < 6e-3,
        "{:e}",
        sweep[2].summary.max_abs_error()
    );
    assert!(sweep[0].summary.max_abs_error() > sweep[1].summary.max_abs_error());
    assert!(sweep[1].summary.max_abs_error() > sweep[2].summary.max_abs_error());

    // The printed law is the regulation law (`control`, r = 0), and it does not track: x1 → 0,
    // so |e1| reaches |sin t| ≈ 1 in [10, 20]; the Φ' check flags it (residual O(1)).
    let printed = slotine_tracking::printed(20.0);
    for (r, a1) in printed.iter().zip(A1_SWEEP) {
        assert!(r.error.is_none());
        assert!(
            r.summary.max_abs_error() > 0.9,
            "{}: {:e}",
            r.label,
            r.summary.max_abs_error()
        );
        assert!(r.identity_residual > 0.1, "{}: {:e}", r.label, r.identity_residual);
        let sys = slotine_tracking::system(THETA, a1);
        for s in r.trajectory.samples.iter().step_by(200) {
            let (law, control) = (
                pi_runtime::Tracker::track(&PrintedLaw(sys), &s.x, &s.r),
                sys.control(&s.x),
            );
            assert!(
                (law - control).abs() <= 1e-12 * (1.0 + control.abs()),
                "{law} vs {control}"
            );
        }
    }

    // Robustness: the controllers built with θ = 0 and θ = (−2, −3, −4, −6) keep the loop bounded
    // but do not reach the nominal accuracy: the θ_a mismatch enters L_fΦ multiplied by α1, so
    // Φ settles at O(α1·Δθ_a/α) and e1 at O(Δθ_a/α) whatever α1 (measured 0.25 to 0.68).
    let robust = slotine_tracking::robustness(20.0);
    assert_eq!(robust.len(), 6);
    for r in &robust {
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        let e = r.summary.max_abs_error();
        assert!(
            e < 1.0 && e > 10.0 * sweep[2].summary.max_abs_error(),
            "{}: {e:e}",
            r.label
        );
    }
}
