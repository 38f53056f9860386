//! Side-by-side timing of every alternative, in one run (criterion):
//!   E1–E3:   hand-written closed form vs pi-control's generated `control`;
//!   chain-n: SymPy-generated code (n = 2..9) vs run-time nested-dual AD (n = 2..9) vs
//!            pi-control (n = 1..12);
//!   both:    the staged law (`law()` built once, `control` called through a reference).
//! Each measured function is one non-inlined call; an iteration evaluates it at POINTS fixed
//! points, so ns/call = criterion's time / POINTS.  All implementations are cross-checked
//! numerically before anything is timed.
//!
//!   cargo bench --bench compare                      # checks, then criterion
//!   cargo bench --bench compare -- --check           # checks only
//!   cargo bench --bench compare -- --list            # the case names (--points: POINTS)
//!   cargo bench --bench compare -- --callgrind NAME ITERS   # ITERS passes of one case (callgrind.sh)
//!   cargo bench --bench compare -- --paired [--write F.tsv]  # interleaved ratios (see `paired`)
//!   cargo bench --bench compare -- <criterion args>  # e.g. a filter such as `chain/sympy`
use criterion::{BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Duration;

mod support;
use support::{ad, hand, sympy, systems as gen, POINTS};

/// Visits every benchmark case with its points and its function.
trait Visitor {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64 + 'static>(&mut self, group: &str, id: &str, n: Option<usize>, pts: &'static [[f64; N]], f: F);
}

/// Systems and points live for the whole run, so cases can be collected (paired mode).
fn leak<T>(t: T) -> &'static T {
    Box::leak(Box::new(t))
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

/// The harness alone: a non-inlined call returning a state component, so the cost of the call
/// and the loop around it can be subtracted from the others (callgrind).
#[inline(never)]
fn empty(x: &[f64; 3]) -> f64 {
    x[0]
}

fn all_cases(v: &mut impl Visitor) {
    v.visit("harness", "empty", None, &leak(support::e2_points())[..], |x| empty(black_box(x)));
    // E1–E3: hand-written vs generated, reading one struct, at the same points.
    macro_rules! paper {
        ($($e:literal $sys:ident($alpha:expr) $points:ident $gen:ident $staged:ident;)*) => {$(
            let s = leak(gen::$sys($alpha));
            let p = &leak(support::$points())[..];
            v.visit($e, "hand", None, p, move |x| hand::$sys(black_box(s), x));
            v.visit($e, "pi-control", None, p, move |x| gen::$gen(black_box(s), x));
            let l = leak(s.law());
            v.visit($e, "staged", None, p, move |x| gen::$staged(black_box(l), x));
        )*};
    }
    paper! {
        "E1" e1(support::E1_ALPHA) e1_points gen_e1 staged_e1;
        "E2" e2([2.0; 3]) e2_points gen_e2 staged_e2;
        "E3" e3(support::E3_ALPHA) e3_points gen_e3 staged_e3;
    }

    // chain-n
    macro_rules! chain {
        ($($n:literal $ty:ident $($sy:ident $adf:ident)?;)*) => {$(
            let p = &leak(support::chain_points::<$n>())[..];
            $(
                v.visit("chain", "sympy", Some($n), p, sympy::$sy);
                v.visit("chain", "ad", Some($n), p, ad::$adf);
            )?
            let s = leak(<gen::$ty as gen::GenChain<$n>>::new());
            v.visit("chain", "pi-control", Some($n), p, move |x| gen::GenChain::call(black_box(s), x));
            let l = leak(gen::GenChain::law(s));
            v.visit("chain", "staged", Some($n), p, move |x| <gen::$ty as gen::GenChain<$n>>::call_law(black_box(l), x));
        )*};
    }
    chain! {
        1 Chain1; 2 Chain2 chain_2 chain_2; 3 Chain3 chain_3 chain_3; 4 Chain4 chain_4 chain_4;
        5 Chain5 chain_5 chain_5; 6 Chain6 chain_6 chain_6; 7 Chain7 chain_7 chain_7;
        8 Chain8 chain_8 chain_8; 9 Chain9 chain_9 chain_9; 10 Chain10; 11 Chain11; 12 Chain12;
    }
}

/// Every case as a boxed "run k passes" closure, by name.
type Case = (String, Box<dyn Fn(usize)>);
#[derive(Default)]
struct Collect(Vec<Case>);
impl Visitor for Collect {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64 + 'static>(&mut self, group: &str, id: &str, n: Option<usize>, pts: &'static [[f64; N]], f: F) {
        self.0.push((name(group, id, n), Box::new(move |k| {
            for _ in 0..k {
                pass(pts, &f)
            }
        })));
    }
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Paired timing, robust on a noisy shared machine: for each (baseline, candidate) pair, many
/// rounds each timing one batch of the baseline and one of the candidate back to back (order
/// alternating), and the median over rounds of the per-round ratio candidate/baseline.
fn paired(write: Option<String>) {
    let mut all = Collect::default();
    all_cases(&mut all);
    let get = |name: &str| &all.0.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no case {name}")).1;
    let mut pairs: Vec<(String, String)> = ["E1", "E2", "E3"]
        .iter()
        .map(|e| (format!("{e}/hand"), format!("{e}/pi-control")))
        .collect();
    pairs.extend(["E1", "E2", "E3"].iter().map(|e| (format!("{e}/hand"), format!("{e}/staged"))));
    for n in 2..=9 {
        pairs.push((format!("chain/sympy/{n}"), format!("chain/staged/{n}")));
        pairs.push((format!("chain/sympy/{n}"), format!("chain/pi-control/{n}")));
        pairs.push((format!("chain/ad/{n}"), format!("chain/pi-control/{n}")));
    }
    // Outer loop over blocks, inner over pairs: a burst of load from other jobs lands in one block
    // of each pair, and the spread of the block medians shows how far to trust the pooled one.
    let (blocks, rounds) = (5, 121);
    let time = |f: &dyn Fn(usize), k: usize| {
        let t = std::time::Instant::now();
        f(k);
        t.elapsed().as_secs_f64()
    };
    let calib: Vec<usize> = pairs
        .iter()
        .map(|(a, b)| {
            // batch size: ~0.5 ms for the slower of the two
            let (fa, fb) = (get(a), get(b));
            let mut k = 1;
            while time(fa, k) + time(fb, k) < 1e-3 && k < 1 << 20 {
                k *= 2;
            }
            k
        })
        .collect();
    // per pair: (per-round ratios, baseline batch times, candidate batch times, block medians)
    type Samples = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);
    let mut data: Vec<Samples> = vec![Default::default(); pairs.len()];
    for _ in 0..blocks {
        for (i, (a, b)) in pairs.iter().enumerate() {
            let (fa, fb, k) = (get(a), get(b), calib[i]);
            let mut block = Vec::with_capacity(rounds);
            for r in 0..rounds {
                let (x, y) = if r % 2 == 0 {
                    let x = time(fa, k);
                    (x, time(fb, k))
                } else {
                    let y = time(fb, k);
                    (time(fa, k), y)
                };
                block.push(y / x);
                data[i].1.push(x);
                data[i].2.push(y);
            }
            data[i].0.extend_from_slice(&block);
            data[i].3.push(quantile(&mut block, 0.5));
        }
    }
    let mut tsv = String::from("baseline\tcandidate\tratio_median\tratio_q1\tratio_q3\tbaseline_ns_per_call\tcandidate_ns_per_call\trounds\tcalls_per_batch\tblock_median_min\tblock_median_max\n");
    println!("{:<22} {:<24} {:>9} {:>17} {:>17} {:>14} {:>14}", "baseline", "candidate", "cand/base", "IQR", "block medians", "base ns/call", "cand ns/call");
    for (i, (a, b)) in pairs.iter().enumerate() {
        let (ratios, ta, tb, meds) = &mut data[i];
        let per_call = 1e9 / (calib[i] * POINTS) as f64;
        let (m, q1, q3) = (quantile(ratios, 0.5), quantile(ratios, 0.25), quantile(ratios, 0.75));
        let (lo, hi) = (quantile(meds, 0.0), quantile(meds, 1.0));
        let (na, nb) = (quantile(ta, 0.5) * per_call, quantile(tb, 0.5) * per_call);
        println!("{a:<22} {b:<24} {m:>9.3} [{q1:>6.3}, {q3:>6.3}] [{lo:>6.3}, {hi:>6.3}] {na:>14.1} {nb:>14.1}");
        tsv += &format!(
            "{a}\t{b}\t{m:.4}\t{q1:.4}\t{q3:.4}\t{na:.2}\t{nb:.2}\t{}\t{}\t{lo:.4}\t{hi:.4}\n",
            ratios.len(),
            calib[i] * POINTS
        );
    }
    if let Some(path) = write {
        std::fs::write(&path, tsv).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        println!("wrote {path}");
    }
}

struct Bench<'a>(&'a mut Criterion);
impl Visitor for Bench<'_> {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64 + 'static>(&mut self, group: &str, id: &str, n: Option<usize>, pts: &'static [[f64; N]], f: F) {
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
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64 + 'static>(&mut self, group: &str, id: &str, n: Option<usize>, _: &'static [[f64; N]], _: F) {
        println!("{}", name(group, id, n));
    }
}

struct Callgrind {
    name: String,
    iters: usize,
    found: bool,
}
impl Visitor for Callgrind {
    fn visit<const N: usize, F: Fn(&[f64; N]) -> f64 + 'static>(&mut self, group: &str, id: &str, n: Option<usize>, pts: &'static [[f64; N]], f: F) {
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
    if args.iter().any(|a| a == "--points") {
        return println!("{POINTS}");
    }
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
    if args.iter().any(|a| a == "--paired") {
        let write = args.iter().position(|a| a == "--write").and_then(|i| args.get(i + 1)).cloned();
        return paired(write);
    }
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(2000))
        .sample_size(40)
        .configure_from_args();
    all_cases(&mut Bench(&mut c));
    c.final_summary();
}
