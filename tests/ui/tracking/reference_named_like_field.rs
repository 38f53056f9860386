use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    reference = k,
    dynamics = [k * x2, u],
)]
pub struct Plant {
    pub k: f64,
    pub alpha: [f64; 2],
}

fn main() {}
