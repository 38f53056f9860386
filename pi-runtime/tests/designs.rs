//! Residual dynamics and certificates for every design, on hand-written laws of
//! the paper's W2a (relative degree 2), the NT normal form and FF2 (damping), derived from
//! docs/method.md §5–§6 independently of `#[pi_system]`, with companions that must fail.

mod common;

use common::certify_by;
use pi_runtime::check::{
    certify, design, find_equilibrium, manifold_residual, split_linearisation, CertifyOptions, ChainCertificate,
    DampingCertificate, EquilibriumError, Item, ResidualStability, Verdict,
};
use pi_runtime::{ControlError, Controller, DampedSystem, ManifoldChain, ManifoldSystem, Plant};

fn checked(u: f64) -> Result<f64, ControlError> {
    if u.is_finite() {
        Ok(u)
    } else {
        Err(ControlError::NonFiniteOutput { value: u })
    }
}

/// W2a: x1' = F1 = −x1 + x1² + x1x2, x2' = x3, x3' = u; Ψ1 = x1 + x2, rates [α_1, α_2].
/// Ψ2 = F1 + x3 + a1Ψ1; u = −((−1 + 2x1 + x2 + a1)F1 + (x1 + a1)x3 + a2Ψ2) (docs/examples.md,
/// "correct"), a_k = α_k/2. `typo` drops the a1 from the F1 coefficient (one term off).
struct W2a {
    alpha: [f64; 2],
    typo: bool,
}

impl W2a {
    fn f1(x: &[f64; 3]) -> f64 {
        -x[0] + x[0] * x[0] + x[0] * x[1]
    }
}

impl Plant<3> for W2a {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        [Self::f1(x), x[2], u]
    }
}

impl Controller<3> for W2a {
    fn control(&self, x: &[f64; 3]) -> f64 {
        let (a1, a2) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0);
        let psi2 = self.manifolds(x)[1];
        let c1 = -1.0 + 2.0 * x[0] + x[1] + if self.typo { 0.0 } else { a1 };
        -(c1 * Self::f1(x) + (x[0] + a1) * x[2] + a2 * psi2)
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        checked(self.control(x))
    }
}

impl ManifoldChain<3, 2> for W2a {
    fn manifolds(&self, x: &[f64; 3]) -> [f64; 2] {
        let psi1 = x[0] + x[1];
        [psi1, Self::f1(x) + x[2] + self.alpha[0] / 2.0 * psi1]
    }
    fn manifold_matrix(&self) -> [[f64; 2]; 2] {
        [[-self.alpha[0] / 2.0, 1.0], [0.0, -self.alpha[1] / 2.0]]
    }
}

/// NT (docs/examples.md): z' = z² + x1 + z·x2, x1' = x2, x2' = u; Ψ1 = x1 − σ1(z), σ1 = −z − z².
/// Ψ2 = L_fΨ1 + a1Ψ1 = x2 + (1 + 2z)ż + a1Ψ1, L_gΨ2 = M = 1 + z + 2z²,
/// u = −(L_fΨ2 + a2Ψ2)/M; zero dynamics z' = −z/M, so the residual eigenvalue at 0 is −1.
struct Nt {
    alpha: [f64; 2],
}

impl Nt {
    fn zdot(x: &[f64; 3]) -> f64 {
        x[0] * x[0] + x[1] + x[0] * x[2]
    }
}

impl Plant<3> for Nt {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        [Self::zdot(x), x[2], u]
    }
}

impl Controller<3> for Nt {
    fn control(&self, x: &[f64; 3]) -> f64 {
        let (z, x2) = (x[0], x[2]);
        let (a1, a2) = (self.alpha[0] / 2.0, self.alpha[1] / 2.0);
        let zd = Self::zdot(x);
        let dpsi2_dz = 2.0 * zd + (1.0 + 2.0 * z) * (2.0 * z + x2) + a1 * (1.0 + 2.0 * z);
        let dpsi2_dx1 = (1.0 + 2.0 * z) + a1;
        let lf = dpsi2_dz * zd + dpsi2_dx1 * x2;
        let m = 1.0 + z + 2.0 * z * z;
        -(lf + a2 * self.manifolds(x)[1]) / m
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        checked(self.control(x))
    }
}

impl ManifoldChain<3, 2> for Nt {
    fn manifolds(&self, x: &[f64; 3]) -> [f64; 2] {
        let z = x[0];
        let psi1 = x[1] + z + z * z;
        [
            psi1,
            x[2] + (1.0 + 2.0 * z) * Self::zdot(x) + self.alpha[0] / 2.0 * psi1,
        ]
    }
    fn manifold_matrix(&self) -> [[f64; 2]; 2] {
        [[-self.alpha[0] / 2.0, 1.0], [0.0, -self.alpha[1] / 2.0]]
    }
}

/// FF2 (Sepulchre): x1' = x2 − x2²u, x2' = u; S = ½x2² + ½W², W = x1 + x2 + x2³/3,
/// u0 = `nominal`·x2 (−x2 in the paper), u = u0 − L_gS with L_gS = x2 + W;
/// S' = L_fS + L_gS·u0 − (L_gS)² with L_fS = W·x2.
struct Ff2 {
    nominal: f64,
}

impl Ff2 {
    fn w(x: &[f64; 2]) -> f64 {
        x[0] + x[1] + x[1].powi(3) / 3.0
    }
}

impl Plant<2> for Ff2 {
    fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
        [x[1] - x[1] * x[1] * u, u]
    }
}

impl Controller<2> for Ff2 {
    fn control(&self, x: &[f64; 2]) -> f64 {
        self.nominal * x[1] - (x[1] + Self::w(x))
    }
    fn try_control(&self, x: &[f64; 2]) -> Result<f64, ControlError> {
        checked(self.control(x))
    }
}

impl DampedSystem<2> for Ff2 {
    fn storage(&self, x: &[f64; 2]) -> f64 {
        0.5 * x[1] * x[1] + 0.5 * Self::w(x).powi(2)
    }
    fn storage_rate(&self, x: &[f64; 2]) -> f64 {
        let lgs = x[1] + Self::w(x);
        Self::w(x) * x[1] + lgs * self.nominal * x[1] - lgs * lgs
    }
}

#[test]
fn newton_finds_equilibria_and_fails_with_typed_errors() {
    // W2a's closed loop vanishes at the origin; from a guess nearby Newton must land there.
    let w = W2a {
        alpha: [8.0, 12.0],
        typo: false,
    };
    let x = find_equilibrium(&w, &w, &[0.2, -0.1, 0.3]).unwrap();
    assert!(x.iter().all(|v| v.abs() < 1e-12), "{x:?}");
    // A shifted equilibrium: x' = u − 2, u = −x → x* = −2 (with a nonlinear term).
    struct Shift;
    impl Plant<1> for Shift {
        fn dynamics(&self, x: &[f64; 1], u: f64) -> [f64; 1] {
            [u - 2.0 + 0.1 * (x[0] + 2.0).powi(3)]
        }
    }
    impl Controller<1> for Shift {
        fn control(&self, x: &[f64; 1]) -> f64 {
            -x[0]
        }
        fn try_control(&self, x: &[f64; 1]) -> Result<f64, ControlError> {
            Ok(-x[0])
        }
    }
    // (y = x + 2: −y + 0.1y³ has the roots 0 and ±√10; Newton finds the one it is near.)
    let x = find_equilibrium(&Shift, &Shift, &[-1.0]).unwrap();
    assert!((x[0] + 2.0).abs() < 1e-12, "{x:?}");
    let x = find_equilibrium(&Shift, &Shift, &[3.0]).unwrap();
    assert!((x[0] - (10f64.sqrt() - 2.0)).abs() < 1e-12, "{x:?}");
    // x' = 1 + x² has no real zero: Newton stalls, a typed error, no panic.
    struct NoRoot;
    impl Plant<1> for NoRoot {
        fn dynamics(&self, x: &[f64; 1], _u: f64) -> [f64; 1] {
            [1.0 + x[0] * x[0]]
        }
    }
    impl Controller<1> for NoRoot {
        fn control(&self, _: &[f64; 1]) -> f64 {
            0.0
        }
        fn try_control(&self, _: &[f64; 1]) -> Result<f64, ControlError> {
            Ok(0.0)
        }
    }
    let e = find_equilibrium(&NoRoot, &NoRoot, &[0.0]).unwrap_err();
    assert!(
        matches!(
            e,
            EquilibriumError::SingularJacobian { .. } | EquilibriumError::NoConvergence { .. }
        ),
        "{e}"
    );
    assert!(matches!(
        find_equilibrium(&NoRoot, &NoRoot, &[f64::NAN]),
        Err(EquilibriumError::NonFinite)
    ));
    // x' = x² − 1 from x = 0: the Jacobian 2x is singular at the guess.
    struct Flat;
    impl Plant<1> for Flat {
        fn dynamics(&self, x: &[f64; 1], _u: f64) -> [f64; 1] {
            [x[0] * x[0] - 1.0]
        }
    }
    impl Controller<1> for Flat {
        fn control(&self, _: &[f64; 1]) -> f64 {
            0.0
        }
        fn try_control(&self, _: &[f64; 1]) -> Result<f64, ControlError> {
            Ok(0.0)
        }
    }
    assert!(matches!(
        find_equilibrium(&Flat, &Flat, &[0.0]),
        Err(EquilibriumError::SingularJacobian { .. })
    ));
    // The controller's refusal is passed on.
    struct Refuses;
    impl Plant<1> for Refuses {
        fn dynamics(&self, x: &[f64; 1], u: f64) -> [f64; 1] {
            [x[0] + u]
        }
    }
    impl Controller<1> for Refuses {
        fn control(&self, _: &[f64; 1]) -> f64 {
            f64::NAN
        }
        fn try_control(&self, _: &[f64; 1]) -> Result<f64, ControlError> {
            Err(ControlError::SingularManifoldGain { value: 0.0 })
        }
    }
    assert!(matches!(
        find_equilibrium(&Refuses, &Refuses, &[1.0]),
        Err(EquilibriumError::Control(_))
    ));
}

#[test]
fn w2a_certifies_with_its_residual_eigenvalue_at_minus_one() {
    let w = W2a {
        alpha: [8.0, 12.0],
        typo: false,
    };
    // Ψ' = AΨ by finite differences at a few states (the law is hand-written, A is exact).
    for x in [[0.3, -0.2, 0.5], [-0.5, 0.4, -1.0], [0.1, 0.1, 0.1]] {
        assert!(manifold_residual(&w, &x).unwrap() < 1e-10);
    }
    let cert = certify(&w, &CertifyOptions::new([-0.5; 3], [0.5; 3]));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    let lin = cert.linearisation.unwrap();
    // On Ψ = 0: x2 = −x1, x3 = −F1, so x1' = −x1: the one residual eigenvalue is −1.
    let res = lin.residual_eigenvalues();
    assert_eq!(res.len(), 1);
    assert!((res[0].re + 1.0).abs() < 1e-8 && res[0].im.abs() < 1e-8, "{res:?}");
    assert_eq!(lin.stability, ResidualStability::Stable);
    for (m, want) in [-4.0, -6.0].into_iter().enumerate() {
        assert_eq!(lin.assigned[m].assigned, want);
        assert!(lin.assigned[m].error < 1e-8, "{:?}", lin.assigned[m]);
    }
    assert!(cert.to_string().lines().last().unwrap() == "verdict: CERTIFIED");
}

#[test]
fn a_chain_law_with_one_term_off_fails_the_identity() {
    let bad = W2a {
        alpha: [8.0, 12.0],
        typo: true,
    };
    assert!(manifold_residual(&bad, &[0.3, -0.2, 0.5]).unwrap() > 1e-3);
    let cert = certify(&bad, &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2));
    assert!(cert.failures().contains(Item::Identity), "{cert}");
    assert!(!cert.is_certified());
    assert!(cert
        .to_string()
        .lines()
        .last()
        .unwrap()
        .contains("Psi' = A Psi (residual"));
}

#[test]
fn nt_residual_eigenvalue_is_that_of_the_zero_dynamics() {
    let nt = Nt { alpha: [4.0, 6.0] };
    for x in [[0.3, -0.2, 0.5], [-0.4, 0.4, -1.0]] {
        assert!(manifold_residual(&nt, &x).unwrap() < 1e-10);
    }
    let cert = certify(&nt, &CertifyOptions::new([-0.5; 3], [0.5; 3]));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    let lin = cert.linearisation.unwrap();
    // z' = −z/M with M(0) = 1: the residual eigenvalue is −1; the assigned ones −2 and −3.
    let res = lin.residual_eigenvalues()[0];
    assert!((res.re + 1.0).abs() < 1e-8 && res.im.abs() < 1e-8, "{res:?}");
    assert!((lin.assigned[0].computed.re + 2.0).abs() < 1e-8 && (lin.assigned[1].computed.re + 3.0).abs() < 1e-8);
    assert!(cert
        .to_string()
        .contains("residual dynamics                 stable (1 of them"));
}

/// x1' = c·x1 + x2, x2' = x3, x3' = u with Ψ1 = x2 (R = 2): Ψ decays as designed while x1,
/// left to itself on Ψ = 0, follows x1' = c·x1. With c = 1 the residual eigenvalue +1 must be
/// caught; with c = 0 (a line of equilibria) it is marginal.
struct UnstableZeroDynamics(f64);

impl Plant<3> for UnstableZeroDynamics {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        [self.0 * x[0] + x[1], x[2], u]
    }
}

impl Controller<3> for UnstableZeroDynamics {
    fn control(&self, x: &[f64; 3]) -> f64 {
        // Ψ2 = x3 + x2 (a1 = 1), L_fΨ2 = x3, u = −(x3 + 2Ψ2) (a2 = 2).
        -(x[2] + 2.0 * (x[2] + x[1]))
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        Ok(self.control(x))
    }
}

impl ManifoldChain<3, 2> for UnstableZeroDynamics {
    fn manifolds(&self, x: &[f64; 3]) -> [f64; 2] {
        [x[1], x[2] + x[1]]
    }
    fn manifold_matrix(&self) -> [[f64; 2]; 2] {
        [[-1.0, 1.0], [0.0, -2.0]]
    }
}

#[test]
fn unstable_residual_dynamics_are_reported_although_psi_decays_exactly() {
    let sys = UnstableZeroDynamics(1.0);
    let cert = certify(&sys, &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2));
    println!("{cert}");
    assert!(cert.identity.max < 1e-10, "Ψ' = AΨ holds: {cert}");
    let lin = cert.linearisation.unwrap();
    assert_eq!(lin.stability, ResidualStability::Unstable);
    assert!((lin.residual_eigenvalues()[0].re - 1.0).abs() < 1e-8);
    let f = cert.failures();
    assert!(f.contains(Item::ResidualEigenvalues) && f.contains(Item::Sweep), "{f}");
    assert!(!f.contains(Item::Identity) && !f.contains(Item::AssignedEigenvalues) && !f.contains(Item::Lyapunov));
    assert!(cert.sweep.diverged > 0);
    assert!(cert.to_string().contains("UNSTABLE"));
    // The same split by hand, through the public function.
    let split = split_linearisation(&sys, &sys, &[0.0; 3], &[-1.0, -2.0], &[1.0; 3]);
    assert_eq!(split.stability, ResidualStability::Unstable);
    // c = 0: x1 stays where Ψ reaches 0, the residual eigenvalue is 0: marginal, not certified.
    let line = UnstableZeroDynamics(0.0);
    let split = split_linearisation(&line, &line, &[0.0; 3], &[-1.0, -2.0], &[1.0; 3]);
    assert_eq!(split.stability, ResidualStability::Marginal);
    assert!(split.residual_eigenvalues()[0].re.abs() <= split.band);
    let cert = certify(&line, &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2));
    assert!(cert.failures().contains(Item::ResidualEigenvalues), "{cert}");
}

#[test]
fn ff2_damping_certifies_and_its_eigenvalues_are_the_papers() {
    let ff2 = Ff2 { nominal: -1.0 };
    let cert = certify(&ff2, &CertifyOptions::new([-1.0; 2], [1.0; 2]));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    assert!(cert.identity.max < 1e-10);
    assert!(cert.along_runs.samples > 1000 && cert.along_runs.violations == 0);
    // Closed loop linear in (x2, W) with eigenvalues (−3 ± √5)/2 (docs/examples.md FF2).
    let lin = cert.linearisation.unwrap();
    let mut re: Vec<f64> = lin.residual_eigenvalues().iter().map(|e| e.re).collect();
    re.sort_by(f64::total_cmp);
    let want = [(-3.0 - 5f64.sqrt()) / 2.0, (-3.0 + 5f64.sqrt()) / 2.0];
    for (r, w) in re.iter().zip(want) {
        assert!((r - w).abs() < 1e-8, "{re:?} vs {want:?}");
    }
    // The sweep waits for the slow eigenvalue (−3 + √5)/2 ≈ −0.38.
    assert!(
        cert.sweep.duration_from_rates && cert.sweep.duration > 30.0,
        "{}",
        cert.sweep.duration
    );
}

#[test]
fn a_damping_design_whose_storage_grows_is_not_certified() {
    // u0 = +x2 instead of −x2: S' = L_fS + L_gS·x2 − (L_gS)² = 2Wx2 + x2² − (x2 + W)² = −W²
    // + 0: still ≤ 0! Take u0 = +3x2: S' = Wx2 + 3x2(x2 + W) − (x2 + W)² = 2x2² + 2Wx2 − W²,
    // positive at W = 0, x2 ≠ 0.
    let bad = Ff2 { nominal: 3.0 };
    let cert = certify(&bad, &CertifyOptions::new([-1.0; 2], [1.0; 2]).grid(3));
    println!("{cert}");
    assert!(cert.failures().contains(Item::StorageRate), "{cert}");
    assert!(cert.grid_storage_rate.0 > 0.1);
    // A storage_rate that is not S' (the formula with a sign slip) fails the identity.
    struct WrongRate(Ff2);
    common::pass_through_loop!(WrongRate, 2, f64);
    impl DampedSystem<2> for WrongRate {
        common::pass_through!(2, f64: storage);
        fn storage_rate(&self, x: &[f64; 2]) -> f64 {
            self.0.storage_rate(x) - Ff2::w(x) * x[1] * 2.0
        }
    }
    certify_by!(WrongRate, 2, f64, DampingCertificate<2>, |s, c, o| design::damping(s, c, o));
    let cert = certify(
        &WrongRate(Ff2 { nominal: -1.0 }),
        &CertifyOptions::new([-1.0; 2], [1.0; 2]).grid(2),
    );
    assert!(cert.failures().contains(Item::Identity), "{cert}");
}

/// M2 of the paper as an R = 1 manifold design: Φ = x1 + (1 + a2)x2 + x3, a2 = α2/2 = 10, rate α.
struct M2 {
    rate: f64,
}

impl Plant<3> for M2 {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        [-x[0] + x[0] * x[0] + x[0] * x[1], x[2], u]
    }
}

impl Controller<3> for M2 {
    fn control(&self, x: &[f64; 3]) -> f64 {
        // u = −(L_fΦ + (α/2)Φ)/L_gΦ, L_gΦ = 1.
        let f = self.dynamics(x, 0.0);
        -(f[0] + 11.0 * f[1] + self.rate / 2.0 * self.manifold(x))
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        Ok(self.control(x))
    }
}

impl ManifoldSystem<3> for M2 {
    fn manifold(&self, x: &[f64; 3]) -> f64 {
        x[0] + 11.0 * x[1] + x[2]
    }
    fn manifold_gradient(&self, _x: &[f64; 3]) -> [f64; 3] {
        [1.0, 11.0, 1.0]
    }
    fn metric(&self, _x: &[f64; 3]) -> [[f64; 3]; 3] {
        let g = [1.0, 11.0, 1.0];
        core::array::from_fn(|i| core::array::from_fn(|j| g[i] * g[j]))
    }
    fn passive_output(&self, x: &[f64; 3]) -> f64 {
        self.manifold(x)
    }
    fn storage(&self, x: &[f64; 3]) -> f64 {
        0.5 * self.manifold(x).powi(2)
    }
}

#[test]
fn the_r1_manifold_form_leaves_n_minus_1_residual_eigenvalues() {
    let m2 = M2 { rate: 10.0 };
    let cert = certify(&m2, &CertifyOptions::new([-0.5; 3], [0.5; 3]));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    let lin = cert.linearisation.unwrap();
    // On Φ = 0: x3 = −x1 − 11x2, so linearised x1' = −x1, x2' = −x1 − 11x2: −1 and −11.
    let mut re: Vec<f64> = lin.residual_eigenvalues().iter().map(|e| e.re).collect();
    re.sort_by(f64::total_cmp);
    assert!((re[0] + 11.0).abs() < 1e-7 && (re[1] + 1.0).abs() < 1e-7, "{re:?}");
    assert!((lin.assigned[0].computed.re + 5.0).abs() < 1e-8);
    // Claiming another rate than the law's shows as a Φ' = −(α/2)Φ residual; a rate ≤ 0 is refused.
    assert!(
        design::manifold(&m2, &m2, 12.0, &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2))
            .failures()
            .contains(Item::Identity)
    );
    let zero = design::manifold(&m2, &m2, 0.0, &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2));
    assert!(zero.failures().contains(Item::Gains), "{zero}");
    assert!(zero.to_string().contains("rate alpha[0] = 0 is not > 0"));
}

certify_by!(W2a, 3, f64, ChainCertificate<3, 2>, |s, c, o| design::chain(s, c, o));
certify_by!(Nt, 3, f64, ChainCertificate<3, 2>, |s, c, o| design::chain(s, c, o));
certify_by!(Ff2, 2, f64, DampingCertificate<2>, |s, c, o| design::damping(s, c, o));
certify_by!(UnstableZeroDynamics, 3, f64, ChainCertificate<3, 2>, |s, c, o| design::chain(s, c, o));
certify_by!(M2, 3, f64, ChainCertificate<3, 1>, |s, c, o| design::manifold(s, c, s.rate, o));
