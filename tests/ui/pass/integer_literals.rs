use pi_runtime::pi_system;

// `2` and `2.0` mean the same; integer powers and negative literals too.
#[pi_system(state = [x1, x2], input = u, gains = alpha, dynamics = [2 * x2 - x1.powi(3), -1 * x1 + 3 * u])]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {
    let p = Plant { alpha: [2, 2].map(f64::from) };
    assert!(p.control(&[0.5, -0.5]).is_finite());
}
