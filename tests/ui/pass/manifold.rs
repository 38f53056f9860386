// M5 (`pi_control::paper::Slotine`) through the manifold trait and its inherent methods.
use pi_control::paper::Slotine;
use pi_runtime::ManifoldSystem;

fn main() {
    let s = Slotine { theta_a: -0.3, theta_b: -0.8, theta_c: -0.25, theta_d: -0.75, a1: 10.0, a2: 0.1, alpha: 20.0 };
    let x = [0.5, -0.5, -0.2];
    assert_eq!(ManifoldSystem::storage(&s, &x), 0.5 * s.manifold(&x).powi(2));
}
