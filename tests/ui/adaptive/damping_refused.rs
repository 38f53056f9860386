use pi_runtime::pi_system;

#[pi_system(state = [x1, x2], input = u, storage = 0.5 * x1 * x1 + 0.5 * x2 * x2, nominal = -x1,
            unknown = [a], adaptation = gamma, dynamics = [x2, a * x1 + u])]
pub struct Cart { pub a: f64, pub gamma: [f64; 1] }

fn main() {}
