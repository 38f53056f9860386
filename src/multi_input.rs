//! Systems with several inputs (docs/method.md §8), declared once for the gallery, the tests
//! and the benchmarks.

use pi_runtime::pi_system;

/// A two-link planar arm in a vertical plane: joint angles q1, q2 (rad), joint rates w1, w2
/// (rad/s), joint torques t1, t2 (N·m). Point masses m1, m2 (kg) at the ends of links of lengths
/// l1, l2 (m); gravity g (m/s²) along −y. The dynamics are `q'' = M(q)⁻¹(τ − C(q, q')q' − G(q))`
/// written out with
///
/// - `M = [[(m1 + m2)l1² + m2l2² + 2m2l1l2·cos q2, m2l2² + m2l1l2·cos q2], [m2l2² + m2l1l2·cos q2, m2l2²]]`
/// - `C(q, q')q' = [−m2l1l2·sin q2·(2w1w2 + w2²), m2l1l2·sin q2·w1²]`
/// - `G = [(m1 + m2)g·l1·cos q1 + m2g·l2·cos(q1 + q2), m2g·l2·cos(q1 + q2)]`
///
/// With `Φ_i = q_i − c_i` (set point c) the vector relative degree is (2, 2) and the law is the
/// computed-torque law `τ = M(q)(−K_d q' − K_p e) + C q' + G`.
#[pi_system(
    state = [q1, q2, w1, w2],
    input = [t1, t2],
    manifold = [q1 - c1, q2 - c2],
    rate = alpha,
    dynamics = [
        w1,
        w2,
        (m2 * l2 * l2 * (t1 + m2 * l1 * l2 * q2.sin() * (2.0 * w1 * w2 + w2 * w2) - (m1 + m2) * g * l1 * q1.cos() - m2 * g * l2 * (q1 + q2).cos())
            - (m2 * l2 * l2 + m2 * l1 * l2 * q2.cos()) * (t2 - m2 * l1 * l2 * q2.sin() * w1 * w1 - m2 * g * l2 * (q1 + q2).cos()))
            / (m1 * m2 * l1 * l1 * l2 * l2 + m2 * m2 * l1 * l1 * l2 * l2 * q2.sin() * q2.sin()),
        (((m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * q2.cos()) * (t2 - m2 * l1 * l2 * q2.sin() * w1 * w1 - m2 * g * l2 * (q1 + q2).cos())
            - (m2 * l2 * l2 + m2 * l1 * l2 * q2.cos()) * (t1 + m2 * l1 * l2 * q2.sin() * (2.0 * w1 * w2 + w2 * w2) - (m1 + m2) * g * l1 * q1.cos() - m2 * g * l2 * (q1 + q2).cos()))
            / (m1 * m2 * l1 * l1 * l2 * l2 + m2 * m2 * l1 * l1 * l2 * l2 * q2.sin() * q2.sin()),
    ],
)]
#[derive(Clone, Copy, Debug)]
pub struct Arm2 {
    pub m1: f64,
    pub m2: f64,
    pub l1: f64,
    pub l2: f64,
    pub g: f64,
    /// The set point (rad).
    pub c1: f64,
    pub c2: f64,
    /// [α_(1,1), α_(1,2), α_(2,1), α_(2,2)] (1/s).
    pub alpha: [f64; 4],
}
