use pi_runtime::pi_system;

#[pi_system(
    scalar = f32,
    state = [x1, x2, x3],
    input = u,
    gains = alpha,
    dynamics = [x2 / m_b, x3 / (2.0 * c_c) - m_b * g, -2.0 * r_c / c_c * (1.0 - x1) * x3 + 2.0 * x3.sqrt() * u],
)]
pub struct MagLev {
    pub m_b: f32,
    pub g: f32,
    pub r_c: f32,
    pub c_c: f32,
    pub alpha: [f32; 3],
}

fn main() {
    let p = MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
    let u: f32 = p.control(&p.equilibrium());
    assert!(u.is_finite());
    // The runtime traits at f32.
    let c: &dyn pi_runtime::PiSystem<3, f32> = &p;
    assert_eq!(c.try_control(&p.equilibrium()), Ok(u));
}
