use pi_runtime::pi_system;

#[pi_system(
    state = [],
    input = u,
    gains = alpha,
    dynamics = [],
)]
pub struct Plant {
    pub alpha: [f64; 0],
}

fn main() {}
