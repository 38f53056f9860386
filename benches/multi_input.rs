//! The several-input law's cost, side by side in one run: the generated closed-form solve of
//! D(x)u = −b(x) (`control`, `track`), the staged law, the same D and b
//! (`decoupling_system`) solved by nalgebra's fixed-size LU instead, and, for the arm, the
//! hand-written computed-torque law. Every alternative is checked against the generated law
//! before anything is timed.
//!
//!   cargo bench --bench multi_input                       # checks, then ns/call
//!   cargo bench --bench multi_input -- --list             # the case names (--points: POINTS)
//!   cargo bench --bench multi_input -- --callgrind NAME ITERS   # for BENCH=multi_input benches/callgrind.sh
use std::hint::black_box;
use std::time::Instant;

use nalgebra::{SMatrix, SVector};
use pi_control::multi_input::{computed_torque, Arm2, Attitude};

const POINTS: usize = 64;

fn arm() -> Arm2 {
    Arm2 { m1: 1.3, m2: 0.8, l1: 0.9, l2: 0.7, g: 9.81, alpha: [3.0, 5.0, 2.0, 7.0] }
}

fn body() -> Attitude {
    Attitude { jx: 0.8, jy: 1.1, jz: 1.7, alpha: [2.0, 3.0, 4.0, 5.0, 1.5, 2.5] }
}

/// Deterministic points (a fixed linear congruential sequence in [−1, 1)).
fn points<const N: usize>(scale: f64) -> Vec<[f64; N]> {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..POINTS).map(|_| std::array::from_fn(|_| scale * next())).collect()
}

/// D u = −b by nalgebra's LU with partial pivoting (the fixed-size alternative to the closed
/// form), at the sizes nalgebra's `solve` names.
macro_rules! lu_solve {
    ($name:ident, $m:literal) => {
        #[inline(always)]
        fn $name((d, b): ([[f64; $m]; $m], [f64; $m])) -> [f64; $m] {
            let d = SMatrix::<f64, $m, $m>::from_fn(|i, j| d[i][j]);
            let rhs = SVector::<f64, $m>::from_fn(|i, _| -b[i]);
            match d.lu().solve(&rhs) {
                Some(u) => std::array::from_fn(|i| u[i]),
                None => [f64::NAN; $m],
            }
        }
    };
}
lu_solve!(lu_solve2, 2);
lu_solve!(lu_solve3, 3);

/// The measured functions, one non-inlined call each: `name(plant, x: [N]) -> [M] = body` takes
/// `x: &[f64; N]` and returns `[f64; M]`.
macro_rules! measured {
    ($($name:ident($p:ident: &$t:ty, $x:ident: [$n:literal]) -> [$m:literal] = $body:expr;)*) => {$(
        #[inline(never)]
        fn $name($p: &$t, $x: &[f64; $n]) -> [f64; $m] {
            $body
        }
    )*};
}
measured! {
    arm_generated(p: &Arm2, x: [4]) -> [2] = p.control(x);
    arm_staged(l: &pi_control::multi_input::Arm2Law, x: [4]) -> [2] = l.control(x);
    arm_lu(p: &Arm2, x: [4]) -> [2] = lu_solve2(p.decoupling_system(x));
    arm_hand(p: &Arm2, x: [4]) -> [2] = computed_torque(p, x, &[[0.0; 3]; 2]);
    attitude_generated(p: &Attitude, x: [6]) -> [3] = p.control(x);
    attitude_staged(l: &pi_control::multi_input::AttitudeLaw, x: [6]) -> [3] = l.control(x);
    attitude_lu(p: &Attitude, x: [6]) -> [3] = lu_solve3(p.decoupling_system(x));
}

#[inline(never)]
fn empty(x: &[f64; 4]) -> [f64; 2] {
    [x[0], x[1]]
}

type Case = (&'static str, Box<dyn Fn()>);

fn cases() -> Vec<Case> {
    let (a, b): (&'static Arm2, &'static Attitude) = (Box::leak(Box::new(arm())), Box::leak(Box::new(body())));
    let al: &'static pi_control::multi_input::Arm2Law = Box::leak(Box::new(a.law()));
    let bl: &'static pi_control::multi_input::AttitudeLaw = Box::leak(Box::new(b.law()));
    let xa: &'static [[f64; 4]] = Box::leak(points::<4>(1.5).into_boxed_slice());
    let xb: &'static [[f64; 6]] = Box::leak(points::<6>(1.0).into_boxed_slice());
    macro_rules! case {
        ($name:literal, $pts:expr, $f:expr) => {
            ($name, Box::new(move || {
                for x in $pts {
                    black_box($f(black_box(x)));
                }
            }) as Box<dyn Fn()>)
        };
    }
    vec![
        case!("harness/empty", xa, |x| empty(x)),
        case!("arm2/hand", xa, |x| arm_hand(black_box(a), x)),
        case!("arm2/generated", xa, |x| arm_generated(black_box(a), x)),
        case!("arm2/staged", xa, |x| arm_staged(black_box(al), x)),
        case!("arm2/lu", xa, |x| arm_lu(black_box(a), x)),
        case!("attitude/generated", xb, |x| attitude_generated(black_box(b), x)),
        case!("attitude/staged", xb, |x| attitude_staged(black_box(bl), x)),
        case!("attitude/lu", xb, |x| attitude_lu(black_box(b), x)),
    ]
}

/// Every alternative agrees with the generated law before it is timed.
fn check() {
    let gap = |a: &[f64], b: &[f64]| {
        let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
    };
    let (a, b) = (arm(), body());
    for x in points::<4>(1.5) {
        let u = a.control(&x);
        for (name, other) in [("hand", arm_hand(&a, &x)), ("staged", a.law().control(&x)), ("lu", arm_lu(&a, &x))] {
            assert!(gap(&other, &u) < 1e-11, "arm2/{name} disagrees at {x:?}: {other:?} vs {u:?}");
        }
    }
    for x in points::<6>(1.0) {
        let u = b.control(&x);
        for (name, other) in [("staged", b.law().control(&x)), ("lu", attitude_lu(&b, &x))] {
            assert!(gap(&other, &u) < 1e-11, "attitude/{name} disagrees at {x:?}: {other:?} vs {u:?}");
        }
    }
    println!("checked: every alternative equals the generated law at {POINTS} points");
}

/// The `#[pi_system(…)]` attribute and struct of `name` in src/multi_input.rs, as written
/// (the arm's macro body with its f64 arguments filled in).
fn declaration(name: &str) -> (proc_macro2::TokenStream, proc_macro2::TokenStream) {
    let source = include_str!("../src/multi_input.rs");
    // A struct declared directly, or the arm's, in its macro's body.
    let start = source.find(&format!("pub struct {name} {{")).or_else(|| source.find("pub struct $name {")).expect("struct");
    let attr_start = source[..start].rfind("#[pi_system(").expect("attribute") + "#[pi_system(".len();
    // The attribute and the struct each close on a line of their own: (where it starts, where it ends).
    let closing_line = |from: usize, close: &str| {
        let mut at = from;
        for line in source[from..].split_inclusive('\n') {
            if line.trim() == close {
                return (at, at + line.len());
            }
            at += line.len();
        }
        panic!("no line `{close}` after byte {from}")
    };
    let (attr_end, item_end) = (closing_line(attr_start, ")]").0, closing_line(start, "}").1);
    let fill = |text: &str| text.replace("$scalar", "f64").replace("$s", "f64").replace("$name", name);
    (fill(&source[attr_start..attr_end]).parse().unwrap(), fill(&source[start..item_end]).parse().unwrap())
}

/// Operations per call of the generated and staged laws (the emitter's counts).
fn op_counts() {
    for name in ["Arm2", "Attitude", "Pmsm", "Unicycle"] {
        let (attr, item) = declaration(name);
        let d = pi_codegen::Derivation::from_tokens(attr, item).unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "{name:<9} ops: control {}, staged control {}, track {:?}, staged track {:?}",
            d.control_op_count(),
            d.staged_op_count(),
            d.track_op_count(),
            d.staged_track_op_count()
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--points") {
        return println!("{POINTS}");
    }
    let all = cases();
    if args.iter().any(|a| a == "--list") {
        return all.iter().for_each(|(name, _)| println!("{name}"));
    }
    if let Some(i) = args.iter().position(|a| a == "--callgrind") {
        let name = args.get(i + 1).expect("--callgrind NAME ITERS");
        let iters: usize = args.get(i + 2).and_then(|s| s.parse().ok()).expect("--callgrind NAME ITERS");
        let (_, f) = all.iter().find(|(n, _)| n == name).expect("no such case");
        return (0..iters).for_each(|_| f());
    }
    check();
    op_counts();
    if args.iter().any(|a| a == "--check") {
        return;
    }
    for (name, f) in &all {
        let passes = 20_000;
        let start = Instant::now();
        for _ in 0..passes {
            f();
        }
        let ns = start.elapsed().as_secs_f64() * 1e9 / (passes * POINTS) as f64;
        println!("{name:<22} {ns:8.1} ns/call");
    }
}
