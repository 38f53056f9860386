use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    reference = r,
    manifold = x2 + k * (x1 - r) - k.dot(),
    rate = alpha,
    dynamics = [x2, u],
)]
pub struct Plant {
    pub k: f64,
    pub alpha: f64,
}

fn main() {}
