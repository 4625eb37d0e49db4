//! The obstacle sweep: the tallest unknown box the robot steps onto without falling, at several positions of
//! its near edge. Every obstacle of the base scenario is given the same height h, for h on a list (step,
//! 2·step, …, max), and moved forward along the start heading by `k · span / n` (k = 0 … n − 1; the span
//! defaults to the scenario's step length, so the positions cover every phase of the gait relative to the
//! edge); all (position, height) runs go in parallel. A run passes when it does not fall and the last
//! touchdown of each foot lies on a box's top (inside its footprint): the robot ends on the box. Per position
//! the result is the tallest height such that it and every lower one on the list passed (the list is kept,
//! so a non-monotone outcome is visible); the worst position is the one with the lowest such height.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::error::SweepError;
use super::push::sweep_base;
use crate::closed_loop::ClosedLoop;
use crate::error::RunError;
use com_mid::ControllerKind;

use crate::scenario::{BoxObstacle, Scenario};
use biped_core::Side;

/// Settings of the obstacle-height sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSweepSettings {
    /// Spacing of the heights tried `[m]`, in [0.001, 0.1].
    pub step_m: f64,
    /// Tallest height tried `[m]`, in [step_m, 0.5].
    pub max_height_m: f64,
    /// Near-edge positions tried, in [1, 50]; 1: the scenario's geometry only.
    pub positions: usize,
    /// Span of the positions along the start heading `[m]`, in (0, 2]; `None`: the scenario's step length.
    pub span_m: Option<f64>,
}

impl Default for ObstacleSweepSettings {
    fn default() -> Self {
        Self {
            step_m: 0.01,
            max_height_m: 0.16,
            positions: 1,
            span_m: None,
        }
    }
}

impl ObstacleSweepSettings {
    /// Checks the ranges; the error names the field.
    pub fn validate(&self) -> Result<(), SweepError> {
        let bad = |field, value, reason| {
            Err(SweepError::Invalid {
                field,
                value,
                reason,
            })
        };
        if !(self.step_m.is_finite() && (0.001..=0.1).contains(&self.step_m)) {
            return bad("step_m", self.step_m, "must be in [0.001, 0.1] m");
        }
        if !(self.max_height_m.is_finite()
            && self.max_height_m >= self.step_m
            && self.max_height_m <= 0.5)
        {
            return bad(
                "max_height_m",
                self.max_height_m,
                "must be in [step_m, 0.5] m",
            );
        }
        if !(1..=50).contains(&self.positions) {
            return bad("positions", self.positions as f64, "must be in [1, 50]");
        }
        if let Some(span) = self.span_m
            && !(span.is_finite() && span > 0.0 && span <= 2.0)
        {
            return bad("span_m", span, "must be in (0, 2] m");
        }
        Ok(())
    }

    /// The shifts of the boxes along the start heading `[m]` for a scenario of step length `step_length`
    /// `[m]`: `k · span / n`, k = 0 … n − 1.
    pub fn shifts(&self, step_length: f64) -> Vec<f64> {
        let span = self.span_m.unwrap_or(step_length);
        (0..self.positions)
            .map(|k| k as f64 * span / self.positions as f64)
            .collect()
    }

    /// The heights tried `[m]`.
    pub fn heights(&self) -> Vec<f64> {
        let n = (self.max_height_m / self.step_m + 1e-9).floor() as usize;
        (1..=n).map(|k| k as f64 * self.step_m).collect()
    }
}

/// The outcome at one height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleOutcome {
    /// Box height `[m]`.
    pub height_m: f64,
    /// No fall, and the last touchdown of each foot on a box's top.
    pub passed: bool,
    /// The last touchdown of each foot lies on a box's top.
    pub ends_on_box: bool,
    /// Step-overs of the swing foot (obstructions it did not land on).
    pub step_overs: usize,
    /// The fall check that fired, if one did.
    pub fall_reason: Option<String>,
    /// Touchdowns inside a box's footprint.
    pub touchdowns_on_box: usize,
    /// Duration `[s]` of the swings that landed on a box's top (first one first).
    pub swing_times_on_box_s: Vec<f64>,
    /// Mean swing time of the steps before the first touchdown on a box `[s]`.
    pub swing_time_before_s: f64,
}

/// The outcomes at one near-edge position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionOutcome {
    /// Shift of the boxes along the start heading from the scenario's geometry `[m]`.
    pub shift_m: f64,
    /// Distance of the first box's near edge from the start along the start heading `[m]` (its centre's
    /// distance less half its length).
    pub near_edge_m: f64,
    /// Tallest height that passed with every lower height of the list `[m]`; 0 if the lowest failed.
    pub max_height_m: f64,
    /// Lowest height that failed `[m]`; `null` if none did.
    pub first_failure_m: Option<f64>,
    /// Every height tried, lowest first.
    pub outcomes: Vec<ObstacleOutcome>,
}

/// `obstacle_sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleSweepReport {
    /// Height controller.
    pub controller: String,
    /// Base scenario.
    pub scenario: String,
    /// Tallest height stepped onto at every position (that of the worst position) `[m]`.
    pub max_height_m: f64,
    /// Shift of the worst position (the first of the lowest `max_height_m`) `[m]`.
    pub worst_shift_m: f64,
    /// Every position, in the order of the shifts.
    pub positions: Vec<PositionOutcome>,
    /// Closed-loop runs.
    pub runs: usize,
    /// Wall time `[s]`.
    pub wall_time_s: f64,
}

impl ObstacleSweepReport {
    /// Writes the report as pretty JSON.
    pub fn write_json(&self, path: &Path) -> Result<(), RunError> {
        crate::json::write_pretty_json(path, self)
    }
}

/// Whether a world point `[m]` lies inside the footprint of `b` (its yaw taken into account).
fn on_top(b: &BoxObstacle, p: [f64; 2]) -> bool {
    let (s, c) = b.yaw_rad.sin_cos();
    let (dx, dy) = (p[0] - b.position_m[0], p[1] - b.position_m[1]);
    let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
    lx.abs() <= 0.5 * b.size_m[0] && ly.abs() <= 0.5 * b.size_m[1]
}

/// The base scenario with its boxes `h` `[m]` high and moved by `shift` `[m]` along `dir` (unit, world).
fn with_boxes(base: &Scenario, h: f64, shift: f64, dir: [f64; 2]) -> Scenario {
    let mut scn = base.clone();
    for o in &mut scn.obstacles {
        o.size_m[2] = h;
        o.position_m[0] += shift * dir[0];
        o.position_m[1] += shift * dir[1];
    }
    scn
}

/// One closed-loop run of `scn` (boxes `h` `[m]` high) and what it shows of the boxes.
fn one_run(scn: Scenario, path: &Path, h: f64) -> Result<ObstacleOutcome, SweepError> {
    let mut sim = ClosedLoop::new(&scn, path)?;
    // The steps are all this run needs: its rows are not kept (no per-tick log for sweep trials).
    sim.stream_only();
    sim.run(&mut |_| {});
    let on: Vec<_> = sim
        .steps
        .iter()
        .filter(|s| scn.obstacles.iter().any(|b| on_top(b, s.p_world_touchdown)))
        .collect();
    let before: Vec<f64> = match on.first() {
        Some(first) => sim
            .steps
            .iter()
            .skip(2)
            .filter(|s| s.t_end < first.t_end)
            .map(|s| s.swing_time())
            .collect(),
        None => Vec::new(),
    };
    let on_box = |p: [f64; 2]| scn.obstacles.iter().any(|b| on_top(b, p));
    let last = |side: Side| sim.steps.iter().rev().find(|s| s.swing == side);
    let ends_on_box = Side::BOTH
        .into_iter()
        .all(|side| last(side).is_some_and(|s| on_box(s.p_world_touchdown)));
    Ok(ObstacleOutcome {
        height_m: h,
        passed: sim.stop.is_none() && ends_on_box,
        ends_on_box,
        step_overs: sim.step_overs(),
        fall_reason: sim.stop.as_ref().map(ToString::to_string),
        touchdowns_on_box: on.len(),
        swing_times_on_box_s: on.iter().map(|s| s.swing_time()).collect(),
        swing_time_before_s: before.iter().sum::<f64>() / before.len().max(1) as f64,
    })
}

/// Per position, the tallest height of `outcomes` (lowest first) that passed with every lower one, and the
/// lowest that failed.
fn tallest(outcomes: &[ObstacleOutcome]) -> (f64, Option<f64>) {
    let first_fail = outcomes.iter().position(|o| !o.passed);
    let max = match first_fail {
        Some(0) => 0.0,
        Some(k) => outcomes[k - 1].height_m,
        None => outcomes.last().map_or(0.0, |o| o.height_m),
    };
    (max, first_fail.map(|k| outcomes[k].height_m))
}

/// Runs the sweep on `scenario` (read from `scenario_path`; its pushes and expectations removed, the height
/// controller replaced by `controller` if given), every (position, height) run in parallel.
pub fn obstacle_height_sweep(
    scenario: &Scenario,
    scenario_path: &Path,
    controller: Option<ControllerKind>,
    settings: &ObstacleSweepSettings,
) -> Result<ObstacleSweepReport, SweepError> {
    settings.validate()?;
    let start = Instant::now();
    let base = sweep_base(scenario, controller);
    if base.obstacles.is_empty() {
        return Err(SweepError::NoObstacle {
            scenario: base.name.clone(),
        });
    }
    let controller_name = base.height_controller.kind.name().to_owned();
    let yaw = base.route.start_pose()[2];
    let dir = [yaw.cos(), yaw.sin()];
    let shifts = settings.shifts(base.walking.step_length_m);
    let heights = settings.heights();
    let grid: Vec<(usize, f64)> = (0..shifts.len())
        .flat_map(|i| heights.iter().map(move |&h| (i, h)))
        .collect();
    let runs = grid
        .par_iter()
        .map(|&(i, h)| one_run(with_boxes(&base, h, shifts[i], dir), scenario_path, h))
        .collect::<Result<Vec<_>, _>>()?;
    let b0 = &base.obstacles[0];
    let positions: Vec<PositionOutcome> = shifts
        .iter()
        .zip(runs.chunks(heights.len()))
        .map(|(&shift, outcomes)| {
            let (max_height_m, first_failure_m) = tallest(outcomes);
            let centre = b0.position_m[0] * dir[0] + b0.position_m[1] * dir[1];
            PositionOutcome {
                shift_m: shift,
                near_edge_m: centre + shift - 0.5 * b0.size_m[0],
                max_height_m,
                first_failure_m,
                outcomes: outcomes.to_vec(),
            }
        })
        .collect();
    let worst = positions
        .iter()
        .min_by(|a, b| a.max_height_m.total_cmp(&b.max_height_m))
        .map_or((0.0, 0.0), |p| (p.max_height_m, p.shift_m));
    Ok(ObstacleSweepReport {
        controller: controller_name,
        scenario: base.name.clone(),
        max_height_m: worst.0,
        worst_shift_m: worst.1,
        positions,
        runs: grid.len(),
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heights_are_the_multiples_of_the_step_up_to_the_maximum() {
        let s = ObstacleSweepSettings {
            step_m: 0.02,
            max_height_m: 0.1,
            ..Default::default()
        };
        let h = s.heights();
        assert_eq!(h.len(), 5, "{h:?}");
        // Multiples of 0.02 m; 1e-12 covers their rounding.
        assert!((h[4] - 0.1).abs() < 1e-12, "{h:?}");
        assert!(ObstacleSweepSettings::default().validate().is_ok());
        let bad = ObstacleSweepSettings {
            step_m: 0.0,
            ..Default::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(SweepError::Invalid {
                field: "step_m",
                ..
            })
        ));
        for (field, bad) in [
            (
                "positions",
                ObstacleSweepSettings {
                    positions: 0,
                    ..Default::default()
                },
            ),
            (
                "span_m",
                ObstacleSweepSettings {
                    span_m: Some(f64::NAN),
                    ..Default::default()
                },
            ),
        ] {
            match bad.validate() {
                Err(SweepError::Invalid { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }

    /// n positions split the span (default: the step length) into n equal parts, the first at the scenario's
    /// geometry; 1e-12 covers the rounding of k · span / n.
    #[test]
    fn positions_cover_one_step_length() {
        let s = ObstacleSweepSettings {
            positions: 8,
            ..Default::default()
        };
        let x = s.shifts(0.12);
        assert_eq!(x.len(), 8);
        assert_eq!(x[0], 0.0);
        assert!(
            (x[7] - 0.105).abs() < 1e-12 && (x[1] - 0.015).abs() < 1e-12,
            "{x:?}"
        );
        let spanned = ObstacleSweepSettings {
            span_m: Some(0.3),
            ..s
        };
        assert!((spanned.shifts(0.12)[4] - 0.15).abs() < 1e-12);
    }

    /// The per-position result is the tallest height below the first failure, even when a taller one passed.
    #[test]
    fn the_tallest_height_stops_at_the_first_failure() {
        let o = |h: f64, passed: bool| ObstacleOutcome {
            height_m: h,
            passed,
            ends_on_box: passed,
            step_overs: 0,
            fall_reason: None,
            touchdowns_on_box: 0,
            swing_times_on_box_s: Vec::new(),
            swing_time_before_s: 0.0,
        };
        assert_eq!(
            tallest(&[o(0.01, true), o(0.02, false), o(0.03, true)]),
            (0.01, Some(0.02))
        );
        assert_eq!(tallest(&[o(0.01, false)]), (0.0, Some(0.01)));
        assert_eq!(tallest(&[o(0.01, true), o(0.02, true)]), (0.02, None));
    }

    #[test]
    fn footprint_test_turns_with_the_box() {
        let b = BoxObstacle {
            position_m: [1.0, 0.0],
            size_m: [1.0, 0.2, 0.05],
            yaw_rad: 0.0,
        };
        assert!(on_top(&b, [1.4, 0.05]));
        assert!(!on_top(&b, [1.4, 0.15]));
        let turned = BoxObstacle {
            yaw_rad: std::f64::consts::FRAC_PI_2,
            ..b
        };
        assert!(!on_top(&turned, [1.4, 0.05]), "long side now along y");
        assert!(on_top(&turned, [1.05, 0.4]));
    }
}
