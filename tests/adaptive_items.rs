//! The adaptive design's generated items besides the law's identity (tests/adaptive.rs): the
//! stateful `<Name>Adaptive` against the plant's methods, the codegen interpreter against the
//! emitted code, the f32 form, the typed errors of `try_adaptive_control`, and the runtime
//! certificate, with a wrong law that it must refuse.

use pi_control::gallery::adaptive::{LevLoad, SlotineUnknown};
use pi_runtime::adaptive::{Adaptive, AdaptiveSystem};
use pi_runtime::check::{self, design, AdaptiveCertificate, Certificate, CertifyOptions, Item, Verdict};
use pi_runtime::integrate::Integrator;
use pi_runtime::simulate::Simulation;
use pi_runtime::{pi_system, ControlError, Controller, Plant};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

mod common;
use common::cube;

#[pi_system(state = [x1, x2, x3], input = u, gains = alpha, unknown = [a, b], adaptation = gamma, reference = r,
            dynamics = [a * x1 + (1.0 + 0.5 * x1.sin()) * x2,
                        x1 * x2 + b * x1.cos() + (1.5 + (x1 * x2).tanh()) * x3,
                        a * x2 * x3 + b + x1 * x3 + (2.0 + x2.sin()) * u])]
pub struct Three { pub a: f64, pub b: f64, pub alpha: [f64; 3], pub gamma: [f64; 2] }

#[pi_system(scalar = f32, state = [x1, x2], input = u, gains = alpha, unknown = [d], adaptation = gamma,
            dynamics = [x2 + x1.sin(), -d * x2 + u])]
pub struct Cart32 { pub d: f32, pub alpha: [f32; 2], pub gamma: [f32; 1] }

#[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [d], adaptation = gamma,
            dynamics = [x2 + x1.sin(), -d * x2 + u])]
pub struct Cart { pub d: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }

const THREE: Three = Three { a: 0.9, b: -1.1, alpha: [2.0, 3.0, 4.0], gamma: [0.7, 1.9] };

/// A random state x ∈ [−1, 1]³, estimate θ̂ ∈ [−2, 2]² and reference r ∈ [−1, 1]⁴ for `Three`.
fn state_estimate_and_reference(rng: &mut StdRng) -> ([f64; 3], [f64; 2], [f64; 4]) {
    (cube(rng, -1.0, 1.0), cube(rng, -2.0, 2.0), cube(rng, -1.0, 1.0))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn the_stateful_law_equals_the_plants_methods_and_steps_the_estimate() {
    let s = THREE;
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..100 {
        let (x, e, r) = state_estimate_and_reference(&mut rng);
        let mut law = s.adaptive(e);
        // Staging regroups sums and products: equal up to rounding.
        assert!(close(law.control(&x), s.adaptive_control(&x, &e), 1e-12));
        assert!(close(law.try_control(&x).unwrap(), s.adaptive_control(&x, &e), 1e-12));
        assert!(close(law.track(&x, &r), s.adaptive_track(&x, &e, &r), 1e-12));
        let rate = s.adaptation(&x, &e);
        for (k, &rate_k) in rate.iter().enumerate() {
            assert!(close(law.rate(&x)[k], rate_k, 1e-12));
            assert!(close(law.tracking_rate(&x, &r)[k], s.tracking_adaptation(&x, &e, &r)[k], 1e-12));
        }
        law.update(&x, 1e-3);
        for (k, &rate_k) in rate.iter().enumerate() {
            assert!(close(law.estimate()[k], e[k] + 1e-3 * rate_k, 1e-12));
        }
        assert!(close(Controller::control(&law, &x), law.control(&x), 0.0));
    }
    assert_eq!(Three::UNKNOWN_DIM, 2);
    assert_eq!(s.unknowns(), [0.9, -1.1]);
}

#[test]
fn the_interpreted_dag_equals_the_emitted_law() {
    let (attr, item) = (
        quote::quote!(state = [x1, x2, x3], input = u, gains = alpha, unknown = [a, b], adaptation = gamma, reference = r,
            dynamics = [a * x1 + (1.0 + 0.5 * x1.sin()) * x2,
                        x1 * x2 + b * x1.cos() + (1.5 + (x1 * x2).tanh()) * x3,
                        a * x2 * x3 + b + x1 * x3 + (2.0 + x2.sin()) * u]),
        quote::quote!(pub struct Three { pub a: f64, pub b: f64, pub alpha: [f64; 3], pub gamma: [f64; 2] }),
    );
    let d = pi_codegen::Derivation::from_tokens(attr, item).expect("derives");
    // The interpreter never reads the unknowns' fields: NaN for them proves it.
    let parameter = |name: &str| if name == "a" || name == "b" { f64::NAN } else { panic!("{name}") };
    let s = THREE;
    let mut rng = StdRng::seed_from_u64(12);
    for _ in 0..50 {
        let (x, e, r) = state_estimate_and_reference(&mut rng);
        let (u, rate) = d.evaluate_adaptive(&x, &e, &r, &parameter, &s.alpha, &s.gamma).unwrap();
        assert!(close(u, s.adaptive_track(&x, &e, &r), 1e-13), "{u} vs {}", s.adaptive_track(&x, &e, &r));
        let emitted = s.tracking_adaptation(&x, &e, &r);
        assert!(close(rate[0], emitted[0], 1e-13) && close(rate[1], emitted[1], 1e-13));
        let (u0, _) = d.evaluate_adaptive(&x, &e, &[], &parameter, &s.alpha, &s.gamma).unwrap();
        assert!(close(u0, s.adaptive_control(&x, &e), 1e-13));
    }
    let text = d.adaptive_derivation_text().unwrap();
    assert!(text.contains("τ_3[a]") && text.contains("z_3") && text.contains("a\u{302}' = gamma[0]·τ_3[a]"), "{text}");
    assert!(Three::adaptive_derivation_latex().to_string().contains("\\hat{a}"));
}

#[test]
fn the_f32_law_agrees_with_the_f64_law() {
    let s32 = Cart32 { d: 0.7, alpha: [2.0, 2.0], gamma: [1.0] };
    let s64 = Cart { d: 0.7, alpha: [2.0, 2.0], gamma: [1.0] };
    let mut rng = StdRng::seed_from_u64(13);
    for _ in 0..100 {
        let x: [f64; 2] = core::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let e = [rng.random_range(-2.0..2.0)];
        let x32 = x.map(|v| v as f32);
        let e32 = e.map(|v| v as f32);
        let u32_ = s32.adaptive_control(&x32, &e32) as f64;
        let u64_ = s64.adaptive_control(&x32.map(f64::from), &e32.map(f64::from));
        // f32 rounding of an O(10)-term law: a few hundred ulps of its largest term at most.
        assert!(close(u32_, u64_, 1e-4), "{u32_} vs {u64_}");
        let staged = s32.adaptive(e32);
        assert!(close(staged.control(&x32) as f64, u64_, 1e-4));
    }
}

#[test]
fn try_adaptive_control_reports_each_error() {
    let x = [0.3, -0.2, 0.1];
    let e = [0.5, 0.5];
    let bad_alpha = Three { alpha: [2.0, 0.0, 4.0], ..THREE };
    assert_eq!(bad_alpha.try_adaptive_control(&x, &e), Err(ControlError::NonPositiveGain { index: 1, value: 0.0 }));
    let bad_gamma = Three { gamma: [0.7, -1.0], ..THREE };
    assert_eq!(bad_gamma.try_adaptive_control(&x, &e), Err(ControlError::NonPositiveAdaptationGain { index: 1, value: -1.0 }));
    assert_eq!(bad_gamma.adaptive(e).try_control(&x), Err(ControlError::NonPositiveAdaptationGain { index: 1, value: -1.0 }));
    assert_eq!(THREE.try_adaptive_control(&x, &[0.5, f64::NAN]), Err(ControlError::NonFiniteEstimate { index: 1 }));
    assert_eq!(THREE.try_adaptive_control(&[f64::INFINITY, 0.0, 0.0], &e), Err(ControlError::NonFiniteState { index: 0 }));
    assert!(THREE.try_adaptive_control(&x, &e).is_ok());
    assert!(THREE.try_adaptive_track(&x, &e, &[0.1, 0.0, 0.0, 0.0]).is_ok());
}

#[pi_system(state = [x1], input = u, gains = alpha, unknown = [a], adaptation = gamma, dynamics = [a * x1 + x1 * u])]
pub struct Vanishing { pub a: f64, pub alpha: [f64; 1], pub gamma: [f64; 1] }

#[test]
fn a_vanishing_input_gain_is_a_typed_error() {
    let s = Vanishing { a: 1.0, alpha: [2.0], gamma: [1.0] };
    assert_eq!(s.try_adaptive_control(&[0.0], &[0.0]), Err(ControlError::SingularInputGain { value: 0.0 }));
    assert_eq!(s.adaptive([0.0]).try_control(&[0.0]), Err(ControlError::SingularInputGain { value: 0.0 }));
}

fn maglev_options() -> CertifyOptions<3> {
    CertifyOptions::new([-0.1, -0.1, 130.0], [0.1, 0.1, 145.0]).starts(6)
}

#[test]
fn check_certify_certifies_the_payload_maglev_by_its_adaptive_design() {
    let plant = LevLoad::paper(5.0);
    let c = check::certify(&plant, &maglev_options());
    eprintln!("{c}");
    assert!(c.is_certified(), "{c}");
    // Both parts decided: the known-parameter law's Theorem 1 certificate and the adaptive checks.
    assert!(c.known.is_certified() && c.known.sweep.converged == c.known.sweep.runs);
    assert!(c.runs == 6 && c.identity_samples.0 > 100 && c.identity <= 1e-6, "{c}");
    assert!(c.to_string().trim_end().ends_with("verdict: CERTIFIED"));
    // certify_with certifies a separate controller against the same design: the staged law.
    let staged = check::certify_with(&plant, &plant.law(), &maglev_options());
    assert!(staged.is_certified(), "{staged}");
}

#[test]
fn check_certify_certifies_the_motor_with_an_unknown_load_whose_friction_estimate_is_not_excited() {
    // At rest the friction regressor vanishes, so θ̂_b stays wherever the transient left it and
    // near x* the terms of V' are below what the stencil can resolve: those states must decide
    // nothing (they read V' + Σc z² = V' with ż rounded to 0), and the others must pass.
    let plant = pi_control::paper::MotorLoad::paper(0.2821, 1.0);
    let options = CertifyOptions::new([-0.5; 3], [0.5; 3]).starts(6).simulation(Simulation::new().dt(1e-4).duration(8.0));
    let c = check::certify(&plant, &options);
    eprintln!("{c}");
    assert!(c.is_certified(), "{c}");
    assert!(c.identity_samples.0 > 100 && c.identity_samples.1 > 0 && c.identity <= 1e-6, "{c}");
}

#[test]
fn check_certify_certifies_an_f32_adaptive_system_in_f64_arithmetic() {
    let s32 = Cart32 { d: 0.7, alpha: [2.0, 2.0], gamma: [1.0] };
    let c = check::certify(&s32, &CertifyOptions::new([-1.0f32, -1.0], [1.0, 1.0]));
    eprintln!("{c}");
    assert!(c.is_certified(), "{c}");
    assert_eq!(c.scalar, "f32");
    // The f32 tolerance follows f32's ε: max(1e-6, 1e4·ε) = 1.2e-3.
    assert!(c.identity_tolerance > 1e-3 && c.identity <= c.identity_tolerance);
}

/// The payload maglev's adaptive law with one piece changed, as a hand-written system that
/// implements `Certify` by the adaptive design over Theorem 1, as a generated one does.
struct Altered {
    plant: LevLoad,
    change: Change,
}

#[derive(Clone, Copy)]
enum Change {
    /// u drops the terms that carry Γ, (∂φ_{m−1}/∂θ̂)Γτ_m and Σ z_j(∂φ_{j−1}/∂θ̂)Γw̄_m, while
    /// the estimator keeps the true Γ: u is the adaptive law of the same system with Γ = 0.
    WithoutEstimateRateTerm,
    /// The estimator moves against its tuning function: θ̂' = −Γτ.
    WrongAdaptationSign,
    /// V is written with 2Γ where the law uses Γ.
    WrongGammaInV,
}

impl Plant<3> for Altered {
    fn dynamics(&self, x: &[f64; 3], u: f64) -> [f64; 3] {
        self.plant.dynamics(x, u)
    }
}

impl Controller<3> for Altered {
    fn control(&self, x: &[f64; 3]) -> f64 {
        self.plant.control(x)
    }
    fn try_control(&self, x: &[f64; 3]) -> Result<f64, ControlError> {
        self.plant.try_control(x)
    }
}

impl AdaptiveSystem<3, 1, 0> for Altered {
    fn unknowns(&self) -> [f64; 1] {
        self.plant.unknowns()
    }
    fn adaptation_gains(&self) -> [f64; 1] {
        match self.change {
            Change::WrongGammaInV => [2.0 * self.plant.gamma[0]],
            _ => self.plant.gamma,
        }
    }
    fn control_with(&self, x: &[f64; 3], theta: &[f64; 1], _: &[f64; 0]) -> f64 {
        match self.change {
            Change::WithoutEstimateRateTerm => LevLoad { gamma: [0.0], ..self.plant }.adaptive_control(x, theta),
            _ => self.plant.adaptive_control(x, theta),
        }
    }
    fn try_control_with(&self, x: &[f64; 3], theta: &[f64; 1], r: &[f64; 0]) -> Result<f64, ControlError> {
        Ok(self.control_with(x, theta, r))
    }
    fn estimate_rate(&self, x: &[f64; 3], theta: &[f64; 1], _: &[f64; 0]) -> [f64; 1] {
        let rate = self.plant.adaptation(x, theta);
        match self.change {
            Change::WrongAdaptationSign => [-rate[0]],
            _ => rate,
        }
    }
    fn errors(&self, x: &[f64; 3], theta: &[f64; 1], r: &[f64; 0]) -> [f64; 3] {
        self.plant.errors(x, theta, r)
    }
    fn lyapunov(&self, x: &[f64; 3], theta: &[f64; 1], r: &[f64; 0]) -> f64 {
        let z = self.plant.errors(x, theta, r);
        let g = self.adaptation_gains()[0];
        0.5 * z.iter().map(|v| v * v).sum::<f64>() + 0.5 * (self.plant.load - theta[0]).powi(2) / g
    }
    fn dissipation(&self, x: &[f64; 3], theta: &[f64; 1], r: &[f64; 0]) -> f64 {
        self.plant.dissipation(x, theta, r)
    }
}

impl check::Certify<3> for Altered {
    type Certificate = AdaptiveCertificate<Certificate<3>>;
    fn certificate<C, I>(&self, controller: &C, options: &CertifyOptions<3, I>) -> Self::Certificate
    where
        C: Controller<3> + ?Sized,
        I: Integrator,
    {
        design::adaptive(self, design::theorem1(&self.plant, controller, options), options)
    }
}

#[test]
fn the_hand_written_system_with_nothing_changed_would_certify() {
    // The companions below differ from the generated law in one piece each; V here is written
    // by hand (½Σz² + ½θ̃²/γ), so first show that this V itself agrees with the generated one.
    let plant = LevLoad::paper(5.0);
    let same = Altered { plant: LevLoad::paper(5.0), change: Change::WrongGammaInV };
    let x = [0.05, -0.02, 140.0];
    let v_generated = plant.lyapunov(&x, &[1.0], &[]);
    let z = plant.errors(&x, &[1.0], &[]);
    let v_hand = 0.5 * z.iter().map(|v| v * v).sum::<f64>() + 0.5 * (5.0f64 - 1.0).powi(2) / plant.gamma[0];
    assert!((v_generated - v_hand).abs() <= 1e-12 * v_hand, "{v_generated} vs {v_hand}");
    assert!(same.lyapunov(&x, &[1.0], &[]) < v_hand);
}

/// The certificate of the paper's levitated load (5) under its law altered by `change`, which
/// must fail the adaptive identity by far.
fn refused_by_the_identity(change: Change) -> AdaptiveCertificate<Certificate<3>> {
    let c = check::certify(&Altered { plant: LevLoad::paper(5.0), change }, &maglev_options());
    eprintln!("{c}");
    assert!(!c.is_certified() && c.failures().failed(Item::Identity), "{c}");
    assert!(c.identity > 1e3 * c.identity_tolerance, "{c}");
    c
}

#[test]
fn check_certify_refuses_a_law_without_the_estimate_rate_term() {
    let c = refused_by_the_identity(Change::WithoutEstimateRateTerm);
    // The known-parameter part is the generated law's and passes; the adaptive identity fails.
    assert!(c.known.is_certified());
    let verdict = c.to_string();
    assert!(verdict.trim_end().lines().last().unwrap().contains("adaptive V' + Σc z² = 0 ("), "{verdict}");
}

#[test]
fn check_certify_refuses_an_estimator_with_the_wrong_sign() {
    refused_by_the_identity(Change::WrongAdaptationSign);
}

#[test]
fn check_certify_refuses_a_storage_with_the_wrong_gamma() {
    refused_by_the_identity(Change::WrongGammaInV);
}

#[test]
fn sampled_and_held_runs_reach_the_target_too() {
    let plant = LevLoad::paper(5.0);
    let law = Adaptive::new(&plant, [0.0]);
    let end = Simulation::new().dt(1e-4).duration(40.0).zero_order_hold(1e-3).run(&plant, &law, [0.1, 0.0, 110.0], |_| {}).unwrap().last;
    assert!(end.x[0].abs() < 1e-6, "{:?}", end.x);
    assert!((end.xi[0] - 5.0).abs() < 1e-3, "{:?}", end.xi);
}

#[test]
fn check_certify_certifies_the_manifold_form_and_a_tracking_system_by_their_adaptive_designs() {
    // The manifold form: the known part is the manifold certificate (Φ' = −(α/2)Φ).
    let slotine = SlotineUnknown::paper();
    let c = check::certify(&slotine, &CertifyOptions::new([-0.5; 3], [0.5; 3]).starts(4));
    eprintln!("{c}");
    assert!(c.is_certified() && c.known.is_certified(), "{c}");
    assert!(c.identity_samples.0 > 50, "{c}");
    // A system with a reference (and state-dependent couplings, p = 2): its laws at r ≡ 0.
    let c = check::certify(&THREE, &CertifyOptions::new([-0.5; 3], [0.5; 3]).starts(4));
    eprintln!("{c}");
    assert!(c.is_certified(), "{c}");
}
