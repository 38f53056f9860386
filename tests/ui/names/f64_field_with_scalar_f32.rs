use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    scalar = f32,
    dynamics = [x2, -k * x1 + u],
)]
pub struct Plant {
    pub k: f64,
    pub alpha: [f32; 2],
}

fn main() {}
