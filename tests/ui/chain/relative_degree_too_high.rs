use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    manifold = x1 + x2,
    rate = alpha,
    dynamics = [x2, u],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
