//! The constrained MPC solve allocates nothing after construction (cold, crash start, warm, shifted warm start,
//! and the error paths), nor does the closed form (its cheap `jerk`/`step` path, its `solve`, and the error
//! paths), counted by a global allocator that counts this thread's allocations only.

// A global allocator is an unsafe trait; it only forwards to the system allocator.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use planner_high::mpc::lipm_step;
use planner_high::{ConstrainedMpc, JerkMpc, LipmMpc, MpcBounds, MpcSettings};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn constrained_mpc_solve_allocates_nothing() {
    let s = MpcSettings::default();
    let n = s.horizon;
    let mut mpc = ConstrainedMpc::new(s, MpcBounds { jerk_max: 200.0 }).unwrap();
    let foothold = |k: usize| {
        if (k / 14).is_multiple_of(2) {
            0.1
        } else {
            -0.1
        }
    };
    // 28 receding-horizon ticks with boxes ±0.02 m (about 11 active constraints each), prepared beforehand.
    let ticks: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..28)
        .map(|k| {
            let r: Vec<f64> = (0..n).map(|i| foothold(k + 1 + i)).collect();
            let lo = r.iter().map(|p| p - 0.02).collect();
            let hi = r.iter().map(|p| p + 0.02).collect();
            (r, lo, hi)
        })
        .collect();
    let mut bad_lo = ticks[0].1.clone();
    bad_lo[5] = ticks[0].2[5] + 1.0;
    let mut active = 0;
    let count = allocations_in(|| {
        let mut x = [0.01, 0.2, 0.0];
        for (r, lo, hi) in &ticks {
            let info = mpc.solve(&x, r, lo, hi).expect("feasible tick");
            active += info.active;
            mpc.solve_cold(&x, r, lo, hi).expect("feasible tick");
            x = lipm_step(&x, mpc.jerk(), s.period);
            mpc.shift_warm_start(1);
        }
        mpc.clear_warm_start();
        let (r, lo, hi) = &ticks[0];
        mpc.solve(&[0.01, 0.2, 0.0], r, lo, hi)
            .expect("crash start");
        assert!(mpc.solve(&[0.01, 0.2, 0.0], r, &bad_lo, hi).is_err());
        assert!(mpc.solve(&[0.01, 0.2, 0.0], &r[..3], lo, hi).is_err());
    });
    assert!(
        active > 28,
        "constraints must be active, else the test proves little: {active} over 28 ticks"
    );
    assert_eq!(count, 0, "allocations during solves: {count}");
}

#[test]
fn closed_form_mpc_allocates_nothing() {
    let s = MpcSettings::default();
    let n = s.horizon;
    let mut mpc = LipmMpc::new(s).unwrap();
    let r: Vec<f64> = (0..n)
        .map(|i| {
            if (i / 14).is_multiple_of(2) {
                0.1
            } else {
                -0.1
            }
        })
        .collect();
    let lo: Vec<f64> = r.iter().map(|p| p - 0.02).collect();
    let hi: Vec<f64> = r.iter().map(|p| p + 0.02).collect();
    let mut bad_lo = lo.clone();
    bad_lo[5] = hi[5] + 1.0;
    let mut sum = 0.0;
    let count = allocations_in(|| {
        let mut x = [0.01, 0.2, 0.0];
        for _ in 0..28 {
            // The cheap path (the CoM reference's), with a full and a shortened reference.
            let (next, u) = mpc.step(&x, &r);
            sum += u + mpc.jerk(&x, &r[..10]);
            // The family's solve, inherent and through the trait.
            let info = mpc.solve(&x, &r, &lo, &hi).expect("valid inputs");
            let dyn_mpc: &mut dyn JerkMpc = &mut mpc;
            let again = dyn_mpc.solve(&x, &r, &lo, &hi).expect("valid inputs");
            assert_eq!(info, again);
            assert_eq!(info.jerk, u);
            sum += dyn_mpc.jerks()[n - 1] + dyn_mpc.predicted_cops()[n - 1];
            x = next;
        }
        assert!(mpc.solve(&x, &r, &bad_lo, &hi).is_err());
        assert!(mpc.solve(&x, &r[..3], &lo, &hi).is_err());
        assert!(mpc.solve(&[f64::NAN, 0.0, 0.0], &r, &lo, &hi).is_err());
    });
    assert!(sum.is_finite());
    assert_eq!(count, 0, "allocations in the closed form: {count}");
}
