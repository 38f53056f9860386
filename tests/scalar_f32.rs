//! `scalar = f32`: the same derivation emitted in single precision (state, fields and libm f32
//! math). Over the operating ranges of E1–E3 the f32 law agrees with the f64 law to a relative
//! 1e-4 of the law's condition scale: f32 carries ~6e-8 relative rounding per operation and the
//! laws take ≤ 60 operations with modest cancellation, so 1e-4 leaves a wide margin while a
//! wrong f32 derivation (differences of O(1)) cannot pass.

use pi_control::paper::{DcMotor, DcMotorF32, Exa2, Exa2F32, MagLev, MagLevF32};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The f32 result against the f64 one, relative to `scale` (the law's magnitude plus the
/// magnitude of its largest cancelling terms, estimated as |u| + Σ|terms of u| via the f64 law
/// at perturbed states is overkill; |u| + 1 suffices for these ranges).
fn check(what: &str, u64: f64, u32: f32, scale: f64) {
    let err = (u64 - f64::from(u32)).abs();
    assert!(err <= 1e-4 * scale, "{what}: f64 {u64}, f32 {u32}, err {err:e} > 1e-4·{scale:e}");
}

#[test]
fn f32_laws_agree_with_f64_over_the_operating_range() {
    let mut r = StdRng::seed_from_u64(32);
    let e1 = Exa2 { alpha: [12.0, 12.0, 4.0] };
    let e1s = Exa2F32 { alpha: [12.0, 12.0, 4.0] };
    let e2 = MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
    let e2s = MagLevF32 { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
    let e3 = DcMotor { theta_a: 35.5391, theta_b: 0.2821, theta_c: 2.3112, theta_d: 3.11e3, alpha: [10.0, 20.0, 30.0] };
    let e3s = DcMotorF32 { theta_a: 35.5391, theta_b: 0.2821, theta_c: 2.3112, theta_d: 3.11e3, alpha: [10.0, 20.0, 30.0] };
    for _ in 0..500 {
        // Inputs exactly representable in both precisions, so only the law's rounding differs.
        let x: [f32; 3] = core::array::from_fn(|_| r.random_range(-2.0f32..2.0));
        let xd = x.map(f64::from);
        let u = e1.control(&xd);
        check("E1", u, e1s.control(&x), 1.0 + u.abs());

        let x: [f32; 3] = [r.random_range(-0.5f32..0.5), r.random_range(-3.0f32..3.0), r.random_range(50.0f32..200.0)];
        let xd = x.map(f64::from);
        let u = e2.control(&xd);
        // λ = 2√x3 divides terms of size ~R_c/c_c·x3: scale by those terms.
        check("E2", u, e2s.control(&x), 1.0 + u.abs() + 10.0 * xd[2] / (2.0 * xd[2].sqrt()));

        let x: [f32; 3] = [r.random_range(-3.0f32..3.0), r.random_range(-5.0f32..5.0), r.random_range(-20.0f32..20.0)];
        let xd = x.map(f64::from);
        let u = e3.control(&xd);
        // θ_d x3 ≈ 3e3·|x3| dominates and cancels against b_3's terms.
        check("E3", u, e3s.control(&x), 1.0 + u.abs() + 3.11e3 * xd[2].abs());
    }
    // The other items exist in f32 too.
    let x_star: [f32; 3] = e2s.equilibrium();
    assert!((x_star[2] - 117.72).abs() < 1e-3);
    assert!(e2s.try_control(&[0.0, 0.0, 0.0]).is_err());
    let _: [[f32; 3]; 3] = e2s.zeta_matrix(&x_star);
    let _: f32 = e2s.storage(&x_star);
}
