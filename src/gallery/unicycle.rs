//! What `examples/unicycle.rs` runs: the dynamically extended unicycle following a circle.

use std::prelude::rust_2021::*;

use core::f64::consts::PI;

use pi_runtime::law::Tracking;
use pi_runtime::multi_input::Joint;
use pi_runtime::plot::{Axis, Curve, Figure, Panel};
use pi_runtime::reference::Sine;
use pi_runtime::simulate::{SimError, Simulation};

use crate::multi_input::Unicycle;

use super::multi_input::{record, Run};

/// The extended unicycle following a circle of radius 1 m at 0.5 rad/s, started inside it.
pub fn unicycle_runs() -> Result<Vec<Run<4, 2, 6>>, SimError<4>> {
    let p = Unicycle { alpha: [2.0, 4.0, 2.0, 4.0] };
    let (x, y) = (Sine::new(1.0, 0.5, PI / 2.0, 0.0), Sine::new(1.0, 0.5, 0.0, 0.0));
    let circle = Joint::<3, 2>::new([&x, &y]);
    let law = Tracking::new(&p, &circle);
    let simulation = Simulation::new().dt(1e-3).duration(20.0);
    Ok(vec![record("from (0.5, 0) heading north at 0.3 m/s", simulation, &p, &law, [0.5, 0.0, PI / 2.0, 0.3], 10)?])
}

/// The unicycle figure: the path against the circle, the position error, the inputs.
pub fn unicycle_figure(runs: &[Run<4, 2, 6>]) -> Figure {
    let mut error = Panel::log(Axis::new("|p - r|: position error", "m")).floor(1e-12);
    let mut inputs = Panel::new(Axis::new("a (m/s^2), om (rad/s)", "-"));
    let mut speed = Panel::new(Axis::new("v: speed", "m/s"));
    for run in runs {
        error = error.curve(Curve::from_samples(run.label.clone(), &run.samples, |s| ((s.x[0] - s.r[0]).powi(2) + (s.x[1] - s.r[3]).powi(2)).sqrt()));
        speed = speed.curve(Curve::from_samples(run.label.clone(), &run.samples, |s| s.x[3]));
        inputs = inputs.curve(Curve::from_samples(format!("{}, a", run.label), &run.samples, |s| s.u[0]));
        inputs = inputs.curve(Curve::from_samples(format!("{}, om", run.label), &run.samples, |s| s.u[1]));
    }
    Figure::new("Unicycle with its speed as a state (dynamic extension) on a circle").panel(error).panel(speed).panel(inputs)
}
