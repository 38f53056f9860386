//! The several-input gallery's runs and figures, shared by the examples (`arm2`, `pmsm`,
//! `attitude`, `unicycle`) and by the tests that assert what they show.

use core::f64::consts::PI;

use pi_runtime::law::Tracking;
use pi_runtime::multi_input::{Joint, Saturated};
use pi_runtime::plot::{Axis, Curve, Figure, Panel, PlotError};
use pi_runtime::reference::{Constant, Reference, RestToRest, Sine};
use pi_runtime::simulate::{Sample, SimError, Simulation};

use super::{Arm2, Attitude, Pmsm, Unicycle};

/// A recorded run: its label and every sample (t, x, u, the stacked references r).
pub struct Run<const N: usize, const M: usize, const KL: usize> {
    pub label: String,
    pub samples: Vec<Sample<N, f64, [f64; M], [f64; KL]>>,
    /// Whether a saturation was ever active (the run's own, or a per-input one of
    /// [`Saturated`]).
    pub saturated: bool,
}

impl<const N: usize, const M: usize, const KL: usize> Run<N, M, KL> {
    /// max over t ≥ `after` of |x_i − r_(i,0)| for the outputs' states `states` and the
    /// references' positions `refs` (stacked index of each r_(l,0)).
    pub fn max_error(&self, after: f64, pairs: &[(usize, usize)]) -> f64 {
        self.samples
            .iter()
            .filter(|s| s.t >= after)
            .flat_map(|s| pairs.iter().map(move |&(i, l)| (s.x[i] - s.r[l]).abs()))
            .fold(0.0, f64::max)
    }
    /// max |u_j| over the run.
    pub fn peak_input(&self, j: usize) -> f64 {
        self.samples.iter().map(|s| s.u[j].abs()).fold(0.0, f64::max)
    }
}

/// Runs `law` on `plant` from `x0` and records every `every`-th sample.
fn record<const N: usize, const M: usize, const KL: usize, P, L>(
    label: &str,
    simulation: Simulation,
    plant: &P,
    law: &L,
    x0: [f64; N],
    every: usize,
) -> Result<Run<N, M, KL>, SimError<N>>
where
    P: pi_runtime::Plant<N, f64, [f64; M]>,
    L: pi_runtime::law::Law<N, f64, [f64; M], Reference = [f64; KL], State = [f64; 0]>,
{
    let mut samples = Vec::new();
    let mut k = 0usize;
    let out = simulation.run(plant, law, x0, |s| {
        if k % every == 0 {
            samples.push(*s);
        }
        k += 1;
    })?;
    samples.push(out.last);
    Ok(Run { label: label.to_string(), samples, saturated: out.saturated })
}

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

/// Where the gallery writes its figures: `target/plots/NAME.svg`.
pub fn write(figure: &Figure, name: &str) -> Result<std::path::PathBuf, PlotError> {
    let manifest_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest_dir.ancestors().find(|d| d.join("Cargo.lock").is_file()).unwrap_or(manifest_dir);
    let dir = root.join("target").join("plots");
    std::fs::create_dir_all(&dir).map_err(PlotError::Io)?;
    let path = dir.join(format!("{name}.svg"));
    figure.write_svg(&path)?;
    Ok(path)
}
