//! The several-input gallery (`examples/arm2.rs`, `pmsm.rs`, `attitude.rs`, `unicycle.rs`):
//! each example's runs, as the example makes them, with what its figure shows asserted.

use pi_control::gallery::{arm2, attitude, multi_input, pmsm, unicycle};

#[test]
fn gallery_arm2_reaches_the_set_point_and_tracks_the_moves() {
    let runs = arm2::arm_runs().unwrap();
    assert_eq!(runs.len(), 4);
    let joints = [(0, 0), (1, 3)];
    // Set point from hanging: slowest mode α/2 = 3 1/s; by t = 5.5 s the error is e^(−3·5.5)·π
    // ≈ 2e-7 times a polynomial factor; 1e-5 rad leaves margin.
    for run in &runs[..2] {
        let e = run.max_error(5.5, &joints);
        assert!(e < 1e-5, "{}: max|e| after 5.5 s = {e:e}", run.label);
    }
    // Started on the reference the error stays at rounding level through both moves: the law
    // is exact (computed torque), the integrator's error is what remains.
    let on = runs[2].max_error(0.0, &joints);
    assert!(on < 1e-6, "on the reference: max|e| = {on:e}");
    // Started 0.2 rad off, the error decays like the set point's.
    let off = runs[3].max_error(5.5, &joints);
    assert!(off < 1e-5, "0.2 rad off: max|e| after 5.5 s = {off:e}");
    // The torques hold the links against gravity: about (m1 + m2)·g·l1 at the shoulder.
    assert!(runs[0].peak_input(0) > 10.0 && runs[0].peak_input(0).is_finite());
    let svg = arm2::arm_figure(&runs).to_svg().unwrap();
    assert!(svg.contains("t1, t2: joint torques (N m)") && svg.contains("q1, q2: joint angles (rad)"));
}

#[test]
fn gallery_pmsm_holds_id_at_zero_and_follows_the_speed_until_the_voltage_limit() {
    let runs = pmsm::pmsm_runs().unwrap();
    let (free, limited) = (&runs[0], &runs[1]);
    let id = |run: &multi_input::Run<3, 2, 3>| run.samples.iter().map(|s| s.x[0].abs()).fold(0.0, f64::max);
    // ±24 V is never reached: after the start (where the load first pulls the motor back) the
    // speed follows the profile to within the 10 kHz hold's error.
    assert!(!free.saturated, "the 24 V limit was reached");
    let e = free.max_error(0.3, &[(2, 0)]);
    assert!(e < 0.05, "speed error {e} rad/s after 0.3 s (of {} at the top)", pmsm::TOP_SPEED);
    assert!(id(free) < 0.05, "i_d reached {} A", id(free));
    // ±14.5 V is reached near top speed and the speed falls behind, but recovers once at speed
    // (steady 3,000 rpm needs 14.1 V).
    assert!(limited.saturated, "the 14.5 V limit was never reached");
    let peak = limited.peak_input(1);
    assert!(peak <= 14.5, "v_q = {peak} V exceeds the limit");
    let behind = limited.max_error(0.3, &[(2, 0)]);
    assert!(behind > 20.0 * e, "saturation made no difference: {behind} vs {e} rad/s");
    let recovered = limited.max_error(1.35, &[(2, 0)]);
    assert!(recovered < 0.05, "the speed did not recover at 3000 rpm: {recovered} rad/s");
    let svg = pmsm::pmsm_figure(&runs).to_svg().unwrap();
    assert!(svg.contains("vd, vq: voltages (V)") && svg.contains("id, iq: currents (A)") && svg.contains("w: speed (rpm)"));
}

#[test]
fn gallery_attitude_reaches_the_target_with_three_torques() {
    let runs = attitude::attitude_runs().unwrap();
    for run in &runs {
        let e = run.max_error(2.5, &[(0, 0), (1, 3), (2, 6)]);
        assert!(e < 1e-4, "{}: max|e| after 2.5 s = {e:e}", run.label);
    }
    // From rest on the reference the angles follow it exactly (rounding and RK4 only).
    assert!(runs[0].max_error(0.0, &[(0, 0), (1, 3), (2, 6)]) < 1e-6);
}

#[test]
fn gallery_unicycle_with_its_speed_as_a_state_follows_the_circle() {
    let runs = unicycle::unicycle_runs().unwrap();
    let run = &runs[0];
    let e = run.max_error(15.0, &[(0, 0), (1, 3)]);
    assert!(e < 1e-4, "position error after 15 s = {e:e}");
    // It never comes to a standstill, where det D = v = 0.
    let min_v = run.samples.iter().map(|s| s.x[3].abs()).fold(f64::INFINITY, f64::min);
    assert!(min_v > 0.05, "speed fell to {min_v}");
}
