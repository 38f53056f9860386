use pi_runtime::pi_system;

// Relative degrees (2, 2): the rates need 4 entries.
#[pi_system(
    state = [q1, q2, w1, w2],
    input = [t1, t2],
    manifold = [q1, q2],
    rate = alpha,
    dynamics = [w1, w2, t1, t2],
)]
pub struct Arm {
    pub alpha: [f64; 3],
}

fn main() {}
