//! Certificates that neither certify a wrong law nor refuse a right one, on plants no other test
//! uses: a 10-state strict-feedback system with trig, exp, tanh, atan and sinh couplings (large
//! Jacobian entries), a DC motor with stiff smoothed Coulomb friction, in f64 and f32, a cart-pole
//! whose residual dynamics are a Jordan block at 0. Each wrong law is refused at the defaults and
//! at every sampling option; each right law certifies.

use pi_runtime::check::{certify, certify_with, design, CertifyOptions, Decision, Item, ResidualStability, Verdict};
use pi_runtime::simulate::Simulation;
use pi_runtime::{pi_system, ControlError, Controller};

#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7, x8, x9, x10],
    input = u,
    gains = alpha,
    dynamics = [
        x1.sin() + x2,
        (2.0 + x1.cos()) * x3 + x2.exp() - 1.0,
        x1 * x3.tanh() + x4,
        (1.5 + x2.sin()) * x5 + x4.atan(),
        x3 * x5.sinh() + x6,
        (2.0 + x1.tanh()) * x7 + x2 * x6.sin(),
        x7 * x7.exp() + x8,
        (1.0 + 0.5 * x8.cos()) * x9 + x7.atan() * x8,
        x9.sinh() + x10,
        x9 * x10.tanh() + (2.0 + x1.sin()) * u,
    ],
)]
pub struct Ten {
    pub alpha: [f64; 10],
}

fn ten() -> Ten {
    Ten { alpha: [2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0] }
}

/// A law off by `gain · x_k` (k 0-based).
struct Off<'a, C> {
    law: &'a C,
    k: usize,
    gain: f64,
}

impl<const N: usize, C: Controller<N>> Controller<N> for Off<'_, C> {
    fn control(&self, x: &[f64; N]) -> f64 {
        self.law.control(x) + self.gain * x[self.k]
    }
    fn try_control(&self, x: &[f64; N]) -> Result<f64, ControlError> {
        self.law.try_control(x).map(|u| u + self.gain * x[self.k])
    }
}

/// The sampling options every wrong law must be refused at.
fn samplings<const N: usize>(lo: f64, hi: f64) -> Vec<(&'static str, CertifyOptions<N>)> {
    let o = || CertifyOptions::new([lo; N], [hi; N]).simulation(Simulation::new().dt(1e-3).duration(2.0));
    vec![
        ("defaults", CertifyOptions::new([lo; N], [hi; N])),
        ("grid(1)", o().grid(1)),
        ("grid(2)", o().grid(2)),
        ("starts(1)", o().starts(1)),
        ("starts(4)", o().starts(4)),
    ]
}

#[test]
fn ten_state_law_plus_3_x10_is_refused_at_every_sampling() {
    let p = ten();
    let law = p.law();
    let off = Off { law: &law, k: 9, gain: 3.0 };
    for (name, options) in samplings::<10>(-0.02, 0.02) {
        let cert = certify_with(&p, &off, &options);
        let f = cert.failures();
        println!("{name}: {}", cert.to_string().lines().last().unwrap());
        assert!(!cert.is_certified(), "{name}: {cert}");
        assert!(f.failed(Item::AssignedEigenvalues), "{name}: the similarity at x* sees the wrong law: {cert}");
        assert_eq!(cert.similarity.decision(), Decision::Fail, "{name}: {cert}");
    }
}

#[test]
fn ten_state_law_off_by_a_small_multiple_of_one_state_is_refused() {
    let p = ten();
    let law = p.law();
    // The law's own terms reach ~1e5·|x| here, so an error has to clear the identity's resolution
    // (~1e-7 of the terms) to be seen: 0.3·x_k does; much smaller ones can be missed.
    for (k, gain) in [(0usize, 0.3), (9, 0.3)] {
        let off = Off { law: &law, k, gain };
        for (name, options) in samplings::<10>(-0.02, 0.02) {
            let cert = certify_with(&p, &off, &options);
            assert!(cert.failures().failed(Item::Identity), "{name}, {gain}·x{}: {cert}", k + 1);
            assert_eq!(cert.similarity.decision(), Decision::Fail, "{name}, {gain}·x{}: {cert}", k + 1);
        }
    }
}

#[test]
fn ten_state_right_law_certifies_with_the_defaults() {
    // Its linearisation's eigenvalues have condition numbers up to 4e7; the similarity
    // T'J = A(x*)T' is what pins them to −α_m/2 (here the direct match passes too).
    let p = ten();
    let cert = certify(&p, &CertifyOptions::new([-0.005; 10], [0.005; 10]));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    assert!(cert.zeta.resolved >= 40, "{cert}");
    assert_eq!(cert.similarity.decision(), Decision::Pass, "{cert}");
    assert!(cert.similarity.triangular && cert.similarity.resolution < 1e-9, "{cert}");
    assert_eq!(cert.sweep.runs, pi_runtime::check::DEFAULT_STARTS, "starts do not grow with N");
}

/// The design's own closed loop ζ' = A(x)ζ from ζ(x0), with x recovered from ζ through the
/// virtual controls (x_m = ζ_m + φ_{m−1}(x_1..x_{m−1})): the largest |u| at the steps over `t`
/// time units, and ζ at the end.
/// A(x) is upper bidiagonal with bounded entries here, so this run is well conditioned where the
/// one in x is not.
fn peak_input_in_zeta_coordinates(p: &Ten, x0: &[f64; 10], t: f64, dt: f64) -> (f64, [f64; 10]) {
    let x_of = |z: &[f64; 10]| {
        let mut x = [0.0; 10];
        for m in 0..10 {
            x[m] = z[m] + p.virtual_controls(&x)[m];
        }
        x
    };
    let rate = |z: &[f64; 10]| -> [f64; 10] {
        let a = p.zeta_matrix(&x_of(z));
        core::array::from_fn(|i| (0..10).map(|j| a[i][j] * z[j]).sum())
    };
    let mut z = p.zeta(x0);
    let mut peak = 0.0f64;
    for _ in 0..(t / dt) as usize {
        let k1 = rate(&z);
        let k2 = rate(&core::array::from_fn(|i| z[i] + 0.5 * dt * k1[i]));
        let k3 = rate(&core::array::from_fn(|i| z[i] + 0.5 * dt * k2[i]));
        let k4 = rate(&core::array::from_fn(|i| z[i] + dt * k3[i]));
        z = core::array::from_fn(|i| z[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        peak = peak.max(p.control(&x_of(&z)).abs());
    }
    (peak, z)
}

#[test]
fn from_a_wider_box_the_ten_state_sweep_refuses_for_a_real_reason() {
    // From ±0.02, ζ(x0) reaches 7e2 (the law's terms are ~1e5·|x|); the closed loop converges
    // in ζ, but on the way through x10 ≈ 1e38 with |u| ≈ 1e23, which no simulation in x follows.
    // The identity and the eigenvalues pass; the sweep alone refuses.
    let p = ten();
    let cert = certify(&p, &CertifyOptions::new([-0.02; 10], [0.02; 10]));
    println!("{cert}");
    let f = cert.failures();
    assert!(!f.contains(Item::Identity) && !f.contains(Item::AssignedEigenvalues), "{cert}");
    assert!(f.failed(Item::Sweep) && cert.sweep.left_domain > 0, "{cert}");
    let x0 = cert.sweep.first_not_converged.expect("a run that did not converge");
    let (coarse, fine) = (peak_input_in_zeta_coordinates(&p, &x0, 0.5, 1e-3), peak_input_in_zeta_coordinates(&p, &x0, 0.5, 5e-4));
    let moved = (0..10).fold(0.0f64, |m, i| m.max((coarse.1[i] - fine.1[i]).abs() / (1.0 + fine.1[i].abs())));
    assert!(moved < 1e-6, "the ζ run is resolved: its end moves by {moved:e} when dt halves");
    assert!(coarse.0.min(fine.0) > 1e15, "the true closed loop needs |u| = {:e}", fine.0);
}

/// An 8-state strict-feedback chain with mild trig, tanh, atan and exp couplings.
#[pi_system(
    state = [x1, x2, x3, x4, x5, x6, x7, x8],
    input = u,
    gains = alpha,
    dynamics = [
        x2 + 0.3 * x1.sin(),
        x3 + 0.2 * x1 * x2.tanh(),
        x4 + 0.2 * x3.atan(),
        x5 + 0.1 * (x4.exp() - 1.0),
        x6 + 0.2 * x5.sin() * x1,
        x7 + 0.1 * x6.tanh(),
        x8 + 0.1 * x7.atan(),
        (1.5 + 0.5 * x1.cos()) * u + 0.2 * x8.sin(),
    ],
)]
pub struct Eight {
    pub alpha: [f64; 8],
}

#[test]
fn eight_state_right_law_certifies_with_the_defaults() {
    let p = Eight { alpha: [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5] };
    let options = CertifyOptions::new([-0.1; 8], [0.1; 8]);
    let cert = certify(&p, &options);
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    assert_eq!(cert.sweep.runs, pi_runtime::check::DEFAULT_STARTS, "starts do not grow with N");
    let staged = certify_with(&p, &p.law(), &options);
    assert!(staged.is_certified(), "{staged}");
    // Off by 0.05·x8: refused at the identity, at every sampling.
    let law = p.law();
    let off = Off { law: &law, k: 7, gain: 0.05 };
    for (name, options) in samplings::<8>(-0.1, 0.1) {
        let cert = certify_with(&p, &off, &options);
        assert!(cert.failures().failed(Item::Identity), "{name}: {cert}");
    }
}

/// E3's DC motor with smoothed Coulomb friction `fc·tanh(w/0.01)` on the shaft, declared in f64
/// and (`scalar = f32`) in f32 from one text.
macro_rules! friction_motor {
    ($name:ident: $t:ident $(, $key:ident = $value:ident)?) => {
        #[pi_system(
            state = [x1, x2, x3],
            input = u,
            gains = alpha,
            $($key = $value,)?
            dynamics = [x2, x3 - theta_a * x1.sin() - theta_b * x2 - fc * (x2 / 0.01).tanh(), -theta_c * x2 - theta_d * x3 + u],
        )]
        pub struct $name {
            pub theta_a: $t,
            pub theta_b: $t,
            pub theta_c: $t,
            pub theta_d: $t,
            pub fc: $t,
            pub alpha: [$t; 3],
        }
    };
}
friction_motor!(FrictionMotor: f64);
friction_motor!(FrictionMotor32: f32, scalar = f32);

const MOTOR_BOX: ([f64; 3], [f64; 3]) = ([-0.5, -1.0, -2.0], [0.5, 1.0, 2.0]);

#[test]
fn stiff_friction_motor_certifies_in_f64_and_f32() {
    let p = FrictionMotor { theta_a: 1.0, theta_b: 0.5, theta_c: 1.0, theta_d: 2.0, fc: 0.5, alpha: [20.0, 40.0, 80.0] };
    let cert = certify(&p, &CertifyOptions::new(MOTOR_BOX.0, MOTOR_BOX.1));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    for (e, want) in cert.matched.iter().zip([-10.0, -20.0, -40.0]) {
        assert!((e.computed.re - want).abs() < 1e-6, "{e:?}");
    }
    let p32 = FrictionMotor32 { theta_a: 1.0, theta_b: 0.5, theta_c: 1.0, theta_d: 2.0, fc: 0.5, alpha: [20.0, 40.0, 80.0] };
    let lo = MOTOR_BOX.0.map(|v| v as f32);
    let hi = MOTOR_BOX.1.map(|v| v as f32);
    let cert = certify(&p32, &CertifyOptions::new(lo, hi));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    for (e, want) in cert.matched.iter().zip([-10.0, -20.0, -40.0]) {
        assert!((e.computed.re - want).abs() < 1e-2, "{e:?}");
    }
}

#[test]
fn friction_motor_with_a_gain_claimed_one_percent_off_is_refused() {
    // The law of α = (20, 40, 80) against a design that claims α_3 = 80.8.
    let p = FrictionMotor { theta_a: 1.0, theta_b: 0.5, theta_c: 1.0, theta_d: 2.0, fc: 0.5, alpha: [20.0, 40.0, 80.8] };
    let law = FrictionMotor { alpha: [20.0, 40.0, 80.0], ..p };
    for (name, options) in samplings::<3>(-0.5, 0.5) {
        let cert = certify_with(&p, &law, &options);
        assert!(cert.failures().failed(Item::Identity), "{name}: {cert}");
    }
}

/// The 3-state Theorem 1 law of `x1' = −x1³ + x2, x2' = x3, x3' = u` by hand, α = (2, 4, 6), with
/// the Lie term `φ_2'` of b_3 optionally dropped (docs/method.md §1).
struct Cubic3 {
    drop_lie_term: bool,
}

impl Cubic3 {
    const A: [f64; 3] = [1.0, 2.0, 3.0]; // α_m/2
    fn law(&self, x: &[f64; 3]) -> f64 {
        let [a1, a2, a3] = Self::A;
        let f1 = -x[0].powi(3) + x[1];
        // φ_1 = x1³ − a1 x1 (γ_1 + b_1 = 0 with b_1 = a1 x1), ζ2 = x2 − φ_1.
        let phi1 = x[0].powi(3) - a1 * x[0];
        let dphi1 = 3.0 * x[0] * x[0] - a1;
        let z2 = x[1] - phi1;
        // φ_2 = −b_2 = −(a2 ζ2 − φ_1'), φ_1' = dphi1·f1.
        let phi2 = -(a2 * z2 - dphi1 * f1);
        let z3 = x[2] - phi2;
        // φ_2' = ∂φ_2/∂x1·f1 + ∂φ_2/∂x2·x2' with x2' = x3.
        let d2_dx1 = a2 * dphi1 + 6.0 * x[0] * f1 + dphi1 * (-3.0 * x[0] * x[0]);
        let d2_dx2 = -a2 + dphi1;
        let lie = if self.drop_lie_term { d2_dx1 * f1 } else { d2_dx1 * f1 + d2_dx2 * x[2] };
        -(a3 * z3 - lie)
    }
}

#[pi_system(state = [x1, x2, x3], input = u, gains = alpha, dynamics = [-x1.powi(3) + x2, x3, u])]
pub struct CubicChain {
    pub alpha: [f64; 3],
}

impl Controller<3> for Cubic3 {
    fn control(&self, x: &[f64; 3]) -> f64 {
        self.law(x)
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        Ok(self.law(x))
    }
}

#[test]
fn a_dropped_lie_term_is_refused_and_the_full_law_certifies() {
    let sys = CubicChain { alpha: [2.0, 4.0, 6.0] };
    let right = certify_with(&sys, &Cubic3 { drop_lie_term: false }, &CertifyOptions::new([-0.5; 3], [0.5; 3]));
    assert!(right.is_certified(), "{right}");
    for (name, options) in samplings::<3>(-0.5, 0.5) {
        let cert = certify_with(&sys, &Cubic3 { drop_lie_term: true }, &options);
        assert!(cert.failures().failed(Item::Identity), "{name}: {cert}");
    }
}

/// M1 (docs/examples.md) in the manifold form: a rate claimed 1 % off is refused.
#[pi_system(state = [x1, x2], input = u, manifold = x2 + x1 * x1, rate = alpha,
    dynamics = [-x1 + x1.powi(3) * x2, u])]
pub struct M1 {
    pub alpha: f64,
}

#[test]
fn a_manifold_rate_off_by_one_percent_is_refused() {
    let m = M1 { alpha: 4.0 };
    let o = || CertifyOptions::new([-0.5; 2], [0.5; 2]).simulation(Simulation::new().dt(1e-3).duration(2.0));
    assert!(certify(&m, &CertifyOptions::new([-0.5; 2], [0.5; 2])).is_certified());
    for (name, options) in [("defaults", CertifyOptions::new([-0.5; 2], [0.5; 2])), ("grid(1)", o().grid(1)), ("starts(1)", o().starts(1))] {
        let cert = design::manifold(&m, &m, 4.04, &options);
        assert!(cert.failures().failed(Item::Identity), "{name}: {cert}");
    }
}

/// A cart-pole (cart x, v; pole θ, ω) with the chain design on Ψ_1 = θ (relative degree 2): the
/// cart is left to itself, a double zero eigenvalue with one eigenvector (x drifts with v).
#[pi_system(
    state = [x, v, th, om],
    input = u,
    manifold = th,
    rate = alpha,
    dynamics = [
        v,
        (u + m * l * om * om * th.sin() - m * g * th.sin() * th.cos()) / (mc + m * th.sin() * th.sin()),
        om,
        (-u * th.cos() - m * l * om * om * th.sin() * th.cos() + (mc + m) * g * th.sin()) / (l * (mc + m * th.sin() * th.sin())),
    ],
)]
pub struct CartPole {
    pub m: f64,
    pub mc: f64,
    pub l: f64,
    pub g: f64,
    pub alpha: [f64; 2],
}

#[test]
fn a_defective_zero_eigenvalue_is_unstable_not_marginal() {
    let cp = CartPole { m: 0.2, mc: 1.0, l: 0.5, g: 9.81, alpha: [4.0, 6.0] };
    let cert = certify(&cp, &CertifyOptions::new([-0.1; 4], [0.1; 4]).simulation(Simulation::new().dt(1e-3).duration(5.0)));
    println!("{cert}");
    let lin = cert.linearisation.expect("x* = 0 is found");
    assert_eq!(lin.stability, ResidualStability::Unstable, "{cert}");
    assert!(lin.defective, "{cert}");
    assert!(cert.to_string().contains("defective"), "{cert}");
    assert!(cert.failures().failed(Item::ResidualEigenvalues));
}

/// An f32 law off by `gain · x_k` (k 0-based).
struct Off32<'a, C> {
    law: &'a C,
    k: usize,
    gain: f32,
}

impl<const N: usize, C: Controller<N, f32>> Controller<N, f32> for Off32<'_, C> {
    fn control(&self, x: &[f32; N]) -> f32 {
        self.law.control(x) + self.gain * x[self.k]
    }
    fn try_control(&self, x: &[f32; N]) -> Result<f32, ControlError> {
        self.law.try_control(x).map(|u| u + self.gain * x[self.k])
    }
}

#[test]
fn f32_maglev_with_equal_gains_certifies_and_a_law_off_by_a_small_term_is_refused() {
    // E2 in f32 with the paper's equal gains α = (2, 2, 2): J has a triple eigenvalue −1, a
    // Jordan block f32 differences cannot pin down (Jordan bound ~0.3 against |λ| = 1). A(x*) is
    // upper bidiagonal, so the similarity T'J = A(x*)T' gives the spectrum exactly; its
    // tolerance follows from the f32 law's measured rounding.
    use pi_control::paper::MagLevF32;
    let e2 = MagLevF32::paper();
    let (lo, hi) = ([-0.3f32, -1.0, 60.0], [0.3f32, 1.0, 150.0]);
    let cert = certify(&e2, &CertifyOptions::new(lo, hi));
    println!("{cert}");
    assert_eq!(cert.scalar, "f32");
    assert!(cert.is_certified(), "{cert}");
    assert_eq!(cert.similarity.decision(), Decision::Pass, "{cert}");
    assert!(cert.matched.iter().all(|m| m.multiplicity == 3), "{cert}");
    // The f32 law's rounding is measured, not assumed: the similarity's worst entry is f32-sized.
    assert!(cert.similarity.residual_at > 1e-7 && cert.similarity.resolution < 1e-3, "{cert}");
    // 0.01·x1 next to the law's own gains (hundreds): refused by the similarity at x*, whatever
    // the sampling.
    let law = MagLevF32::paper();
    let off = Off32 { law: &law, k: 0, gain: 0.01 };
    let o = || CertifyOptions::new(lo, hi).simulation(Simulation::new().dt(1e-3).duration(2.0).scalar::<f32>());
    for (name, options) in [("defaults", CertifyOptions::new(lo, hi)), ("grid(1)", o().grid(1)), ("starts(1)", o().starts(1))] {
        let cert = certify_with(&e2, &off, &options);
        println!("{name}: {}", cert.to_string().lines().last().unwrap());
        assert!(cert.failures().failed(Item::AssignedEigenvalues), "{name}: {cert}");
    }
}
