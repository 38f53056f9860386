//! Shared code of the benchmark targets: the alternatives pi-control is compared against, the
//! systems defined with `#[pi_system]`, and the evaluation points.
#![allow(dead_code)]

pub mod ad;
pub mod hand;
pub mod checks;
pub mod systems;

/// SymPy-generated chain-n laws (benches/anchors/gen_sympy.py).
pub mod sympy {
    include!("../anchors/sympy_chain.rs");
}
/// SymPy's reference values for chain-n at a few points.
pub mod sympy_ref {
    include!("../anchors/sympy_ref.rs");
}

/// Number of points every benchmark cycles through per iteration (ns/call = time / POINTS).
pub const POINTS: usize = 8;

/// Deterministic points in [-r, r]^N (+ offset), from a fixed LCG.
pub fn points<const N: usize>(count: usize, r: f64, offset: [f64; N], seed: u64) -> Vec<[f64; N]> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..count).map(|_| core::array::from_fn(|i| offset[i] + r * next())).collect()
}

/// Points for chain-n (moderate magnitudes: the laws grow fast with |x|).
pub fn chain_points<const N: usize>() -> Vec<[f64; N]> {
    points(POINTS, 0.8, [0.0; N], N as u64)
}

/// Relative difference, scaled by max(1, |b|).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

// The paper's parameters (docs/examples.md).
pub const E1_ALPHA: [f64; 3] = [12.0, 12.0, 4.0];
pub const E2_PARAMS: (f64, f64, f64, f64) = (3.0, 9.81, 10.0, 2.0); // m_b, g, R_c, c_c
pub const E3_PARAMS: (f64, f64, f64, f64) = (35.5391, 0.2821, 2.3112, 3.11e3);
pub const E3_ALPHA: [f64; 3] = [4.0, 6.0, 8.0];

pub fn e1_points() -> Vec<[f64; 3]> {
    points(POINTS, 1.5, [0.0; 3], 101)
}
pub fn e2_points() -> Vec<[f64; 3]> {
    points(POINTS, 0.5, [0.0, 0.0, 117.72], 102) // x3 > 0 (λ = 2√x3)
}
pub fn e3_points() -> Vec<[f64; 3]> {
    points(POINTS, 2.0, [0.0; 3], 103)
}
