//! The walk the runner follows: planner-high's [`WalkPlan`] of the scenario (on its map, or on a free map
//! around a straight walk), or a plan of stepping in place that needs no planner. [`RoutePlanner`] keeps the
//! planner of a map run so that the loop can replan from the robot's current stance foot and CoM
//! (`PlanStart::Walking`). The plan itself answers the loop's questions ([`WalkPlan::step`]).

use std::path::Path;

use biped_core::{GRAVITY, Side};
use planner_high::{
    AxisState, FootstepPlanner, InflatedGrid, OccupancyGrid, PlanStart, Planner, WalkPlan,
};

use crate::error::RunError;
use crate::scenario::Scenario;

/// A free map around the straight walk from `start` to `goal` (for scenarios without a map) `[m]`.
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

fn planner_error(e: impl std::fmt::Display) -> RunError {
    RunError::Setup {
        level: "planner-high",
        message: e.to_string(),
    }
}

/// The planner of a walking scenario, kept for replanning.
#[derive(Debug, Clone)]
pub struct RoutePlanner {
    planner: Planner,
    /// The goal `[m]`.
    pub goal: [f64; 2],
    /// Whether the scenario has a real map (not the free map around a straight walk).
    pub has_map: bool,
}

impl RoutePlanner {
    /// The inflated foothold grid (footholds must lie in its free cells).
    pub fn inflated(&self) -> &InflatedGrid {
        self.planner.inflated()
    }

    /// A new plan from the robot's current stance foot and CoM state (`PlanStart::Walking`), `time_in_step`
    /// `[s]` after the stance foot touched down.
    pub fn replan(
        &self,
        stance: Side,
        p_world_stance: [f64; 2],
        com_x: AxisState,
        com_y: AxisState,
        time_in_step: f64,
        heading: f64,
    ) -> Result<WalkPlan, planner_high::PlanError> {
        let plan = self.planner.plan(
            &PlanStart::Walking {
                stance_side: stance,
                p_world_stance,
                com_x,
                com_y,
                time_in_step,
            },
            self.goal,
        )?;
        Ok(plan.with_start_heading(heading))
    }
}

/// Makes the plan of a scenario: planner-high on the scenario's map (or on a free map around a straight
/// walk when the scenario has a goal or a step length but no map); footholds in place otherwise. Returns the
/// planner too when there is one (for replanning).
pub fn make_plan(
    s: &Scenario,
    scenario_path: &Path,
) -> Result<(WalkPlan, Option<RoutePlanner>), RunError> {
    let [x, y, yaw] = s.route.start_pose();
    let d = 0.5 * s.walking.step_width_m;
    let (c, sn) = (yaw.cos(), yaw.sin());
    let step_time = s.walking.step_time_s;
    let walking = s.walking.step_length_m > 0.0 || s.route.goal.is_some() || s.route.map.is_some();
    if !walking {
        // Stepping in place: the left foot stays down first; footholds alternate at ± d.
        let plan = WalkPlan::stepping_in_place(
            [
                ([x - sn * d, y + c * d], Side::Left),
                ([x + sn * d, y - c * d], Side::Right),
            ],
            [x, y],
            yaw,
            step_time,
            s.walking.com_height_m,
            GRAVITY,
        );
        return Ok((plan, None));
    }
    let goal = s.route.goal.unwrap_or_else(|| {
        let speed = s.walking.step_length_m / s.walking.step_time_s;
        // 30 % beyond what the duration needs, so that a robot ahead of the plan's clock does not run out of it.
        let dist = 1.3 * speed * (s.duration_s - s.gait.stand_time).max(0.0);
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
    let planner = Planner::new(&map, s.planner_settings()).map_err(planner_error)?;
    let route = RoutePlanner {
        planner,
        goal,
        has_map: s.route.map.is_some(),
    };
    let plan = route
        .planner
        .plan(
            &PlanStart::Standstill {
                p_world: [x, y],
                first_stance: Side::Left,
            },
            goal,
        )
        .map_err(planner_error)?;
    Ok((plan.with_start_heading(yaw), Some(route)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A replan from a walking state on the depot map (`PlanStart::Walking`): the current stance foot is kept as
    /// foothold 0, the sides alternate from it, every new foothold lies in free space of the inflated map, and
    /// the plan goes on stepping in place past its end.
    #[test]
    fn replan_on_the_depot_keeps_the_stance_foot_and_stays_in_free_space() {
        let path = crate::workspace_root().join("scenarios/replan_test.toml");
        let s = Scenario::from_toml_str(
            "robot = \"robots/biped.urdf\"\nduration_s = 80.0\n[walking]\nstep_length_m = 0.12\n\
             [route]\nmap = \"maps/depot.yaml\"\nstart = [3.0, 12.0, -0.3325]\ngoal = [25.0, 4.4]\n",
            &path,
        )
        .expect("scenario parses");
        let (first, route) = make_plan(&s, &path).expect("plans");
        let route = route.expect("a planner for a map walk");
        let n = first.planned_footholds();
        assert!(route.has_map && n > 100, "{n} footholds");
        // The robot 20 steps in, standing on its (left) foothold displaced by 6 cm, CoM between the feet moving
        // along the path.
        let step = first.step(20);
        assert_eq!(step.stance, Side::Left);
        let f = step.p_world_stance;
        let stance = [f[0] + 0.04, f[1] - 0.045];
        let g = step.p_world_foothold;
        let mid = [0.5 * (f[0] + g[0]), 0.5 * (f[1] + g[1])];
        let h = step.heading;
        let v = 0.35;
        let plan = route
            .replan(
                Side::Left,
                stance,
                [mid[0], v * h.cos(), 0.0],
                [mid[1], v * h.sin(), 0.0],
                0.0,
                h,
            )
            .expect("replans");
        let s0 = plan.step(0);
        assert_eq!(s0.p_world_stance, stance, "the stance foot is foothold 0");
        assert_eq!(s0.stance, Side::Left, "the stance side is kept");
        let m = plan.planned_footholds();
        for k in 0..m + 4 {
            assert_ne!(
                plan.step(k).stance,
                plan.step(k + 1).stance,
                "sides alternate at step {k}"
            );
        }
        let grid = route.inflated();
        for k in 0..m - 1 {
            let p = plan.step(k).p_world_foothold;
            assert!(grid.is_free_world(p), "foothold {} at {p:?} blocked", k + 1);
        }
        // Past the end it steps in place on the last two footholds.
        assert!(!plan.step(m - 1).planned);
        assert_eq!(
            plan.step(m).p_world_foothold,
            plan.step(m - 2).p_world_foothold
        );
        // The first new step is a normal step from the stance foot (no start ramp): 10–35 cm away.
        let p1 = s0.p_world_foothold;
        let d = (p1[0] - stance[0]).hypot(p1[1] - stance[1]);
        assert!((0.1..0.35).contains(&d), "first step {d} m");
        // It still ends at the goal: the last planned foothold within a step width of it.
        let last = plan.step(m - 2).p_world_foothold;
        let e = (last[0] - 25.0).hypot(last[1] - 4.4);
        assert!(e < 0.2, "last foothold {e} m from the goal");
    }
}
