use pi_runtime::pi_system;

// x1' = −x1 does not involve any other state: no derivative of x1 ever sees u.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    manifold = x1,
    rate = alpha,
    dynamics = [-x1, x3, u],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
