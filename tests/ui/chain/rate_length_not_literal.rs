use pi_runtime::pi_system;

const R: usize = 2;

#[pi_system(
    state = [x1, x2, x3],
    input = u,
    manifold = x1 + x2,
    rate = alpha,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u],
)]
pub struct Plant {
    pub alpha: [f64; R],
}

fn main() {}
