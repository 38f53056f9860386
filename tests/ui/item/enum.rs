use pi_runtime::pi_system;

#[pi_system(state = [x1], input = u, gains = alpha, dynamics = [u])]
pub enum Plant {
    A,
}

fn main() {}
