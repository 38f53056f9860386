use pi_runtime::pi_system;

// S depends on x1 only, and u drives x2 only: L_gS ≡ 0.
#[pi_system(
    state = [x1, x2],
    input = u,
    storage = 0.5 * x1 * x1,
    nominal = -x2,
    dynamics = [x2, u],
)]
pub struct Plant {}

fn main() {}
