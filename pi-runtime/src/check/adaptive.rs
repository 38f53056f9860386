//! The adaptive design's certificate (docs/method.md §9): along runs of the plant with its true θ
//! under the adaptive law from θ̂(0) = 0, and at states of the box, V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃ must obey
//! V' = −Σc_m z_m² (by stencil), never increase, z must reach 0, and θ̂ must stay in the bound
//! V ≤ V(0) gives; whether θ̂ → θ (persistent excitation) is reported, not required.

use core::fmt;

use super::{Failures, Item, Verdict};
use crate::adaptive::{Adaptive, AdaptiveSystem};
use crate::simulate::Simulation;

/// Settings of [`certify`]: the box of starts, the run, and the tolerances.
#[derive(Debug, Clone, Copy)]
pub struct AdaptiveOptions<const N: usize> {
    lower: [f64; N],
    upper: [f64; N],
    starts: usize,
    run: Simulation,
    settle: f64,
}

impl<const N: usize> AdaptiveOptions<N> {
    /// Starts in the box `[lower, upper]` (its corners, its centre, then pseudo-random points; 16
    /// runs), each for 30 time units at dt = 1e-3, z → 0 meaning |z(T)| ≤ 1e-3·max(1, |z(0)|).
    pub fn new(lower: [f64; N], upper: [f64; N]) -> Self {
        AdaptiveOptions { lower, upper, starts: 16, run: Simulation::new().dt(1e-3).duration(30.0), settle: 1e-3 }
    }
    /// The number of runs.
    pub fn starts(mut self, starts: usize) -> Self {
        self.starts = starts;
        self
    }
    /// Each run's settings (integrator, step, duration; continuous input, so that V' = −Σc z²
    /// holds along it).
    pub fn run(mut self, run: Simulation) -> Self {
        self.run = run;
        self
    }
    /// |z(T)| ≤ settle·max(1, |z(0)|) counts as z → 0.
    pub fn settle(mut self, settle: f64) -> Self {
        self.settle = settle;
        self
    }

    fn start(&self, i: usize) -> [f64; N] {
        // Corners first (for N ≤ 4), then a fixed low-discrepancy sequence: reproducible.
        let corners = if N <= 4 { 1usize << N } else { 0 };
        core::array::from_fn(|j| {
            let (lo, hi) = (self.lower[j], self.upper[j]);
            let f = if i < corners {
                ((i >> j) & 1) as f64
            } else {
                let k = (i - corners + 1) as f64;
                // Weyl sequence with the j-th prime's square root.
                let primes = [2.0f64, 3.0, 5.0, 7.0, 11.0, 13.0, 17.0, 19.0];
                let a = libm::sqrt(primes[j % 8]);
                k * a - libm::floor(k * a)
            };
            lo + f * (hi - lo)
        })
    }
}

/// What [`certify`] measured on an adaptive system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveCertificate {
    /// Runs made.
    pub runs: usize,
    /// The time of the first run that failed (the law refused, or the state left the domain).
    pub refused: Option<f64>,
    /// max |V' + Σc z²| / scale over samples of the runs and over random states (stencil of V
    /// along the closed-loop field), and the number of samples that decided.
    pub identity: f64,
    /// Samples where the stencil decided / where it could not.
    pub identity_samples: (usize, usize),
    /// The largest increase of V between two steps, relative to V(0) of the run.
    pub v_increase: f64,
    /// The largest |z(T)| / max(1, |z(0)|).
    pub final_error: f64,
    /// The largest |θ_k − θ̂_k(t)| / √(2γ_k V(0)) along the runs: ≤ 1 is the bound V ≤ V(0) gives.
    pub estimate_bound: f64,
    /// Runs that ended with θ̂ within 1 % of θ (persistent excitation): reported, not required.
    pub estimates_converged: usize,
    /// The largest final |θ̂_k − θ_k| / max(1, |θ_k|).
    pub estimate_error: f64,
    settle: f64,
}

/// Tolerance of the identity, relative to its terms: the stencil (Richardson of central
/// differences, step 1e-3 along the flow) is good to ~1e-10 on smooth laws.
const IDENTITY_TOLERANCE: f64 = 1e-6;
/// V may rise between steps by RK4's local error only: relative to V(0).
const V_TOLERANCE: f64 = 1e-8;

/// Certified: no run failed and z → 0 from every start with θ̂(0) = 0 (`Sweep`), V' = −Σc z²
/// within tolerance wherever the stencil decides (`Identity`), V never increased
/// (`StorageRate`), and θ̂ stayed in the bound V ≤ V(0) gives (`EstimateBound`).
impl Verdict for AdaptiveCertificate {
    fn failures(&self) -> Failures {
        let mut f = Failures::default();
        f.note(Item::Sweep, self.refused.is_some() || !(self.final_error <= self.settle));
        f.note(Item::Identity, self.identity_samples.0 == 0 || !(self.identity <= IDENTITY_TOLERANCE));
        f.note(Item::StorageRate, !(self.v_increase <= V_TOLERANCE));
        f.note(Item::EstimateBound, !(self.estimate_bound <= 1.0 + 1e-6));
        f
    }
}

impl fmt::Display for AdaptiveCertificate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mark = |failed: bool| if failed { "FAIL" } else { "ok" };
        let failures = self.failures();
        writeln!(f, "adaptive design (V = ½Σz² + ½θ̃ᵀΓ⁻¹θ̃), {} runs from θ̂(0) = 0", self.runs)?;
        if let Some(t) = self.refused {
            writeln!(f, "  a run failed at t = {t} (the law refused or the state left its domain)  FAIL")?;
        }
        writeln!(
            f,
            "  V' + Σc z² = 0      {:>9.2e} (≤ {:.0e}; {} samples decided, {} could not)  {}",
            self.identity, IDENTITY_TOLERANCE, self.identity_samples.0, self.identity_samples.1, mark(failures.contains(Item::Identity))
        )?;
        writeln!(f, "  V non-increasing    {:>9.2e} (≤ {:.0e} of V(0))  {}", self.v_increase, V_TOLERANCE, mark(failures.contains(Item::StorageRate)))?;
        writeln!(f, "  z → 0               {:>9.2e} (≤ {:.0e})  {}", self.final_error, self.settle, mark(self.refused.is_some() || !(self.final_error <= self.settle)))?;
        writeln!(f, "  θ̂ bounded           {:>9.2e} (≤ 1 of √(2γV(0)))  {}", self.estimate_bound, mark(failures.contains(Item::EstimateBound)))?;
        writeln!(
            f,
            "  θ̂ → θ (reported)    {} of {} runs within 1 %; worst final error {:.2e}",
            self.estimates_converged, self.runs, self.estimate_error
        )?;
        super::table::write_verdict(f, &failures, failures)
    }
}

/// The identity at (x, θ̂): V' = Σ z_m ż_m − Σ θ̃_k θ̂'_k/γ_k with ż by Richardson of central
/// differences (steps h and h/2 along the closed-loop flow), against −Σc z². Returns the
/// residual relative to the sum of the terms' magnitudes, and whether the stencil's own error
/// estimate (the difference of its two steps) is small enough for the point to decide.
fn identity_at<const N: usize, const P: usize, const K: usize, A: AdaptiveSystem<N, P, K>>(
    system: &A,
    x: &[f64; N],
    estimate: &[f64; P],
    r: &[f64; K],
) -> (f64, bool) {
    let u = system.control_with(x, estimate, r);
    let dx = system.dynamics(x, u);
    let de = system.estimate_rate(x, estimate, r);
    let size = x.iter().chain(estimate).fold(1.0f64, |m, v| m.max(v.abs()));
    let speed = dx.iter().chain(&de).fold(1.0f64, |m, v| m.max(v.abs()));
    let h = 1e-3 * size / speed;
    let z_at = |s: f64| {
        let x: [f64; N] = core::array::from_fn(|i| x[i] + s * dx[i]);
        let e: [f64; P] = core::array::from_fn(|k| estimate[k] + s * de[k]);
        system.errors(&x, &e, r)
    };
    let central = |h: f64| {
        let (p2, p1, m1, m2) = (z_at(2.0 * h), z_at(h), z_at(-h), z_at(-2.0 * h));
        let d: [f64; N] = core::array::from_fn(|m| (-p2[m] + 8.0 * p1[m] - 8.0 * m1[m] + m2[m]) / (12.0 * h));
        d
    };
    let (coarse, fine) = (central(h), central(h / 2.0));
    let z = system.errors(x, estimate, r);
    let (theta, gains) = (system.unknowns(), system.adaptation_gains());
    let (mut vdot, mut scale, mut uncertainty) = (0.0, 0.0, 0.0);
    for m in 0..N {
        let zdot = (16.0 * fine[m] - coarse[m]) / 15.0;
        vdot += z[m] * zdot;
        scale += (z[m] * zdot).abs();
        uncertainty += (z[m] * (fine[m] - coarse[m])).abs();
    }
    for k in 0..P {
        let term = (theta[k] - estimate[k]) * de[k] / gains[k];
        vdot -= term;
        scale += term.abs();
    }
    let decay = system.dissipation(x, estimate, r);
    let scale = scale + decay.abs() + 1e-300;
    let residual = (vdot + decay).abs() / scale;
    (residual, uncertainty <= 0.1 * IDENTITY_TOLERANCE * scale && residual.is_finite())
}

/// Certifies the adaptive regulation law of `system` (with a reference: its law at r ≡ 0): runs
/// from the box's starts with θ̂(0) = 0, the plant with its true θ, and checks V' = −Σc z² (at
/// samples of the runs and at random states), V non-increasing, z → 0, θ̂ bounded, and reports
/// whether θ̂ → θ.
pub fn certify<const N: usize, const P: usize, const K: usize, A: AdaptiveSystem<N, P, K>>(
    system: &A,
    options: &AdaptiveOptions<N>,
) -> AdaptiveCertificate {
    let r = [0.0; K];
    let theta = system.unknowns();
    let gains = system.adaptation_gains();
    let mut cert = AdaptiveCertificate {
        runs: 0,
        refused: None,
        identity: 0.0,
        identity_samples: (0, 0),
        v_increase: 0.0,
        final_error: 0.0,
        estimate_bound: 0.0,
        estimates_converged: 0,
        estimate_error: 0.0,
        settle: options.settle,
    };
    let norm = |z: &[f64; N]| libm::sqrt(z.iter().map(|v| v * v).sum::<f64>());
    let note = |cert: &mut AdaptiveCertificate, x: &[f64; N], e: &[f64; P]| {
        let (residual, decides) = identity_at(system, x, e, &r);
        if decides {
            cert.identity_samples.0 += 1;
            cert.identity = cert.identity.max(residual);
        } else {
            cert.identity_samples.1 += 1;
        }
    };
    for i in 0..options.starts {
        let x0 = options.start(i);
        // θ̂ at random values in [θ − 1, θ + 1] for the state checks: the identity holds for any θ̂.
        note(&mut cert, &x0, &core::array::from_fn(|k| theta[k] + libm::sin(1.7 * (i + k) as f64)));
        let e0 = [0.0; P];
        let v0 = system.lyapunov(&x0, &e0, &r);
        let z0 = norm(&system.errors(&x0, &e0, &r)).max(1.0);
        let mut last_v = v0;
        let mut step = 0usize;
        let steps_between_checks = 97;
        let law = Adaptive::<A, P, K, f64>::new(system, e0);
        let result = options.run.run(system, &law, x0, |s| {
            let v = system.lyapunov(&s.x, &s.xi, &r);
            cert.v_increase = cert.v_increase.max((v - last_v) / v0.max(1e-300));
            last_v = v;
            for k in 0..P {
                let bound = libm::sqrt(2.0 * gains[k] * v0);
                cert.estimate_bound = cert.estimate_bound.max((theta[k] - s.xi[k]).abs() / bound.max(1e-300));
            }
            if step % steps_between_checks == 0 {
                let (x, e) = (s.x, s.xi);
                note(&mut cert, &x, &e);
            }
            step += 1;
        });
        cert.runs += 1;
        match result {
            Err(e) => {
                cert.refused.get_or_insert(e.t);
            }
            Ok(outcome) => {
                let end = outcome.last;
                cert.final_error = cert.final_error.max(norm(&system.errors(&end.x, &end.xi, &r)) / z0);
                let error = (0..P).fold(0.0f64, |m, k| m.max((end.xi[k] - theta[k]).abs() / theta[k].abs().max(1.0)));
                cert.estimate_error = cert.estimate_error.max(error);
                if error <= 1e-2 {
                    cert.estimates_converged += 1;
                }
            }
        }
    }
    cert
}
