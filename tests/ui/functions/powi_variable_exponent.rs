use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    dynamics = [x2, x1.powi(k) + u],
)]
pub struct Plant {
    pub k: f64,
    pub alpha: [f64; 2],
}

fn main() {}
