use pi_runtime::pi_system;

#[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [a], adaptation = gamma,
            dynamics = [x2, x1 + a * a * x2 + u])]
pub struct Cart { pub a: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }

fn main() {}
