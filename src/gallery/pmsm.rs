//! What `examples/pmsm.rs` runs: a salient PMSM with i_d → 0 following a speed profile, with
//! voltage limits.

use std::prelude::rust_2021::*;

use core::f64::consts::PI;

use pi_runtime::law::Tracking;
use pi_runtime::multi_input::Saturated;
use pi_runtime::plot::{Axis, Curve, Figure, Panel};
use pi_runtime::reference::RestToRest;
use pi_runtime::simulate::{SimError, Simulation};

use crate::multi_input::Pmsm;

use super::multi_input::{record, Run};

/// A small salient PMSM (lq > ld), 4 pole pairs, 0.2 N·m load.
pub fn motor() -> Pmsm {
    Pmsm { rs: 0.4, ld: 0.2e-3, lq: 0.3e-3, psi_m: 0.01, np: 4.0, j: 1.0e-3, b: 1.0e-4, t_load: 0.2, alpha: [2000.0, 100.0, 400.0] }
}

/// 3,000 rpm in rad/s.
pub const TOP_SPEED: f64 = 3000.0 * 2.0 * PI / 60.0;

/// The speed profile: 0 → 3,000 rpm over [0.1, 1.1] s, rest to rest.
pub fn speed_profile() -> RestToRest<3> {
    RestToRest::new(0.0, TOP_SPEED, 0.1, 1.0)
}

/// The motor from rest following `speed_profile` with i_d → 0, the voltages limited per axis
/// to ±24 V (never reached) and to ±14.5 V (reached near top speed, where the back EMF and the
/// accelerating current need more than the 14.1 V of steady 3,000 rpm), under a 10 kHz hold as
/// a drive's PWM would sample them.
pub fn pmsm_runs() -> Result<Vec<Run<3, 2, 3>>, SimError<3>> {
    let p = motor();
    let profile = speed_profile();
    let law = Tracking::new(&p, &profile);
    let simulation = Simulation::new().dt(1e-5).duration(1.4).zero_order_hold(1e-4);
    let mut runs = Vec::new();
    for limit in [24.0, 14.5] {
        let limited = Saturated::new(&law, [(-limit, limit), (-limit, limit)]);
        let mut run = record(&format!("|v| <= {limit} V"), simulation, &p, &limited, [0.0; 3], 20)?;
        run.saturated = run.samples.iter().any(|s| s.u.iter().any(|v| v.abs() >= limit));
        runs.push(run);
    }
    Ok(runs)
}

/// The motor's figure: speed (rpm), currents, voltages.
pub fn pmsm_figure(runs: &[Run<3, 2, 3>]) -> Figure {
    let rpm = 60.0 / (2.0 * PI);
    let mut speed = Panel::new(Axis::new("w: speed", "rpm"));
    let mut currents = Panel::new(Axis::new("id, iq: currents", "A"));
    let mut voltages = Panel::new(Axis::new("vd, vq: voltages", "V"));
    for run in runs {
        speed = speed.curve(Curve::from_samples(run.label.clone(), &run.samples, |s| s.x[2] * rpm));
        for (j, axis) in ["d", "q"].iter().enumerate() {
            let label = format!("{}, {axis} axis", run.label);
            currents = currents.curve(Curve::from_samples(label.clone(), &run.samples, |s| s.x[j]));
            voltages = voltages.curve(Curve::from_samples(label, &run.samples, |s| s.u[j]));
        }
    }
    if let Some(run) = runs.first() {
        speed = speed.curve(Curve::from_samples("reference", &run.samples, |s| s.r[0] * rpm).dashed());
    }
    Figure::new("Salient PMSM: i_d -> 0, speed 0 -> 3000 rpm, voltage limits").panel(speed).panel(currents).panel(voltages)
}
