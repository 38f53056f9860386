//! The adaptive gallery's studies (`pi_control::adaptive_gallery`, run by the examples
//! `adaptive_maglev`, `adaptive_slotine`, `adaptive_motor`): what each shows, checked.

use pi_control::gallery::adaptive::{maglev, motor, slotine};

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
