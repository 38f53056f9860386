use pi_runtime::pi_system;

#[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [m], adaptation = gamma,
            dynamics = [x2, -x1 / m + u])]
pub struct Cart { pub m: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }

fn main() {}
