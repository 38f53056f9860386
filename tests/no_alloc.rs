//! `control`, `try_control`, `track` and `try_track` allocate nothing: a counting global allocator sees no allocation
//! across many calls (own binary, `harness = false`, so no test-runner thread allocates meanwhile).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use pi_control::paper::{MagLev, Sepulchre, SlotineTracking, W2b};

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
    let p = MagLev::paper();
    let st = SlotineTracking::paper(100.0);
    let w2b = W2b { alpha: [8.0, 12.0] };
    let ff2 = Sepulchre {};
    let states: Vec<[f64; 3]> = (0..1000).map(|i| [0.001 * i as f64, -0.002 * i as f64, 1.0 + 0.3 * i as f64]).collect();
    let singular = [0.0, 0.0, 0.0];
    // The staged laws, built before counting (as a firmware loop builds them once).
    let (p_law, st_law) = (p.law(), st.law());
    let mut sink = 0.0;
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for x in &states {
        sink += std::hint::black_box(p.control(std::hint::black_box(x)));
        sink += std::hint::black_box(p.try_control(std::hint::black_box(x))).unwrap_or(0.0);
        sink += std::hint::black_box(p.try_control(std::hint::black_box(&singular))).unwrap_or(1.0);
        let r = [0.01 * x[0], 0.1, -0.2, 0.3];
        sink += std::hint::black_box(p.track(std::hint::black_box(x), std::hint::black_box(&r)));
        sink += std::hint::black_box(p.try_track(std::hint::black_box(x), &r)).unwrap_or(0.0);
        sink += std::hint::black_box(p.try_track(std::hint::black_box(&singular), &r)).unwrap_or(1.0);
        sink += std::hint::black_box(st.track(std::hint::black_box(x), std::hint::black_box(&[0.5, 0.1, -0.1])));
        sink += std::hint::black_box(st.try_track(std::hint::black_box(x), &[0.5, 0.1, -0.1])).unwrap_or(0.0);
        sink += std::hint::black_box(p_law.track(std::hint::black_box(x), std::hint::black_box(&r)));
        sink += std::hint::black_box(p_law.try_track(std::hint::black_box(&singular), &r)).unwrap_or(1.0);
        sink += std::hint::black_box(st_law.try_track(std::hint::black_box(x), &[0.5, 0.1, -0.1])).unwrap_or(0.0);
        // The chain (singular at x1 = 0, as `singular` is) and the damping design.
        sink += std::hint::black_box(w2b.try_control(std::hint::black_box(x))).unwrap_or(0.0);
        sink += std::hint::black_box(w2b.try_control(std::hint::black_box(&singular))).unwrap_or(1.0);
        sink += std::hint::black_box(ff2.try_control(std::hint::black_box(&[x[0], x[1]]))).unwrap_or(0.0);
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "control/try_control/track/try_track allocated {} times", after - before);
    // The counter works: a Vec allocates.
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(ALLOCATIONS.load(Ordering::SeqCst) > after, "the counting allocator saw no allocation");
    drop(v);
    println!("no_alloc: 14000 calls of control/try_control/track/try_track (plant and staged law), 0 allocations");
}
