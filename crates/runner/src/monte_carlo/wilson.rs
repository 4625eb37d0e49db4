//! The Wilson score interval of a success rate.

/// The normal quantile of a two-sided 95 % interval, Φ⁻¹(0.975).
pub const Z95: f64 = 1.959964;

/// Wilson score interval of `k` successes in `n` trials at quantile `z`:
/// centre `(p̂ + z²/2n) / (1 + z²/n)`, half-width `z / (1 + z²/n) · √(p̂(1 − p̂)/n + z²/4n²)`, `p̂ = k/n`;
/// at k = 0 the lower end is 0 and at k = n the upper end 1 exactly (the formula gives them up to rounding).
/// No trials: `[0, 1]`.
pub fn wilson(k: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let d = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / d;
    let half = z / d * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    [lo, hi]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 190 of 200 worked by hand: p̂ = 0.95, z²/n = 0.0192073, centre = 0.9596036 / 1.0192073 = 0.941520,
    /// half-width = 1.923028 · √(0.0002375 + 0.0000240) = 0.031098 → [0.910422, 0.972618] (6 digits, so 1e-6).
    #[test]
    fn matches_the_hand_computed_interval() {
        let [lo, hi] = wilson(190, 200, Z95);
        assert!(
            (lo - 0.910422).abs() < 1e-6 && (hi - 0.972618).abs() < 1e-6,
            "[{lo}, {hi}]"
        );
    }

    /// At k = 0 the interval is [0, z²/(n + z²)], at k = n it is [n/(n + z²), 1] (p̂(1 − p̂) = 0 makes the
    /// half-width z²/2n/d, equal to the centre's distance from the edge).
    #[test]
    fn edge_cases_have_their_closed_forms() {
        let z2 = Z95 * Z95;
        let [lo, hi] = wilson(0, 20, Z95);
        assert_eq!(lo, 0.0);
        assert!((hi - z2 / (20.0 + z2)).abs() < 1e-12, "{hi}");
        let [lo, hi] = wilson(20, 20, Z95);
        assert_eq!(hi, 1.0);
        assert!((lo - 20.0 / (20.0 + z2)).abs() < 1e-12, "{lo}");
        assert_eq!(wilson(0, 0, Z95), [0.0, 1.0]);
    }
}
