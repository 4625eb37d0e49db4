//! The walk the runner follows: planner-high's [`WalkPlan`] converted into the footholds, headings and
//! nominal end-of-step capture points the stepping glue needs ([`StepPlan`]); stepping in place needs no
//! planner. [`RoutePlanner`] keeps the planner of a map run so that the loop can replan from the robot's
//! current stance foot and CoM (`PlanStart::Walking`).

use std::path::Path;

use nalgebra::Vector2;
use planner_high::{
    AxisState, FootstepPlanner, InflatedGrid, OccupancyGrid, PlanStart, Planner, PlannerSettings,
    Side, WalkPlan,
};

use crate::error::RunError;
use crate::scenario::Scenario;

/// Footholds in walking order with the facts the stepping glue needs.
///
/// Step `k` stands on `footholds[k]` and lands on `footholds[k + 1]`. After the planned footholds the list
/// goes on stepping in place on the last two (the robot has no standing-still phase at the end of a walk).
#[derive(Debug, Clone, PartialEq)]
pub struct StepPlan {
    /// Foothold (CoP) positions, world frame [m]; `footholds[0]` is the first stance foot.
    pub footholds: Vec<[f64; 2]>,
    /// Whether each foothold is a left foot.
    pub left: Vec<bool>,
    /// Number of footholds that come from the plan; the rest step in place on the last two.
    pub planned: usize,
    /// Heading of step `k` [rad] (midpoint direction, Eq. 5; the last heading with motion where a step has
    /// none).
    pub headings: Vec<f64>,
    /// Nominal capture point at the end of step `k`, world frame [m]
    /// ([`wbos_low::end_of_step_capture_points`]); one fewer than the footholds.
    pub xi_end: Vec<[f64; 2]>,
    /// Planned CoM path, world frame [m] (for plots).
    pub com: Vec<[f64; 2]>,
    /// Heading of the walk at the start [rad].
    pub start_heading: f64,
    /// The planner's plan, when one was made.
    pub walk_plan: Option<WalkPlan>,
}

fn mid(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
}

impl StepPlan {
    /// Builds the plan from footholds and sides: extends it by stepping in place on the last two footholds up
    /// to `total` footholds, and computes headings and nominal capture points for a pendulum with `omega`
    /// [1/s] and steps of `step_time` [s].
    pub fn new(
        mut footholds: Vec<[f64; 2]>,
        mut left: Vec<bool>,
        total: usize,
        start_heading: f64,
        omega: f64,
        step_time: f64,
    ) -> Self {
        let planned = footholds.len();
        if planned >= 2 {
            while footholds.len() < total {
                let j = footholds.len() - 2;
                footholds.push(footholds[j]);
                left.push(left[j]);
            }
        }
        let n = footholds.len();
        let mut headings = Vec::with_capacity(n);
        let mut last = start_heading;
        for k in 0..n {
            if k + 2 < n {
                let m0 = mid(footholds[k], footholds[k + 1]);
                let m1 = mid(footholds[k + 1], footholds[k + 2]);
                let (dx, dy) = (m1[0] - m0[0], m1[1] - m0[1]);
                if dx.hypot(dy) >= 1e-6 {
                    last = dy.atan2(dx);
                }
            }
            headings.push(last);
        }
        let pts: Vec<Vector2<f64>> = footholds.iter().map(|p| Vector2::new(p[0], p[1])).collect();
        let xi_end = wbos_low::end_of_step_capture_points(&pts, omega, step_time)
            .iter()
            .map(|v| [v.x, v.y])
            .collect();
        Self {
            footholds,
            left,
            planned,
            headings,
            xi_end,
            com: Vec::new(),
            start_heading,
            walk_plan: None,
        }
    }

    /// Heading [rad] of step `k` (the last one past the end).
    pub fn heading(&self, k: usize) -> f64 {
        self.headings
            .get(k)
            .or(self.headings.last())
            .copied()
            .unwrap_or(self.start_heading)
    }

    /// Step length [m] of step `k` along its heading (foothold `k` to `k + 1`); 0 past the end.
    pub fn step_length(&self, k: usize) -> f64 {
        match (self.footholds.get(k), self.footholds.get(k + 1)) {
            (Some(a), Some(b)) => {
                let h = self.heading(k);
                (b[0] - a[0]) * h.cos() + (b[1] - a[1]) * h.sin()
            }
            _ => 0.0,
        }
    }

    /// The planned CoM [m] at the planned touchdown of foothold `k` (`None` without a planner's plan).
    pub fn com_at_foothold(&self, k: usize) -> Option<[f64; 2]> {
        let wp = self.walk_plan.as_ref()?;
        let f = wp.footsteps.get(k)?;
        let c = wp.com_at(f.t)?;
        Some([c.x, c.y])
    }
}

/// Planner settings from the scenario's walking parameters (and the route's inflation radius).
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
        inflation_radius: s.route.inflation_m.unwrap_or(d.inflation_radius),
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
    /// The goal [m].
    pub goal: [f64; 2],
    /// Whether the scenario has a real map (not the free map around a straight walk).
    pub has_map: bool,
    omega: f64,
    step_time: f64,
    total: usize,
}

impl RoutePlanner {
    /// The inflated foothold grid (footholds must lie in its free cells).
    pub fn inflated(&self) -> &InflatedGrid {
        self.planner.inflated()
    }

    fn to_step_plan(&self, plan: WalkPlan, start_heading: f64) -> StepPlan {
        let footholds = plan.footsteps.iter().map(|f| [f.x, f.y]).collect();
        let left = plan
            .footsteps
            .iter()
            .map(|f| f.side == Side::Left)
            .collect();
        let mut sp = StepPlan::new(
            footholds,
            left,
            self.total,
            start_heading,
            self.omega,
            self.step_time,
        );
        sp.com = plan.com.iter().map(|c| [c.x, c.y]).collect();
        sp.walk_plan = Some(plan);
        sp
    }

    /// A new plan from the robot's current stance foot and CoM state (`PlanStart::Walking`), `time_in_step`
    /// [s] after the stance foot touched down.
    pub fn replan(
        &self,
        left_stance: bool,
        p_world_stance: [f64; 2],
        com_x: AxisState,
        com_y: AxisState,
        time_in_step: f64,
        heading: f64,
    ) -> Result<StepPlan, planner_high::PlanError> {
        let plan = self.planner.plan(
            &PlanStart::Walking {
                stance_side: if left_stance { Side::Left } else { Side::Right },
                p_world_stance,
                com_x,
                com_y,
                time_in_step,
            },
            self.goal,
        )?;
        Ok(self.to_step_plan(plan, heading))
    }
}

/// Number of footholds a run of the scenario can use (the planned ones are extended by stepping in place).
fn total_footholds(s: &Scenario) -> usize {
    ((s.duration_s / (0.5 * s.walking.step_time_s)).ceil() as usize + 8).min(200_000)
}

/// Makes the plan of a scenario: planner-high on the scenario's map (or on a free map around a straight
/// walk when the scenario has a goal or a step length but no map); footholds in place otherwise. Returns the
/// planner too when there is one (for replanning).
pub fn make_plan(
    s: &Scenario,
    scenario_path: &Path,
) -> Result<(StepPlan, Option<RoutePlanner>), RunError> {
    let [x, y, yaw] = s.route.start_pose();
    let d = 0.5 * s.walking.step_width_m;
    let (c, sn) = (yaw.cos(), yaw.sin());
    let omega = (9.81 / s.walking.com_height_m).sqrt();
    let step_time = s.walking.step_time_s;
    let total = total_footholds(s);
    let walking = s.walking.step_length_m > 0.0 || s.route.goal.is_some() || s.route.map.is_some();
    if !walking {
        // Stepping in place: the left foot stays down first; footholds alternate at ± d.
        let footholds = vec![[x - sn * d, y + c * d], [x + sn * d, y - c * d]];
        let mut sp = StepPlan::new(footholds, vec![true, false], total, yaw, omega, step_time);
        sp.com = vec![[x, y]];
        return Ok((sp, None));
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
    let planner = Planner::new(&map, planner_settings(s)).map_err(planner_error)?;
    let route = RoutePlanner {
        planner,
        goal,
        has_map: s.route.map.is_some(),
        omega,
        step_time,
        total,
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
    let sp = route.to_step_plan(plan, yaw);
    Ok((sp, Some(route)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stepping in place: the list alternates the two feet, the headings stay the start heading, and the
    /// nominal capture point of each step lies 2d/(E + 1) inside the landing foot (the periodic lateral
    /// gait; far from the list's end the terminal condition has decayed). Tolerance: rounding.
    #[test]
    fn in_place_plan_alternates_and_has_the_periodic_capture_points() {
        let (w, t, d) = ((9.81f64 / 0.78).sqrt(), 0.33, 0.1);
        let sp = StepPlan::new(vec![[0.0, d], [0.0, -d]], vec![true, false], 60, 0.3, w, t);
        assert_eq!(sp.footholds.len(), 60);
        assert_eq!(sp.planned, 2);
        assert!(sp.left.iter().enumerate().all(|(k, &l)| l == (k % 2 == 0)));
        assert!(sp.headings.iter().all(|&h| h == 0.3));
        let e = (w * t).exp();
        for k in 0..10 {
            let land = sp.footholds[k + 1];
            let want = land[1] - land[1].signum() * 2.0 * d / (e + 1.0);
            assert!(
                (sp.xi_end[k][1] - want).abs() < 1e-12 && sp.xi_end[k][0].abs() < 1e-12,
                "step {k}: {:?}, expected y {want}",
                sp.xi_end[k]
            );
        }
    }

    #[test]
    fn headings_follow_the_midpoints_and_hold_at_the_end() {
        // Two steps east, then north; then side by side.
        let f = vec![[0.0, 0.1], [0.1, -0.1], [0.2, 0.1], [0.3, -0.1], [0.3, 0.1]];
        let sp = StepPlan::new(f, vec![true, false, true, false, true], 12, 1.0, 3.5, 0.33);
        assert_eq!(sp.planned, 5);
        assert!(sp.heading(0).abs() < 1e-12, "east: {}", sp.heading(0));
        // The last planned step has no length: it keeps the last heading with motion.
        let last = sp.heading(sp.planned - 1);
        assert!((last - sp.heading(2)).abs() < 1e-12, "hold heading {last}");
        assert_eq!(sp.footholds[5], sp.footholds[3]);
        assert_eq!(sp.footholds[6], sp.footholds[4]);
    }

    /// A replan from a walking state on the depot map (`PlanStart::Walking`): the current stance foot is kept as
    /// foothold 0, the sides alternate from it, every new foothold lies in free space of the inflated map, the
    /// list is extended by stepping in place, and the nominal capture points come with it.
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
        assert!(
            route.has_map && first.planned > 100,
            "{} footholds",
            first.planned
        );
        // The robot 20 steps in, standing on its (left) foothold displaced by 6 cm, CoM between the feet moving
        // along the path.
        let k = 20;
        assert!(first.left[k]);
        let stance = [first.footholds[k][0] + 0.04, first.footholds[k][1] - 0.045];
        let mid = [
            0.5 * (first.footholds[k][0] + first.footholds[k + 1][0]),
            0.5 * (first.footholds[k][1] + first.footholds[k + 1][1]),
        ];
        let h = first.heading(k);
        let v = 0.35;
        let sp = route
            .replan(
                true,
                stance,
                [mid[0], v * h.cos(), 0.0],
                [mid[1], v * h.sin(), 0.0],
                0.0,
                h,
            )
            .expect("replans");
        assert_eq!(sp.footholds[0], stance, "the stance foot is foothold 0");
        assert!(
            sp.left[0] && !sp.left[1],
            "sides alternate from the stance foot"
        );
        assert!(sp.left.windows(2).all(|w| w[0] != w[1]));
        let grid = route.inflated();
        for (j, f) in sp.footholds[1..sp.planned].iter().enumerate() {
            assert!(
                grid.is_free_world(*f),
                "foothold {} at {f:?} blocked",
                j + 1
            );
        }
        assert_eq!(sp.footholds.len(), first.footholds.len());
        assert_eq!(sp.xi_end.len(), sp.footholds.len() - 1);
        // The first new step is a normal step from the stance foot (no start ramp): 10–35 cm away.
        let d = (sp.footholds[1][0] - stance[0]).hypot(sp.footholds[1][1] - stance[1]);
        assert!((0.1..0.35).contains(&d), "first step {d} m");
        // It still ends at the goal: the last planned foothold within a step width of it.
        let last = sp.footholds[sp.planned - 1];
        let g = (last[0] - 25.0).hypot(last[1] - 4.4);
        assert!(g < 0.2, "last foothold {g} m from the goal");
    }
}
