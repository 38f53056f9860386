//! What `examples/attitude.rs` runs: a rigid body's attitude, three inputs.

use std::prelude::rust_2021::*;

use core::f64::consts::PI;

use pi_runtime::law::Tracking;
use pi_runtime::multi_input::Joint;
use pi_runtime::plot::{Axis, Curve, Figure, Panel};
use pi_runtime::reference::RestToRest;
use pi_runtime::simulate::{SimError, Simulation};

use crate::multi_input::Attitude;

use super::multi_input::{record, Run};

/// The rigid body of the gallery.
pub fn body() -> Attitude {
    Attitude { jx: 0.02, jy: 0.03, jz: 0.04, alpha: [8.0, 16.0, 8.0, 16.0, 8.0, 16.0] }
}

/// The attitude target (rad): roll 20°, pitch −15°, yaw 45°, each reached rest to rest over
/// [0.2, 1.7] s.
pub const ATTITUDE_TARGET: [f64; 3] = [20.0 * PI / 180.0, -15.0 * PI / 180.0, 45.0 * PI / 180.0];

/// The body from rest at level, tumbling at (1, −1, 0.5) rad/s, to the target.
pub fn attitude_runs() -> Result<Vec<Run<6, 3, 9>>, SimError<6>> {
    let p = body();
    let r: [RestToRest<3>; 3] = core::array::from_fn(|i| RestToRest::new(0.0, ATTITUDE_TARGET[i], 0.2, 1.5));
    let references = Joint::<3, 3>::new([&r[0], &r[1], &r[2]]);
    let law = Tracking::new(&p, &references);
    let simulation = Simulation::new().dt(1e-3).duration(3.0);
    Ok(vec![
        record("from rest", simulation, &p, &law, [0.0; 6], 5)?,
        record("tumbling at t = 0", simulation, &p, &law, [0.0, 0.0, 0.0, 1.0, -1.0, 0.5], 5)?,
    ])
}

/// The attitude figure: angles, torques.
pub fn attitude_figure(runs: &[Run<6, 3, 9>]) -> Figure {
    let deg = 180.0 / PI;
    let mut angles = Panel::new(Axis::new("roll, pitch, yaw", "deg"));
    let mut torques = Panel::new(Axis::new("tx, ty, tz: torques", "N m"));
    for run in runs {
        for (i, name) in ["roll", "pitch", "yaw"].iter().enumerate() {
            angles = angles.curve(Curve::from_samples(format!("{}, {name}", run.label), &run.samples, |s| s.x[i] * deg));
        }
        for (j, name) in ["tx", "ty", "tz"].iter().enumerate() {
            torques = torques.curve(Curve::from_samples(format!("{}, {name}", run.label), &run.samples, |s| s.u[j]));
        }
    }
    Figure::new("Rigid-body attitude, three torques: Euler angles to a target").panel(angles).panel(torques)
}
