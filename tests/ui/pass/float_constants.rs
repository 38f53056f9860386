use pi_runtime::pi_system;

// The f64 and f32 constants by their paths, lowered to their values: on Φ = x1 with
// x1' = a·x1 + b·u the manifold law is u = −(a + α/2)·x1/b, checked with α = 2.
#[pi_system(
    state = [x1],
    input = u,
    manifold = x1,
    rate = alpha,
    dynamics = [std::f64::consts::PI * x1 + core::f64::consts::SQRT_2 * u],
)]
pub struct Paths {
    pub alpha: f64,
}

#[pi_system(
    state = [x1],
    input = u,
    manifold = x1,
    rate = alpha,
    dynamics = [f64::consts::E * x1 + ::std::f32::consts::LN_2 * u],
)]
pub struct ShortPaths {
    pub alpha: f64,
}

#[pi_system(
    state = [x1],
    input = u,
    manifold = x1,
    rate = alpha,
    scalar = f32,
    dynamics = [f32::consts::FRAC_PI_2 * x1 + std::f64::consts::TAU * u],
)]
pub struct Single {
    pub alpha: f32,
}

fn main() {
    use std::f64::consts::{E, PI, SQRT_2};
    let x = 0.3;
    let u = Paths { alpha: 2.0 }.control(&[x]);
    let want = -(PI + 1.0) * x / SQRT_2;
    assert!((u - want).abs() <= 1e-15, "Paths: {u} vs {want}");

    let ln_2 = f64::from(std::f32::consts::LN_2);
    let u = ShortPaths { alpha: 2.0 }.control(&[x]);
    let want = -(E + 1.0) * x / ln_2;
    assert!((u - want).abs() <= 1e-14, "ShortPaths: {u} vs {want}");

    let u = Single { alpha: 2.0 }.control(&[0.3f32]);
    let want = -(std::f32::consts::FRAC_PI_2 + 1.0) * 0.3 / std::f32::consts::TAU;
    assert!((u - want).abs() <= 1e-6, "Single: {u} vs {want}");
}
