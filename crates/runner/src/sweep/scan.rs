//! The upward scan of a push-sweep cell: impulses on an even grid, smallest first, until the first one that
//! falls. Unlike the bisection it assumes nothing about monotonicity: its result, the last grid impulse before
//! the first fall, is the lower edge of the cell's first hole, and every grid impulse below it was tried and
//! survived. (A bisection's second probe at half the range decides which edge of a hole it reports; see
//! docs/robustness.md, "The handover walks at z_n?".)

use serde::{Deserialize, Serialize};

/// One grid impulse of a scan: how many of its trials ran and how many survived.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScanLevel {
    /// The impulse [N·s].
    pub impulse_ns: f64,
    /// Trials that survived.
    pub survived: usize,
    /// Trials run (an ensemble stops as soon as its majority is decided).
    pub trials: usize,
}

/// Result of [`scan_first_fall`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// The last grid impulse before the first fall `[N·s]`; 0 when the first grid impulse falls.
    pub last_survived: f64,
    /// The first grid impulse that fell `[N·s]`; `None` when every grid impulse up to the top survived.
    pub first_failed: Option<f64>,
    /// Every grid impulse tried, ascending.
    pub levels: Vec<ScanLevel>,
}

/// The grid `step, 2 step, …, top` `[N·s]` (the last point at or below `top` + 1e-9 `step`), ascending.
pub fn scan_grid(step_ns: f64, top_ns: f64) -> Vec<f64> {
    if !(step_ns > 0.0 && top_ns >= step_ns) {
        return Vec::new();
    }
    // 1e-9 of a step absorbs the rounding of top/step when top is a multiple of step.
    let n = (top_ns / step_ns + 1e-9).floor() as usize;
    (1..=n).map(|k| k as f64 * step_ns).collect()
}

/// Tries the grid impulses of [`scan_grid`] in ascending order; `level(j)` returns (survived, trials) of the
/// impulse j and the impulse counts as survived when `survived ≥ trials/2`. Stops at the first impulse that
/// falls. An error of a trial stops the scan and is returned.
pub fn scan_first_fall<E>(
    step_ns: f64,
    top_ns: f64,
    mut level: impl FnMut(f64) -> Result<(usize, usize), E>,
) -> Result<Scan, E> {
    let mut levels = Vec::new();
    let mut last_survived = 0.0;
    for j in scan_grid(step_ns, top_ns) {
        let (survived, trials) = level(j)?;
        levels.push(ScanLevel {
            impulse_ns: j,
            survived,
            trials,
        });
        if 2 * survived < trials {
            return Ok(Scan {
                last_survived,
                first_failed: Some(j),
                levels,
            });
        }
        last_survived = j;
    }
    Ok(Scan {
        last_survived,
        first_failed: None,
        levels,
    })
}

/// Runs up to `n` trials in order and stops as soon as the majority (survived ≥ n/2, the sweep's rule) is
/// decided either way; returns (survived, trials run). `trial(i)` runs trial i and says whether it survived.
pub fn decided_majority<E>(
    n: usize,
    mut trial: impl FnMut(usize) -> Result<bool, E>,
) -> Result<(usize, usize), E> {
    let need = n.div_ceil(2); // Survivals that make 2 s ≥ n.
    let (mut survived, mut run) = (0, 0);
    for i in 0..n {
        if survived >= need || (run - survived) > n - need {
            break;
        }
        survived += usize::from(trial(i)?);
        run += 1;
    }
    Ok((survived, run))
}

#[cfg(test)]
mod tests {
    use super::*;

    type Never = std::convert::Infallible;

    #[test]
    fn the_grid_ends_at_the_top_and_rejects_bad_steps() {
        assert_eq!(scan_grid(0.5, 2.0), vec![0.5, 1.0, 1.5, 2.0]);
        // 0.1 × 30 is 3.0000000000000004 in floating point; the top is still on the grid.
        assert_eq!(scan_grid(0.1, 3.0).len(), 30);
        assert_eq!(scan_grid(0.75, 2.0), vec![0.75, 1.5]);
        assert!(scan_grid(0.0, 2.0).is_empty());
        assert!(scan_grid(-1.0, 2.0).is_empty());
        assert!(scan_grid(3.0, 2.0).is_empty());
        assert!(scan_grid(f64::NAN, 2.0).is_empty());
    }

    /// A cell with a hole at [16, 18] and survival again above it: the scan reports the hole's lower edge,
    /// where a bisection on [0, 40] whose probe at 20 survives would report the upper edge of survival.
    #[test]
    fn the_scan_stops_at_the_lower_edge_of_the_first_hole() {
        let survives = |j: f64| !(16.0..=18.0).contains(&j) && j <= 23.0;
        let s = scan_first_fall(0.5, 40.0, |j| Ok::<_, Never>((usize::from(survives(j)), 1)))
            .expect("infallible");
        assert_eq!(s.last_survived, 15.5);
        assert_eq!(s.first_failed, Some(16.0));
        assert_eq!(s.levels.len(), 32);
        assert!(s.levels.iter().take(31).all(|l| l.survived == 1));
        // Negative control: the bisection, which assumes monotonicity, lands above the hole.
        let b =
            super::super::bisect::bisect_largest(0.0, 40.0, 0.25, |j| Ok::<_, Never>(survives(j)))
                .expect("infallible");
        assert!(b.max_survived > 20.0, "bisection {b:?}");
    }

    #[test]
    fn a_scan_without_a_fall_is_capped_and_an_early_fall_gives_zero() {
        let all = scan_first_fall(1.0, 3.0, |_| Ok::<_, Never>((5, 5))).expect("infallible");
        assert_eq!((all.last_survived, all.first_failed), (3.0, None));
        let none = scan_first_fall(1.0, 3.0, |_| Ok::<_, Never>((2, 5))).expect("infallible");
        assert_eq!((none.last_survived, none.first_failed), (0.0, Some(1.0)));
        // A tie of an even ensemble survives (the sweep's rule ≥ half).
        let tie = scan_first_fall(1.0, 2.0, |_| Ok::<_, Never>((1, 2))).expect("infallible");
        assert_eq!(tie.first_failed, None);
    }

    #[test]
    fn an_error_stops_the_scan() {
        let mut calls = 0;
        let r = scan_first_fall(1.0, 10.0, |j| {
            calls += 1;
            if j >= 3.0 { Err("fault") } else { Ok((1, 1)) }
        });
        assert_eq!(r, Err("fault"));
        assert_eq!(calls, 3);
    }

    /// The early stop runs only as many trials as decide the majority, and its verdict equals that of running
    /// all n (checked against every outcome pattern of up to 7 trials).
    #[test]
    fn the_majority_is_decided_early_and_equals_the_full_count() {
        for n in 1..=7usize {
            for mask in 0u32..(1 << n) {
                let outcome = |i: usize| mask & (1 << i) != 0;
                let full = (0..n).filter(|&i| outcome(i)).count();
                let (s, run) = decided_majority(n, |i| Ok::<_, Never>(outcome(i))).expect("ok");
                assert!(run <= n && s <= run, "n {n} mask {mask:b}");
                // The verdict of all n, and the scan's rule on the trials run (2 s ≥ trials) agrees with it.
                assert_eq!(2 * s >= n, 2 * full >= n, "n {n} mask {mask:b}");
                assert_eq!(2 * s >= run, 2 * full >= n, "n {n} mask {mask:b}");
                // Only as many as needed: the verdict was open before the last trial run.
                let before: usize = (0..run - 1).filter(|&i| outcome(i)).count();
                let need = n.div_ceil(2);
                assert!(
                    before < need && (run - 1 - before) <= n - need,
                    "n {n} mask {mask:b}: ran {run}, decided earlier"
                );
            }
        }
    }
}
