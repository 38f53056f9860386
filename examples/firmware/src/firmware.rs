//! The bare-metal program: closed loops of E2 and E3 under their generated controllers, a table
//! over semihosting, instruction counts of `control`, and QEMU's exit status = the verdict.

use core::hint::black_box;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};

use crate::count::Counter;
use crate::sim::{closed_loop_f32, closed_loop_f64, Outcome};
use pi_control::paper::{DcMotor, DcMotorLaw, MagLev, MagLevF32, MagLevF32Law, MagLevLaw};

/// Control period: 1 kHz sampling, zero-order hold.
const T_S: f64 = 1e-3;
/// Simulated time of every run.
const T_END: f64 = 10.0;
const PERIODS: u32 = (T_END / T_S) as u32;

const MAGLEV: MagLev = MagLev { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
const MAGLEV32: MagLevF32 = MagLevF32 { m_b: 3.0, g: 9.81, r_c: 10.0, c_c: 2.0, alpha: [2.0; 3] };
const DC_MOTOR: DcMotor =
    DcMotor { theta_a: 35.5391, theta_b: 0.2821, theta_c: 2.3112, theta_d: 3110.0, alpha: [20.0; 3] };

/// RK4 steps per control period. E2: h = 1e-4 s. E3: θ_d = 3110 s⁻¹ is stiff; h = 5e-5 s keeps
/// h·θ_d = 0.16, deep inside RK4's stability region (|hλ| < 2.78) and accurate for the fast current mode.
const E2_SUBSTEPS: u32 = 10;
const E3_SUBSTEPS: u32 = 20;

/// Pass criterion, relative: ‖x(10 s) − x*‖∞ ≤ TOL · ‖x(0) − x*‖∞ (and every value finite).
/// E2, α = 2: the ζ-loop has a triple pole at −1 (ζ ~ t² e^{−t}), so 10 s gains about 10³ at best.
/// E3, α = 20: poles at −10, so 10 s reaches the rounding floor.
const E2_TOL: f64 = 5e-2;
const E3_TOL: f64 = 1e-9;
const E2_TOL_F32: f64 = 5e-2;

const E2_X0: [[f64; 3]; 4] = [[0.1, 0.0, 117.72], [-0.2, 0.5, 100.0], [0.3, -1.0, 150.0], [0.0, 0.0, 60.0]];
const E3_X0: [[f64; 3]; 4] = [[0.5, 0.0, 0.0], [-1.0, 2.0, 0.0], [3.0, 0.0, 0.0], [0.1, -0.1, 5.0]];

#[entry]
fn main() -> ! {
    let cp = match cortex_m::Peripherals::take() {
        Some(cp) => cp,
        None => fail(),
    };
    let counter = Counter::new(cp.SYST);

    hprintln!("pi-control on an emulated Cortex-M4 (QEMU mps2-an386): controllers from #[pi_system]");
    let mut all_ok = cross_check();
    hprintln!("closed loops: 1 kHz zero-order hold, RK4 plant, {} s each; ok = finite and |x(T)-x*| <= tol * |x0-x*| (inf-norms)", T_END);
    hprintln!("{:<5} {:<4} {:<26} {:>9} {:>9} {:>9} {:>9} {:>8}  {}", "plant", "prec", "x0", "|x0-x*|", "|x(T)-x*|", "ratio", "max|u|", "tol", "ok");

    // The loops run the staged laws: built once by `law()`, as a controller task would.
    let (maglev, dc_motor, maglev32) = (MAGLEV.law(), DC_MOTOR.law(), MAGLEV32.law());
    let x_star = MAGLEV.equilibrium();
    for x0 in E2_X0 {
        let o = closed_loop_f64(|x, u| MAGLEV.dynamics(x, u), |x| maglev.control(x), x0, x_star, T_S, E2_SUBSTEPS, PERIODS);
        all_ok &= row("E2", "f64", &x0, &o, E2_TOL);
    }
    let x_star = DC_MOTOR.equilibrium();
    for x0 in E3_X0 {
        let o = closed_loop_f64(|x, u| DC_MOTOR.dynamics(x, u), |x| dc_motor.control(x), x0, x_star, T_S, E3_SUBSTEPS, PERIODS);
        all_ok &= row("E3", "f64", &x0, &o, E3_TOL);
    }
    let x_star = MAGLEV32.equilibrium();
    for x0 in [E2_X0[1], E2_X0[2]] {
        let x0 = x0.map(|v| v as f32);
        let o = closed_loop_f32(|x, u| MAGLEV32.dynamics(x, u), |x| maglev32.control(x), x0, x_star, T_S as f32, E2_SUBSTEPS, PERIODS);
        let o64 = Outcome {
            x_final: o.x_final.map(|v| v as f64),
            err_initial: o.err_initial as f64,
            err_final: o.err_final as f64,
            max_abs_u: o.max_abs_u as f64,
            finite: o.finite,
        };
        all_ok &= row("E2", "f32", &x0.map(|v| v as f64), &o64, E2_TOL_F32);
    }

    // Instructions per `control` call, through non-inlined wrappers (as a firmware loop calls
    // them): the generated plant law, the hand-derived one of `reference.rs`, and the staged law
    // built once by `law()` and passed by reference (so its precomputed values are not folded in).
    const K: u32 = 2000;
    let xs64: [[f64; 3]; 4] = [[0.01, 0.0, 117.0], [-0.02, 0.05, 110.0], [0.03, -0.1, 125.0], [0.0, 0.02, 119.0]];
    let xs32: [[f32; 3]; 4] = xs64.map(|x| x.map(|v| v as f32));
    let per_call64 = |f: &dyn Fn(&[f64; 3]) -> f64| counter.per_call(&xs64, K, f, |x| x[0]);
    let per_call32 = |f: &dyn Fn(&[f32; 3]) -> f64| counter.per_call(&xs32, K, f, |x| x[0] as f64);
    let e2 = [
        per_call64(&|x| maglev_control_f64(black_box(&MAGLEV), x)),
        per_call64(&|x| maglev_hand_f64(black_box(&MAGLEV), x)),
        per_call64(&|x| maglev_staged_f64(black_box(&maglev), x)),
    ];
    let e3 = [
        per_call64(&|x| dc_motor_control_f64(black_box(&DC_MOTOR), x)),
        per_call64(&|x| dc_motor_hand_f64(black_box(&DC_MOTOR), x)),
        per_call64(&|x| dc_motor_staged_f64(black_box(&dc_motor), x)),
    ];
    let e2_32 = [
        per_call32(&|x| maglev_control_f32(black_box(&MAGLEV32), x) as f64),
        per_call32(&|x| maglev_staged_f32(black_box(&maglev32), x) as f64),
    ];
    let n_sqrt64 = per_call64(&|x| libm::sqrt(x[2]));
    let n_sqrtf = per_call32(&|x| libm::sqrtf(x[2]) as f64);
    let n_vsqrt = per_call32(&|x| pi_runtime::__private::math32::sqrt(x[2]) as f64);
    hprintln!(
        "instructions per control call ({}):",
        if counter.deterministic { "exact: QEMU -icount shift=0, SysTick" } else { "NOT deterministic: run QEMU with -icount shift=0" }
    );
    hprintln!("{:<7} {:>10} {:>10} {:>10}", "law", "generated", "hand", "staged");
    hprintln!("{:<7} {:>10.1} {:>10.1} {:>10.1}", "E2 f64", e2[0], e2[1], e2[2]);
    hprintln!("{:<7} {:>10.1} {:>10.1} {:>10.1}", "E3 f64", e3[0], e3[1], e3[2]);
    hprintln!("{:<7} {:>10.1} {:>10} {:>10.1}", "E2 f32", e2_32[0], "-", e2_32[1]);
    hprintln!("square roots alone: libm sqrt (f64) {:.1}, libm sqrtf {:.1}, math32::sqrt (FPU vsqrt.f32) {:.1}", n_sqrt64, n_sqrtf, n_vsqrt);

    all_ok &= crate::tracking::run(&counter);
    all_ok &= crate::arm::run(&counter);
    all_ok &= crate::adaptive::run(&counter);

    if all_ok {
        hprintln!("all runs converged");
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        hprintln!("FAILED: some run did not converge");
        debug::exit(debug::EXIT_FAILURE);
    }
    loop {}
}

/// Each function below, marked `#[inline(never)]`: one call of the law, as the cycle counts time it.
macro_rules! non_inlined {
    ($(fn $name:ident($($arg:ident: $ty:ty),*) -> $out:ty { $body:expr })*) => {$(
        #[inline(never)]
        fn $name($($arg: $ty),*) -> $out {
            $body
        }
    )*};
}

non_inlined! {
    fn maglev_control_f64(p: &MagLev, x: &[f64; 3]) -> f64 { p.control(x) }
    fn maglev_control_f32(p: &MagLevF32, x: &[f32; 3]) -> f32 { p.control(x) }
    fn dc_motor_control_f64(p: &DcMotor, x: &[f64; 3]) -> f64 { p.control(x) }
    fn maglev_hand_f64(p: &MagLev, x: &[f64; 3]) -> f64 {
        crate::reference::maglev_control(&[p.m_b, p.g, p.r_c, p.c_c], &p.alpha, x)
    }
    fn dc_motor_hand_f64(p: &DcMotor, x: &[f64; 3]) -> f64 {
        crate::reference::dc_motor_control(&[p.theta_a, p.theta_b, p.theta_c, p.theta_d], &p.alpha, x)
    }
    fn maglev_staged_f64(l: &MagLevLaw, x: &[f64; 3]) -> f64 { l.control(x) }
    fn maglev_staged_f32(l: &MagLevF32Law, x: &[f32; 3]) -> f32 { l.control(x) }
    fn dc_motor_staged_f64(l: &DcMotorLaw, x: &[f64; 3]) -> f64 { l.control(x) }
}

/// The generated laws against the hand-derived ones (f64, relative 1e-12), and the f32 law against
/// the f64 one (relative 1e-4), over each plant's operating range.
fn cross_check() -> bool {
    let p2 = [MAGLEV.m_b, MAGLEV.g, MAGLEV.r_c, MAGLEV.c_c];
    let p3 = [DC_MOTOR.theta_a, DC_MOTOR.theta_b, DC_MOTOR.theta_c, DC_MOTOR.theta_d];
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1.0);
    let (maglev, dc_motor, maglev32) = (MAGLEV.law(), DC_MOTOR.law(), MAGLEV32.law());
    let (mut e2, mut e3, mut e32) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..=10 {
        for j in 0..=10 {
            let (s, t) = (i as f64 / 10.0, j as f64 / 10.0);
            let x2 = [-0.3 + 0.6 * s, -1.0 + 2.0 * t, 50.0 + 100.0 * (s + t) / 2.0];
            let u = crate::reference::maglev_control(&p2, &MAGLEV.alpha, &x2);
            e2 = e2.max(rel(MAGLEV.control(&x2), u)).max(rel(maglev.control(&x2), u));
            let x2_32 = x2.map(|v| v as f32);
            e32 = e32.max(rel(MAGLEV32.control(&x2_32) as f64, u)).max(rel(maglev32.control(&x2_32) as f64, u));
            let x3 = [-3.0 + 6.0 * s, -2.0 + 4.0 * t, -5.0 + 10.0 * s * t];
            let u3 = crate::reference::dc_motor_control(&p3, &DC_MOTOR.alpha, &x3);
            e3 = e3.max(rel(DC_MOTOR.control(&x3), u3)).max(rel(dc_motor.control(&x3), u3));
        }
    }
    let ok = e2 <= 1e-12 && e3 <= 1e-12 && e32 <= 1e-4;
    hprintln!(
        "generated and staged control vs hand-derived law, 121 states each: E2 rel {:.1e}, E3 rel {:.1e} (tol 1e-12); E2 f32 vs f64 rel {:.1e} (tol 1e-4)  {}",
        e2, e3, e32, if ok { "ok" } else { "MISMATCH" }
    );
    ok
}

fn row(plant: &str, prec: &str, x0: &[f64; 3], o: &Outcome<f64>, tol: f64) -> bool {
    let ratio = o.err_final / o.err_initial;
    let ok = o.finite && o.err_final <= tol * o.err_initial;
    hprintln!(
        "{:<5} {:<4} ({:>6.2},{:>6.2},{:>7.2}) {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>8.0e}  {}",
        plant, prec, x0[0], x0[1], x0[2], o.err_initial, o.err_final, ratio, o.max_abs_u, tol,
        if ok { "yes" } else { "NO" }
    );
    ok
}

fn fail() -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    fail()
}
