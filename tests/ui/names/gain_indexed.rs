use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    dynamics = [k[0] * x2, u],
)]
pub struct Plant {
    pub k: [f64; 2],
    pub alpha: [f64; 2],
}

fn main() {}
