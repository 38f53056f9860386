// The unknown mass divides x2 in equation 1: it is in the coupling ϑ_1.
use pi_runtime::pi_system;

#[pi_system(state = [x1, x2], input = u, gains = alpha, unknown = [m], adaptation = gamma,
            dynamics = [x2 / m, x1.sin() + u])]
pub struct Cart { pub m: f64, pub alpha: [f64; 2], pub gamma: [f64; 1] }

fn main() {}
