//! The README's rule for the reference values a tracking law takes: K = j + R + 1, for j the
//! highest `.dot()` order the design writes and R the relative degree it assigns (n in the
//! Theorem 1 form, 1 in the manifold form, R for a chain with `rate: [f64; R]`). Each case
//! states j and R by hand; the generated `REFERENCE_ORDER` must be K − 1, and the last value
//! r^(K−1) must change `track`, so K is what the law needs and not more.

use pi_runtime::pi_system;

#[pi_system(state = [x1, x2], input = u, gains = alpha, reference = r,
    dynamics = [x2 + x1.sin(), (1.5 + x1.cos()) * u])]
pub struct Theorem1N2 {
    pub alpha: [f64; 2],
}

#[pi_system(state = [x1, x2, x3], input = u, gains = alpha, reference = r,
    dynamics = [x2 - x1.powi(3), x3 + x1 * x2, (2.0 + x1.cos()) * u])]
pub struct Theorem1N3 {
    pub alpha: [f64; 3],
}

#[pi_system(state = [x1, x2], input = u, manifold = x2 + x1 - r, rate = alpha, reference = r,
    dynamics = [x2, -x1.sin() + u])]
pub struct ManifoldJ0 {
    pub alpha: f64,
}

#[pi_system(state = [x1, x2], input = u, manifold = x2 - r.dot() + 2.0 * (x1 - r), rate = alpha, reference = r,
    dynamics = [x2, -x1.sin() + u])]
pub struct ManifoldJ1 {
    pub alpha: f64,
}

#[pi_system(state = [x1, x2, x3], input = u, manifold = x3 - r.dot().dot() + x2 - r.dot() + x1 - r, rate = alpha,
    reference = r, dynamics = [x2, x3, x1 * x2 + u])]
pub struct ManifoldJ2 {
    pub alpha: f64,
}

#[pi_system(state = [x1, x2], input = u, manifold = x1 - r, rate = alpha, reference = r,
    dynamics = [x2, -x1.sin() + u])]
pub struct ChainR2J0 {
    pub alpha: [f64; 2],
}

#[pi_system(state = [x1, x2, x3], input = u, manifold = x2 - r.dot() + x1 - r, rate = alpha, reference = r,
    dynamics = [x2, x3, x1 * x2 + u])]
pub struct ChainR2J1 {
    pub alpha: [f64; 2],
}

#[pi_system(state = [x1, x2, x3], input = u, manifold = x1 - r, rate = alpha, reference = r,
    dynamics = [x2, x3, x1 * x2 + u])]
pub struct ChainR3J0 {
    pub alpha: [f64; 3],
}

/// K − 1 from the generated constant, and whether the last reference value moves `track`.
macro_rules! case {
    ($system:expr, $ty:ident, $n:literal) => {{
        let system = $system;
        let x = [0.3; $n];
        let mut r = [0.2; $ty::REFERENCE_ORDER + 1];
        let before = system.track(&x, &r);
        r[$ty::REFERENCE_ORDER] += 1.0;
        let after = system.track(&x, &r);
        (stringify!($ty), $ty::REFERENCE_ORDER + 1, before != after)
    }};
}

#[test]
fn the_number_of_reference_values_is_j_plus_r_plus_one() {
    // (case, K from the code, r^(K−1) used, j, R), j and R read off each declaration above.
    let cases = [
        (case!(Theorem1N2 { alpha: [1.0, 2.0] }, Theorem1N2, 2), 0, 2),
        (case!(Theorem1N3 { alpha: [1.0, 2.0, 3.0] }, Theorem1N3, 3), 0, 3),
        (case!(ManifoldJ0 { alpha: 2.0 }, ManifoldJ0, 2), 0, 1),
        (case!(ManifoldJ1 { alpha: 2.0 }, ManifoldJ1, 2), 1, 1),
        (case!(ManifoldJ2 { alpha: 2.0 }, ManifoldJ2, 3), 2, 1),
        (case!(ChainR2J0 { alpha: [1.0, 2.0] }, ChainR2J0, 2), 0, 2),
        (case!(ChainR2J1 { alpha: [1.0, 2.0] }, ChainR2J1, 3), 1, 2),
        (case!(ChainR3J0 { alpha: [1.0, 2.0, 3.0] }, ChainR3J0, 3), 0, 3),
    ];
    for ((name, k, last_used), j, relative_degree) in cases {
        assert_eq!(k, j + relative_degree + 1, "{name}: K = {k}, but j + R + 1 = {}", j + relative_degree + 1);
        assert!(last_used, "{name}: the last reference value r^({}) does not change `track`", k - 1);
    }
}

#[test]
fn the_readme_states_the_rule() {
    let readme = include_str!("../README.md");
    assert!(readme.contains("K = j + R + 1"), "README.md no longer states K = j + R + 1");
}
