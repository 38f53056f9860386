use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    dynamics = [x[1], u],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
