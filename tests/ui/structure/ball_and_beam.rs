use pi_runtime::pi_system;

// Ball and beam: the ball's acceleration depends on the beam angle and its rate, so no order
// of the four states is strict-feedback; the message points to the manifold designs.
#[pi_system(
    state = [r, v, theta, omega],
    input = u,
    gains = alpha,
    dynamics = [v, b * (r * omega * omega - g * theta.sin()), omega, u],
)]
pub struct BallAndBeam {
    pub b: f64,
    pub g: f64,
    pub alpha: [f64; 4],
}

fn main() {}
