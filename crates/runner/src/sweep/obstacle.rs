//! The obstacle-height sweep: the tallest unknown box the robot steps onto without falling. Every obstacle of
//! the base scenario is given the same height h, for h on a list (step, 2·step, …, max), each in parallel.
//! A height counts as stepped onto when the run does not fall and at least one touchdown lies on a box's top
//! (inside its footprint); the result is the tallest height such that it and every lower one on the list
//! passed (the list is kept, so a non-monotone outcome is visible).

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

/// Settings of the obstacle-height sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleSweepSettings {
    /// Spacing of the heights tried `[m]`, in [0.001, 0.1].
    pub step_m: f64,
    /// Tallest height tried `[m]`, in [step_m, 0.5].
    pub max_height_m: f64,
}

impl Default for ObstacleSweepSettings {
    fn default() -> Self {
        Self {
            step_m: 0.01,
            max_height_m: 0.16,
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
        Ok(())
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
    /// No fall and a touchdown on a box's top.
    pub passed: bool,
    /// The fall check that fired, if one did.
    pub fall_reason: Option<String>,
    /// Touchdowns inside a box's footprint.
    pub touchdowns_on_box: usize,
    /// Duration `[s]` of the swings that landed on a box's top (first one first).
    pub swing_times_on_box_s: Vec<f64>,
    /// Mean swing time of the steps before the first touchdown on a box `[s]`.
    pub swing_time_before_s: f64,
}

/// `obstacle_sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleSweepReport {
    /// Height controller.
    pub controller: String,
    /// Base scenario.
    pub scenario: String,
    /// Tallest height that passed with every lower height of the list `[m]`; 0 if the lowest failed.
    pub max_height_m: f64,
    /// Lowest height that failed `[m]`; `null` if none did.
    pub first_failure_m: Option<f64>,
    /// Every height tried, lowest first.
    pub outcomes: Vec<ObstacleOutcome>,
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

fn one_height(base: &Scenario, path: &Path, h: f64) -> Result<ObstacleOutcome, SweepError> {
    let mut scn = base.clone();
    for o in &mut scn.obstacles {
        o.size_m[2] = h;
    }
    let mut sim = ClosedLoop::new(&scn, path)?;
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
    Ok(ObstacleOutcome {
        height_m: h,
        passed: sim.stop.is_none() && !on.is_empty(),
        fall_reason: sim.stop.as_ref().map(ToString::to_string),
        touchdowns_on_box: on.len(),
        swing_times_on_box_s: on.iter().map(|s| s.swing_time()).collect(),
        swing_time_before_s: before.iter().sum::<f64>() / before.len().max(1) as f64,
    })
}

/// Runs the sweep on `scenario` (read from `scenario_path`; its pushes and expectations removed, the height
/// controller replaced by `controller` if given), every height in parallel.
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
    let outcomes = settings
        .heights()
        .par_iter()
        .map(|&h| one_height(&base, scenario_path, h))
        .collect::<Result<Vec<_>, _>>()?;
    let first_fail = outcomes.iter().position(|o| !o.passed);
    let max_height_m = match first_fail {
        Some(0) => 0.0,
        Some(k) => outcomes[k - 1].height_m,
        None => outcomes.last().map_or(0.0, |o| o.height_m),
    };
    Ok(ObstacleSweepReport {
        controller: controller_name,
        scenario: base.name.clone(),
        max_height_m,
        first_failure_m: first_fail.map(|k| outcomes[k].height_m),
        outcomes,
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
