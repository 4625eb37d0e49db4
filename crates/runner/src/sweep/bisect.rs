//! Bisection for the largest value a trial survives, assuming survival is monotone (what survives at x
//! survives below x). The assumption is not checked by the closed loop; the result is "the largest value
//! found to survive with a failure within `tol` above it", which is what the sweep reports.

/// Result of [`bisect_largest`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bisection {
    /// Largest value that survived (or the lower bound, assumed to survive, if nothing above it did).
    pub max_survived: f64,
    /// Smallest value that failed; `None` if the upper bound survived (the result is capped).
    pub min_failed: Option<f64>,
    /// Trials run.
    pub trials: usize,
}

/// Largest x in [lo, hi] with `survives(x)`, to within `tol`: `survives(hi)` first (true → capped at hi), then
/// bisection of [lo, hi] keeping lo survived and hi failed until hi − lo ≤ tol. `lo` is assumed to survive and
/// never tried. At most 1 + ⌈log₂((hi − lo)/tol)⌉ trials. An error of a trial stops the search and is returned.
pub fn bisect_largest<E>(
    lo: f64,
    hi: f64,
    tol: f64,
    mut survives: impl FnMut(f64) -> Result<bool, E>,
) -> Result<Bisection, E> {
    let mut trials = 1;
    if survives(hi)? {
        return Ok(Bisection {
            max_survived: hi,
            min_failed: None,
            trials,
        });
    }
    let (mut lo, mut hi) = (lo, hi);
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        trials += 1;
        if survives(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Bisection {
        max_survived: lo,
        min_failed: Some(hi),
        trials,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    type Never = std::convert::Infallible;

    /// For step thresholds x* across (lo, hi) and several tolerances: the result brackets x* within tol and
    /// the trial count obeys the logarithmic bound.
    #[test]
    fn brackets_a_threshold_within_tolerance() {
        let (lo, hi) = (0.0, 40.0);
        for tol in [0.01, 0.25, 1.0, 3.0] {
            for i in 1..200 {
                let x_star = lo + (hi - lo) * f64::from(i) / 200.0 + 1e-3;
                let b =
                    bisect_largest::<Never>(lo, hi, tol, |x| Ok(x <= x_star)).expect("infallible");
                let failed = b.min_failed.expect("hi fails");
                assert!(
                    b.max_survived <= x_star && x_star < failed,
                    "{} <= {x_star} < {failed}",
                    b.max_survived
                );
                assert!(
                    failed - b.max_survived <= tol,
                    "gap {} > tol {tol}",
                    failed - b.max_survived
                );
                let bound = 1 + ((hi - lo) / tol).log2().ceil() as usize;
                assert!(b.trials <= bound, "{} trials > {bound}", b.trials);
            }
        }
    }

    #[test]
    fn surviving_upper_bound_is_capped_after_one_trial() {
        let b = bisect_largest::<Never>(0.0, 10.0, 0.1, |_| Ok(true)).expect("infallible");
        assert_eq!(
            b,
            Bisection {
                max_survived: 10.0,
                min_failed: None,
                trials: 1
            }
        );
    }

    #[test]
    fn nothing_above_the_lower_bound_survives() {
        let b = bisect_largest::<Never>(0.0, 10.0, 0.5, |x| Ok(x <= 0.0)).expect("infallible");
        assert_eq!(b.max_survived, 0.0, "{b:?}");
        assert!(b.min_failed.is_some_and(|f| f <= 0.5), "{b:?}");
    }

    #[test]
    fn a_trial_error_stops_the_search() {
        let mut calls = 0;
        let r = bisect_largest(0.0, 10.0, 0.1, |x| {
            calls += 1;
            if x < 6.0 { Err("boom") } else { Ok(false) }
        });
        assert_eq!(r, Err("boom"));
        assert_eq!(calls, 2, "hi, then the first midpoint");
    }
}
