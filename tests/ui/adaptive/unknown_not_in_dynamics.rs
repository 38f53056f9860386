use pi_runtime::pi_system;

#[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [a, b], adaptation = gamma,
            dynamics = [x2, a * x1 + u])]
pub struct Cart { pub a: f64, pub b: f64, pub alpha: [f64; 2], pub gamma: [f64; 2] }

fn main() {}
