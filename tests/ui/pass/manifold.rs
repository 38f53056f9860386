use pi_runtime::{pi_system, ManifoldSystem};

#[pi_system(
    state = [x1, x2, x3],
    input = u,
    manifold = a1 * x1 + x3 + x1 * x1 - a2 * x2,
    rate = alpha,
    dynamics = [
        x3 - theta_a * x1,
        -theta_b * x1 * x1 - x2,
        x2.tanh() - theta_c * x3 - theta_d * x1 * x1 + u,
    ],
)]
pub struct Slotine {
    pub theta_a: f64, pub theta_b: f64, pub theta_c: f64, pub theta_d: f64,
    pub a1: f64, pub a2: f64, pub alpha: f64,
}

fn main() {
    let s = Slotine { theta_a: -0.3, theta_b: -0.8, theta_c: -0.25, theta_d: -0.75, a1: 10.0, a2: 0.1, alpha: 20.0 };
    let x = [0.5, -0.5, -0.2];
    assert_eq!(ManifoldSystem::storage(&s, &x), 0.5 * s.manifold(&x).powi(2));
}
