//! What the tests against independent references share: the closeness assertion their
//! tolerances are stated in, and the uniform samples they draw.
// Each test binary compiles this module on its own and uses part of it.
#![allow(dead_code)]

use rand::Rng;

/// |got − want| ≤ tol · scale with both finite, with a readable failure.
pub fn assert_close(what: &str, got: f64, want: f64, scale: f64, tol: f64) {
    assert!(got.is_finite() && want.is_finite(), "{what}: got {got}, want {want}");
    let err = (got - want).abs();
    assert!(err <= tol * scale, "{what}: got {got}, want {want}, |err| = {err:e} > {tol:e} · {scale:e}");
}

/// A point drawn uniformly from [lo, hi)^N, one coordinate after the other.
pub fn cube<const N: usize>(r: &mut impl Rng, lo: f64, hi: f64) -> [f64; N] {
    core::array::from_fn(|_| r.random_range(lo..hi))
}
