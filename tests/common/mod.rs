//! What the tests against independent references share: the closeness assertion their
//! tolerances are stated in.
// Each test binary compiles this module on its own and uses part of it.
#![allow(dead_code)]

/// |got − want| ≤ tol · scale with both finite, with a readable failure.
pub fn assert_close(what: &str, got: f64, want: f64, scale: f64, tol: f64) {
    assert!(got.is_finite() && want.is_finite(), "{what}: got {got}, want {want}");
    let err = (got - want).abs();
    assert!(err <= tol * scale, "{what}: got {got}, want {want}, |err| = {err:e} > {tol:e} · {scale:e}");
}
