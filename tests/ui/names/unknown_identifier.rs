use pi_runtime::pi_system;

#[pi_system(
    state = [x1, x2],
    input = u,
    gains = alpha,
    dynamics = [x2 / m_c, u],
)]
pub struct Plant {
    pub m_b: f64,
    pub alpha: [f64; 2],
}

fn main() {}
