//! Height metrics of a closed-loop run, for comparing the CoM-height controllers: com-mid's chattering
//! measure (docs/com-mid.md) and the CoM-height tracking error of the whole-body task.

use serde::{Deserialize, Serialize};

use biped_core::Support;

use crate::record::TickRow;

/// Height metrics over the single-support ticks of a run from a start time on.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HeightMetrics {
    /// Total variation of the commanded z̈ per second of stance, Σ|z̈_k − z̈_(k−1)| / time, within stance
    /// phases (stance switches excluded) [m/s³].
    pub chattering_m_s3: f64,
    /// Root mean square of the CoM-height task error (desired − measured) `[m]`.
    pub height_rms_error_m: f64,
    /// Largest absolute CoM-height task error `[m]`.
    pub height_max_error_m: f64,
    /// Single-support time the metrics cover `[s]`.
    pub stance_time_s: f64,
}

/// Metrics over the single-support rows with t ≥ `from_t` `[s]`. Consecutive rows belong to the same stance
/// phase when they have the same support and are one tick apart (≤ 1.5 tick of the median spacing).
pub fn height_metrics(rows: &[TickRow], from_t: f64) -> HeightMetrics {
    let start = rows.partition_point(|r| r.t < from_t);
    let rows = &rows[start..];
    let single = |r: &TickRow| matches!(r.support, Support::Left | Support::Right);
    let dt = rows
        .windows(2)
        .map(|w| w[1].t - w[0].t)
        .find(|d| *d > 0.0)
        .unwrap_or(1e-3);
    let (mut tv, mut time) = (0.0, 0.0);
    for w in rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if single(a) && a.support == b.support && b.t - a.t <= 1.5 * dt {
            tv += (b.zddot_des - a.zddot_des).abs();
            time += b.t - a.t;
        }
    }
    let errs: Vec<f64> = rows
        .iter()
        .filter(|r| single(r))
        .map(|r| r.task_err[0])
        .collect();
    let n = errs.len().max(1) as f64;
    HeightMetrics {
        chattering_m_s3: if time > 0.0 { tv / time } else { 0.0 },
        height_rms_error_m: (errs.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        height_max_error_m: errs.iter().fold(0.0, |m, e| m.max(e.abs())),
        stance_time_s: errs.len() as f64 * dt,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of two stance phases (left then right), 1 ms apart, with commanded z̈ `zdd(t)` and a height error
    /// `err(t)`.
    fn rows(zdd: impl Fn(f64) -> f64, err: impl Fn(f64) -> f64) -> Vec<TickRow> {
        (0..1000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                TickRow {
                    t,
                    zddot_des: zdd(t),
                    support: if k < 500 {
                        Support::Left
                    } else {
                        Support::Right
                    },
                    task_err: [err(t), 0.0, 0.0, 0.0, 0.0, 0.0],
                    ..TickRow::default()
                }
            })
            .collect()
    }

    #[test]
    fn constant_command_does_not_chatter_and_the_switch_is_excluded() {
        // z̈ = 0 in the first stance, 5 m/s² in the second: the jump sits at the stance switch and is not counted.
        let m = height_metrics(&rows(|t| if t < 0.5 { 0.0 } else { 5.0 }, |_| 0.01), 0.0);
        assert_eq!(m.chattering_m_s3, 0.0, "{m:?}");
        assert!((m.height_rms_error_m - 0.01).abs() < 1e-12, "{m:?}");
        assert!((m.height_max_error_m - 0.01).abs() < 1e-12, "{m:?}");
        // 1000 single-support rows of 1 ms.
        assert!((m.stance_time_s - 1.0).abs() < 1e-9, "{m:?}");
    }

    #[test]
    fn square_wave_chattering_is_its_jumps_per_second() {
        // z̈ flips between ±a every 10 ms: each flip adds 2a of variation; 49 flips per 0.5 s stance (the flip at
        // 0.5 s is the stance switch) — independent route: count the flips.
        let a = 1.2;
        let zdd = |t: f64| {
            if ((t * 1000.0).round() as i64 / 10) % 2 == 0 {
                a
            } else {
                -a
            }
        };
        let m = height_metrics(&rows(zdd, |t| if t < 0.5 { 0.02 } else { -0.02 }), 0.0);
        let flips = (1..1000)
            .filter(|&k| k != 500 && zdd(k as f64 * 1e-3) != zdd((k - 1) as f64 * 1e-3))
            .count() as f64;
        let time = 998.0 * 1e-3;
        let want = flips * 2.0 * a / time;
        assert!(
            (m.chattering_m_s3 - want).abs() < 1e-6 * want,
            "chattering {} expected {want}",
            m.chattering_m_s3
        );
        assert!((m.height_rms_error_m - 0.02).abs() < 1e-12, "{m:?}");
    }

    #[test]
    fn rows_before_the_start_time_and_double_support_are_ignored() {
        let mut r = rows(|_| 0.0, |_| 0.0);
        for row in r.iter_mut().take(100) {
            row.support = Support::Double;
            row.task_err[0] = 1.0;
        }
        r[300].task_err[0] = 0.5;
        let m = height_metrics(&r, 0.4);
        assert_eq!(m.height_max_error_m, 0.0, "row 300 is before 0.4 s: {m:?}");
        let m = height_metrics(&r, 0.0);
        assert_eq!(m.height_max_error_m, 0.5, "double support ignored: {m:?}");
    }
}
