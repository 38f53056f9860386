use pi_runtime::pi_system;

// With the reference, the chain is checked on Ψ_1(x, r) too; here both have degree 3.
#[pi_system(
    state = [x1, x2, x3],
    input = u,
    manifold = x1 - r,
    rate = alpha,
    reference = r,
    dynamics = [x2, x3, u],
)]
pub struct Plant {
    pub alpha: [f64; 2],
}

fn main() {}
