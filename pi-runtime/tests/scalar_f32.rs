//! f32 systems in the runtime: a hand-written `scalar = f32` plant and law (E2, magnetic
//! levitation) simulated with f32 arithmetic throughout and compared with the f64 original,
//! and checked by the same functions as an f64 system.

// NaN must fail the singularity test, hence `!(a >= b)`.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod common;

use pi_runtime::check::{linearize, zeta_residual, Verdict};
use pi_runtime::integrate::{Integrator, Rk4};
use pi_runtime::simulate::{Settling, Simulation};
use pi_runtime::{ControlError, Controller, PiSystem, Plant, Scalar};

common::maglev_by_hand!(
    /// E2 in f32, written the way `#[pi_system(scalar = f32)]` writes it: every operation in f32.
    MagLev32, f32
);

/// The classical RK4 tableau written out in f32, as the oracle for the runtime's f32 step (which
/// examples/firmware runs on the chip).
fn rk4_f32<const N: usize>(f: impl Fn(&[f32; N]) -> [f32; N], x: &[f32; N], h: f32) -> [f32; N] {
    let add = |a: &[f32; N], s: f32, k: &[f32; N]| -> [f32; N] { core::array::from_fn(|i| a[i] + s * k[i]) };
    let k1 = f(x);
    let k2 = f(&add(x, 0.5 * h, &k1));
    let k3 = f(&add(x, 0.5 * h, &k2));
    let k4 = f(&add(x, h, &k3));
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

const X0: [f64; 3] = [0.1, -0.2, 100.0];

#[test]
fn the_f32_step_is_the_classical_tableau_bit_for_bit() {
    let ml = MagLev32::paper();
    let f = |x: &[f32; 3]| ml.dynamics(x, ml.control(x));
    let mut a = X0.map(|v| v as f32);
    let mut b = a;
    for _ in 0..2000 {
        a = Rk4.step(f, &a, 1e-3);
        b = rk4_f32(f, &b, 1e-3);
        assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));
    }
}

#[test]
fn the_f32_law_simulated_on_the_host_matches_the_f64_one_to_f32_precision() {
    let (ml32, ml64) = (MagLev32::paper(), common::MagLev::paper());
    let sim64 = Simulation::new().dt(1e-3).duration(20.0).zero_order_hold(1e-2);
    let sim32: Simulation<Rk4, f32> = sim64.scalar::<f32>();
    let x_star32 = ml32.equilibrium();
    let mut settle32 = Settling::relative(x_star32, 1e-4f32);
    let mut worst = 0.0f64;
    let mut traj64 = Vec::new();
    sim64.run(&ml64, &ml64, X0, |s| traj64.push(*s)).unwrap();
    let mut k = 0;
    let out32 = sim32
        .run(&ml32, &ml32, X0.map(|v| v as f32), |s| {
            settle32.observe(s);
            // Same schedule: sample k of both runs is at the same time.
            let s64 = &traj64[k];
            assert!((s.t as f64 - s64.t).abs() <= 1e-6 * (1.0 + s64.t));
            for i in 0..3 {
                let d = (s.x[i] as f64 - s64.x[i]).abs() / (1.0 + s64.x[i].abs());
                worst = worst.max(d);
            }
            k += 1;
        })
        .unwrap();
    assert_eq!(k, traj64.len());
    // Near x* the stiff term −(2R_c/c_c)(1 − x1)x3 ≈ −1177 cancels against λu in x3', so f32
    // leaves an absolute error of ~ε_f32·1177 ≈ 1.4e-4 there, which the loop (rate α/2 = 1)
    // turns into state offsets of that size (measured: 1.9e-4 in x2). The runs must agree to
    // 1e-3, and not to 1e-9 (were the f32 run secretly f64, they would agree to rounding).
    assert!(worst < 1e-3, "f32 vs f64 relative difference {worst:e}");
    assert!(worst > 1e-9, "the f32 run must be f32: difference {worst:e}");
    assert!(settle32.settling_time().is_some(), "f32 run settles near x*");
    assert!(out32.last.x[2] > 100.0 && out32.peak_abs_u > 0.0);
    // `scalar::<f32>()` kept the schedule: 20 s in steps of 1e-3 (the hold period over ten
    // steps, so the step and the end time are the f32 roundings of 1e-3 and 20).
    assert_eq!(out32.steps, 20_000);
    assert!((out32.step - 1e-3).abs() <= 1e-9 && (out32.last.t - 20.0).abs() <= 1e-4, "{out32:?}");
}

#[test]
fn checks_take_an_f32_system_and_compute_in_f64() {
    let ml = MagLev32::paper();
    let x_star = ml.equilibrium();
    // The Jacobian from f32 evaluations with the f32 step 2^-5: ~ε_f32^{4/5}·scale ≈ 1e-4 here.
    let j = linearize(&ml, &ml, &x_star).unwrap();
    let c = pi_runtime::check::characteristic_polynomial(&j);
    for (x, y) in c.iter().zip([1.0, 3.0, 3.0]) {
        assert!((x - y).abs() < 1e-3, "{c:?}");
    }
    // ζ' = A(x)ζ holds to f32 precision (measured 2.4e-6 ≈ ε_f32^{4/5}), and fails for a wrong
    // A (α_2/2 = 2 instead of 1): the residual is then |ζ2|/(1 + |ζ'| + |Aζ|) ≈ 0.2 at x.
    for x in [[0.1f32, 0.2, 100.0], [-0.3, 1.0, 20.0], [0.0, 0.0, 117.72]] {
        let r = zeta_residual(&ml, &x).unwrap();
        assert!(r < 1e2 * f32::EPS.powf(0.8), "residual {r:e} at {x:?}");
    }
    struct WrongA(MagLev32);
    common::pass_through_loop!(WrongA, 3, f32);
    impl PiSystem<3, f32> for WrongA {
        common::pass_through!(3, f32: virtual_controls, zeta, storage, equilibrium);
        fn zeta_matrix(&self, x: &[f32; 3]) -> [[f32; 3]; 3] {
            let mut a = self.0.zeta_matrix(x);
            a[1][1] = -2.0;
            a
        }
    }
    let r = zeta_residual(&WrongA(ml), &[0.5f32, 1.0, 100.0]).unwrap();
    assert!(r > 1e-2, "the oracle must see the wrong A in f32 too: {r:e}");
}

#[test]
fn an_f32_system_is_certified_with_f32_tolerances_and_an_f32_sweep() {
    use pi_runtime::check::{certify, CertifyOptions};
    let options = CertifyOptions::new([-0.3f32, -1.0, 60.0], [0.3, 1.0, 150.0]);
    // The paper's equal gains: a triple eigenvalue (Jordan block) that f32 differences cannot
    // pin down directly; the similarity T'J = A(x*)T' gives it exactly.
    let equal = certify(&MagLev32::paper(), &options);
    assert!(equal.is_certified() && equal.failures().is_empty(), "{equal}");
    assert_eq!(equal.similarity.decision(), pi_runtime::check::Decision::Pass, "{equal}");
    let ml = MagLev32 { alpha: [2.0, 3.0, 4.0], ..MagLev32::paper() };
    let cert = certify(&ml, &options);
    println!("{cert}");
    assert_eq!(cert.scalar, "f32");
    assert!(cert.is_certified(), "{cert}");
    // The f32 law's identity residual is f32-sized, far above an f64 law's 1e-12, and within the
    // tolerance its own rounding explains; the check still resolves 2e-3 of the identity's terms
    // (each derivative's error is at least the disagreement of two step sequences, which f32
    // rounding makes about as large as the error itself: 1.4e-3 measured).
    assert!(cert.zeta.max > 1e-9 && cert.zeta.worst_ratio <= 1.0, "{}", cert.zeta.max);
    assert!(cert.zeta.resolution < 2e-3 && cert.zeta.resolved >= pi_runtime::check::MIN_RESOLVED, "{cert}");
}

/// W2a (relative degree 2) in f32: Ψ1 = x1 + x2, Ψ2 = F1 + x3 + a1Ψ1,
/// u = −((−1 + 2x1 + x2 + a1)F1 + (x1 + a1)x3 + a2Ψ2).
struct W2a32 {
    alpha: [f32; 2],
}

impl W2a32 {
    fn f1(x: &[f32; 3]) -> f32 {
        -x[0] + x[0] * x[0] + x[0] * x[1]
    }
}

impl Plant<3, f32> for W2a32 {
    fn dynamics(&self, x: &[f32; 3], u: f32) -> [f32; 3] {
        [Self::f1(x), x[2], u]
    }
}

impl Controller<3, f32> for W2a32 {
    fn control(&self, x: &[f32; 3]) -> f32 {
        use pi_runtime::ManifoldChain;
        let (a1, a2) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0);
        -((-1.0 + 2.0 * x[0] + x[1] + a1) * Self::f1(x) + (x[0] + a1) * x[2] + a2 * self.manifolds(x)[1])
    }
    fn try_control(&self, x: &[f32; 3]) -> Result<f32, ControlError> {
        Ok(self.control(x))
    }
}

impl pi_runtime::ManifoldChain<3, 2, f32> for W2a32 {
    fn manifolds(&self, x: &[f32; 3]) -> [f32; 2] {
        let psi1 = x[0] + x[1];
        [psi1, Self::f1(x) + x[2] + self.alpha[0] / 2.0 * psi1]
    }
    fn manifold_matrix(&self) -> [[f32; 2]; 2] {
        [[-self.alpha[0] / 2.0, 1.0], [0.0, -self.alpha[1] / 2.0]]
    }
}

#[test]
fn an_f32_manifold_chain_is_certified_with_its_residual_eigenvalue() {
    use pi_runtime::check::{certify, CertifyOptions};
    let w = W2a32 { alpha: [8.0, 12.0] };
    let cert = certify(&w, &CertifyOptions::new([-0.5f32; 3], [0.5; 3]));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    assert_eq!(cert.scalar, "f32");
    // The residual eigenvalue −1 from f32 evaluations: ~scale·ε_f32^{4/5}.
    let res = cert.linearisation.unwrap().residual_eigenvalues()[0];
    assert!((res.re + 1.0).abs() < 1e-3, "{res:?}");
}

common::certify_by!(MagLev32, 3, f32, pi_runtime::check::Certificate<3>, |s, c, o| pi_runtime::check::design::theorem1(s, c, o));
common::certify_by!(W2a32, 3, f32, pi_runtime::check::ChainCertificate<3, 2>, |s, c, o| pi_runtime::check::design::chain(s, c, o));
