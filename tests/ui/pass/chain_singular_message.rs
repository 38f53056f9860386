use pi_runtime::{pi_system, ControlError};

// A chain of relative degree 2 on Ψ_1 = x1 whose divisor L_gΨ_2 = x1 vanishes at x1 = 0: the
// run-time error names L_gΨ_R, the chain's divisor.
#[pi_system(state = [x1, x2], input = u, manifold = x1, rate = alpha, dynamics = [x2, x1 * u])]
pub struct Chain2 {
    pub alpha: [f64; 2],
}

fn main() {
    let error = Chain2 { alpha: [1.0, 2.0] }.try_control(&[0.0, 0.5]).unwrap_err();
    assert_eq!(error, ControlError::SingularManifoldGain { value: 0.0 });
    let message = error.to_string();
    assert!(message.contains("L_gΨ_R(x) = 0e0"), "{message}");
}
