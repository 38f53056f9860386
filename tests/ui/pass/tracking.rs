// Tracking in both designs: a Theorem 1 f32 system (inherent methods only), a manifold using
// the reference's second derivative inside a function, and the Tracker trait for f64.
use pi_runtime::{pi_system, Tracker};

#[pi_system(scalar = f32, state = [x1, x2], input = u, gains = alpha, reference = r, dynamics = [x2 - x1.powi(3), (2.0 + x1.cos()) * u])]
pub struct Light {
    pub alpha: [f32; 2],
}

#[pi_system(
    state = [x1, x2],
    input = u,
    reference = yr,
    manifold = x2 - yr.dot() + k * (x1 - yr) + (yr.dot().dot() - x1).sin() * 0.1,
    rate = alpha,
    dynamics = [x2, -x1 + u],
)]
pub struct Follower {
    pub k: f64,
    pub alpha: f64,
}

fn track_with<T: Tracker<2, 4>>(t: &T, x: &[f64; 2], r: &[f64; 4]) -> f64 {
    t.track(x, r)
}

fn main() {
    let light = Light { alpha: [2.0, 3.0] };
    let x = [0.3f32, -0.2];
    assert_eq!(Light::REFERENCE_ORDER, 2);
    let r = [0.5f32, 0.1, -0.2];
    assert!(light.track(&x, &r).is_finite());
    assert_eq!(light.tracking_zeta(&light.reference_state(&r), &r)[0], 0.0);
    assert!((light.track(&x, &[0.0; 3]) - light.control(&x)).abs() <= 1e-5 * (1.0 + light.control(&x).abs()));

    let f = Follower { k: 2.0, alpha: 4.0 };
    assert_eq!(Follower::REFERENCE_ORDER, 3, "Φ uses yr'' so the law uses yr'''");
    let (x, r) = ([0.3, -0.2], [0.5, 0.1, -0.2, 0.7]);
    assert_eq!(track_with(&f, &x, &r), f.track(&x, &r));
    assert_eq!(f.try_track(&x, &r), Ok(f.track(&x, &r)));
    assert!((f.tracking_manifold(&x, &[0.0; 4]) - f.manifold(&x)).abs() <= 1e-12);
}
