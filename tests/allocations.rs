//! No allocation per step in steady state (issue 17 item 1, "no allocation per step in steady
//! state"): after the buffers of an open channel have reached their largest size, a step of
//! the whole runner (outputs off) allocates nothing. Counted with a global allocator that
//! counts the allocations of the thread pool's threads and the main thread alike.

// The counting allocator forwards every call to `System` unchanged: the one use of `unsafe`
// here is the `GlobalAlloc` contract itself.
#![allow(unsafe_code)]

use marea::Simulation;
use marea_case::Case;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Held for the whole body of each test here: the counter is global, so one test's set-up
/// must not count in the other's steps (the two ran in parallel and the open channel counted
/// 8 of the flap's allocations).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The allocations of `steps` steps of `case` (outputs off) after it has run to `warm` (s).
/// The steps run inside a pool: called from outside, each parallel loop injects a job into
/// rayon's global queue, whose blocks (crossbeam-deque's Injector) are allocated as jobs come
/// (measured: 108 allocations over 200 steps of the closed hydrostatic tank, all there); from a
/// worker thread the jobs go to its own deque.
fn allocations_over(case: Case, warm: f64, steps: usize) -> u64 {
    let mut sim = Simulation::new(case.build().unwrap(), false).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().build().unwrap();
    pool.install(|| {
        while sim.time() < warm {
            sim.step().unwrap();
        }
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..steps {
            sim.step().unwrap();
        }
        ALLOCATIONS.load(Ordering::Relaxed) - before
    })
}

#[test]
fn an_open_channel_step_allocates_nothing_in_steady_state() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/open_channel.ron");
    let mut case = Case::load(path).unwrap();
    for (k, v) in [("resolution", "10"), ("end_time", "100")] {
        case.set(k, v).unwrap();
    }
    // Two passes of the channel (L/U = 2 s at ≈ 1.4 ms a step): the buffers and the fluid
    // have reached their largest sizes.
    let steps = 200;
    let n = allocations_over(case, 4.0, steps);
    println!("{n} allocations over {steps} steps");
    assert_eq!(
        n, 0,
        "{n} allocations over {steps} steps of the open channel"
    );
}

/// A moving solid beside a still one (the flap of `cases/wave_flap.ron`, hinged at the
/// tank's floor, rolling): the ghosts of the two are reconciled at every stage
/// (`marea_boundary::Walls`, where solids meet), with buffers kept between placements, so a
/// step allocates nothing once they have grown.
#[test]
fn a_flap_beside_a_floor_allocates_nothing_in_steady_state() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/wave_flap.ron");
    let mut case = Case::load(path).unwrap();
    for (k, v) in [("resolution", "6"), ("end_time", "100")] {
        case.set(k, v).unwrap();
    }
    // Past the wave maker's ramp (2.4 s): the flap rolls at its full stroke.
    let steps = 100;
    let n = allocations_over(case, 3.0, steps);
    println!("{n} allocations over {steps} steps");
    assert_eq!(n, 0, "{n} allocations over {steps} steps of the flap");
}
