//! The sweep: closed-loop runs from the sampled initial states of [`CertifyOptions`], each
//! classified, shared by every certificate.

use super::options::CertifyOptions;
use crate::integrate::Integrator;
use crate::scalar::widen;
use crate::simulate::{norm, Sample, Settling, SimError, SimErrorKind};
use crate::{Controller, Plant, Scalar, Signal};

/// Cap on the integration steps of a run whose duration is chosen from the rates.
pub(crate) const MAX_AUTO_STEPS: f64 = 1e5;

/// How one run of the sweep ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunVerdict {
    /// Inside the settling ball from its settling time to the end of the run.
    Converged,
    /// Ended outside the ball, but closer to x* than it started: a longer run may settle.
    NotSettledYet,
    /// Ended farther from x* than it started, or the state became non-finite.
    Diverged,
    /// Came to rest away from x*: over the last fifth of the run it moved less than the
    /// settling radius (an equilibrium other than x*, e.g. on a line of equilibria).
    SettledElsewhere,
    /// The controller refused a state on the way (`try_control` failed or returned a
    /// non-finite input): the run left the domain where the law is defined.
    LeftDomain,
    /// The simulation settings are unusable.
    InvalidConfig,
}

impl RunVerdict {
    pub(super) fn label(self) -> &'static str {
        match self {
            RunVerdict::Converged => "converged",
            RunVerdict::NotSettledYet => "not settled yet",
            RunVerdict::Diverged => "diverged",
            RunVerdict::SettledElsewhere => "settled elsewhere",
            RunVerdict::LeftDomain => "left the domain",
            RunVerdict::InvalidConfig => "invalid settings",
        }
    }
}

/// One run of the sweep, in f64 whatever the system's scalar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunRecord<const N: usize> {
    /// Initial state.
    pub x0: [f64; N],
    /// How the run ended.
    pub verdict: RunVerdict,
    /// ‖x0 − x*‖.
    pub start_distance: f64,
    /// ‖x − x*‖ at the end of the run (at the last finite state for a failed run).
    pub final_distance: f64,
    /// Time at which the run ended.
    pub end_time: f64,
    /// Start of the final stay inside the settling ball, for a converged run.
    pub settling_time: Option<f64>,
}

/// How many runs a [`SweepReport`] lists one by one (the counts cover every run).
pub(crate) const LISTED_RUNS: usize = 32;

/// Closed-loop runs from the sampled initial states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepReport<const N: usize> {
    /// Lower corner of the box.
    pub lower: [f64; N],
    /// Upper corner of the box.
    pub upper: [f64; N],
    /// Grid points per axis, for a full grid (`None` for the Halton starts).
    pub grid: Option<usize>,
    /// Of the runs, how many started at a corner of the box (Halton starts only).
    pub corners: usize,
    /// Runs made.
    pub runs: usize,
    /// Runs that ended inside the settling ball.
    pub converged: usize,
    /// Runs that ended outside the ball but closer to x* than they started.
    pub not_settled: usize,
    /// Runs that ended farther from x* than they started, or whose state became non-finite.
    pub diverged: usize,
    /// Runs that came to rest away from x*.
    pub settled_elsewhere: usize,
    /// Runs stopped because the controller refused a state (outside the law's domain).
    pub left_domain: usize,
    /// Runs that failed with a [`SimError`] (of any kind: a subset of the three above, plus
    /// invalid settings).
    pub failed: usize,
    /// The settling ball's radius `tol · (1 + ‖x*‖)`.
    pub radius: f64,
    /// Simulated time of each run.
    pub duration: f64,
    /// Whether `duration` was chosen from the slowest assigned rate (see [`CertifyOptions`]).
    pub duration_from_rates: bool,
    /// Whether that choice hit the cap of 1e5 integration steps.
    pub duration_capped: bool,
    /// Runs that had not settled yet at `duration` (chosen from the rates) and were run again
    /// for twice as long, and again, up to the cap: the rates bound the decay of the design's
    /// coordinates, whose transient the start distance in x does not show.
    pub extended: usize,
    /// Longest settling time among converged runs, with its initial state.
    pub worst_settling: Option<(f64, [f64; N])>,
    /// Largest final distance ‖x − x*‖ over all runs, with its initial state.
    pub worst_final_distance: (f64, [f64; N]),
    /// Largest |u| over all runs, with its initial state.
    pub peak_abs_u: (f64, [f64; N]),
    /// Initial states of a run that did not converge, if any (the first found).
    pub first_not_converged: Option<[f64; N]>,
    /// The error of the first failed run, if any.
    pub first_error: Option<SimError<N>>,
    /// The first 32 runs, in grid order (`records[..listed]` are valid).
    pub records: [RunRecord<N>; LISTED_RUNS],
    /// How many of `records` are valid: `min(runs, LISTED_RUNS)`.
    pub listed: usize,
}

impl<const N: usize> SweepReport<N> {
    /// Fraction of runs that converged.
    pub(crate) fn fraction_converged(&self) -> f64 {
        if self.runs == 0 {
            0.0
        } else {
            self.converged as f64 / self.runs as f64
        }
    }
    /// Whether every run converged (and there was at least one).
    pub(crate) fn all_converged(&self) -> bool {
        self.runs > 0 && self.converged == self.runs
    }
    /// The runs listed one by one.
    pub fn listed_runs(&self) -> &[RunRecord<N>] {
        &self.records[..self.listed]
    }
}

/// Runs the closed loop from every grid point of `options` and classifies each run (the
/// sweep of every certificate). `observe` sees every sample of every run.
pub(crate) fn run_sweep<const N: usize, T, U, P, C, I, F>(
    plant: &P,
    controller: &C,
    x_star: &[T; N],
    options: &CertifyOptions<N, I, T>,
    slowest_rate: f64,
    mut observe: F,
) -> SweepReport<N>
where
    T: Scalar,
    U: Signal<T>,
    P: Plant<N, T, U> + ?Sized,
    C: Controller<N, T, U> + ?Sized,
    I: Integrator,
    F: FnMut(&Sample<N, T, U>),
{
    let xs = widen(x_star);
    let (duration, duration_from_rates, duration_capped) = options.sweep_duration(&xs, slowest_rate);
    let runs = options.runs();
    let none = RunRecord { x0: xs, verdict: RunVerdict::InvalidConfig, start_distance: 0.0, final_distance: 0.0, end_time: 0.0, settling_time: None };
    let mut sweep = SweepReport {
        lower: widen(&options.lower),
        upper: widen(&options.upper),
        grid: options.grid_size(),
        corners: options.corner_count(),
        runs,
        converged: 0,
        not_settled: 0,
        diverged: 0,
        settled_elsewhere: 0,
        left_domain: 0,
        failed: 0,
        radius: options.tolerance * (1.0 + norm(&xs)),
        duration,
        duration_from_rates,
        duration_capped,
        extended: 0,
        worst_settling: None,
        worst_final_distance: (0.0, xs),
        peak_abs_u: (0.0, xs),
        first_not_converged: None,
        first_error: None,
        records: [none; LISTED_RUNS],
        listed: 0,
    };
    // One run from `x0_t` over `duration`: its record (a failed run's error and the peak input
    // go into `sweep`).
    let mut run_once = |duration: f64, x0_t: [T; N], sweep: &mut SweepReport<N>| -> RunRecord<N> {
        let x0 = widen(&x0_t);
        let mut settle = Settling::relative(*x_star, T::narrow(options.tolerance));
        sweep.radius = settle.radius().widen();
        let start_distance = crate::simulate::distance(&x0, &xs);
        // The state at 4/5 of the run: a run that moves less than the radius after it has come to rest.
        let mut late: Option<[f64; N]> = None;
        let late_from = 0.8 * duration;
        let result = options.simulation.run_for(T::narrow(duration), plant, controller, x0_t, |s| {
            settle.observe(s);
            observe(s);
            if late.is_none() && s.t.widen() >= late_from {
                late = Some(widen(&s.x));
            }
            core::ops::ControlFlow::Continue(())
        });
        match result {
            Ok(out) => {
                if out.peak_abs_u.widen() > sweep.peak_abs_u.0 {
                    sweep.peak_abs_u = (out.peak_abs_u.widen(), x0);
                }
                let final_distance = settle.last_distance().widen();
                let settling_time = settle.settling_time().map(|t| t.widen());
                let at_rest = late.map_or(false, |x| crate::simulate::distance(&x, &widen(&out.last.x)) <= settle.radius().widen());
                let verdict = match settling_time {
                    Some(_) => RunVerdict::Converged,
                    None if at_rest => RunVerdict::SettledElsewhere,
                    None if final_distance < start_distance => RunVerdict::NotSettledYet,
                    None => RunVerdict::Diverged,
                };
                RunRecord { x0, verdict, start_distance, final_distance, end_time: out.last.t.widen(), settling_time }
            }
            Err(e) => {
                sweep.failed += 1;
                let e = e.widen();
                if sweep.first_error.is_none() {
                    sweep.first_error = Some(e);
                }
                let verdict = match e.kind {
                    SimErrorKind::Control(_) | SimErrorKind::NonFiniteInput { .. } => RunVerdict::LeftDomain,
                    SimErrorKind::NonFiniteState { .. } | SimErrorKind::NonFiniteLawState { .. } => RunVerdict::Diverged,
                    SimErrorKind::InvalidConfig(_) | SimErrorKind::NonFiniteReference { .. } => RunVerdict::InvalidConfig,
                };
                let final_distance = crate::simulate::distance(&e.x, &xs);
                RunRecord { x0, verdict, start_distance, final_distance, end_time: e.t, settling_time: None }
            }
        }
    };
    let cap = MAX_AUTO_STEPS * options.simulation.step().widen();
    for idx in 0..runs {
        let x0_t = options.grid_point(idx);
        let mut run_duration = duration;
        let mut record = run_once(run_duration, x0_t, &mut sweep);
        let mut extended = false;
        while record.verdict == RunVerdict::NotSettledYet && duration_from_rates && 2.0 * run_duration <= cap {
            run_duration *= 2.0;
            extended = true;
            record = run_once(run_duration, x0_t, &mut sweep);
        }
        sweep.extended += extended as usize;
        let x0 = record.x0;
        match record.verdict {
            RunVerdict::Converged => {
                sweep.converged += 1;
                let ts = record.settling_time.unwrap_or(0.0);
                if sweep.worst_settling.map_or(true, |(w, _)| ts > w) {
                    sweep.worst_settling = Some((ts, x0));
                }
            }
            RunVerdict::NotSettledYet => sweep.not_settled += 1,
            RunVerdict::Diverged => sweep.diverged += 1,
            RunVerdict::SettledElsewhere => sweep.settled_elsewhere += 1,
            RunVerdict::LeftDomain => sweep.left_domain += 1,
            RunVerdict::InvalidConfig => {}
        }
        if record.verdict != RunVerdict::Converged && sweep.first_not_converged.is_none() {
            sweep.first_not_converged = Some(x0);
        }
        if !(record.final_distance <= sweep.worst_final_distance.0) {
            sweep.worst_final_distance = (record.final_distance, x0);
        }
        if sweep.listed < LISTED_RUNS {
            sweep.records[sweep.listed] = record;
            sweep.listed += 1;
        }
    }
    sweep
}

impl<const N: usize, I: Integrator, T: Scalar> CertifyOptions<N, I, T> {
    /// Run duration and whether it was chosen from the rates and capped (type documentation).
    fn sweep_duration(&self, x_star: &[f64; N], slowest_rate: f64) -> (f64, bool, bool) {
        let fixed = self.simulation.configured_duration().widen();
        if !(self.auto_duration && slowest_rate > 0.0 && slowest_rate.is_finite()) {
            return (fixed, false, false);
        }
        let radius = self.tolerance * (1.0 + norm(x_star));
        let d0 = (0..self.runs()).fold(0.0f64, |m, idx| m.max(crate::simulate::distance(&widen(&self.grid_point(idx)), x_star)));
        let ratio = d0 / radius;
        let ratio = if ratio > core::f64::consts::E { ratio } else { core::f64::consts::E };
        let t = 2.0 * libm::log(ratio) / slowest_rate;
        let cap = MAX_AUTO_STEPS * self.simulation.step().widen();
        if t > cap {
            (cap, true, true)
        } else {
            (t, true, false)
        }
    }}
