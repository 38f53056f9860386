//! One test per manifold-mode gallery example (m1, m3, m4, m5, m6): each runs the example's own
//! system, parameters and initial states (`pi_control::gallery::<example>`, what the example prints), over the horizon
//! stated in the test, and asserts what the example claims.
//!
//! Residual bounds used below (RK4, h = 1e-3, u at every stage; see `pi_runtime::invariance`):
//! - `max_residual_vs_phi0 ≤ 1e-9`: the departure of Φ from Φ₀e^{−αt/2}, relative to |Φ₀|, is
//!   RK4's global error, ≈ (Lh)⁴/120 per unit time with L the loop's fastest rate (α/2 ≤ 10
//!   here: ≤ 1e-10) — measured 5e-14 to 1e-10. M1 is the exception: its x1⁵ term has rate
//!   5θ_a x1⁴ = 80 at x1 = 2, hence (80h)⁴/120 ≈ 3e-7 per unit time: bound 1e-6 there;
//! - for an affine Φ the pointwise relative residual equals `predicted_linear_residual` (the
//!   RK4 stability polynomial against e^{−αh/2}, exact): checked with h = 1e-2, where it is
//!   1e-9 to 1e-5 and rounding is negligible, to 1 %;
//! - for a curved Φ, halving h divides the residual by 16 ± 25 % (fourth order);
//! - over whole runs, down to the floor, `max_relative_residual ≤ 1e-3`: the floor keeps the
//!   rounding part below 1/FLOOR_FACTOR = 1e-3 even if all rounding errors had one sign.

use pi_control::gallery::{m1, m3, m4, m5, m6};

use pi_runtime::integrate::Rk4;
use pi_runtime::invariance::{predicted_linear_residual, DecayMonitor, DecayReport, FLOOR_FACTOR};
use pi_runtime::simulate::Simulation;
use pi_runtime::{ControlError, Controller, ManifoldSystem};

/// The Φ-decay check of one run of `sys` under its own law, simulated here with step `h`.
fn decay<const N: usize, S: ManifoldSystem<N>>(sys: &S, alpha: f64, h: f64, duration: f64, x0: [f64; N]) -> DecayReport {
    let mut m = DecayMonitor::new(alpha, h).unwrap();
    let mut failure = None;
    Simulation::new()
        .dt(h)
        .duration(duration)
        .run(sys, sys, x0, |s| {
            if let Err(e) = m.observe(sys, s) {
                failure.get_or_insert(e);
            }
        })
        .unwrap();
    assert_eq!(failure, None);
    m.report()
}

fn assert_whole_run_decay(name: &str, d: &Result<DecayReport, pi_runtime::invariance::InvarianceError>, vs_phi0: f64) -> DecayReport {
    let d = d.unwrap_or_else(|e| panic!("{name}: check failed: {e}"));
    assert!(d.max_residual_vs_phi0 <= vs_phi0, "{name}: {d:?}");
    assert!(d.max_relative_residual <= 1.0 / FLOOR_FACTOR, "{name}: {d:?}");
    assert!(d.resolved_until > 1.0, "{name}: {d:?}");
    d
}

#[test]
fn gallery_m1_phi_decays_and_the_state_converges() {
    // Zero dynamics x1' = −x1 − x1⁵: rate 1, ‖x‖ ≤ 1e-6 by t ≈ 14.5 s (example: ≤ 14.51); 16 s.
    let runs = m1::runs(16.0);
    assert_eq!(runs.len(), 5);
    for m in &runs {
        let r = &m.run;
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(r.final_distance <= m1::TOL, "{}: |x(T)| = {:e}", r.label, r.final_distance);
        let d = assert_whole_run_decay(&r.label, &m.decay, 1e-6);
        // dist = |Φ|/‖∇Φ‖ ≤ |Φ| (∂Φ/∂x2 = 1) ≈ |Φ₀|e^{−αT/2}, up to the residual.
        let designed = d.phi0.abs() * (-0.5 * m1::system().alpha * 16.0).exp();
        assert!(d.final_distance <= 1.01 * designed, "{}: {d:?}", r.label);
    }
    // Φ = x2 + x1² is curved: the residual is RK4's O(h⁴) error, 16× smaller at h/2 (3.9e-8
    // at h = 1e-3 from (2, −3), where the x1⁵ term is stiff: bound 1e-6 as above).
    let sys = m1::system();
    let coarse = decay(&sys, sys.alpha, 2e-3, 3.0, [2.0, -3.0]).max_relative_residual;
    let fine = decay(&sys, sys.alpha, 1e-3, 3.0, [2.0, -3.0]).max_relative_residual;
    assert!(fine < 1e-6 && (12.0..20.0).contains(&(coarse / fine)), "{coarse:e} / {fine:e}");
}

/// The paper's printed M3 law (with its extra +x3): the check must reject it.
struct PrintedM3Law(m3::M3);
impl Controller<3> for PrintedM3Law {
    fn control(&self, x: &[f64; 3]) -> f64 {
        self.0.control(x) + x[2]
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        Ok(self.control(x))
    }
}

#[test]
fn gallery_m3_matches_the_closed_form_solution_and_rejects_the_printed_law() {
    let sys = m3::system();
    let a = sys.alpha;
    // ‖x‖ ≤ 1e-6 by t ≈ 18.6 s from (3, 2, −4) (example: 18.61); 20 s.
    let runs = m3::runs(20.0);
    for m in &runs {
        let r = &m.run;
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(r.final_distance <= m3::TOL, "{}: |x(T)| = {:e}", r.label, r.final_distance);
        let d = assert_whole_run_decay(&r.label, &m.decay, 1e-9);
        // Independent oracle: x1' = x1(Φ − 1) with Φ = Φ₀e^{−αt/2} integrates to
        // x1(t) = x1(0) exp(−t + (2Φ₀/α)(1 − e^{−αt/2})). RK4's relative error on it is O(h⁴)
        // times the rates (≤ 1e-10 over 20 s); 1e-9 relative.
        for s in &r.trajectory.samples {
            let want = r.x0[0] * (-s.t + 2.0 * d.phi0 / a * (1.0 - (-0.5 * a * s.t).exp())).exp();
            assert!((s.x[0] - want).abs() <= 1e-9 * want.abs() + 1e-300, "{}: t = {}: {} vs {want}", r.label, s.t, s.x[0]);
        }
    }
    // Φ affine: the residual is RK4's exact decay error, at h = 1e-2 over 3 s
    // 300·(2e-2)⁵/120 ≈ 8e-9, to 1 % (rounding ≤ 1e-13).
    let predicted = predicted_linear_residual(&Rk4, a, 1e-2, 300);
    let d = decay(&sys, a, 1e-2, 3.0, [1.0, -1.0, 2.0]);
    assert!((d.max_relative_residual - predicted).abs() <= 0.01 * predicted, "{d:?} vs {predicted:e}");
    let h = 1e-3;
    // The printed law (u + x3) breaks Φ' = −(α/2)Φ by x3: an O(1) relative residual.
    let printed = PrintedM3Law(m3::system());
    let mut m = DecayMonitor::new(a, h).unwrap();
    Simulation::new().dt(h).duration(3.0).run(&sys, &printed, [1.0, -1.0, 2.0], |s| m.observe(&sys, s).unwrap()).unwrap();
    assert!(m.report().max_relative_residual > 0.1, "{:?}", m.report());
}

#[test]
fn gallery_m4_converges_from_both_initial_states_of_the_paper() {
    // Slowest zero-dynamics rate 2/3: ‖x‖ ≤ 1e-6 by t ≈ 25.6 s from (9, 9, 9) (example:
    // 25.61); 30 s.
    let runs = m4::runs(30.0);
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[1].run.x0, [9.0; 3]);
    for m in &runs {
        let r = &m.run;
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(r.final_distance <= m4::TOL, "{}: |x(T)| = {:e}", r.label, r.final_distance);
        assert!(r.settling_time.is_some());
        assert_whole_run_decay(&r.label, &m.decay, 1e-9);
    }
    // Φ affine, α = 20: at h = 1e-2 over 0.5 s (Φ ≥ e^{−5}|Φ₀|) the residual is the exact RK4
    // decay error, 50·(0.1)⁵/120·e^{0.1} ≈ 4.6e-6, to 1 %.
    let sys = m4::system();
    let predicted = predicted_linear_residual(&Rk4, sys.alpha, 1e-2, 50);
    for x0 in m4::initial_states() {
        let d = decay(&sys, sys.alpha, 1e-2, 0.5, x0);
        assert!((d.max_relative_residual - predicted).abs() <= 0.01 * predicted, "{x0:?}: {d:?} vs {predicted:e}");
    }
}

#[test]
fn gallery_m5_nominal_and_robustness_study() {
    // Nominal: the slow zero-dynamics mode x2' ≈ −x2 sets ‖x‖ ≤ 1e-6 at t ≈ 13.1 s; 15 s.
    let runs = m5::runs(15.0);
    assert_eq!(runs.len(), 3);
    let nominal = &runs[0];
    assert!(nominal.run.error.is_none());
    assert!(nominal.run.final_distance <= m5::TOL, "{:e}", nominal.run.final_distance);
    let d = assert_whole_run_decay("M5 nominal", &nominal.decay, 1e-9);
    assert!((d.phi0 - 5.1).abs() < 1e-12);
    // Robustness (controller θ = 0 and θ = (−2,−3,−4,−6), plant nominal): what the example
    // reports. The state still converges, as fast as under the nominal law (the paper's
    // claim holds for the state) ...
    for m in &runs[1..] {
        let r = &m.run;
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        assert!(r.final_distance <= m5::TOL, "{}: |x(T)| = {:e}", r.label, r.final_distance);
        let t = r.settling_time.unwrap();
        assert!((t - nominal.run.settling_time.unwrap()).abs() < 0.1, "{}: settles at {t}", r.label);
        // ... but Φ no longer follows the designed decay: Φ' = −(α/2)Φ + Δ(x), Δ(x0) ≠ 0,
        // and the check sees a departure of more than 1e-3·|Φ₀| (measured 1.4e-2 and 4.1e-2),
        // seven orders above the nominal run's.
        let d = m.decay.unwrap();
        assert!(d.max_residual_vs_phi0 > 1e-3, "{}: {d:?}", r.label);
        assert!(d.max_relative_residual > 1.0, "{}: {d:?}", r.label);
    }
    for (_, theta) in &m5::CONTROLLERS[1..] {
        assert!(m5::mismatch(*theta, &m5::X0).abs() > 1.0);
    }
    assert_eq!(m5::mismatch(m5::CONTROLLERS[0].1, &m5::X0), 0.0);
    // Curved Φ: fourth-order residual.
    let sys = m5::nominal();
    let coarse = decay(&sys, sys.alpha, 2e-3, 1.0, m5::X0).max_relative_residual;
    let fine = decay(&sys, sys.alpha, 1e-3, 1.0, m5::X0).max_relative_residual;
    assert!(fine < 1e-8 && (12.0..20.0).contains(&(coarse / fine)), "{coarse:e} / {fine:e}");
}

#[test]
fn gallery_m6_settles_on_a_periodic_orbit_of_the_target_pendulum() {
    // ψ = x2 − kx1 decays at rate 1, so the orbit is reached to 1e-6 after ~20 s; three
    // agreeing pairs of ~7.6 s cycles more need ~30 s: 60 s.
    let sys = m6::system();
    let a = m6::target_a(&sys);
    assert!((a - 10.0 / 11.0).abs() < 1e-15);
    let runs = m6::runs(60.0);
    assert_eq!(runs.len(), 3);
    for w in &runs {
        let r = &w.run.run;
        assert!(r.error.is_none(), "{}: {:?}", r.label, r.error);
        let d = assert_whole_run_decay(&r.label, &w.run.decay, 1e-9);
        assert!(d.final_distance < 1e-12, "{}: {d:?}", r.label);
        let last = r.trajectory.last().unwrap();
        assert!((last.x[1] - sys.k * last.x[0]).abs() < 1e-6, "{}: ψ(T) = {}", r.label, last.x[1] - sys.k * last.x[0]);
        // The orbit check: period and extremes stop changing (1e-6, three pairs) ...
        let o = &w.orbit;
        assert!(o.settled, "{}: {o:?}", r.label);
        assert!(o.period_change < 1e-9 && o.amplitude_change < 1e-9, "{}: {o:?}", r.label);
        // ... onto an orbit of the target pendulum x1'' = −a sin x1 centred on the upright
        // position: symmetric extremes, and the period 4K(sin²(A/2))/√a of its amplitude
        // (elliptic integral by AGM, exact to rounding; the detector's return times and
        // extremes are accurate to ~1e-9 with h = 1e-3).
        let c = o.last.unwrap();
        assert!(c.center().abs() < 1e-8, "{}: {c:?}", r.label);
        let want = m6::pendulum_period(a, c.amplitude());
        assert!((c.period - want).abs() < 1e-7 * want, "{}: T = {} vs {want}", r.label, c.period);
    }
    // From hanging (the paper's figure) the link is lifted to oscillate in the upper half-plane.
    let hanging = runs[0].orbit.last.unwrap();
    assert!(hanging.amplitude() > 1.0 && hanging.amplitude() < std::f64::consts::FRAC_PI_2, "{hanging:?}");
    // The detector is not fooled by the transient: the first cycles are not agreeing.
    assert!(runs[0].orbit.settled_since.unwrap() > 5.0);
    // The elliptic period reduces to 2π/√a for small amplitude.
    assert!((m6::pendulum_period(a, 1e-6) - 2.0 * std::f64::consts::PI / a.sqrt()).abs() < 1e-9);
}

#[test]
fn gallery_m6_prints_within_100_columns_and_its_figure_says_what_each_axis_is() {
    // Short runs: the layout, not the orbit, is under test.
    let runs = m6::runs(12.0);
    let report = m6::report(&runs, 12.0);
    let widest = report.lines().map(|l| l.trim_end().chars().count()).max().unwrap();
    assert!(widest <= pi_control::gallery::manifold::MAX_TABLE_WIDTH, "{widest} columns:\n{report}");
    assert!(report.contains("T of target") && report.contains("max rel. residual"));
    // x3 is named for what it is, with its unit, in the phase portrait and its time panel.
    let axes = m6::axes().map(|a| a.label());
    assert_eq!(axes[0], "x1: pendulum angle from upright (rad)");
    assert_eq!(axes[2], "x3: pendulum angular velocity (rad/s)");
    let series: Vec<(String, &[pi_runtime::simulate::Sample<4>])> =
        runs.iter().map(|r| (r.run.run.label.clone(), r.run.run.trajectory.samples.as_slice())).collect();
    let path = pi_control::gallery::manifold::plot_phase("m6-test", "m6 test", &m6::axes(), (0, 2), &[0, 2], &series, 12.0);
    let path = path.unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(svg.matches(">x3: pendulum angular velocity (rad/s)<").count(), 2, "portrait and time panel");
    assert!(svg.contains("time (s)"));
    assert!(svg.matches("<circle").count() >= runs.len(), "each orbit's start is marked");
}
