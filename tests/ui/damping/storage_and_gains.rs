use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    storage = 0.5 * x2 * x2,
    nominal = -x2,
    dynamics = [x2, u],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
