use pi_runtime::pi_system;
use std::f64::consts::PI;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    dynamics = [x2 - PI * x1, u],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {
    let _ = PI;
}
