//! [`TickStats`]: what the summary reads of the per-tick rows, accumulated tick by tick in constant memory
//! (plus one entry per step), so that a run of any length is summarized without keeping its rows.
//!
//! Every number is computed with the same operations in the same order as a pass over the whole log would
//! (sums start from the neutral element of `f64`'s `Sum`, −0.0), so that the summary of a streamed run is the
//! summary of the same run with its rows kept, to the bit.

use std::collections::VecDeque;

use biped_core::Side;

use super::{StepRecord, TickRow};

/// How much of the end of the log [`TickStats`] keeps `[s]`: the summary averages the CoM over the last
/// second, and looks up the state just after each touchdown (5 ms after it); 1.5 s covers both with room for
/// a run whose reported end lies a few ticks after its last row.
const RECENT_S: f64 = 1.5;

/// Every how many rows the CoM path length is sampled (0.1 s at 1 kHz, see `Summary::com_path_length_m`).
pub const PATH_SAMPLE_EVERY: usize = 100;

/// Delay of the lateral state read after a touchdown for the push recovery `[s]` (see
/// [`crate::summary::recovery_time`]).
pub const TOUCHDOWN_STATE_DELAY_S: f64 = 0.005;

/// The signals of a recent row that the end-of-run and touchdown figures need.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Recent {
    t: f64,
    p_xy: [f64; 2],
    yaw: f64,
    y_rel: f64,
    vy: f64,
}

/// The lateral state just after a touchdown: what the push recovery compares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TouchdownState {
    /// Touchdown time `[s]`.
    pub t_end: f64,
    /// The foot that landed (the new stance foot).
    pub stance: Side,
    /// y − y_CoP of the first row [`TOUCHDOWN_STATE_DELAY_S`] or more after the touchdown `[m]`.
    pub y_rel: f64,
    /// Lateral CoM velocity of that row `[m/s]`.
    pub vy: f64,
}

/// Running statistics of every tick of a run (the summary's inputs from the log).
#[derive(Debug, Clone, PartialEq)]
pub struct TickStats {
    rows: usize,
    first_com: Option<[f64; 3]>,
    last_com: Option<[f64; 3]>,
    recent: VecDeque<Recent>,
    path_length_m: f64,
    path_sample: Option<[f64; 2]>,
    last_yaw: Option<f64>,
    heading_change_rad: f64,
    drift_last_rad: Option<f64>,
    drift_max_abs_rad: f64,
    drift_sum_abs_rad: f64,
    /// |yaw − planned heading| at each touchdown seen so far, step order.
    td_heading_rad: Vec<f64>,
    /// Steps whose touchdown heading is resolved.
    td_heading_done: usize,
    /// The lateral state after each touchdown seen so far, step order.
    td_states: Vec<TouchdownState>,
    controller_us_sum: f64,
    plant_us_sum: f64,
    max_tick_us: f64,
}

/// The neutral element of `f64`'s `Sum` (−0.0), so that a running sum equals `iter().sum()`.
fn sum_start() -> f64 {
    std::iter::empty::<f64>().sum()
}

/// Wraps an angle to (−π, π] `[rad]`.
pub(crate) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a - t * (a / t).round();
    if w <= -std::f64::consts::PI { w + t } else { w }
}

impl Default for TickStats {
    fn default() -> Self {
        Self::new()
    }
}

impl TickStats {
    /// No rows yet.
    pub fn new() -> Self {
        Self::with_step_capacity(0)
    }

    /// No rows yet, with room for the touchdowns of `steps` steps (so that a run allocates nothing per step).
    pub fn with_step_capacity(steps: usize) -> Self {
        Self {
            rows: 0,
            first_com: None,
            last_com: None,
            recent: VecDeque::with_capacity(1600),
            path_length_m: sum_start(),
            path_sample: None,
            last_yaw: None,
            heading_change_rad: 0.0,
            drift_last_rad: None,
            drift_max_abs_rad: 0.0,
            drift_sum_abs_rad: sum_start(),
            td_heading_rad: Vec::with_capacity(steps),
            td_heading_done: 0,
            td_states: Vec::with_capacity(steps),
            controller_us_sum: sum_start(),
            plant_us_sum: sum_start(),
            max_tick_us: 0.0,
        }
    }

    /// The statistics of a whole log at once (rows in time order, the run's steps).
    pub fn of_rows(rows: &[TickRow], steps: &[StepRecord]) -> Self {
        let mut s = Self::new();
        for r in rows {
            s.push(r, steps);
        }
        s
    }

    /// Adds the next row (rows come in time order). `steps` are the steps recorded so far (a prefix of the
    /// run's steps, time order): the touchdown figures of those whose first row at or after the touchdown is
    /// known are taken.
    pub fn push(&mut self, r: &TickRow, steps: &[StepRecord]) {
        let k = self.rows;
        self.rows += 1;
        let com = r.p_world_com;
        if self.first_com.is_none() {
            self.first_com = Some(com);
        }
        self.last_com = Some(com);
        if k.is_multiple_of(PATH_SAMPLE_EVERY) {
            let p = [com[0], com[1]];
            if let Some(q) = self.path_sample {
                self.path_length_m += (p[0] - q[0]).hypot(p[1] - q[1]);
            }
            self.path_sample = Some(p);
        }
        let yaw = r.rpy_torso[2];
        if let Some(prev) = self.last_yaw {
            self.heading_change_rad += wrap(yaw - prev);
        }
        self.last_yaw = Some(yaw);
        let drift = wrap(yaw - r.heading_plan);
        self.drift_last_rad = Some(drift);
        self.drift_max_abs_rad = self.drift_max_abs_rad.max(drift.abs());
        self.drift_sum_abs_rad += drift.abs();
        self.controller_us_sum += r.controller_us;
        self.plant_us_sum += r.plant_us;
        self.max_tick_us = self.max_tick_us.max(r.controller_us + r.plant_us);
        self.recent.push_back(Recent {
            t: r.t,
            p_xy: [com[0], com[1]],
            yaw,
            y_rel: r.y_rel,
            vy: r.v_world_com[1],
        });
        while self.recent.front().is_some_and(|f| f.t < r.t - RECENT_S) {
            self.recent.pop_front();
        }
        self.resolve_touchdowns(steps);
    }

    /// The first recent row at or after `t`, if the log has reached it.
    fn first_at_or_after(&self, t: f64) -> Option<&Recent> {
        let k = self.recent.partition_point(|x| x.t < t);
        self.recent.get(k)
    }

    fn resolve_touchdowns(&mut self, steps: &[StepRecord]) {
        while let Some(s) = steps.get(self.td_heading_done) {
            let Some(x) = self.first_at_or_after(s.t_end) else {
                break;
            };
            let e = wrap(x.yaw - s.heading_rad).abs();
            self.td_heading_rad.push(e);
            self.td_heading_done += 1;
        }
        while let Some(s) = steps.get(self.td_states.len()) {
            let Some(x) = self.first_at_or_after(s.t_end + TOUCHDOWN_STATE_DELAY_S) else {
                break;
            };
            let state = TouchdownState {
                t_end: s.t_end,
                stance: s.swing,
                y_rel: x.y_rel,
                vy: x.vy,
            };
            self.td_states.push(state);
        }
    }

    /// Rows seen.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// CoM of the first row `[m]` (zeros without rows).
    pub fn first_com(&self) -> [f64; 3] {
        self.first_com.unwrap_or([0.0; 3])
    }

    /// CoM of the last row `[m]` (the first's without rows).
    pub fn last_com(&self) -> [f64; 3] {
        self.last_com.unwrap_or_else(|| self.first_com())
    }

    /// Mean horizontal CoM of the rows with t ≥ `from_t` `[m]`, and how many there are (the summary's
    /// "last second"; `from_t` must lie within the last 1.5 s of the log).
    pub fn mean_com_xy_from(&self, from_t: f64) -> ([f64; 2], usize) {
        let k = self.recent.partition_point(|x| x.t < from_t);
        let n = self.recent.len() - k;
        let mut end = [0.0; 2];
        for x in self.recent.iter().skip(k) {
            end[0] += x.p_xy[0] / n as f64;
            end[1] += x.p_xy[1] / n as f64;
        }
        (end, n)
    }

    /// Length of the horizontal CoM path sampled every [`PATH_SAMPLE_EVERY`] rows and at the last row `[m]`.
    pub fn com_path_length_m(&self) -> f64 {
        match (self.path_sample, self.last_com) {
            (Some(q), Some(p)) => self.path_length_m + (p[0] - q[0]).hypot(p[1] - q[1]),
            _ => self.path_length_m,
        }
    }

    /// Unwrapped change of the true torso yaw from the first to the last row `[rad]`.
    pub fn heading_change_rad(&self) -> f64 {
        self.heading_change_rad
    }

    /// Torso yaw − planned heading: at the last row, its largest and its mean magnitude `[rad]`.
    pub fn heading_drift_rad(&self) -> (f64, f64, f64) {
        (
            self.drift_last_rad.unwrap_or(0.0),
            self.drift_max_abs_rad,
            self.drift_sum_abs_rad / self.rows.max(1) as f64,
        )
    }

    /// |torso yaw − the step's planned heading| at each touchdown the log reached, step order `[rad]`.
    pub fn touchdown_heading_errors_rad(&self) -> &[f64] {
        &self.td_heading_rad
    }

    /// The lateral state after each touchdown the log reached, step order.
    pub fn touchdown_states(&self) -> &[TouchdownState] {
        &self.td_states
    }

    /// Mean wall time of the controller part and of the plant step, largest tick `[µs]`.
    pub fn tick_times_us(&self) -> (f64, f64, f64) {
        let n = self.rows.max(1) as f64;
        (
            self.controller_us_sum / n,
            self.plant_us_sum / n,
            self.max_tick_us,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::Side;

    /// Rows with irregular signals (a fixed-seed LCG), yaw crossing ±π, timing noise.
    fn rows(n: usize) -> Vec<TickRow> {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|k| TickRow {
                t: k as f64 * 1e-3,
                p_world_com: [1e-3 * k as f64 + 0.01 * next(), 0.03 * next(), 0.78],
                v_world_com: [0.0, next() - 0.5, 0.0],
                y_rel: 0.05 * (next() - 0.5),
                rpy_torso: [0.0, 0.0, std::f64::consts::PI * (2.0 * next() - 1.0)],
                heading_plan: 0.3 * next(),
                controller_us: 30.0 * next(),
                plant_us: 100.0 * next(),
                ..TickRow::default()
            })
            .collect()
    }

    fn steps(t_ends: &[f64]) -> Vec<StepRecord> {
        t_ends
            .iter()
            .enumerate()
            .map(|(i, &t)| StepRecord {
                swing: if i % 2 == 0 { Side::Left } else { Side::Right },
                t_start: t - 0.3,
                t_end: t,
                p_world_touchdown: [0.0; 2],
                p_world_target: [0.0; 2],
                p_world_planned: [0.0; 2],
                heading_rad: 0.1 * i as f64,
                in_free_space: None,
                clearance_m: None,
            })
            .collect()
    }

    /// The running statistics equal, to the bit, the whole-log formulas of the summary before issue 21
    /// (copied here from `summary::summarize` at 0da3c92), for logs shorter and longer than the kept tail, a
    /// single row and none; with steps given all at once and steps arriving as the run goes (each appended
    /// at its touchdown tick, as the loop does), and a step the log never reaches.
    #[test]
    fn running_statistics_equal_the_whole_log_formulas_to_the_bit() {
        for n in [0usize, 1, 150, 2500, 7000] {
            let rows = rows(n);
            let t_end = n as f64 * 1e-3;
            let st = steps(&[0.3, 0.6331, 0.9, 1.2, 2.0004, 5.5, t_end + 1.0]);
            let sim_time_s = rows.last().map_or(0.0, |r| r.t) + 1e-3;
            // The formulas before issue 21.
            let first = rows.first().map_or([0.0; 3], |r| r.p_world_com);
            let tail_start = rows.partition_point(|r| r.t < sim_time_s - 1.0);
            let tail = &rows[tail_start.min(rows.len())..];
            let mut end = [0.0; 2];
            for r in tail {
                end[0] += r.p_world_com[0] / tail.len() as f64;
                end[1] += r.p_world_com[1] / tail.len() as f64;
            }
            let last = rows.last().map_or(first, |r| r.p_world_com);
            let path: f64 = rows
                .iter()
                .step_by(100)
                .chain(rows.last())
                .collect::<Vec<_>>()
                .windows(2)
                .map(|w| {
                    (w[1].p_world_com[0] - w[0].p_world_com[0])
                        .hypot(w[1].p_world_com[1] - w[0].p_world_com[1])
                })
                .sum();
            let mut turn = 0.0;
            for w in rows.windows(2) {
                turn += wrap(w[1].rpy_torso[2] - w[0].rpy_torso[2]);
            }
            let drift: Vec<f64> = rows
                .iter()
                .map(|r| wrap(r.rpy_torso[2] - r.heading_plan))
                .collect();
            let drift_stats = (
                drift.last().copied().unwrap_or(0.0),
                drift.iter().map(|d| d.abs()).fold(0.0, f64::max),
                drift.iter().map(|d| d.abs()).sum::<f64>() / drift.len().max(1) as f64,
            );
            let td: Vec<f64> = st
                .iter()
                .filter_map(|s| {
                    let k = rows.partition_point(|r| r.t < s.t_end);
                    rows.get(k)
                        .map(|r| wrap(r.rpy_torso[2] - s.heading_rad).abs())
                })
                .collect();
            let states: Vec<(f64, f64)> = st
                .iter()
                .filter_map(|s| {
                    let k = rows.partition_point(|r| r.t < s.t_end + 0.005);
                    rows.get(k).map(|r| (r.y_rel, r.v_world_com[1]))
                })
                .collect();
            let nn = rows.len().max(1) as f64;
            let times = (
                rows.iter().map(|r| r.controller_us).sum::<f64>() / nn,
                rows.iter().map(|r| r.plant_us).sum::<f64>() / nn,
                rows.iter()
                    .map(|r| r.controller_us + r.plant_us)
                    .fold(0.0, f64::max),
            );
            // Steps all known from the start, and steps appended at their touchdown tick.
            let at_once = TickStats::of_rows(&rows, &st);
            let mut as_we_go = TickStats::new();
            for r in &rows {
                let known = st.partition_point(|s| s.t_end <= r.t);
                as_we_go.push(r, &st[..known]);
            }
            for (how, s) in [("at once", &at_once), ("as the run goes", &as_we_go)] {
                let bits = |v: f64| v.to_bits();
                let (mean, count) = s.mean_com_xy_from(sim_time_s - 1.0);
                assert_eq!(count, tail.len(), "{n} {how}");
                assert_eq!(mean.map(bits), end.map(bits), "{n} {how}");
                assert_eq!(s.first_com().map(bits), first.map(bits), "{n} {how}");
                assert_eq!(s.last_com().map(bits), last.map(bits), "{n} {how}");
                assert_eq!(bits(s.com_path_length_m()), bits(path), "{n} {how}");
                assert_eq!(bits(s.heading_change_rad()), bits(turn), "{n} {how}");
                let d = s.heading_drift_rad();
                assert_eq!(
                    [d.0, d.1, d.2].map(bits),
                    [drift_stats.0, drift_stats.1, drift_stats.2].map(bits),
                    "{n} {how}"
                );
                assert_eq!(s.touchdown_heading_errors_rad(), td.as_slice(), "{n} {how}");
                let got: Vec<(f64, f64)> = s
                    .touchdown_states()
                    .iter()
                    .map(|x| (x.y_rel, x.vy))
                    .collect();
                assert_eq!(got, states, "{n} {how}");
                let tt = s.tick_times_us();
                assert_eq!(
                    [tt.0, tt.1, tt.2].map(bits),
                    [times.0, times.1, times.2].map(bits),
                    "{n} {how}"
                );
                assert_eq!(s.rows(), n);
            }
            if n == 7000 {
                assert_eq!(td.len(), 6, "the step after the log is not reached");
                assert!(tail.len() > 900, "the tail is a second of rows");
            }
        }
    }
}
