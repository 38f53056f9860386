//! The adaptive gallery's studies (`pi_control::adaptive_gallery`, run by the examples
//! `adaptive_maglev`, `adaptive_slotine`, `adaptive_motor`): what each shows, checked.

use pi_control::gallery::adaptive::{maglev, motor, slotine, slotine_tracking};

#[test]
fn maglev_payload_fixed_law_offset_adaptive_none() {
    let s = maglev(5.0, 40.0);
    eprintln!("fixed offset {:e}, adaptive {:e}, estimate {} (load {}), V increase {:e}", s.fixed_offset, s.adaptive_offset, s.estimate, s.load, s.v_increase);
    assert!(s.fixed_offset.abs() > 0.1, "the fixed law should leave an offset: {}", s.fixed_offset);
    assert!(s.adaptive_offset.abs() < 1e-4, "adaptive offset {}", s.adaptive_offset);
    assert!((s.estimate - s.load).abs() < 1e-3 * s.load, "θ̂(T) = {}", s.estimate);
    assert!(s.v_increase <= 1e-8, "V increased by {:e} of V(0)", s.v_increase);
}

#[test]
fn slotine_all_four_unknown_phi_and_e1_to_zero() {
    for run in slotine(20.0) {
        eprintln!("{}: |Φ(T)| {:e}, |e1(T)| {:e}, θ̂ {:?}, V increase {:e}", run.label, run.final_phi, run.final_e1, run.estimate, run.v_increase);
        assert!(run.final_phi < 1e-6 && run.final_e1 < 1e-3, "{}", run.label);
        assert!(run.v_increase <= 1e-8, "{}: V increased by {:e}", run.label, run.v_increase);
    }
}

#[test]
fn motor_load_and_friction_tracking() {
    let s = motor(0.8, 5.0, 8.0);
    eprintln!("fixed {:e}, adaptive {:e}, peak {:e}, θ̂ {:?}", s.fixed_error, s.adaptive_error, s.adaptive_peak_error, s.estimate);
    assert!(s.fixed_error > 1e-2, "the fixed law should miss the target: {}", s.fixed_error);
    assert!(s.adaptive_error < 1e-4, "adaptive error {}", s.adaptive_error);
}

#[test]
fn slotine_tracking_adaptive_on_the_theta_free_manifold() {
    // Runs 0..3: ST's fixed law built with the true θ, θ = 0, θ = (−2,−3,−4,−6); runs 3..5: the
    // adaptive law on the θ-free Φ from θ̂(0) = those two wrong θ. The plant keeps the true θ.
    // |Φ| is printed, not asserted: it goes to 0 only asymptotically (V' = −(α/2)Φ² with α = 2)
    // and, driven by the sine, not monotonically (0.08 at 20 s, 0.16 at 60 s from the second θ).
    let (short, long) = (slotine_tracking(10.0, 20.0), slotine_tracking(10.0, 60.0));
    for r in short.iter().chain(&long) {
        eprintln!("{}: RMS e {:e}, |Φ(T)| {:e}, θ̂(T) {:?}, V increase {:e}", r.label, r.rms_error, r.final_phi, r.estimate, r.v_increase);
    }
    let nominal = long[0].rms_error;
    for (k, adaptive) in long[3..].iter().enumerate() {
        let fixed_wrong = &long[1 + k];
        // From the same wrong θ, the adaptive law tracks better than the fixed law built with it,
        // and within 1.5 times ST's own law with the true θ (1.18 and 1.32 measured over
        // [10, 60]: the θ_a·xd term left out of Φ and the estimates' transient).
        assert!(adaptive.rms_error < 0.5 * fixed_wrong.rms_error, "{} vs {}", adaptive.label, fixed_wrong.label);
        assert!(adaptive.rms_error < 1.5 * nominal, "{}: {} vs nominal {nominal}", adaptive.label, adaptive.rms_error);
        assert!(adaptive.v_increase <= 1e-8, "{}: V rose by {:e}", adaptive.label, adaptive.v_increase);
    }
}
