//! Issue 21: logging costs the same memory whatever the length of the run. A counting global allocator (in
//! this test binary of its own, so that no other test shares its counters) measures the peak of the bytes
//! allocated at once during `run_scenario` — the `cargo xtask run-scenario` path, its log at the full
//! 1 kHz rate — for `stepping_in_place` cut to 10 s and to 60 s: the peaks must agree within 10 %.
//!
//! Why 10 s and 60 s: both are longer than the plots' decimated copy holds at full rate (8.19 s), so what
//! is left to grow with the length is the per-step records (≈ 3 steps/s × ~200 bytes: ~30 kB for the extra
//! 50 s, well inside 10 % of a peak of several MB); keeping every row, as the path before the issue did,
//! grows by ~0.6 kB per tick (30 MB for the same 50 s). The negative control below measures that growth with
//! the rows kept, on a cheaper pair (10 s vs 20 s, still > 10 % apart), so that the measure is shown to see it.
#![allow(unsafe_code)] // The GlobalAlloc wrapper (two `unsafe` calls forwarding to the system allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting the bytes held and their peak.
struct Counting;

static HELD: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call forwards to `System` with the caller's layout and pointer unchanged; the counters are
// only bookkeeping.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is (the caller upholds `alloc`'s contract).
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = HELD.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded as is (the caller upholds `dealloc`'s contract).
        unsafe { System.dealloc(ptr, layout) };
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The peak of the bytes held while `f` runs, above what was held before it `[bytes]`.
fn peak_during(f: impl FnOnce()) -> usize {
    let before = HELD.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    f();
    PEAK.load(Ordering::Relaxed).saturating_sub(before)
}

/// `stepping_in_place` cut to `seconds`, written into `dir`.
fn scenario(dir: &Path, seconds: u32) -> (PathBuf, runner::Scenario) {
    let text =
        std::fs::read_to_string(runner::workspace_root().join("scenarios/stepping_in_place.toml"))
            .expect("scenario file")
            .replace("duration_s = 20.0", &format!("duration_s = {seconds}.0"));
    let path = dir.join(format!("stepping_{seconds}.toml"));
    std::fs::write(&path, text).expect("scenario written");
    let s = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    assert_eq!(s.duration_s, f64::from(seconds), "duration edited");
    (path, s)
}

/// One test, so that no other test of this binary allocates while it measures.
#[test]
fn peak_allocation_does_not_grow_with_the_length_of_the_run() {
    let dir = std::env::temp_dir().join(format!("runner-peak-alloc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let streamed = |seconds: u32| {
        let (path, s) = scenario(&dir, seconds);
        let out = dir.join(format!("out_{seconds}"));
        let mut steps = 0;
        let peak = peak_during(|| {
            let r = runner::run_scenario(&path, &s, &out, &mut |_| {})
                .unwrap_or_else(|e| panic!("run: {e}"));
            assert!(!r.summary.fell, "{seconds} s: {:?}", r.summary.fall_reason);
            steps = r.summary.steps;
        });
        let rows = std::fs::read_to_string(out.join("log.csv"))
            .expect("log written")
            .lines()
            .count()
            - 1;
        assert_eq!(rows, seconds as usize * 1000, "every tick logged");
        (peak, steps)
    };
    let (short, short_steps) = streamed(10);
    let (long, long_steps) = streamed(60);
    eprintln!(
        "streamed: peak {short} B at 10 s ({short_steps} steps), {long} B at 60 s ({long_steps} steps)"
    );
    assert!(long_steps > 5 * short_steps, "the long run stepped on");
    let ratio = long as f64 / short as f64;
    assert!(
        (ratio - 1.0).abs() <= 0.10,
        "peak allocation 10 s: {short} B, 60 s: {long} B (ratio {ratio:.3}): more than 10 % apart"
    );

    // Negative control: with every row kept (the path before issue 21) the same measure grows with the run.
    let kept = |seconds: u32| {
        let (path, s) = scenario(&dir, seconds);
        peak_during(|| {
            let mut sim = runner::closed_loop::ClosedLoop::new(&s, &path)
                .unwrap_or_else(|e| panic!("setup: {e}"));
            sim.run(&mut |_| {});
            assert_eq!(sim.rows.len(), seconds as usize * 1000);
        })
    };
    let (k10, k20) = (kept(10), kept(20));
    eprintln!("rows kept: peak {k10} B at 10 s, {k20} B at 20 s");
    assert!(
        k20 as f64 > 1.10 * k10 as f64,
        "with the rows kept the peak must grow with the run: {k10} B vs {k20} B"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
