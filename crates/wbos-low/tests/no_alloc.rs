//! A controller tick allocates nothing after warm-up (counting global allocator).

#![allow(unsafe_code)]

use biped_core::{ContactEvents, Support};
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DVector, Vector3};
use wbos_low::controller::{WbosController, WbosSettings};
use wbos_low::tasks::{PointTarget, ScalarTarget, TaskTargets};
use wbos_low::{GaitEvent, GaitSettings, GaitStateMachine, RobotModel};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether allocations of this thread are counted: only the test's own thread is, since the test
    /// harness's threads allocate at times of their own (4 allocations in 1 of 3 runs on a loaded machine
    /// when every thread was counted).
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn count() {
    if COUNTED.try_with(std::cell::Cell::get).unwrap_or(false) {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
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

#[test]
fn controller_tick_does_not_allocate_after_warm_up() {
    COUNTED.with(|c| c.set(true));
    // Positive control: an allocation on this thread is counted.
    let before = ALLOCS.load(Ordering::SeqCst);
    drop(std::hint::black_box(vec![0u8; 16]));
    assert_eq!(
        ALLOCS.load(Ordering::SeqCst) - before,
        1,
        "the counter counts"
    );
    let model = RobotModel::from_urdf_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf"),
    )
    .expect("loads");
    let mut c = WbosController::new(&model, WbosSettings::default()).expect("controller");
    let mut q = model.neutral_q();
    q[2] = 0.78;
    for (i, x) in [0.05, -0.35, 0.7, -0.35, -0.05, -0.3, 0.65, -0.35]
        .iter()
        .enumerate()
    {
        q[7 + i] = *x;
    }
    let v = DVector::from_fn(model.nv(), |i, _| 0.05 * (i as f64 - 7.0));
    let targets = TaskTargets {
        com_height: ScalarTarget::hold(0.8),
        swing_foot: PointTarget {
            pos: Vector3::new(0.1, -0.1, 0.05),
            ..PointTarget::default()
        },
        ..TaskTargets::default()
    };
    for stance in [Support::Left, Support::Right, Support::Double] {
        let _ = c.compute(&q, &v, stance, &targets);
    }
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut sum = 0.0;
    for _ in 0..50 {
        for stance in [Support::Left, Support::Right, Support::Double] {
            sum += c.compute(&q, &v, stance, &targets).tau[0];
        }
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(sum.is_finite());
    assert_eq!(
        after - before,
        0,
        "{} allocations in 150 ticks",
        after - before
    );

    // The same tick split in two (prepare, then compute_prepared), as the runner calls it.
    let before = ALLOCS.load(Ordering::SeqCst);
    for _ in 0..50 {
        for stance in [Support::Left, Support::Right, Support::Double] {
            sum += c.prepare(&q, &v).map_or(f64::NAN, |d| d.com().z);
            sum += c.compute_prepared(&v, stance, &targets).tau[0];
        }
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(sum.is_finite());
    assert_eq!(
        after - before,
        0,
        "{} allocations in 150 prepared ticks",
        after - before
    );

    // The walking state machine — in the same test function, since the counter is global and tests of one
    // binary run on parallel threads.
    let mut g = GaitStateMachine::new(
        GaitSettings::default(),
        0.33,
        biped_core::Side::Left,
        [true, true],
    )
    .expect("gait");
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut steps = 0;
    for i in 0..2000 {
        let e = ContactEvents {
            touchdown: [i % 150 == 0; 2],
            liftoff: [i % 150 == 75; 2],
        };
        if matches!(g.update(0.001 * i as f64, &e), GaitEvent::Touchdown { .. }) {
            steps += 1;
        }
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(steps > 0, "the state machine stepped");
    assert_eq!(
        after - before,
        0,
        "{} allocations in 2000 state-machine ticks",
        after - before
    );
}
