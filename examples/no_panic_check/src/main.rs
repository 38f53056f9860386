//! Evidence for "the generated controller can neither panic nor allocate".
//!
//! * Panics: every wrapper below carries `#[no_panic]`. The attribute puts a guard on the stack whose
//!   `Drop` (run only while unwinding) references an undefined symbol; if the optimiser cannot prove
//!   that nothing in the call tree unwinds (any panic path: indexing, overflow checks, `unwrap`,
//!   a libm branch, ...), the release build fails to LINK with `ERROR[no-panic]` naming the function.
//!   So "this binary exists" is the proof. Built with `--features must-fail`, a deliberately
//!   panicking function is added and the link must fail: the check is not vacuous.
//! * Allocation: a counting global allocator wraps the system one; after the wrappers have run on a
//!   grid of states (including singular and non-finite ones), the count must still be zero.
//!
//! The plants are docs/examples.md's E1–E3 in f64 and E2 in `scalar = f32`, the W2b chain of
//! relative degree 2 and the damped FF2, as `pi_control::paper` declares them for the gallery, with
//! pi-runtime built without `std`, as in the firmware.

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

use no_panic::no_panic;
use pi_control::paper::{DcMotor, Exa2, MagLev, MagLevF32, Sepulchre, W2b};
use pi_runtime::ControlError;

// ---- the wrappers: link fails if any of these can panic -------------------------------------

/// Each function below, marked `#[no_panic]` and `#[inline(never)]` (one call of generated code).
macro_rules! no_panic_wrappers {
    ($(fn $name:ident($($arg:ident: $ty:ty),*) -> $out:ty { $body:expr })*) => {$(
        #[no_panic]
        #[inline(never)]
        fn $name($($arg: $ty),*) -> $out {
            $body
        }
    )*};
}

no_panic_wrappers! {
    fn w2b_try_control(p: &W2b, x: &[f64; 3]) -> Result<f64, ControlError> { p.try_control(x) }
    fn w2b_certificate(p: &W2b, x: &[f64; 3]) -> (f64, [f64; 2], [[f64; 2]; 2], [[f64; 3]; 3], f64) {
        (p.control(x), p.manifolds(x), p.manifold_matrix(), p.metric(x), p.storage(x))
    }
    fn sepulchre_try_control(p: &Sepulchre, x: &[f64; 2]) -> Result<f64, ControlError> {
        p.try_control(x)
    }
    fn sepulchre_storage(p: &Sepulchre, x: &[f64; 2]) -> (f64, f64, f64) {
        (p.control(x), p.storage(x), p.storage_rate(x))
    }
    fn cubic_control(p: &Exa2, x: &[f64; 3]) -> f64 { p.control(x) }
    fn cubic_try_control(p: &Exa2, x: &[f64; 3]) -> Result<f64, ControlError> { p.try_control(x) }
    fn maglev_control(p: &MagLev, x: &[f64; 3]) -> f64 { p.control(x) }
    fn maglev_try_control(p: &MagLev, x: &[f64; 3]) -> Result<f64, ControlError> {
        p.try_control(x)
    }
    fn maglev_dynamics(p: &MagLev, x: &[f64; 3], u: f64) -> [f64; 3] { p.dynamics(x, u) }
    fn maglev_certificate(p: &MagLev, x: &[f64; 3]) -> ([f64; 3], [f64; 3], f64, [[f64; 3]; 3], [f64; 3]) {
        (p.zeta(x), p.virtual_controls(x), p.storage(x), p.zeta_matrix(x), p.equilibrium())
    }
    fn maglev32_control(p: &MagLevF32, x: &[f32; 3]) -> f32 { p.control(x) }
    fn maglev32_try_control(p: &MagLevF32, x: &[f32; 3]) -> Result<f32, ControlError> {
        p.try_control(x)
    }
    fn maglev32_dynamics(p: &MagLevF32, x: &[f32; 3], u: f32) -> [f32; 3] { p.dynamics(x, u) }
    fn dc_motor_control(p: &DcMotor, x: &[f64; 3]) -> f64 { p.control(x) }
    fn dc_motor_try_control(p: &DcMotor, x: &[f64; 3]) -> Result<f64, ControlError> {
        p.try_control(x)
    }
}

/// Can panic (index out of bounds for i ≥ 3): with `--features must-fail` this must not link.
#[cfg(feature = "must-fail")]
#[no_panic]
#[inline(never)]
fn deliberately_panicking(x: &[f64; 3], i: usize) -> f64 {
    x[i]
}

// ---- allocation counter ---------------------------------------------------------------------

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    let cubic = black_box(Exa2 { alpha: [12.0, 12.0, 4.0] });
    let maglev = black_box(MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] });
    let maglev32 = black_box(MagLevF32 { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] });
    let w2b = black_box(W2b { alpha: [8.0, 12.0] });
    let sepulchre = black_box(Sepulchre {});
    let dc = black_box(DcMotor { theta_a: 35.5391, theta_b: 0.2821, theta_c: 2.3112, theta_d: 3110.0, alpha: [20.0; 3] });

    // Regular states, plus the edges: x3 = 0 (λ = 0), x3 < 0 (sqrt of a negative), NaN, ±∞.
    let specials = [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e-300];
    let mut states: [[f64; 3]; 64] = [[0.0; 3]; 64];
    let mut n = 0;
    for a in [-2.0, 0.1, 3.0] {
        for b in [-1.0, 0.5] {
            for c in [117.72, 1e-3, 50.0] {
                states[n] = [a, b, c];
                n += 1;
            }
        }
    }
    for s in &specials {
        states[n] = [*s, 0.1, 100.0];
        states[n + 1] = [0.1, *s, 100.0];
        states[n + 2] = [0.1, 0.2, *s];
        n += 3;
    }
    let states = &states[..n];

    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let (mut finite, mut refused, mut acc) = (0usize, 0usize, 0.0f64);
    for x in states {
        let x = black_box(x);
        let x32 = x.map(|v| v as f32);
        for r in [
            cubic_try_control(&cubic, x),
            maglev_try_control(&maglev, x),
            dc_motor_try_control(&dc, x),
            maglev32_try_control(&maglev32, &x32).map(f64::from),
            w2b_try_control(&w2b, x),
            sepulchre_try_control(&sepulchre, &[x[0], x[1]]),
        ] {
            match r {
                Ok(u) => {
                    finite += 1;
                    acc += u;
                }
                Err(_) => refused += 1,
            }
        }
        acc += cubic_control(&cubic, x) + maglev_control(&maglev, x) + dc_motor_control(&dc, x);
        acc += maglev32_control(&maglev32, &x32) as f64;
        acc += maglev_dynamics(&maglev, x, 1.0)[2] + maglev32_dynamics(&maglev32, &x32, 1.0)[2] as f64;
        let (z, phi, s, a, e) = maglev_certificate(&maglev, x);
        acc += z[0] + phi[1] + s + a[0][1] + e[2];
        let (u, psi, m, r, s) = w2b_certificate(&w2b, x);
        acc += u + psi[1] + m[0][1] + r[1][2] + s;
        let (u, s, rate) = sepulchre_storage(&sepulchre, &[x[0], x[1]]);
        acc += u + s + rate;
    }
    #[cfg(feature = "must-fail")]
    {
        acc += deliberately_panicking(black_box(&[1.0, 2.0, 3.0]), black_box(1));
    }
    let allocations = ALLOCATIONS.load(Ordering::SeqCst) - before;
    black_box(acc);

    println!(
        "no-panic: 15 #[no_panic] wrappers of generated code (E1, E2, E3 f64; E2 f32; the W2b chain; FF2 damped) linked in an LTO release build"
    );
    println!(
        "no-alloc: {} states (incl. singular and non-finite), {} try_control Ok, {} Err, {} heap allocations",
        states.len(),
        finite,
        refused,
        allocations
    );
    if allocations != 0 {
        eprintln!("generated code allocated {allocations} times");
        std::process::exit(1);
    }
}
