use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    storage = 0.5 * x2 * x2,
    nominal = -x2,
    rate = alpha,
    dynamics = [x2, u],
)]
pub struct Plant {
    pub alpha: f64,
}

fn main() {}
