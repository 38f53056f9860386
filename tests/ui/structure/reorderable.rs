use pi_runtime::pi_system;

// Strict-feedback once x2 comes first: x2' = x1, x1' = x3, x3' = u; the message gives that order.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [x3, x1, u],
)]
pub struct Plant {
    pub alpha: [f64; 3],
}

fn main() {}
