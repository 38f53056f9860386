use pi_runtime::pi_system;

#[pi_system(state = [x1, x2], input = u, manifold = x2 + k * x1, rate = alpha, unknown = [k], adaptation = gamma,
            dynamics = [x2, k * x1 + u])]
pub struct Cart { pub k: f64, pub alpha: f64, pub gamma: [f64; 1] }

fn main() {}
