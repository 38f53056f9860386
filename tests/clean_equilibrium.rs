//! `equilibrium()` (and `reference_state(r)`) are derived by forward substitution in the DAG,
//! x*_1 = 0, x*_{m+1} = φ_m(x*), so a component that is exactly zero folds to the constant 0
//! and is returned as `+0.0`, not as the `−0.0` or ±1e-16 residue of evaluating φ_m at x* in
//! floating point. (The f32 E2's equilibrium is checked in tests/f32_runtime.rs.)

use pi_control::paper::{DcMotor, Exa2, MagLev};

/// `v` is exactly +0.0: `== 0.0` alone would accept −0.0.
fn clean_zero(what: &str, v: f64) {
    assert!(v == 0.0 && v.is_sign_positive(), "{what} = {v:e} ({:#x}), not +0.0", v.to_bits());
}

#[test]
fn zero_components_of_the_equilibrium_are_positive_zeros() {
    // Gains that are not all equal, so no cancellation happens by accident.
    for alpha in [[12.0, 12.0, 4.0], [2.0, 3.0, 5.0], [0.7, 11.0, 3.3]] {
        let e1 = Exa2 { alpha }.equilibrium();
        (0..3).for_each(|i| clean_zero(&format!("E1 x*_{}", i + 1), e1[i]));
        let e3 = DcMotor::paper(alpha).equilibrium();
        (0..3).for_each(|i| clean_zero(&format!("E3 x*_{}", i + 1), e3[i]));

        // E2: x* = (0, 0, 2 c_c m_b g) for any gains.
        for (m_b, g, c_c) in [(3.0, 9.81, 2.0), (0.05, 9.80665, 0.3), (7.0, 1.62, 11.0)] {
            let e2 = MagLev { m_b, g, c_c, r_c: 10.0, alpha };
            let x = e2.equilibrium();
            clean_zero("E2 x*_1", x[0]);
            clean_zero("E2 x*_2", x[1]);
            // 2·c_c·m_b·g in some association order: within 2 ulp of the product.
            let want = 2.0 * c_c * m_b * g;
            assert!((x[2] - want).abs() <= 2.0 * f64::EPSILON * want, "E2 x*_3 = {} vs {want}", x[2]);
        }
    }
}

#[test]
fn the_reference_state_at_zero_is_the_equilibrium_and_follows_a_constant_reference() {
    let e2 = MagLev { alpha: [2.0, 3.0, 5.0], ..MagLev::paper() };
    assert_eq!(e2.reference_state(&[0.0; 4]).map(f64::to_bits), e2.equilibrium().map(f64::to_bits));
    let e1 = Exa2 { alpha: [12.0, 12.0, 4.0] };
    let xd = e1.reference_state(&[0.0; 4]);
    (0..3).for_each(|i| clean_zero(&format!("E1 x_d,{} at r = 0", i + 1), xd[i]));
    // A constant r = 0.5: x1 = 0.5, x2 = x1³ (so x1' = 0), x3 = 0 (so x2' = 0) — independent of
    // the gains, computed by hand from the dynamics.
    let xd = e1.reference_state(&[0.5, 0.0, 0.0, 0.0]);
    assert_eq!(xd[0], 0.5);
    assert!((xd[1] - 0.125).abs() <= 1e-15, "{xd:?}");
    assert!(xd[2].abs() <= 1e-15, "{xd:?}");
    // And E2 held at x1 = r: the ball rests where gravity is balanced, x3 = 2 c_c m_b g again.
    let xd = e2.reference_state(&[0.1, 0.0, 0.0, 0.0]);
    assert_eq!(xd[0], 0.1);
    clean_zero("E2 x_d,2 at a constant r", xd[1]);
    assert!((xd[2] - 117.72).abs() <= 1e-12 * 117.72, "{xd:?}");
}
