//! The closed-loop tick allocates nothing after warm-up: a counting global allocator over 1000 ticks of a
//! walk (plan following, the gait state machine, the height controller, placement, swing, WBOS, actuation,
//! the record), after the standing phase and the first steps have sized every buffer. The plant is wrapped
//! so that the allocations inside rapier's own step (its narrow phase and change tracking allocate every
//! step; not ours to change) are counted apart and reported.

#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use biped_sim::{IndexMask, JointInfo, Plant, Push, RapierBiped, Sensed, SimError, StepEvents};
use runner::closed_loop::{ClosedLoop, rapier_plant};

struct Counting;
/// Allocations outside the plant's own calls.
static LOOP_ALLOCS: AtomicUsize = AtomicUsize::new(0);
/// Allocations inside the plant's calls.
static PLANT_ALLOCS: AtomicUsize = AtomicUsize::new(0);
static IN_PLANT: AtomicBool = AtomicBool::new(false);

thread_local! {
    /// Whether allocations of this thread are counted: only the test's own thread is, since the test
    /// harness's threads allocate at times of their own (seen as 4 stray allocations on a loaded machine).
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if !COUNTED.try_with(std::cell::Cell::get).unwrap_or(false) {
        return;
    }
    if IN_PLANT.load(Ordering::SeqCst) {
        PLANT_ALLOCS.fetch_add(1, Ordering::SeqCst);
    } else {
        LOOP_ALLOCS.fetch_add(1, Ordering::SeqCst);
    }
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The rapier plant, with its calls marked so that their allocations count apart.
#[derive(Debug)]
struct Marked(RapierBiped);

fn in_plant<T>(f: impl FnOnce() -> T) -> T {
    IN_PLANT.store(true, Ordering::SeqCst);
    let r = f();
    IN_PLANT.store(false, Ordering::SeqCst);
    r
}

impl Plant for Marked {
    type Error = SimError;
    fn sensed(&self) -> &Sensed {
        self.0.sensed()
    }
    fn joint_info(&self) -> &[JointInfo] {
        self.0.joint_info()
    }
    fn set_torques(&mut self, tau: &[f64]) -> Result<IndexMask, SimError> {
        in_plant(|| self.0.set_torques(tau))
    }
    fn step(&mut self) -> Result<StepEvents, SimError> {
        in_plant(|| self.0.step())
    }
    fn push(&mut self, push: &Push) -> Result<(), SimError> {
        in_plant(|| self.0.push(push))
    }
    fn time(&self) -> f64 {
        self.0.time()
    }
    fn dt(&self) -> f64 {
        self.0.dt()
    }
}

/// 1000 ticks (1 s, three steps) of `walk_forward` after 2 s of warm-up (standing, the first steps, the
/// early replan): no allocation in any stage of the loop. A negative control shows the counter sees the
/// loop's allocations (setting up another loop), and the plant's count shows it sees rapier's.
#[test]
fn a_walking_tick_allocates_nothing_after_warm_up() {
    COUNTED.with(|c| c.set(true));
    let path = runner::workspace_root().join("scenarios/walk_forward.toml");
    let scenario = runner::Scenario::load(&path).expect("scenario");
    let plant = Marked(rapier_plant(&scenario, &path).expect("plant"));
    let mut sim = ClosedLoop::with_plant(&scenario, &path, plant).expect("setup");
    assert!(sim.run_ticks(2000), "warm-up: {:?}", sim.stop);
    let (steps0, replans0) = (sim.steps.len(), sim.replans.len());
    let (loop0, plant0) = (
        LOOP_ALLOCS.load(Ordering::SeqCst),
        PLANT_ALLOCS.load(Ordering::SeqCst),
    );
    assert!(sim.run_ticks(1000), "walk: {:?}", sim.stop);
    let loop_allocs = LOOP_ALLOCS.load(Ordering::SeqCst) - loop0;
    let plant_allocs = PLANT_ALLOCS.load(Ordering::SeqCst) - plant0;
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
    eprintln!(
        "1000 ticks: {loop_allocs} allocations in the loop, {plant_allocs} inside rapier's step"
    );
    assert_eq!(
        loop_allocs, 0,
        "{loop_allocs} allocations in 1000 ticks ({steps} steps)"
    );
    assert!(
        plant_allocs > 0,
        "the counter sees the plant's allocations (rapier allocates per step)"
    );

    // Negative control: the counter does see the loop's allocations — setting up another loop allocates.
    let before = LOOP_ALLOCS.load(Ordering::SeqCst);
    let other = ClosedLoop::new(&scenario, &path).expect("setup");
    assert!(
        LOOP_ALLOCS.load(Ordering::SeqCst) - before > 100,
        "setup allocates"
    );
    drop(other);
}
