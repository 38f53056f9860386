//! Honest certificates: non-positive gains refused, eigenvalues matched to the
//! gain they belong to, sweep duration from the slowest rate with each run's fate, one verdict
//! as a value, Jordan-aware eigenvalue tolerance, clean zeros in print.

mod common;

use common::{certify_by, Exa2, MagLev, MooreGreitzer};
use pi_runtime::check::{certify, CertifyOptions, Decision, Item, RunVerdict};
use pi_runtime::simulate::Simulation;
use pi_runtime::{ControlError, Controller, PiSystem, Plant};

#[test]
fn negative_or_zero_gains_are_refused() {
    for alpha in [[-2.0, 4.0, 8.0], [0.0, 4.0, 8.0]] {
        let sys = Exa2 { alpha };
        let cert = certify(&sys, &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2));
        assert_eq!(cert.nonpositive_gain, Some((0, alpha[0])), "{cert}");
        assert!(!cert.is_certified());
        let failures = cert.failures();
        assert!(
            failures.contains(Item::Gains) && failures.contains(Item::Lyapunov),
            "{failures}"
        );
        let text = cert.to_string();
        let verdict = text.lines().last().unwrap();
        assert!(verdict.starts_with("verdict: NOT certified"), "{verdict}");
        assert!(
            verdict.contains(&format!("alpha[0] = {} is not > 0", alpha[0])),
            "{verdict}"
        );
    }
    // With α_1 = −2 the eigenvalue +1 is matched to its gain (not hidden by a sort): the
    // linearisation really has it, so the match is good, and the gain check is what fails.
    let cert = certify(
        &Exa2 {
            alpha: [-2.0, 4.0, 8.0],
        },
        &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2),
    );
    assert!(
        (cert.matched[0].computed.re - 1.0).abs() < 1e-8,
        "{:?}",
        cert.matched[0]
    );
    assert!(cert.sweep.converged < cert.sweep.runs);
}

#[test]
fn each_assigned_eigenvalue_is_matched_to_its_own_gain() {
    // α = [2, 4, 8]: row m must show −α_m/2 in declaration order, −1, −2, −4, each matched to
    // the computed eigenvalue next to it (two sorts would pair −4 with −α_1/2 = −1).
    let sys = Exa2 { alpha: [2.0, 4.0, 8.0] };
    let cert = certify(&sys, &CertifyOptions::new([-0.5; 3], [0.5; 3]).grid(2));
    for (m, want) in [-1.0, -2.0, -4.0].into_iter().enumerate() {
        let e = &cert.matched[m];
        assert_eq!(e.assigned, want);
        assert!(
            (e.computed.re - want).abs() < 1e-8 && e.computed.im.abs() < 1e-8,
            "{e:?}"
        );
        assert!(e.decision() == Decision::Pass && e.multiplicity == 1);
    }
    assert!(cert.is_certified(), "{cert}");
    let text = cert.to_string();
    let row1 = text.lines().find(|l| l.trim_start().starts_with("1 ")).unwrap();
    assert!(row1.contains("-1.000000") && !row1.contains("-4.000000"), "{row1}");
}

#[test]
fn moore_greitzer_certifies_with_the_defaults() {
    // The user's report: α = [2, 4] over (−1, −1)..(1, 1) gave "converged 1/9" in 10 s. The
    // slowest rate α_1/2 = 1 and a start distance √2 against the radius 1e-6 ask for
    // 2·ln(√2·1e6) ≈ 28.3 time units.
    let mg = MooreGreitzer { alpha: [2.0, 4.0] };
    let cert = certify(&mg, &CertifyOptions::new([-1.0, -1.0], [1.0, 1.0]).grid(3));
    println!("{cert}");
    assert!(cert.sweep.duration_from_rates && !cert.sweep.duration_capped);
    let want = 2.0 * (2f64.sqrt() / 1e-6).ln();
    assert!((cert.sweep.duration - want).abs() < 1e-9, "{}", cert.sweep.duration);
    assert_eq!(cert.sweep.converged, 9, "{cert}");
    assert!(cert.is_certified(), "{cert}");
    assert!(cert.to_string().lines().last().unwrap() == "verdict: CERTIFIED");
    // Every run's final distance is reported, within the radius.
    assert_eq!(cert.sweep.listed_runs().len(), 9);
    for r in cert.sweep.listed_runs() {
        assert_eq!(r.verdict, RunVerdict::Converged);
        assert!(r.final_distance <= cert.sweep.radius && r.settling_time.unwrap() > 0.0 || r.start_distance == 0.0);
    }
}

#[test]
fn not_settled_yet_is_told_from_diverged_and_from_leaving_the_domain() {
    // 10 time units are too short for Moore–Greitzer: the runs approach x* but are not inside
    // the ball yet; the verdict says so and does not call it divergence.
    let mg = MooreGreitzer { alpha: [2.0, 4.0] };
    let short = CertifyOptions::new([-1.0, -1.0], [1.0, 1.0]).grid(3).simulation(Simulation::new().duration(10.0));
    let cert = certify(&mg, &short);
    assert!(!cert.sweep.duration_from_rates && cert.sweep.duration == 10.0);
    let s = &cert.sweep;
    assert!(s.not_settled >= 5 && s.converged + s.not_settled == 9, "{cert}");
    assert_eq!(s.diverged + s.left_domain, 0);
    assert!(!cert.is_certified());
    let verdict = cert.to_string().lines().last().unwrap().to_string();
    let want = format!(
        "sweep (converged {}/9: {} not settled yet, 0 settled elsewhere, 0 diverged, 0 left the domain)",
        s.converged, s.not_settled
    );
    assert!(verdict.contains(&want), "{verdict}");
    for r in cert
        .sweep
        .listed_runs()
        .iter()
        .filter(|r| r.verdict == RunVerdict::NotSettledYet)
    {
        assert!(
            r.final_distance < r.start_distance && r.final_distance > cert.sweep.radius,
            "{r:?}"
        );
    }

    // A law with the wrong sign drives the state away: diverged.
    struct Reversed(MooreGreitzer);
    impl Plant<2> for Reversed {
        common::pass_through!(2, f64: dynamics);
    }
    impl Controller<2> for Reversed {
        fn control(&self, x: &[f64; 2]) -> f64 {
            -self.0.control(x)
        }
        fn try_control(&self, x: &[f64; 2]) -> Result<f64, ControlError> {
            self.0.try_control(x).map(|u| -u)
        }
    }
    impl PiSystem<2> for Reversed {
        common::pass_through!(2, f64: virtual_controls, zeta, storage, equilibrium, zeta_matrix);
    }
    certify_by!(Reversed, 2, f64, pi_runtime::check::Certificate<2>, |s, c, o| pi_runtime::check::design::theorem1(s, c, o));
    let cert = certify(
        &Reversed(mg),
        &CertifyOptions::new([-1.0, -1.0], [1.0, 1.0]).grid(3).simulation(Simulation::new().duration(10.0)),
    );
    assert_eq!(cert.sweep.diverged, 8, "{cert}");
    let failures = cert.failures();
    for item in [Item::Identity, Item::AssignedEigenvalues, Item::Sweep] {
        assert!(failures.contains(item), "{item:?} in {failures}");
    }
    assert!(
        !failures.contains(Item::Gains) && !failures.contains(Item::Lyapunov),
        "A itself is fine: {failures}"
    );

    // Maglev from x3 ≤ 0: λ = 2√x3 vanishes, the law refuses: left the domain.
    let ml = MagLev::paper();
    let cert = certify(&ml, &CertifyOptions::new([-0.1, 0.0, -10.0], [0.1, 0.0, 50.0]).grid(2));
    assert_eq!(cert.sweep.left_domain, 4, "{cert}");
    assert!(cert
        .sweep
        .listed_runs()
        .iter()
        .filter(|r| r.x0[2] <= 0.0)
        .all(|r| r.verdict == RunVerdict::LeftDomain));
    assert!(cert.to_string().contains("left the domain"));
}

#[test]
fn maglev_with_the_papers_parameters_certifies_despite_its_jordan_block() {
    // All α = 2: A(x*) is a 3×3 Jordan block and the finite-difference eigenvalues scatter by
    // ~(1e-13)^{1/3} (measured 2.2e-5). The tolerance for a triple value is scale·η^{1/3}.
    let ml = MagLev::paper();
    let cert = certify(&ml, &CertifyOptions::new([-0.3, -1.0, 60.0], [0.3, 1.0, 150.0]));
    println!("{cert}");
    assert!(cert.is_certified(), "{cert}");
    for e in &cert.matched {
        assert_eq!(e.multiplicity, 3);
        assert!(e.error > 1e-7 && e.error < e.tolerance, "{e:?}");
    }
    assert_eq!(cert.sweep.runs, 16 + 8, "16 Halton starts and the 8 corners");
    assert!(cert.sweep.duration_from_rates);
    // A law for α_3 = 2 against a claimed α_3 = 2.4: the eigenvalue −1.2 is not there.
    struct Claims(MagLev);
    common::pass_through_loop!(Claims, 3, f64);
    impl PiSystem<3> for Claims {
        common::pass_through!(3, f64: virtual_controls, zeta, storage);
        fn equilibrium(&self) -> [f64; 3] {
            // −0.0 and a rounding −1.3e-16 where the value is 0 (printed as clean zeros)
            [-0.0, -1.3e-16, self.0.equilibrium()[2]]
        }
        fn zeta_matrix(&self, x: &[f64; 3]) -> [[f64; 3]; 3] {
            let mut a = self.0.zeta_matrix(x);
            a[2][2] = -1.2;
            a
        }
    }
    certify_by!(Claims, 3, f64, pi_runtime::check::Certificate<3>, |s, c, o| pi_runtime::check::design::theorem1(s, c, o));
    let cert = certify(
        &Claims(ml),
        &CertifyOptions::new([-0.3, -1.0, 60.0], [0.3, 1.0, 150.0]).grid(2),
    );
    assert!(cert.failures().contains(Item::AssignedEigenvalues), "{cert}");
    assert!(cert.failures().contains(Item::Identity), "{cert}");
    let text = cert.to_string();
    assert!(
        text.contains("equilibrium x*                    (0.000000, 0.000000, 117.720000)"),
        "{text}"
    );
    assert!(!text.contains("-0.000000"), "{text}");
}

#[test]
fn f32_systems_certify_with_f32_tolerances() {
    // The f64 maglev through an f32-rounding adaptor would be a different law; instead the
    // hand-written f32 E2 of tests/scalar_f32.rs is reused via its own test. Here: the default
    // tolerances follow the scalar.
    #[pi_runtime::pi_system(state = [x1, x2], input = u, gains = alpha, dynamics = [x2, -x1.sin() + u])]
    pub struct P64 { pub alpha: [f64; 2] }
    #[pi_runtime::pi_system(state = [x1, x2], input = u, gains = alpha, scalar = f32, dynamics = [x2, -x1.sin() + u])]
    pub struct P32 { pub alpha: [f32; 2] }
    let c64 = certify(&P64 { alpha: [2.0, 4.0] }, &CertifyOptions::new([-1.0; 2], [1.0; 2]).grid(1));
    let c32 = certify(&P32 { alpha: [2.0, 4.0] }, &CertifyOptions::new([-1.0f32; 2], [1.0; 2]).grid(1));
    assert_eq!(c64.sweep.radius, 1e-6);
    assert!((c32.sweep.radius - 1e4 * f32::EPSILON as f64).abs() < 1e-12);
    // The identity's resolution follows the scalar: its tolerances come from rounding estimates.
    assert!(c64.zeta.resolution < 1e-9 && c32.zeta.resolution > 1e-7, "{c64}\n{c32}");
}

#[test]
fn theorem1_is_the_split_with_r_equal_to_n() {
    // For Theorem 1 every eigenvalue is assigned: no residual dynamics to judge.
    use pi_runtime::check::{split_linearisation, ResidualStability};
    let sys = Exa2 { alpha: [2.0, 4.0, 8.0] };
    let split = split_linearisation(&sys, &sys, &sys.equilibrium(), &[-1.0, -2.0, -4.0], &[1.0; 3]);
    assert_eq!(split.stability, ResidualStability::None);
    assert!(split.residual_eigenvalues().is_empty() && split.assigned_decision() == Decision::Pass);
    // Leaving out −4 makes it the one residual eigenvalue, judged stable.
    let split = split_linearisation(&sys, &sys, &sys.equilibrium(), &[-1.0, -2.0], &[1.0; 3]);
    assert_eq!(split.stability, ResidualStability::Stable);
    assert!((split.residual_eigenvalues()[0].re + 4.0).abs() < 1e-8);
}
