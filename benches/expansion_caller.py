#!/usr/bin/env python3
"""The caller crate's src/bin/calls.rs for benches/expansion.sh: each case one non-inlined call
per point, `empty` the loop alone.

    expansion_caller.py CRATE N STRUCT INIT TRACKS(0|1)
"""
import sys
crate, n, ty, init, tracks = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5] == "1"
k = f"{ty}::REFERENCE_ORDER + 1" if tracks else "1"
shims = f"""
#[inline(never)]
fn track(s: &{ty}, x: &[f64; {n}], r: &[f64; {k}]) -> f64 {{ s.track(x, r) }}
#[inline(never)]
fn staged_track(l: &{ty}Law, x: &[f64; {n}], r: &[f64; {k}]) -> f64 {{ l.track(x, r) }}
""" if tracks else ""
cases = """
        "track" => pass(&|x| track(&sys, x, &r)),
        "staged_track" => pass(&|x| staged_track(&law, x, &r)),""" if tracks else ""
print(f"""use std::hint::black_box;
use {crate.replace('-', '_')}::*;

#[inline(never)]
fn control(s: &{ty}, x: &[f64; {n}]) -> f64 {{ s.control(x) }}
#[inline(never)]
fn staged(l: &{ty}Law, x: &[f64; {n}]) -> f64 {{ l.control(x) }}
#[inline(never)]
fn empty(x: &[f64; {n}]) -> f64 {{ x[0] }}
{shims}
fn main() {{
    let args: Vec<String> = std::env::args().collect();
    let (case, iters): (&str, usize) = (&args[1], args[2].parse().unwrap());
    let sys = {init};
    let law = sys.law();
    // Deterministic points in [-0.5, 0.5]^n (the laws grow fast with |x|).
    let mut s: u64 = 0x9e3779b97f4a7c15;
    let mut next = move || {{
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }};
    let pts: Vec<[f64; {n}]> = (0..8).map(|_| core::array::from_fn(|_| next())).collect();
    let r: [f64; {k}] = [0.1; {k}];
    let _ = &r;
    let mut acc = 0.0;
    let mut pass = |f: &dyn Fn(&[f64; {n}]) -> f64| {{
        for _ in 0..iters {{
            for x in &pts {{
                acc += f(black_box(x));
            }}
        }}
    }};
    match case {{
        "control" => pass(&|x| control(&sys, x)),
        "staged" => pass(&|x| staged(&law, x)),{cases}
        "empty" => pass(&|x| empty(x)),
        other => panic!("unknown case {{other}}"),
    }}
    println!("{{}}", black_box(acc));
}}""")
