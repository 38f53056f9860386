use pi_runtime::pi_system;

// Both outputs see the inputs only through u1 + u2: D = [[1, 1], [1, 1]], det D ≡ 0.
#[pi_system(
    state = [x1, x2],
    input = [u1, u2],
    manifold = [x1, x2],
    rate = alpha,
    dynamics = [u1 + u2, x1 + u1 + u2],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
