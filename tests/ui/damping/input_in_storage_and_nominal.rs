use pi_runtime::pi_system;

// Both are reported in one compile.
#[pi_system(
    state = [x1, x2],
    input = u,
    storage = 0.5 * x2 * x2 + u,
    nominal = -x2 * u,
    dynamics = [x2, u],
)]
pub struct Plant {}

fn main() {}
