use pi_runtime::pi_system;

#[pi_system(state = [x1], input = u, gains = alpha, dynamics = [u])]
pub struct Plant([f64; 1]);

fn main() {}
