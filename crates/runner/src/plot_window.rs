//! The zoom window of the time-series plots (issue 19): where the lower panel of `com_height.png`,
//! `torques.png` and `estimation_*.png` looks, and why.
//!
//! The first rule that applies picks the window's centre:
//! 1. the scenario's `[output] zoom_window_s = [t0, t1]` (used as given, no centre);
//! 2. a fall: the summary's fall time (the run's end);
//! 3. the first push that starts inside the run;
//! 4. the first touchdown on an unknown obstacle (`[[obstacle]]`: the touchdown point inside a box's footprint);
//! 5. the largest excursion of the plotted signal from its median (per plot), from the first step on;
//! 6. the run's middle.
//!
//! Around the centre the window spans [`HALF_WIDTH_STEPS`] step periods either side, clipped to the run.

use std::fmt;

use crate::record::StepRecord;
use crate::scenario::BoxObstacle;

/// Step periods the zoom window spans either side of its event: 3 shows the steps before the event, the
/// event's own and the recovery's first steps (≈ 2 s at the paper's 0.33 s step).
pub const HALF_WIDTH_STEPS: f64 = 3.0;

/// Why the zoom window is where it is; each event carries its time `[s]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ZoomReason {
    /// The scenario's `[output] zoom_window_s`.
    Setting,
    /// The run ended in a fall at this time `[s]`.
    Fall(f64),
    /// The first push started at this time `[s]`.
    Push(f64),
    /// The first touchdown on an unknown obstacle ended its step at this time `[s]`.
    Obstacle(f64),
    /// The plotted signal is farthest from its median at this time `[s]`.
    Excursion(f64),
    /// The run's middle `[s]` (no event, a flat signal).
    Middle(f64),
}

impl ZoomReason {
    /// The event's time `[s]` (none for a window the scenario set).
    pub fn time_s(&self) -> Option<f64> {
        match *self {
            Self::Setting => None,
            Self::Fall(t)
            | Self::Push(t)
            | Self::Obstacle(t)
            | Self::Excursion(t)
            | Self::Middle(t) => Some(t),
        }
    }
}

impl fmt::Display for ZoomReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Setting => write!(f, "set by [output] zoom_window_s"),
            Self::Fall(t) => write!(f, "fall at {t:.2} s"),
            Self::Push(t) => write!(f, "push at {t:.2} s"),
            Self::Obstacle(t) => write!(f, "touchdown on the obstacle at {t:.2} s"),
            Self::Excursion(t) => write!(f, "largest excursion from the median at {t:.2} s"),
            Self::Middle(t) => write!(f, "middle of the run, {t:.2} s"),
        }
    }
}

/// A plot's zoom window `[t0_s, t1_s]` `[s]` and why it was chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoomWindow {
    /// Start `[s]`.
    pub t0_s: f64,
    /// End `[s]`, after `t0_s`.
    pub t1_s: f64,
    /// Why.
    pub reason: ZoomReason,
}

impl fmt::Display for ZoomWindow {
    /// The panel title: `zoom 1.39–3.37 s: push at 2.38 s`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "zoom {:.2}–{:.2} s: {}",
            self.t0_s, self.t1_s, self.reason
        )
    }
}

/// What the run-level rules (1–4) look at.
#[derive(Debug, Clone, Copy)]
pub struct RunEvents<'a> {
    /// Time of the first plotted row `[s]`.
    pub t_first_s: f64,
    /// Time of the last plotted row `[s]`.
    pub t_last_s: f64,
    /// The window the scenario set (`[output] zoom_window_s`) `[s]`.
    pub setting_s: Option<[f64; 2]>,
    /// The fall time when the run fell `[s]`.
    pub fall_s: Option<f64>,
    /// Push start times `[s]`, any order.
    pub push_times_s: &'a [f64],
    /// The end of the first step that touched down on an unknown obstacle `[s]` ([`first_obstacle_touchdown`]).
    pub obstacle_touchdown_s: Option<f64>,
    /// One step period `[s]` ([`step_period`]).
    pub step_period_s: f64,
    /// The first step's start `[s]` (the run's start without steps): rule 5 looks from here on, since the
    /// settling of the stand phase before it would otherwise be every run's largest excursion.
    pub walk_start_s: f64,
}

/// The zoom window of one plot: the run's event (rules 1–4), else the plotted signal's largest excursion
/// (`excursion_s`, rule 5, [`largest_excursion`]), else the run's middle.
pub fn choose(ev: &RunEvents<'_>, excursion_s: Option<f64>) -> ZoomWindow {
    if let Some([t0_s, t1_s]) = ev.setting_s {
        return ZoomWindow {
            t0_s,
            t1_s,
            reason: ZoomReason::Setting,
        };
    }
    let (lo, hi) = (ev.t_first_s, ev.t_last_s.max(ev.t_first_s));
    let inside = |t: f64| t.is_finite() && (lo..=hi).contains(&t);
    let push = ev
        .push_times_s
        .iter()
        .copied()
        .filter(|&t| inside(t))
        .reduce(f64::min);
    let reason = if let Some(t) = ev.fall_s.filter(|&t| t.is_finite()) {
        ZoomReason::Fall(t)
    } else if let Some(t) = push {
        ZoomReason::Push(t)
    } else if let Some(t) = ev.obstacle_touchdown_s.filter(|&t| inside(t)) {
        ZoomReason::Obstacle(t)
    } else if let Some(t) = excursion_s.filter(|&t| inside(t)) {
        ZoomReason::Excursion(t)
    } else {
        ZoomReason::Middle(0.5 * (lo + hi))
    };
    let centre = reason.time_s().unwrap_or(lo);
    let half = HALF_WIDTH_STEPS * ev.step_period_s.max(1e-3);
    let (t0_s, mut t1_s) = ((centre - half).max(lo), (centre + half).min(hi));
    if t1_s <= t0_s {
        // A run of one row: a window 1 ms wide keeps the axis valid.
        t1_s = t0_s + 1e-3;
    }
    ZoomWindow { t0_s, t1_s, reason }
}

/// One step period `[s]`: the median time between consecutive step starts, or `nominal_s` (the scenario's
/// `walking.step_time_s`) with fewer than two steps.
pub fn step_period(steps: &[StepRecord], nominal_s: f64) -> f64 {
    let mut gaps: Vec<f64> = steps
        .windows(2)
        .map(|w| w[1].t_start - w[0].t_start)
        .filter(|g| g.is_finite() && *g > 0.0)
        .collect();
    if gaps.is_empty() {
        return nominal_s;
    }
    gaps.sort_by(f64::total_cmp);
    gaps[gaps.len() / 2]
}

/// The end `[s]` of the first step whose touchdown point lies on the footprint of one of `obstacles`
/// (the box's rectangle turned by its yaw).
pub fn first_obstacle_touchdown(steps: &[StepRecord], obstacles: &[BoxObstacle]) -> Option<f64> {
    let on = |p: [f64; 2], o: &BoxObstacle| {
        let (dx, dy) = (p[0] - o.position_m[0], p[1] - o.position_m[1]);
        let (s, c) = o.yaw_rad.sin_cos();
        // The point in the box's own frame.
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        x.abs() <= 0.5 * o.size_m[0] && y.abs() <= 0.5 * o.size_m[1]
    };
    steps
        .iter()
        .find(|st| obstacles.iter().any(|o| on(st.p_world_touchdown, o)))
        .map(|st| st.t_end)
}

/// Excursions up to this size, in the plot's unit (`[m]`, `[rad]`, `[N·m]`), are round-off (the orientation
/// error of a ground-truth estimator), not an event: six orders below the zoom panel's 1 mm / 1 mrad floor,
/// they cannot be seen.
pub const NEGLIGIBLE_EXCURSION: f64 = 1e-9;

/// The time `[s]` at which a curve of the plot is farthest from its own median, looking at the samples from
/// `from_s` `[s]` on: for curve `k`, `max_i |curves[k][i] − median_k|`, the largest over the curves (one plot
/// shares one unit). Non-finite values are skipped; `None` when nothing is finite or no curve moves more than
/// [`NEGLIGIBLE_EXCURSION`].
pub fn largest_excursion(t_s: &[f64], curves: &[Vec<f64>], from_s: f64) -> Option<f64> {
    let k = t_s.partition_point(|&t| t < from_s);
    let t_s = &t_s[k..];
    let mut best: Option<(f64, f64)> = None;
    for c in curves {
        let c = c.get(k..).unwrap_or(&[]);
        let mut finite: Vec<f64> = c.iter().copied().filter(|v| v.is_finite()).collect();
        if finite.is_empty() {
            continue;
        }
        finite.sort_by(f64::total_cmp);
        let median = finite[finite.len() / 2];
        for (&t, &v) in t_s.iter().zip(c) {
            let d = (v - median).abs();
            if d.is_finite() && d > NEGLIGIBLE_EXCURSION && best.is_none_or(|(_, b)| d > b) {
                best = Some((t, d));
            }
        }
    }
    best.map(|(t, _)| t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::Side;

    /// A 20 s run at a 0.4 s step period: 3 periods either side are 1.2 s.
    fn events() -> RunEvents<'static> {
        RunEvents {
            t_first_s: 0.0,
            t_last_s: 20.0,
            setting_s: None,
            fall_s: None,
            push_times_s: &[],
            obstacle_touchdown_s: None,
            step_period_s: 0.4,
            walk_start_s: 0.3,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn with_no_event_and_a_flat_signal_the_window_is_the_middle() {
        let w = choose(&events(), None);
        assert_eq!(w.reason, ZoomReason::Middle(10.0));
        assert!(close(w.t0_s, 8.8) && close(w.t1_s, 11.2), "{w}");
    }

    #[test]
    fn an_excursion_beats_the_middle() {
        let w = choose(&events(), Some(4.0));
        assert_eq!(w.reason, ZoomReason::Excursion(4.0));
        assert!(close(w.t0_s, 2.8) && close(w.t1_s, 5.2), "{w}");
    }

    #[test]
    fn an_obstacle_touchdown_beats_an_excursion() {
        let ev = RunEvents {
            obstacle_touchdown_s: Some(6.0),
            ..events()
        };
        assert_eq!(choose(&ev, Some(4.0)).reason, ZoomReason::Obstacle(6.0));
    }

    /// The first push inside the run, whatever the order of the list; a push the run never reached (after a
    /// fall ended it) does not count.
    #[test]
    fn the_first_push_beats_an_obstacle() {
        let ev = RunEvents {
            obstacle_touchdown_s: Some(6.0),
            push_times_s: &[25.0, 9.0, 7.5],
            ..events()
        };
        let w = choose(&ev, Some(4.0));
        assert_eq!(w.reason, ZoomReason::Push(7.5));
        assert!(close(w.t0_s, 6.3) && close(w.t1_s, 8.7), "{w}");
        let late = RunEvents {
            push_times_s: &[25.0],
            ..events()
        };
        assert_eq!(choose(&late, None).reason, ZoomReason::Middle(10.0));
    }

    /// A fall beats a push; its window is clipped at the run's end (there is no data after the fall).
    #[test]
    fn a_fall_beats_a_push_and_the_window_is_clipped_to_the_run() {
        let ev = RunEvents {
            t_last_s: 12.0,
            fall_s: Some(12.0),
            push_times_s: &[7.5],
            obstacle_touchdown_s: Some(6.0),
            ..events()
        };
        let w = choose(&ev, Some(4.0));
        assert_eq!(w.reason, ZoomReason::Fall(12.0));
        assert!(close(w.t0_s, 10.8) && close(w.t1_s, 12.0), "{w}");
        let early = choose(
            &RunEvents {
                push_times_s: &[0.5],
                ..events()
            },
            None,
        );
        assert!(close(early.t0_s, 0.0) && close(early.t1_s, 1.7), "{early}");
    }

    #[test]
    fn the_setting_beats_everything_and_is_used_as_given() {
        let ev = RunEvents {
            setting_s: Some([3.0, 3.5]),
            fall_s: Some(12.0),
            push_times_s: &[7.5],
            ..events()
        };
        let w = choose(&ev, Some(4.0));
        assert_eq!(
            w,
            ZoomWindow {
                t0_s: 3.0,
                t1_s: 3.5,
                reason: ZoomReason::Setting
            }
        );
        assert_eq!(
            w.to_string(),
            "zoom 3.00–3.50 s: set by [output] zoom_window_s"
        );
    }

    #[test]
    fn the_title_names_the_event() {
        let ev = RunEvents {
            push_times_s: &[2.38],
            ..events()
        };
        assert_eq!(
            choose(&ev, None).to_string(),
            "zoom 1.18–3.58 s: push at 2.38 s"
        );
    }

    fn step(t_start: f64, t_end: f64, at: [f64; 2]) -> StepRecord {
        StepRecord {
            swing: Side::Left,
            t_start,
            t_end,
            p_world_touchdown: at,
            p_world_target: at,
            p_world_planned: at,
            heading_rad: 0.0,
            in_free_space: None,
            clearance_m: None,
        }
    }

    /// A box 1 m long (x) and 0.2 m wide (y), turned 90° about the vertical: it covers |x − 2| ≤ 0.1,
    /// |y| ≤ 0.5. A point at (2.3, 0) lies on the unturned box but not on the turned one (negative control of
    /// the yaw); (2.0, 0.4) lies on the turned one only.
    #[test]
    fn an_obstacle_touchdown_is_a_touchdown_inside_the_turned_footprint() {
        let boxed = |yaw_rad: f64| BoxObstacle {
            position_m: [2.0, 0.0],
            size_m: [1.0, 0.2, 0.08],
            yaw_rad,
        };
        let steps = [
            step(0.0, 0.3, [1.0, 0.0]),
            step(0.4, 0.7, [2.3, 0.0]),
            step(0.8, 1.1, [2.0, 0.4]),
        ];
        assert_eq!(first_obstacle_touchdown(&steps, &[boxed(0.0)]), Some(0.7));
        let turned = boxed(std::f64::consts::FRAC_PI_2);
        assert_eq!(
            first_obstacle_touchdown(&steps, std::slice::from_ref(&turned)),
            Some(1.1)
        );
        assert_eq!(first_obstacle_touchdown(&steps[..2], &[turned]), None);
        assert_eq!(first_obstacle_touchdown(&steps, &[]), None);
    }

    /// The median gap ignores one long pause (the double support of a recovery) that a mean would count.
    #[test]
    fn the_step_period_is_the_median_gap_between_step_starts() {
        let steps = [
            step(0.3, 0.6, [0.0; 2]),
            step(0.7, 1.0, [0.0; 2]),
            step(1.1, 1.4, [0.0; 2]),
            step(3.1, 3.4, [0.0; 2]),
        ];
        assert!(close(step_period(&steps, 0.33), 0.4));
        assert!(close(step_period(&steps[..1], 0.33), 0.33));
    }

    /// The curve farther from its own median wins, wherever its median sits: curve 0 has a large offset but
    /// a small bump, curve 1 a large spike. Samples before `from_s` (the stand phase) do not count.
    #[test]
    fn the_largest_excursion_is_measured_from_each_curves_median() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let mut a = vec![100.0; 10];
        a[2] = 101.0;
        let mut b = vec![0.0; 10];
        b[7] = -5.0;
        b[8] = f64::NAN;
        assert_eq!(
            largest_excursion(&t, &[a.clone(), b.clone()], 0.0),
            Some(7.0)
        );
        assert_eq!(largest_excursion(&t, &[a.clone()], 0.0), Some(2.0));
        assert_eq!(largest_excursion(&t, &[vec![3.0; 10]], 0.0), None);
        assert_eq!(largest_excursion(&t, &[vec![f64::NAN; 10]], 0.0), None);
        // Round-off of 1e-12 is no event; 1e-6 (a micrometre, visible in a zoom on it) is.
        let mut tiny = vec![0.0; 10];
        tiny[4] = 1e-12;
        assert_eq!(largest_excursion(&t, &[tiny.clone()], 0.0), None);
        tiny[5] = 1e-6;
        assert_eq!(largest_excursion(&t, &[tiny], 0.0), Some(5.0));
        // From t = 3 s on, curve 0's bump at 2 s is out of sight; from 8 s on, so is curve 1's spike.
        assert_eq!(largest_excursion(&t, &[a.clone()], 3.0), None);
        assert_eq!(largest_excursion(&t, &[a, b], 8.0), None);
    }
}
