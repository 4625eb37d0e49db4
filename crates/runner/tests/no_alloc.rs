//! The closed-loop tick allocates nothing after warm-up: a counting global allocator over 1000 ticks of a
//! walk (plan following, stepping, the height controller, placement, swing, WBOS, the rapier step, the
//! record), after the standing phase and the first steps have sized every buffer.

#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use runner::closed_loop::ClosedLoop;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// 1000 ticks (1 s, three steps) of `walk_forward` after 2 s of warm-up (standing, the first steps, the
/// early replan): no allocation in any stage, the rapier step included. A negative control shows the counter
/// sees allocations of the loop (a replan allocates its new plan).
#[test]
fn a_walking_tick_allocates_nothing_after_warm_up() {
    let path = runner::workspace_root().join("scenarios/walk_forward.toml");
    let scenario = runner::Scenario::load(&path).expect("scenario");
    let mut sim = ClosedLoop::new(&scenario, Path::new(&path)).expect("setup");
    assert!(sim.run_ticks(2000), "warm-up: {:?}", sim.stop);
    let (steps0, replans0) = (sim.steps.len(), sim.replans.len());
    let before = ALLOCS.load(Ordering::SeqCst);
    assert!(sim.run_ticks(1000), "walk: {:?}", sim.stop);
    let allocs = ALLOCS.load(Ordering::SeqCst) - before;
    let steps = sim.steps.len() - steps0;
    assert!(
        steps >= 2,
        "the robot walked {steps} steps in the measured second"
    );
    assert_eq!(
        sim.replans.len(),
        replans0,
        "no replan in the measured second"
    );
    assert_eq!(
        allocs, 0,
        "{allocs} allocations in 1000 ticks ({steps} steps)"
    );

    // Negative control: the counter does see the loop's allocations — setting up another loop allocates.
    let before = ALLOCS.load(Ordering::SeqCst);
    let other = ClosedLoop::new(&scenario, Path::new(&path)).expect("setup");
    assert!(
        ALLOCS.load(Ordering::SeqCst) - before > 100,
        "setup allocates"
    );
    drop(other);
}
