//! The simulation loop, the Lyapunov solver and `certify` allocate nothing: counted with a
//! global allocator wrapper (per thread, so the test harness's own threads do not interfere).

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|c| c.get());
    f();
    ALLOCATIONS.with(|c| c.get()) - before
}

#[test]
fn runtime_paths_do_not_allocate() {
    use pi_runtime::check::{certify, lyapunov, CertifyOptions};
    use pi_runtime::simulate::{Settling, Simulation};

    let ml = common::MagLev::paper();
    let sim = Simulation::new()
        .dt(1e-3)
        .duration(2.0)
        .zero_order_hold(1e-2)
        .saturation(0.0, 500.0);
    let opts = CertifyOptions::new([-0.1, -0.1, 100.0], [0.1, 0.1, 130.0])
        .grid(2)
        .simulation(Simulation::new().dt(1e-3).duration(2.0));
    // The counter works: a Vec allocates.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);

    let n = allocations_in(|| {
        let mut settle = Settling::relative([0.0, 0.0, 117.72], 1e-6);
        let out = sim.run(&ml, &ml, [0.1, 0.0, 110.0], |s| settle.observe(s)).unwrap();
        std::hint::black_box(out);
        let every_stage = Simulation::new().dt(1e-3).duration(2.0);
        std::hint::black_box(every_stage.run(&ml, &ml, [0.1, 0.0, 110.0], |_| {}).unwrap());
        let p = lyapunov(&[[-1.0, 2.0], [0.0, -3.0]], &[[1.0, 0.0], [0.0, 1.0]]).unwrap();
        std::hint::black_box(p);
        std::hint::black_box(certify(&ml, &opts));
        // The design certificates (equilibrium search, split linearisation, sweeps) too.
        let chain_opts = CertifyOptions::new([-0.5; 2], [0.5; 2])
            .grid(2)
            .simulation(Simulation::new().dt(1e-3).duration(1.0));
        std::hint::black_box(pi_runtime::check::design::chain(&Chain, &Chain, &chain_opts));
        std::hint::black_box(pi_runtime::check::design::damping(&Chain, &Chain, &chain_opts));
    });
    assert_eq!(n, 0, "allocations on the no_std paths");
}

/// x1' = x2, x2' = u with Ψ1 = x1 (R = 2), u = −3x2 − 2x1, and the storage ½(x1² + x2²)
/// (its rate is what it is; the certificates only need to run here).
struct Chain;

impl pi_runtime::Plant<2> for Chain {
    fn dynamics(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
        [x[1], u]
    }
}

impl pi_runtime::Controller<2> for Chain {
    fn control(&self, x: &[f64; 2]) -> f64 {
        -3.0 * x[1] - 2.0 * x[0]
    }
    fn try_control(&self, x: &[f64; 2]) -> Result<f64, pi_runtime::ControlError> {
        Ok(self.control(x))
    }
}

impl pi_runtime::ManifoldChain<2, 2> for Chain {
    fn manifolds(&self, x: &[f64; 2]) -> [f64; 2] {
        [x[0], x[1] + x[0]]
    }
    fn manifold_matrix(&self) -> [[f64; 2]; 2] {
        [[-1.0, 1.0], [0.0, -2.0]]
    }
}

impl pi_runtime::DampedSystem<2> for Chain {
    fn storage(&self, x: &[f64; 2]) -> f64 {
        0.5 * (x[0] * x[0] + x[1] * x[1])
    }
    fn storage_rate(&self, x: &[f64; 2]) -> f64 {
        x[0] * x[1] + x[1] * pi_runtime::Controller::control(self, x)
    }
}

/// Chain as a tracker of x1 → r: u = r'' − 3(x2 − r') − 2(x1 − r), so e'' + 3e' + 2e = 0.
impl pi_runtime::Tracker<2, 3> for Chain {
    fn track(&self, x: &[f64; 2], r: &[f64; 3]) -> f64 {
        r[2] - 3.0 * (x[1] - r[1]) - 2.0 * (x[0] - r[0])
    }
    fn try_track(&self, x: &[f64; 2], r: &[f64; 3]) -> Result<f64, pi_runtime::ControlError> {
        Ok(self.track(x, r))
    }
}

#[test]
fn tracking_runs_and_checks_do_not_allocate() {
    use pi_runtime::reference::{FilteredStep, Reference, RestToRest, Sine, Sum};
    use pi_runtime::simulate::Simulation;
    use pi_runtime::check::{tracking_manifold_residual, tracking_zeta_residual};
    use pi_runtime::invariance::DecayMonitor;
    use pi_runtime::law::Tracking;
    use pi_runtime::tracking::TrackingSummary;

    let reference = Sum(
        Sum(Sine::new(1.0, 2.0, 0.1, 0.0), RestToRest::<3>::new(0.0, 1.0, 0.5, 1.0)),
        FilteredStep::<3>::new(0.0, -1.0, 1.0, 0.2),
    );
    let zeta = |x: &[f64; 2], r: &[f64; 3]| [x[0] - r[0], x[1] - r[1] + x[0] - r[0]];
    // The counter works on this thread: a Vec allocates.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
    let n = allocations_in(|| {
        let mut summary = TrackingSummary::new(1.0, 1e-3);
        let mut decay = DecayMonitor::new(2.0, 1e-3).unwrap();
        let mut worst = 0.0f64;
        for sim in [
            Simulation::new().dt(1e-3).duration(2.0),
            Simulation::new()
                .dt(1e-3)
                .duration(2.0)
                .zero_order_hold(1e-2)
                .saturation(-50.0, 50.0),
        ] {
            decay = DecayMonitor::new(2.0, 1e-3).unwrap();
            let out = sim.run(&Chain, &Tracking::new(&Chain, &reference), [0.5, 0.0], |s| {
                summary.observe(s);
                let a = [[-1.0, 1.0], [0.0, -2.0]];
                worst = worst.max(tracking_zeta_residual(&Chain, &Chain, zeta, &a, &s.x, &s.r).unwrap());
                let phi = |x: &[f64; 2], r: &[f64; 3]| zeta(x, r)[1];
                worst = worst.max(tracking_manifold_residual(&Chain, &Chain, phi, 4.0, &s.x, &s.r).unwrap());
                decay.observe_value(s.t, phi(&s.x, &s.r), 1e-12).unwrap();
            });
            std::hint::black_box(out.unwrap());
        }
        std::hint::black_box((summary, decay, worst, reference.at(0.7)));
    });
    assert_eq!(n, 0, "allocations in tracking runs, summaries, checks and references");
}
