use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    reference = r,
    manifold = x2 + x1 - r,
    rate = alpha,
    dynamics = [x2 + r, u],
)]
pub struct Plant {
    pub alpha: f64,
}

fn main() {}
