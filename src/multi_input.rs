//! Systems with several inputs (docs/method.md §8), declared once for the gallery, the tests
//! and the benchmarks.

use pi_runtime::pi_system;

/// Declares the two-link arm at a scalar type (f64 for the gallery, f32 for firmware), from one
/// text of its dynamics.
macro_rules! two_link_arm {
    ($(#[$doc:meta])* $name:ident, $s:ty, $scalar:ident) => {
        $(#[$doc])*
        #[pi_system(
            state = [q1, q2, w1, w2],
            input = [t1, t2],
            manifold = [q1 - r1, q2 - r2],
            rate = alpha,
            reference = [r1, r2],
            scalar = $scalar,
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
        pub struct $name {
            pub m1: $s,
            pub m2: $s,
            pub l1: $s,
            pub l2: $s,
            pub g: $s,
            /// [α_(1,1), α_(1,2), α_(2,1), α_(2,2)] (1/s).
            pub alpha: [$s; 4],
        }
    };
}

two_link_arm!(
    /// A two-link planar arm in a vertical plane: joint angles q1, q2 (rad), joint rates w1, w2
    /// (rad/s), joint torques t1, t2 (N·m). Point masses m1, m2 (kg) at the ends of links of lengths
    /// l1, l2 (m); gravity g (m/s²) along −y. The dynamics are `q'' = M(q)⁻¹(τ − C(q, q')q' − G(q))`
    /// written out with
    ///
    /// - `M = [[(m1 + m2)l1² + m2l2² + 2m2l1l2·cos q2, m2l2² + m2l1l2·cos q2], [m2l2² + m2l1l2·cos q2, m2l2²]]`
    /// - `C(q, q')q' = [−m2l1l2·sin q2·(2w1w2 + w2²), m2l1l2·sin q2·w1²]`
    /// - `G = [(m1 + m2)g·l1·cos q1 + m2g·l2·cos(q1 + q2), m2g·l2·cos(q1 + q2)]`
    ///
    /// With `Φ_i = q_i − r_i` for joint references r1, r2 the vector relative degree is (2, 2) and
    /// `track` is the computed-torque law `τ = M(q)(r'' − K_d e' − K_p e) + C(q, q')q' + G(q)`, e = q − r,
    /// with K_d = (α_(i,1) + α_(i,2))/2 and K_p = α_(i,1)α_(i,2)/4 per joint; a set point is a constant
    /// reference, and `control` is the set point q = 0.
    Arm2,
    f64,
    f64
);

/// The computed-torque law `τ = M(q)(r'' − K_d e' − K_p e) + C(q, q')q' + G(q)`, e = q − r,
/// written by hand from the arm's textbook model (not from the generated code), with the gains
/// the chains assign: e'' = −(a1 + a2)e' − a1·a2·e, a_k = α_(i,k)/2. The tests' independent
/// reference for [`Arm2::track`], and the benchmarks' hand-written law.
// f64's trigonometry comes with std, which the `gallery` feature brings (the firmware, no_std,
// keeps its own hand-written reference).
#[cfg(feature = "gallery")]
pub fn computed_torque(p: &Arm2, x: &[f64; 4], r: &[[f64; 3]; 2]) -> [f64; 2] {
    let [q1, q2, w1, w2] = *x;
    let (m1, m2, l1, l2, g) = (p.m1, p.m2, p.l1, p.l2, p.g);
    let (s2, c2) = q2.sin_cos();
    let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
    let m12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
    let m22 = m2 * l2 * l2;
    let h = m2 * l1 * l2 * s2;
    let coriolis = [-h * (2.0 * w1 * w2 + w2 * w2), h * w1 * w1];
    let c12 = (q1 + q2).cos();
    let gravity = [(m1 + m2) * g * l1 * q1.cos() + m2 * g * l2 * c12, m2 * g * l2 * c12];
    let acceleration: [f64; 2] = core::array::from_fn(|i| {
        let (a1, a2) = (p.alpha[2 * i] / 2.0, p.alpha[2 * i + 1] / 2.0);
        let (kd, kp) = (a1 + a2, a1 * a2);
        r[i][2] - kd * (x[2 + i] - r[i][1]) - kp * (x[i] - r[i][0])
    });
    [
        m11 * acceleration[0] + m12 * acceleration[1] + coriolis[0] + gravity[0],
        m12 * acceleration[0] + m22 * acceleration[1] + coriolis[1] + gravity[1],
    ]
}

two_link_arm!(
    /// [`Arm2`] in single precision, for firmware (`scalar = f32`).
    Arm2F32,
    f32,
    f32
);

/// A rigid body's attitude with three torques: roll, pitch, yaw (Z-Y-X Euler angles, rad),
/// body rates wx, wy, wz (rad/s), torques tx, ty, tz (N·m) about principal axes with inertias
/// jx, jy, jz (kg·m²). Euler's equations and the Euler-angle kinematics; the manifolds are the
/// angle errors to three references, vector relative degree (2, 2, 2) and no residual dynamics.
/// det D = 1/(jx·jy·jz·cos(pitch)), regular wherever the Euler-angle kinematics are defined
/// (|pitch| < 90°; at gimbal lock the kinematics themselves, not D, break down).
#[pi_system(
    state = [roll, pitch, yaw, wx, wy, wz],
    input = [tx, ty, tz],
    manifold = [roll - roll_ref, pitch - pitch_ref, yaw - yaw_ref],
    rate = alpha,
    reference = [roll_ref, pitch_ref, yaw_ref],
    dynamics = [
        wx + (wy * roll.sin() + wz * roll.cos()) * pitch.tan(),
        wy * roll.cos() - wz * roll.sin(),
        (wy * roll.sin() + wz * roll.cos()) / pitch.cos(),
        ((jy - jz) * wy * wz + tx) / jx,
        ((jz - jx) * wz * wx + ty) / jy,
        ((jx - jy) * wx * wy + tz) / jz,
    ],
)]
#[derive(Clone, Copy, Debug)]
pub struct Attitude {
    pub jx: f64,
    pub jy: f64,
    pub jz: f64,
    /// Rates, roll's chain first (1/s).
    pub alpha: [f64; 6],
}

/// A salient permanent-magnet synchronous motor in the rotor (d, q) frame: currents id, iq (A),
/// mechanical speed w (rad/s), voltages vd, vq (V). Stator resistance rs (Ω), inductances ld, lq
/// (H), magnet flux linkage psi_m (Wb), pole pairs np, inertia j (kg·m²), friction b (N·m·s),
/// load torque t_load (N·m). The manifolds are `id` (relative degree 1: maximum torque per ampere
/// for a surface motor, zero d-current) and the speed error `w − w_ref` (relative degree 2),
/// so P = 3 = n: no residual dynamics. det D = 1.5·np·(psi_m + (ld − lq)·id)/(j·ld·lq).
#[pi_system(
    state = [id, iq, w],
    input = [vd, vq],
    manifold = [id, w - w_ref],
    rate = alpha,
    reference = w_ref,
    dynamics = [
        (vd - rs * id + np * w * lq * iq) / ld,
        (vq - rs * iq - np * w * ld * id - np * w * psi_m) / lq,
        (1.5 * np * (psi_m * iq + (ld - lq) * id * iq) - b * w - t_load) / j,
    ],
)]
#[derive(Clone, Copy, Debug)]
pub struct Pmsm {
    pub rs: f64,
    pub ld: f64,
    pub lq: f64,
    pub psi_m: f64,
    pub np: f64,
    pub j: f64,
    pub b: f64,
    pub t_load: f64,
    /// [α_(id), α_(w,1), α_(w,2)] (1/s).
    pub alpha: [f64; 3],
}

/// The unicycle with its speed as a state (a dynamic extension): position px, py (m), heading
/// th (rad), speed v (m/s); inputs the acceleration a (m/s²) and the turn rate om (rad/s). With
/// the speed as an input instead, the position outputs see only v at their first derivative and
/// det D ≡ 0 (no static law exists; `tests/ui/multi_input/unicycle_without_extension.rs`):
/// integrating v once makes both inputs appear at the second derivative, with det D = v, a
/// run-time singularity at standstill only.
#[pi_system(
    state = [px, py, th, v],
    input = [a, om],
    manifold = [px - x_ref, py - y_ref],
    rate = alpha,
    reference = [x_ref, y_ref],
    dynamics = [v * th.cos(), v * th.sin(), om, a],
)]
#[derive(Clone, Copy, Debug)]
pub struct Unicycle {
    /// [α_(x,1), α_(x,2), α_(y,1), α_(y,2)] (1/s).
    pub alpha: [f64; 4],
}

