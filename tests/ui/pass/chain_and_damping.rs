use pi_control::paper::{Sepulchre, W2a, W2aF32};
use pi_runtime::{pi_system, DampedSystem, ManifoldChain, ManifoldSystem};

// The chain of relative degree 2 and the damping design, through their traits at f64 and at
// f32 (`ManifoldChain<3, 2, f32>`, `DampedSystem<2, f32>`) and their inherent methods.
#[pi_system(state = [x1, x2], input = u, storage = 0.5 * x2 * x2 + 0.5 * x1 * x1, nominal = -k * x2, scalar = f32,
    dynamics = [x2, u])]
pub struct Damped32 {
    pub k: f32,
}

#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 + x2 - r, rate = alpha, reference = r,
    dynamics = [-x1 + x1 * x1 + x1 * x2, x3, u])]
pub struct W2aTracker {
    pub alpha: [f64; 2],
}

fn chain<S: ManifoldChain<3, 2> + ManifoldSystem<3>>(s: &S, x: &[f64; 3]) -> f64 {
    s.manifolds(x)[1] + s.manifold_matrix()[0][1] + s.passive_output(x)
}

fn damped<S: DampedSystem<2>>(s: &S, x: &[f64; 2]) -> f64 {
    s.storage(x) + s.storage_rate(x)
}

fn main() {
    let w = W2a { alpha: [8.0, 12.0] };
    let x = [0.1, 0.2, 0.3];
    assert!(chain(&w, &x).is_finite() && w.try_control(&x).is_ok());
    assert_eq!(W2a::RELATIVE_DEGREE, 2);
    let w32 = W2aF32 { alpha: [8.0, 12.0] };
    assert!(w32.try_control(&[0.1, 0.2, 0.3]).is_ok() && w32.manifolds(&[0.1, 0.2, 0.3])[1].is_finite());
    let x32 = [0.1f32, 0.2, 0.3];
    assert_eq!(ManifoldChain::<3, 2, f32>::manifolds(&w32, &x32), w32.manifolds(&x32));
    assert_eq!(ManifoldSystem::<3, f32>::manifold(&w32, &x32), w32.manifold(&x32));
    let t = W2aTracker { alpha: [8.0, 12.0] };
    assert_eq!(W2aTracker::REFERENCE_ORDER, 2);
    assert!(pi_runtime::Tracker::try_track(&t, &x, &[0.1, 0.0, 0.0]).is_ok() && t.tracking_manifolds(&x, &[0.1, 0.0, 0.0])[1].is_finite());
    let s = Sepulchre {};
    assert!(damped(&s, &[0.5, -0.5]) <= s.storage(&[0.5, -0.5]) && s.try_control(&[0.5, -0.5]).is_ok());
    let d = Damped32 { k: 2.0 };
    assert!(d.storage_rate(&[0.5, -0.5]) < 0.0 && d.try_control(&[0.5, -0.5]).is_ok());
    assert_eq!(DampedSystem::<2, f32>::storage_rate(&d, &[0.5, -0.5]), d.storage_rate(&[0.5, -0.5]));
}
