use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = [u1, u2],
    gains = alpha,
    dynamics = [x2 + u2, u1],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
