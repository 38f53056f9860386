use pi_runtime::pi_system;

// The unicycle with its speed as an input: the position sees only v at its first derivative,
// D = [[cos th, 0], [sin th, 0]]. The dynamic extension (v a state, its rate the input) is
// `pi_control::multi_input::Unicycle`.
#[pi_system(
    state = [px, py, th],
    input = [v, om],
    manifold = [px - x_ref, py - y_ref],
    rate = alpha,
    reference = [x_ref, y_ref],
    dynamics = [v * th.cos(), v * th.sin(), om],
)]
pub struct Unicycle {
    pub alpha: [f64; 2],
}

fn main() {}
