use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    manifold = x1,
    rate = alpha,
    dynamics = [x2, u],
)]
pub struct Plant {
    pub alpha: [i32; 2],
}

fn main() {}
