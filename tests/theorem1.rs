//! The derived Theorem 1 laws against independent references:
//! - E1–E3 (docs/examples.md, declared in `pi_control::paper`): `control` against closed forms
//!   derived by hand from docs/method.md §1 and typed in below (and E2's law as printed in the paper,
//!   valid for α = (2, 2, 2));
//! - every system, including an n = 1 and an n = 7 one with state-dependent ϑ and λ: the
//!   closed-loop identity d/dt ζ(x) = A(x) ζ(x), the equilibrium, and internal consistency.
//!
//! Tolerances. Closed forms: the generated code and the reference evaluate the same function
//! through different but equally short sequences of f64 operations, so they differ by a few ulps
//! of the largest intermediate term; we bound the difference by 1e-12 relative to the sum of the
//! magnitudes of the reference's terms (its condition scale), which for the sampled ranges is
//! within a factor 10 of |u| itself. Closed-loop identity: a five-point central difference along
//! the closed-loop vector field with step h has truncation error h⁴/30·|ζ⁽⁵⁾| and rounding error
//! ≈ 1.5·eps·|ζ|/h; with h·‖f‖ = 1e-3·(1 + ‖x‖) both stay below 1e-9 of the scale, so 1e-7 is
//! a safe bound that a wrong law (residual O(1), see `identity_check_detects_a_wrong_law`)
//! exceeds by orders of magnitude.

use pi_control::paper::{Chain7, DcMotor, Exa2, MagLev};
use pi_runtime::{pi_system, Controller, PiSystem};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod common;
use common::{assert_close, cube};

/// n = 1 with a state-dependent input gain.
#[pi_system(state = [x], input = u, gains = alpha, dynamics = [k * x.sin() + (2 + x.cos()) * u])]
pub struct Scalar1 {
    pub k: f64,
    pub alpha: [f64; 1],
}


/// chain-12 of docs/method.md §3: 3,329 operations in `control` and some 9,000 `let`s over all
/// generated items, which also checks that long bodies compile with debuginfo (the emitter cuts
/// them into blocks, see `pi_codegen::emit`).
#[pi_system(state = [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12], input = u, gains = alpha, dynamics = [-x1.powi(3) + x2, x1 * x2.sin() + x3, x2 * x3.sin() + x4, x3 * x4.sin() + x5, x4 * x5.sin() + x6, x5 * x6.sin() + x7, x6 * x7.sin() + x8, x7 * x8.sin() + x9, x8 * x9.sin() + x10, x9 * x10.sin() + x11, x10 * x11.sin() + x12, x11 * x12.sin() + (2.0 + x1.cos()) * u])]
pub struct Chain12 {
    pub alpha: [f64; 12],
}

fn rng() -> StdRng {
    StdRng::seed_from_u64(0x5eed_1234)
}

// ---------- E1 -------------------------------------------------------------------------------

/// Theorem 1 by hand for E1 (a_m = α_m/2): returns (u, condition scale).
fn exa2_reference(alpha: [f64; 3], x: [f64; 3]) -> (f64, f64) {
    let [a1, a2, a3] = alpha.map(|a| a / 2.0);
    let [x1, x2, x3] = x;
    let omega1 = -x1.powi(3) + x2;
    let phi1 = x1.powi(3) - a1 * x1;
    let b2 = a2 * (x2 - phi1) - (3.0 * x1 * x1 - a1) * omega1;
    let phi2 = -b2;
    let dphi2_dx1 = -a2 * (-3.0 * x1 * x1 + a1) + 6.0 * x1 * (x2 - x1.powi(3)) - 3.0 * x1 * x1 * (3.0 * x1 * x1 - a1);
    let dphi2_dx2 = -a2 + 3.0 * x1 * x1 - a1;
    let b3 = a3 * (x3 - phi2) - (dphi2_dx1 * omega1 + dphi2_dx2 * x3);
    let scale = (a3 * x3).abs() + (a3 * phi2).abs() + (dphi2_dx1 * omega1).abs() + (dphi2_dx2 * x3).abs();
    (-b3, scale)
}

#[test]
fn e1_matches_hand_derived_law() {
    let mut r = rng();
    for _ in 0..300 {
        let alpha = cube(&mut r, 0.1, 20.0);
        let x = cube(&mut r, -3.0, 3.0);
        let sys = Exa2 { alpha };
        let (want, scale) = exa2_reference(alpha, x);
        assert_close("E1 u", sys.control(&x), want, scale, 1e-12);
        // φ_1 as printed in the paper: x1³ − (α1/2) x1.
        assert_close("E1 φ1", sys.virtual_controls(&x)[1], x[0].powi(3) - alpha[0] / 2.0 * x[0], 1.0 + x[0].abs().powi(3) * 2.0, 1e-14);
    }
}

// ---------- E2 -------------------------------------------------------------------------------

/// E2's law as printed in the paper (valid for α = (2, 2, 2)).
fn maglev_printed(p: &MagLev, x: [f64; 3]) -> (f64, f64) {
    let (m, g, r, c) = (p.m_b, p.g, p.r_c, p.c_c);
    let [x1, x2, x3] = x;
    let b3 = 2.0 * c * x2 + 4.0 * c * (x3 / (2.0 * c) - m * g) + (x3 - 2.0 * c * m * g + 2.0 * c * x2 + 2.0 * c * (x2 + m * x1));
    let gamma3 = -(2.0 * r / c) * (1.0 - x1) * x3;
    let scale = (gamma3.abs() + (2.0 * x3).abs() + (4.0 * c * m * g).abs() + (6.0 * c * x2).abs() + (2.0 * c * m * x1).abs()) / (2.0 * x3.sqrt());
    (-(1.0 / (2.0 * x3.sqrt())) * (gamma3 + b3), scale)
}

/// Theorem 1 by hand for E2 with general gains.
fn maglev_reference(p: &MagLev, x: [f64; 3]) -> (f64, f64) {
    let (m, g, r, c) = (p.m_b, p.g, p.r_c, p.c_c);
    let [a1, a2, a3] = p.alpha.map(|a| a / 2.0);
    let [x1, x2, x3] = x;
    let b2 = a2 * (x2 + m * a1 * x1) + a1 * x2;
    let phi2 = 2.0 * c * (m * g - b2);
    let dphi2_dx1 = -2.0 * c * a2 * m * a1;
    let dphi2_dx2 = -2.0 * c * (a2 + a1);
    let omega1 = x2 / m;
    let omega2 = x3 / (2.0 * c) - m * g;
    let b3 = a3 * (x3 - phi2) - (dphi2_dx1 * omega1 + dphi2_dx2 * omega2);
    let gamma3 = -(2.0 * r / c) * (1.0 - x1) * x3;
    let lambda = 2.0 * x3.sqrt();
    let scale = (gamma3.abs() + (a3 * x3).abs() + (a3 * phi2).abs() + (dphi2_dx1 * omega1).abs()
        + (dphi2_dx2 * x3 / (2.0 * c)).abs() + (dphi2_dx2 * m * g).abs())
        / lambda;
    (-(gamma3 + b3) / lambda, scale)
}

fn random_maglev(r: &mut StdRng, alpha: Option<[f64; 3]>) -> MagLev {
    MagLev {
        m_b: r.random_range(0.5..5.0),
        g: r.random_range(1.0..20.0),
        r_c: r.random_range(1.0..20.0),
        c_c: r.random_range(0.5..4.0),
        alpha: alpha.unwrap_or_else(|| cube(r, 0.1, 20.0)),
    }
}

#[test]
fn e2_matches_printed_law_at_alpha_two() {
    let mut r = rng();
    for _ in 0..300 {
        let p = random_maglev(&mut r, Some([2.0; 3]));
        let x = [r.random_range(-1.0..1.0), r.random_range(-5.0..5.0), r.random_range(0.1..300.0)];
        let (want, scale) = maglev_printed(&p, x);
        assert_close("E2 u (printed)", p.control(&x), want, scale, 1e-12);
        // φ_1 = −m_b x1 and φ_2 as printed.
        let phi = p.virtual_controls(&x);
        assert_close("E2 φ1", phi[1], -p.m_b * x[0], p.m_b * x[0].abs() + 1e-300, 1e-15);
        let (c, m, g) = (p.c_c, p.m_b, p.g);
        let phi2 = 2.0 * c * m * g - 2.0 * c * x[1] - 2.0 * c * (x[1] + m * x[0]);
        assert_close("E2 φ2", phi[2], phi2, 2.0 * c * (m * g + 2.0 * x[1].abs() + m * x[0].abs()), 1e-14);
    }
}

#[test]
fn e2_matches_hand_derived_law_for_any_gains() {
    let mut r = rng();
    for _ in 0..300 {
        let p = random_maglev(&mut r, None);
        let x = [r.random_range(-1.0..1.0), r.random_range(-5.0..5.0), r.random_range(0.1..300.0)];
        let (want, scale) = maglev_reference(&p, x);
        assert_close("E2 u", p.control(&x), want, scale, 1e-12);
    }
}

// ---------- E3 -------------------------------------------------------------------------------

/// Theorem 1 by hand for E3 (with docs/examples.md's correction of the paper's b_2).
fn dc_motor_reference(p: &DcMotor, x: [f64; 3]) -> (f64, f64) {
    let (ta, tb, tc, td) = (p.theta_a, p.theta_b, p.theta_c, p.theta_d);
    let [a1, a2, a3] = p.alpha.map(|a| a / 2.0);
    let [x1, x2, x3] = x;
    let b2 = a2 * (x2 + a1 * x1) + a1 * x2;
    let phi2 = ta * x1.sin() + tb * x2 - b2;
    let omega2 = x3 - ta * x1.sin() - tb * x2;
    let dphi2_dx1 = ta * x1.cos() - a2 * a1;
    let dphi2_dx2 = tb - a2 - a1;
    let b3 = a3 * (x3 - phi2) - (dphi2_dx1 * x2 + dphi2_dx2 * omega2);
    let gamma3 = -tc * x2 - td * x3;
    let scale = (tc * x2).abs() + (td * x3).abs() + (a3 * x3).abs() + (a3 * phi2).abs() + (dphi2_dx1 * x2).abs()
        + (dphi2_dx2 * x3).abs() + (dphi2_dx2 * ta).abs() + (dphi2_dx2 * tb * x2).abs();
    (-(gamma3 + b3), scale)
}

#[test]
fn e3_matches_hand_derived_law() {
    let mut r = rng();
    for i in 0..300 {
        // The paper's parameters first, then random ones.
        let p = if i < 50 {
            DcMotor::paper(cube(&mut r, 0.1, 40.0))
        } else {
            DcMotor {
                theta_a: r.random_range(0.0..50.0),
                theta_b: r.random_range(0.0..2.0),
                theta_c: r.random_range(0.0..5.0),
                theta_d: r.random_range(0.0..5000.0),
                alpha: cube(&mut r, 0.1, 40.0),
            }
        };
        let x = [r.random_range(-3.2..3.2), r.random_range(-10.0..10.0), r.random_range(-50.0..50.0)];
        let (want, scale) = dc_motor_reference(&p, x);
        assert_close("E3 u", p.control(&x), want, scale, 1e-12);
    }
}

// ---------- the closed loop, for every system --------------------------------------------------

/// Largest |d/dt ζ(x) − A(x) ζ(x)| relative to the scale, at `x`, under `controller`.
fn identity_residual<const N: usize, S: PiSystem<N>>(sys: &S, controller: &impl Controller<N>, x: &[f64; N]) -> f64 {
    let u = controller.control(x);
    let f = sys.dynamics(x, u);
    let norm_x = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let norm_f = f.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let h = 1e-3 * (1.0 + norm_x) / norm_f;
    let at = |s: f64| sys.zeta(&core::array::from_fn(|i| x[i] + s * f[i]));
    let (p2, p1, m1, m2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
    let zeta = sys.zeta(x);
    let a = sys.zeta_matrix(x);
    let mut worst: f64 = 0.0;
    for m in 0..N {
        let derivative = (-p2[m] + 8.0 * p1[m] - 8.0 * m1[m] + m2[m]) / (12.0 * h);
        let a_zeta: f64 = (0..N).map(|k| a[m][k] * zeta[k]).sum();
        let scale = 1.0 + a_zeta.abs() + (0..N).map(|k| (a[m][k] * zeta[k]).abs()).sum::<f64>() + zeta[m].abs() / h * 1e-12;
        worst = worst.max((derivative - a_zeta).abs() / scale);
    }
    worst
}

fn check_system<const N: usize, S: PiSystem<N>>(name: &str, sys: &S, sample: impl Fn(&mut StdRng) -> [f64; N]) {
    let mut r = rng();
    for _ in 0..200 {
        let x = sample(&mut r);
        let res = identity_residual(sys, sys, &x);
        assert!(res <= 1e-7, "{name}: ζ' ≠ A(x)ζ at {x:?}: residual {res:e}");
        // virtual_controls and zeta agree: ζ_m = x_m − φ_{m−1}.
        let (phi, zeta) = (sys.virtual_controls(&x), sys.zeta(&x));
        assert_eq!(phi[0], 0.0);
        for m in 0..N {
            assert_close(&format!("{name} ζ_{}", m + 1), zeta[m], x[m] - phi[m], 1.0 + x[m].abs() + phi[m].abs(), 1e-15);
        }
        let storage = 0.5 * zeta.iter().map(|z| z * z).sum::<f64>();
        assert_close(&format!("{name} storage"), sys.storage(&x), storage, storage.max(1e-300), 1e-14);
        // try_control agrees with control where the law is regular.
        assert_eq!(sys.try_control(&x), Ok(sys.control(&x)));
    }
    // The equilibrium: ζ(x*) = 0 and x* is a rest point of the closed loop.
    let x_star = sys.equilibrium();
    let scale = 1.0 + x_star.iter().map(|v| v.abs()).sum::<f64>();
    for (m, z) in sys.zeta(&x_star).iter().enumerate() {
        assert!(z.abs() <= 1e-13 * scale, "{name}: ζ_{}(x*) = {z:e}", m + 1);
    }
    let rest = sys.dynamics(&x_star, sys.control(&x_star));
    for (i, v) in rest.iter().enumerate() {
        assert!(v.abs() <= 1e-12 * scale, "{name}: x_{}' at x* = {v:e}", i + 1);
    }
    // A(x) has the documented shape.
    let a = sys.zeta_matrix(&sample(&mut r));
    for (m, row) in a.iter().enumerate() {
        for (k, entry) in row.iter().enumerate() {
            if k != m && k != m + 1 {
                assert_eq!(*entry, 0.0, "{name}: A[{m}][{k}] must be zero");
            }
        }
    }
}

#[test]
fn e1_closed_loop_identity() {
    let sys = Exa2 { alpha: [12.0, 12.0, 4.0] };
    check_system("E1", &sys, |r| core::array::from_fn(|_| r.random_range(-2.0..2.0)));
    assert_eq!(sys.equilibrium(), [0.0; 3]);
}

#[test]
fn e2_closed_loop_identity_and_equilibrium() {
    let sys = MagLev { alpha: [2.0, 3.0, 5.0], ..MagLev::paper() };
    check_system("E2", &sys, |r| [r.random_range(-1.0..1.0), r.random_range(-5.0..5.0), r.random_range(1.0..300.0)]);
    let x_star = sys.equilibrium();
    assert!(x_star[0] == 0.0 && x_star[1] == 0.0);
    assert_close("E2 x3*", x_star[2], 2.0 * 2.0 * 3.0 * 9.81, 117.72, 1e-15);
    // ϑ_1 = 1/m_b, ϑ_2 = 1/(2 c_c) on the superdiagonal.
    let a = sys.zeta_matrix(&[0.3, 0.1, 50.0]);
    assert_close("A[0][1]", a[0][1], 1.0 / 3.0, 1.0, 1e-16);
    assert_close("A[1][2]", a[1][2], 0.25, 1.0, 1e-16);
    assert_close("A[2][2]", a[2][2], -2.5, 1.0, 1e-16);
}

#[test]
fn e3_closed_loop_identity() {
    let sys = DcMotor::paper([10.0, 20.0, 30.0]);
    check_system("E3", &sys, |r| [r.random_range(-3.0..3.0), r.random_range(-10.0..10.0), r.random_range(-50.0..50.0)]);
}

#[test]
fn scalar_system_closed_loop_identity() {
    let sys = Scalar1 { k: 1.7, alpha: [3.0] };
    check_system("n=1", &sys, |r| [r.random_range(-5.0..5.0)]);
    // n = 1 by hand: u = −(k sin x + (α/2) x)/(2 + cos x).
    for x in [-2.0, -0.3, 0.0, 0.8, 4.0] {
        let want = -(1.7 * f64::sin(x) + 1.5 * x) / (2.0 + f64::cos(x));
        assert_close("n=1 u", sys.control(&[x]), want, 1.0 + want.abs(), 1e-15);
    }
}

#[test]
fn seven_state_system_with_state_dependent_couplings() {
    let sys = Chain7 { c: 0.8, alpha: [2.0, 3.0, 4.0, 2.5, 3.5, 2.0, 5.0] };
    check_system("n=7", &sys, |r| core::array::from_fn(|_| r.random_range(-1.0..1.0)));
    // ϑ_1 = 2 + cos x1 is state dependent: it shows on A's superdiagonal.
    let x = [0.4, -0.2, 0.1, 0.3, -0.5, 0.2, 0.0];
    assert_close("ϑ_1", sys.zeta_matrix(&x)[0][1], 2.0 + f64::cos(0.4), 3.0, 1e-15);
}

/// ζ_12 holds eleventh derivatives of the dynamics and u is large (≈3e4 at |x| ≈ 0.3), so the
/// fixed step of `identity_residual` (scaled by 1/‖f‖) is dominated by rounding. Here the step
/// is chosen per state: five-point estimates on a ladder h_k = 1e-2·2^{−k} (time units), and
/// the estimate where consecutive rungs agree best — where truncation and rounding balance.
/// The observed agreement is ~1e-12 relative; 1e-8 bounds it with a wide margin.
#[test]
fn chain_12_closed_loop_identity() {
    let sys = Chain12 { alpha: [2.0; 12] };
    let mut r = rng();
    for _ in 0..50 {
        let x: [f64; 12] = core::array::from_fn(|_| r.random_range(-0.5..0.5));
        let f = sys.dynamics(&x, sys.control(&x));
        let (zeta, a) = (sys.zeta(&x), sys.zeta_matrix(&x));
        let estimates: Vec<[f64; 12]> = (0..16)
            .map(|k| {
                let h = 1e-2 * 0.5f64.powi(k);
                let at = |s: f64| sys.zeta(&core::array::from_fn(|i| x[i] + s * f[i]));
                let (p2, p1, m1, m2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
                core::array::from_fn(|m| (-p2[m] + 8.0 * p1[m] - 8.0 * m1[m] + m2[m]) / (12.0 * h))
            })
            .collect();
        for m in 0..12 {
            let (k, _) = (0..15)
                .map(|k| (k, (estimates[k][m] - estimates[k + 1][m]).abs()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            let derivative = estimates[k + 1][m];
            let a_zeta: f64 = (0..12).map(|j| a[m][j] * zeta[j]).sum();
            let scale = 1.0 + a_zeta.abs() + (0..12).map(|j| (a[m][j] * zeta[j]).abs()).sum::<f64>();
            assert!((derivative - a_zeta).abs() <= 1e-8 * scale, "chain-12 row {}: ζ' = {derivative}, Aζ = {a_zeta} at {x:?}", m + 1);
        }
    }
    let x_star = sys.equilibrium();
    assert_eq!(x_star, [0.0; 12]);
    assert_eq!(sys.dynamics(&x_star, sys.control(&x_star)), [0.0; 12]);
}

/// The identity check is sharp: a controller off by 1 % fails it by far.
#[test]
fn identity_check_detects_a_wrong_law() {
    struct Perturbed<'a>(&'a MagLev);
    impl Controller<3> for Perturbed<'_> {
        fn control(&self, x: &[f64; 3]) -> f64 {
            self.0.control(x) * 1.01 + 0.01
        }
        fn try_control(&self, x: &[f64; 3]) -> Result<f64, pi_runtime::ControlError> {
            Ok(self.control(x))
        }
    }
    let sys = MagLev::paper();
    let x = [0.2, -0.4, 90.0];
    assert!(identity_residual(&sys, &sys, &x) <= 1e-7);
    assert!(identity_residual(&sys, &Perturbed(&sys), &x) > 1e-3);
}

// ---------- try_control errors ---------------------------------------------------------------

#[test]
fn try_control_reports_singular_and_non_finite_cases() {
    use pi_runtime::ControlError;
    let maglev = MagLev::paper();
    // λ = 2√x3 vanishes at x3 = 0.
    assert!(matches!(maglev.try_control(&[0.0, 0.0, 0.0]), Err(ControlError::SingularInputGain { .. })));
    // √ of a negative number: λ is NaN, reported as singular, not as a value.
    assert!(matches!(maglev.try_control(&[0.0, 0.0, -1.0]), Err(ControlError::SingularInputGain { .. })));
    assert_eq!(maglev.try_control(&[f64::NAN, 0.0, 1.0]), Err(ControlError::NonFiniteState { index: 0 }));
    assert_eq!(maglev.try_control(&[0.0, 0.0, f64::INFINITY]), Err(ControlError::NonFiniteState { index: 2 }));
    assert!(maglev.control(&[0.0, 0.0, 0.0]).is_infinite() || maglev.control(&[0.0, 0.0, 0.0]).is_nan());
    // A coupling that vanishes: ϑ_1 = 1/m_b with m_b huge.
    let flat = MagLev { m_b: 1e12, ..maglev };
    assert!(matches!(flat.try_control(&[0.0, 0.0, 1.0]), Err(ControlError::SingularCoupling { equation: 1, .. })));
    // Overflow to infinity is a non-finite output.
    let big = Exa2 { alpha: [1.0; 3] };
    assert!(matches!(big.try_control(&[1e120, 0.0, 0.0]), Err(ControlError::NonFiniteOutput { .. })));
}

