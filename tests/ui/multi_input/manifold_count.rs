use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2, x3],
    input = [u1, u2],
    manifold = [x1],
    rate = alpha,
    dynamics = [x2, u1, u2],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
