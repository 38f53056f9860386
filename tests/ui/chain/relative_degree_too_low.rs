use pi_runtime::pi_system;

// x1 reaches u only after three differentiations.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    manifold = x1,
    rate = alpha,
    dynamics = [x2 + x1 * x1, x3, u],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
