use pi_runtime::pi_system;

// Every supported method at least once, including in couplings and the input gain.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [
        x1.sin() + x1.cos() * x1.tan() + (2.0 + x1.tanh()) * x2,
        x1.sinh() - x2.cosh() + x1.atan() + (1.0 + x1.exp()) * x3,
        (1.0 + x3 * x3).ln() + (1.0 + x2 * x2).sqrt() + x1.recip() + x2.powi(-2) + x3.powf(k) + (1.5 + x1.cos()) * u,
    ],
)]
pub struct Plant {
    pub k: f64,
    pub alpha: [f64; 3],
}

fn main() {
    let p = Plant { k: 1.5, alpha: [1.0, 2.0, 3.0] };
    assert!(p.try_control(&[0.3, 0.2, 0.1]).is_ok());
}
