// E2 in f32 (`pi_control::paper::MagLevF32`) through the runtime traits at f32.
use pi_control::paper::MagLevF32;

fn main() {
    let p = MagLevF32 { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
    let u: f32 = p.control(&p.equilibrium());
    assert!(u.is_finite());
    // The runtime traits at f32.
    let c: &dyn pi_runtime::PiSystem<3, f32> = &p;
    assert_eq!(c.try_control(&p.equilibrium()), Ok(u));
}
