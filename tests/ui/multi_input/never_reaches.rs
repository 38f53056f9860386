use pi_runtime::pi_system;

// x3 decays on its own: no input reaches Φ_2 = x3.
#[pi_system(
    state = [x1, x2, x3],
    input = [u1, u2],
    manifold = [x1, x3],
    rate = alpha,
    dynamics = [x2 + u1, u2, -x3],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
