//! Side-by-side timing of every alternative, in one run (criterion):
//!   E1–E3:   hand-written closed form vs pi-control's generated `control`;
//!   chain-n: SymPy-generated code (n = 2..9) vs run-time nested-dual AD (n = 2..9) vs
//!            pi-control (n = 1..12).
//! Each measured function is one non-inlined call; an iteration evaluates it at POINTS fixed
//! points, so ns/call = criterion's time / POINTS.  All implementations are cross-checked
//! numerically before anything is timed.
//!
//!   cargo bench --bench compare                      # checks, then criterion
//!   cargo bench --bench compare -- --check           # checks only
//!   cargo bench --bench compare -- --list            # the case names
//!   cargo bench --bench compare -- --callgrind NAME ITERS   # ITERS passes of one case (callgrind.sh)
//!   cargo bench --bench compare -- <criterion args>  # e.g. a filter such as `chain/sympy`
use criterion::{BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Duration;

mod support;
use support::{ad, sympy, systems as gen, POINTS};

/// Visits every benchmark case with its points and its function.
trait Visitor {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64>(&mut self, group: &str, id: &str, n: Option<usize>, pts: &[[f64; N]], f: F);
}

#[inline(always)]
fn pass<const N: usize, F: Fn(&[f64; N]) -> f64>(pts: &[[f64; N]], f: &F) {
    for x in pts {
        black_box(f(black_box(x)));
    }
}

fn name(group: &str, id: &str, n: Option<usize>) -> String {
    match n {
        Some(n) => format!("{group}/{id}/{n}"),
        None => format!("{group}/{id}"),
    }
}

fn all_cases(v: &mut impl Visitor) {
    // E1–E3: hand-written vs generated, same struct contents, same points.
    let (g, h) = gen::e1(support::E1_ALPHA);
    let p = support::e1_points();
    v.visit("E1", "hand", None, &p, |x| black_box(&h).control(x));
    v.visit("E1", "pi-control", None, &p, |x| gen::gen_e1(black_box(&g), x));
    let (g, h) = gen::e2([2.0; 3]);
    let p = support::e2_points();
    v.visit("E2", "hand", None, &p, |x| black_box(&h).control(x));
    v.visit("E2", "pi-control", None, &p, |x| gen::gen_e2(black_box(&g), x));
    let (g, h) = gen::e3(support::E3_ALPHA);
    let p = support::e3_points();
    v.visit("E3", "hand", None, &p, |x| black_box(&h).control(x));
    v.visit("E3", "pi-control", None, &p, |x| gen::gen_e3(black_box(&g), x));

    // chain-n
    macro_rules! chain {
        ($($n:literal $ty:ident $($sy:ident $adf:ident)?;)*) => {$(
            let p = support::chain_points::<$n>();
            $(
                v.visit("chain", "sympy", Some($n), &p, sympy::$sy);
                v.visit("chain", "ad", Some($n), &p, ad::$adf);
            )?
            let s = <gen::$ty as gen::GenChain<$n>>::new();
            v.visit("chain", "pi-control", Some($n), &p, |x| gen::GenChain::call(black_box(&s), x));
        )*};
    }
    chain! {
        1 Chain1; 2 Chain2 chain_2 chain_2; 3 Chain3 chain_3 chain_3; 4 Chain4 chain_4 chain_4;
        5 Chain5 chain_5 chain_5; 6 Chain6 chain_6 chain_6; 7 Chain7 chain_7 chain_7;
        8 Chain8 chain_8 chain_8; 9 Chain9 chain_9 chain_9; 10 Chain10; 11 Chain11; 12 Chain12;
    }
}

struct Bench<'a>(&'a mut Criterion);
impl Visitor for Bench<'_> {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64>(&mut self, group: &str, id: &str, n: Option<usize>, pts: &[[f64; N]], f: F) {
        assert_eq!(pts.len(), POINTS);
        let mut g = self.0.benchmark_group(group);
        match n {
            Some(n) => g.bench_with_input(BenchmarkId::new(id, n), &n, |b, _| b.iter(|| pass(pts, &f))),
            None => g.bench_function(id, |b| b.iter(|| pass(pts, &f))),
        };
        g.finish();
    }
}

struct List;
impl Visitor for List {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64>(&mut self, group: &str, id: &str, n: Option<usize>, _: &[[f64; N]], _: F) {
        println!("{}", name(group, id, n));
    }
}

struct Callgrind {
    name: String,
    iters: usize,
    found: bool,
}
impl Visitor for Callgrind {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64>(&mut self, group: &str, id: &str, n: Option<usize>, pts: &[[f64; N]], f: F) {
        if name(group, id, n) == self.name {
            self.found = true;
            for _ in 0..self.iters {
                pass(pts, &f);
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--list") {
        return all_cases(&mut List);
    }
    if let Some(i) = args.iter().position(|a| a == "--callgrind") {
        let name = args.get(i + 1).expect("--callgrind NAME ITERS").clone();
        let iters = args.get(i + 2).and_then(|s| s.parse().ok()).expect("--callgrind NAME ITERS");
        let mut v = Callgrind { name, iters, found: false };
        all_cases(&mut v);
        assert!(v.found, "no case named {}", v.name);
        return;
    }
    // Never time code that disagrees with the others.
    print!("{}", support::checks::run_all());
    if args.iter().any(|a| a == "--check") {
        return;
    }
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(1500))
        .sample_size(30)
        .configure_from_args();
    all_cases(&mut Bench(&mut c));
    c.final_summary();
}
