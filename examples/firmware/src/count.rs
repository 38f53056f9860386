//! Deterministic instruction counts from SysTick under `qemu-system-arm -icount shift=0`.
//!
//! With `-icount shift=0` QEMU advances its virtual clock by exactly 2^0 = 1 ns per executed guest
//! instruction, and the mps2-an386 SysTick counts the 25 MHz system clock of that virtual time: one
//! tick per 40 instructions. `calibrate` checks this with a loop of a known instruction count (so a
//! run without `-icount`, where the clock follows the host, is reported as such instead of being
//! trusted). Per-call counts come from K calls, so the 40-instruction tick quantum becomes 40/K.

use core::hint::black_box;
use cortex_m::peripheral::{syst::SystClkSource, SYST};

const RELOAD: u32 = 0x00FF_FFFF;

pub struct Counter {
    _syst: SYST,
    /// Instructions per SysTick tick, measured by `calibrate`.
    pub instr_per_tick: f64,
    /// The calibration hit the `-icount shift=0` value exactly (reproducible counts).
    pub deterministic: bool,
}

#[inline(always)]
fn now() -> u32 {
    SYST::get_current()
}

#[inline(always)]
fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & RELOAD // down-counter; intervals must stay under 2^24 ticks
}

/// Exactly 2 n instructions (`subs` + `bne` per iteration), n ≥ 1.
#[inline(always)]
fn spin(n: u32) {
    unsafe {
        core::arch::asm!("1:", "subs {0}, {0}, #1", "bne 1b", inout(reg) n => _, options(nomem, nostack));
    }
}

impl Counter {
    pub fn new(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        let mut c = Counter { _syst: syst, instr_per_tick: 0.0, deterministic: false };
        c.calibrate();
        c
    }

    fn calibrate(&mut self) {
        // Difference of two spins: the 2·(n2 − n1) extra instructions, fixed costs cancel.
        let (n1, n2) = (10_000u32, 410_000u32);
        let t = |n: u32| {
            let s = now();
            spin(black_box(n));
            elapsed(s, now())
        };
        let (d1, d2) = (t(n1), t(n2));
        let ticks = d2.wrapping_sub(d1) as f64;
        self.instr_per_tick = if ticks > 0.0 { 2.0 * (n2 - n1) as f64 / ticks } else { 0.0 };
        self.deterministic = (self.instr_per_tick - 40.0).abs() < 0.01;
    }

    /// Instructions per call of `f` on `xs[i % M]`, net of the loop's own cost (measured with `base`).
    pub fn per_call<S, R>(&self, xs: &[S], k: u32, f: impl Fn(&S) -> R, base: impl Fn(&S) -> R) -> f64 {
        let run = |g: &dyn Fn(&S) -> R| {
            let s = now();
            for i in 0..k {
                let x = black_box(&xs[i as usize % xs.len()]);
                black_box(g(x));
            }
            elapsed(s, now()) as f64
        };
        let (t_f, t_0) = (run(&f), run(&base));
        (t_f - t_0) * self.instr_per_tick / k as f64
    }
}
