use pi_runtime::{pi_system, PiSystem};

// Parameters anywhere, couplings that depend on earlier states, a state-dependent λ.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    gains = gains,
    dynamics = [
        -a * x1 + (b + x1 * x1) * x2,
        x1 * x2 + x3 / (c + x2.cos()),
        -x3 + (2.0 + x1.sin() * x2.sin()) * u,
    ],
)]
pub struct Plant {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub gains: [f64; 3],
}

fn generic<S: PiSystem<3>>(s: &S) -> f64 {
    s.storage(&s.equilibrium())
}

fn main() {
    let p = Plant { a: 1.0, b: 2.0, c: 3.0, gains: [1.0; 3] };
    assert_eq!(generic(&p), 0.0);
}
