//! The walk the runner follows: planner-high's [`WalkPlan`] converted into the footholds, step lengths and
//! headings the stepping glue needs ([`StepPlan`]); stepping in place needs no planner.

use std::path::Path;

use planner_high::{
    FootstepPlanner, OccupancyGrid, PlanStart, Planner, PlannerSettings, Side, WalkPlan,
};

use crate::error::RunError;
use crate::scenario::Scenario;

/// Footholds in walking order with the facts the stepping glue needs.
#[derive(Debug, Clone, PartialEq)]
pub struct StepPlan {
    /// Foothold (CoP) positions, world frame [m]; `footholds[0]` is the first stance foot.
    pub footholds: Vec<[f64; 2]>,
    /// Whether each foothold is a left foot.
    pub left: Vec<bool>,
    /// Planned CoM path, world frame [m] (for plots).
    pub com: Vec<[f64; 2]>,
    /// Heading of the walk at the start [rad].
    pub start_heading: f64,
    /// The planner's plan, when one was made.
    pub walk_plan: Option<WalkPlan>,
}

impl StepPlan {
    /// Heading [rad] of step `k` (from foothold `k` to foothold `k + 1`, midpoints of Eq. 5 when available):
    /// the direction of the midpoint path; the start heading where the step has no length.
    pub fn heading(&self, k: usize) -> f64 {
        let n = self.footholds.len();
        if n < 3 || k + 2 >= n {
            return self.last_heading();
        }
        let m0 = mid(self.footholds[k], self.footholds[k + 1]);
        let m1 = mid(self.footholds[k + 1], self.footholds[k + 2]);
        let (dx, dy) = (m1[0] - m0[0], m1[1] - m0[1]);
        if dx.hypot(dy) < 1e-6 {
            self.last_heading_before(k)
        } else {
            dy.atan2(dx)
        }
    }

    fn last_heading_before(&self, k: usize) -> f64 {
        (0..k.min(self.footholds.len().saturating_sub(2)))
            .rev()
            .find_map(|j| {
                let m0 = mid(self.footholds[j], self.footholds[j + 1]);
                let m1 = mid(self.footholds[j + 1], *self.footholds.get(j + 2)?);
                let (dx, dy) = (m1[0] - m0[0], m1[1] - m0[1]);
                (dx.hypot(dy) >= 1e-6).then(|| dy.atan2(dx))
            })
            .unwrap_or(self.start_heading)
    }

    fn last_heading(&self) -> f64 {
        self.last_heading_before(self.footholds.len())
    }

    /// Step length [m] of step `k` along its heading (foothold `k` to `k + 1`); 0 past the plan's end.
    pub fn step_length(&self, k: usize) -> f64 {
        match (self.footholds.get(k), self.footholds.get(k + 1)) {
            (Some(a), Some(b)) => {
                let h = self.heading(k);
                (b[0] - a[0]) * h.cos() + (b[1] - a[1]) * h.sin()
            }
            _ => 0.0,
        }
    }
}

fn mid(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
}

/// Planner settings from the scenario's walking parameters.
pub fn planner_settings(s: &Scenario) -> PlannerSettings {
    let w = &s.walking;
    let d = PlannerSettings::default();
    PlannerSettings {
        step_length: w.step_length_m.max(0.02),
        step_width: w.step_width_m,
        step_time: w.step_time_s,
        com_height: w.com_height_m,
        ramp_steps: w.ramp_steps as usize,
        initial_shift_time: w.stand_s,
        max_step_length: d.max_step_length.max(w.step_length_m),
        min_step_width: d.min_step_width.min(w.step_width_m),
        max_step_width: d.max_step_width.max(w.step_width_m),
        mpc_period: w.step_time_s / 10.0,
        ..d
    }
}

/// A free map around the straight walk from `start` to `goal` (for scenarios without a map) [m].
fn free_map(start: [f64; 2], goal: [f64; 2]) -> Result<OccupancyGrid, RunError> {
    let res = 0.05;
    let margin = 1.5;
    let (x0, y0) = (
        start[0].min(goal[0]) - margin,
        start[1].min(goal[1]) - margin,
    );
    let (x1, y1) = (
        start[0].max(goal[0]) + margin,
        start[1].max(goal[1]) + margin,
    );
    let (w, h) = (
        ((x1 - x0) / res).ceil() as usize,
        ((y1 - y0) / res).ceil() as usize,
    );
    let row = ".".repeat(w);
    let text = vec![row; h].join("\n");
    OccupancyGrid::from_text(&text, res, [x0, y0, 0.0]).map_err(|e| RunError::Setup {
        level: "planner-high",
        message: e.to_string(),
    })
}

/// Makes the plan of a scenario: planner-high on the scenario's map (or on a free map around a straight
/// walk when the scenario has a goal or a step length but no map); footholds in place otherwise.
pub fn make_plan(s: &Scenario, scenario_path: &Path) -> Result<StepPlan, RunError> {
    let [x, y, yaw] = s.route.start_pose();
    let d = 0.5 * s.walking.step_width_m;
    let (c, sn) = (yaw.cos(), yaw.sin());
    let walking = s.walking.step_length_m > 0.0 || s.route.goal.is_some() || s.route.map.is_some();
    if !walking {
        // Stepping in place: the left foot stays down first; footholds alternate at ± d.
        let n = ((s.duration_s / s.walking.step_time_s).ceil() as usize + 4).min(100_000);
        let footholds = (0..n)
            .map(|k| {
                let side = if k % 2 == 0 { 1.0 } else { -1.0 };
                [x - sn * side * d, y + c * side * d]
            })
            .collect();
        let left = (0..n).map(|k| k % 2 == 0).collect();
        return Ok(StepPlan {
            footholds,
            left,
            com: vec![[x, y]],
            start_heading: yaw,
            walk_plan: None,
        });
    }
    let goal = s.route.goal.unwrap_or_else(|| {
        let speed = s.walking.step_length_m / s.walking.step_time_s;
        // 30 % beyond what the duration needs, so that a robot ahead of the plan's clock does not run out of it.
        let dist = 1.3 * speed * (s.duration_s - s.walking.stand_s).max(0.0);
        [x + c * dist, y + sn * dist]
    });
    let map = match &s.route.map {
        Some(m) => {
            let p = s.resolve(scenario_path, "route.map", m)?;
            OccupancyGrid::load_yaml(&p).map_err(|e| RunError::Setup {
                level: "planner-high",
                message: format!("{}: {e}", p.display()),
            })?
        }
        None => free_map([x, y], goal)?,
    };
    let planner = Planner::new(&map, planner_settings(s)).map_err(|e| RunError::Setup {
        level: "planner-high",
        message: e.to_string(),
    })?;
    let plan = planner
        .plan(
            &PlanStart::Standstill {
                p_world: [x, y],
                first_stance: Side::Left,
            },
            goal,
        )
        .map_err(|e| RunError::Setup {
            level: "planner-high",
            message: e.to_string(),
        })?;
    let footholds = plan.footsteps.iter().map(|f| [f.x, f.y]).collect();
    let left = plan
        .footsteps
        .iter()
        .map(|f| f.side == Side::Left)
        .collect();
    let com = plan.com.iter().map(|c| [c.x, c.y]).collect();
    Ok(StepPlan {
        footholds,
        left,
        com,
        start_heading: yaw,
        walk_plan: Some(plan),
    })
}
