//! What `examples/arm2.rs` runs: the two-link arm to a set point and along rest-to-rest joint
//! moves, under the several-input law (the computed-torque law).

use std::prelude::rust_2021::*;

use core::f64::consts::PI;

use pi_runtime::law::Tracking;
use pi_runtime::multi_input::Joint;
use pi_runtime::plot::{Axis, Curve, Figure, Panel};
use pi_runtime::reference::{Constant, Reference, RestToRest};
use pi_runtime::simulate::{SimError, Simulation};

use crate::multi_input::Arm2;

use super::multi_input::{record, Run};

/// The arm of the gallery: point masses 1.3 and 0.8 kg on links of 0.9 and 0.7 m.
pub fn arm() -> Arm2 {
    Arm2 { m1: 1.3, m2: 0.8, l1: 0.9, l2: 0.7, g: 9.81, alpha: [6.0, 10.0, 6.0, 10.0] }
}

/// The arm's set point (rad).
pub const ARM_SET_POINT: [f64; 2] = [PI / 4.0, -PI / 3.0];

/// The arm to `ARM_SET_POINT` from hanging at rest, the law every stage and under a 1 kHz hold;
/// then a rest-to-rest move of both joints (0 → π/2 and 0 → −π/2 over [0.5, 2.5] s, back over
/// [3.5, 5.5] s), started on the reference and 0.2 rad off it.
pub fn arm_runs() -> Result<Vec<Run<4, 2, 6>>, SimError<4>> {
    let p = arm();
    let simulation = Simulation::new().dt(1e-3).duration(6.0);
    let (c1, c2) = (Constant::new(ARM_SET_POINT[0]), Constant::new(ARM_SET_POINT[1]));
    let set_point = Joint::<3, 2>::new([&c1, &c2]);
    let law = Tracking::new(&p, &set_point);
    let hanging = [-PI / 2.0, 0.0, 0.0, 0.0];
    let mut runs = vec![record("set point, every stage", simulation, &p, &law, hanging, 5)?];
    let held = simulation.zero_order_hold(1e-3);
    runs.push(record("set point, 1 kHz hold", held, &p, &law, hanging, 5)?);
    let (m1, m2) = (moves(0.0, PI / 2.0), moves(0.0, -PI / 2.0));
    let trajectory = Joint::<3, 2>::new([&m1, &m2]);
    let law = Tracking::new(&p, &trajectory);
    runs.push(record("trajectory, on it at t = 0", simulation, &p, &law, [0.0; 4], 5)?);
    runs.push(record("trajectory, 0.2 rad off", simulation, &p, &law, [0.2, -0.2, 0.0, 0.0], 5)?);
    Ok(runs)
}

/// `from` → `to` over [0.5, 2.5] s and back over [3.5, 5.5] s, rest to rest (r, r', r'').
pub fn moves(from: f64, to: f64) -> impl Reference<3> {
    let (out, back) = (RestToRest::<3>::new(from, to, 0.5, 2.0), RestToRest::<3>::new(0.0, from - to, 3.5, 2.0));
    move |t: f64| {
        let (a, b) = (out.at(t), back.at(t));
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
}

/// The arm's figure: angles against references, |e| (log), torques.
pub fn arm_figure(runs: &[Run<4, 2, 6>]) -> Figure {
    let mut angles = Panel::new(Axis::new("q1, q2: joint angles", "rad"));
    let mut errors = Panel::log(Axis::new("|q - r|: joint errors", "rad")).floor(1e-12);
    let mut torques = Panel::new(Axis::new("t1, t2: joint torques", "N m"));
    for run in runs {
        for j in 0..2 {
            let label = format!("{}, joint {}", run.label, j + 1);
            angles = angles.curve(Curve::from_samples(label.clone(), &run.samples, |s| s.x[j]));
            errors = errors.curve(Curve::from_samples(label.clone(), &run.samples, |s| (s.x[j] - s.r[3 * j]).abs()));
            torques = torques.curve(Curve::from_samples(label, &run.samples, |s| s.u[j]));
        }
    }
    Figure::new("2-link arm: set point, then rest-to-rest moves (computed torque)").panel(angles).panel(errors).panel(torques)
}
