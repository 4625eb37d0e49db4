//! The planner: inflation and MPC gains set up once (Model), then `plan` per query.

use crate::Point2;
use crate::astar::astar;
use crate::com_ref::com_reference;
use crate::error::SettingsError;
use crate::footsteps::{nominal_foothold, optimise_turns, stations, turn_windows};
use crate::inflate::InflatedGrid;
use crate::map::OccupancyGrid;
use crate::mpc::{AxisState, LipmMpc};
use crate::path::{Path, shortcut, with_arcs};
use crate::settings::PlannerSettings;
use biped_core::Side;

use crate::walkplan::{Foothold, WalkPlan};

/// Where a plan starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanStart {
    /// Standing still with both feet beside `p_world` `[m]` (half the step width left and right of the path);
    /// `first_stance` is the foot that stays down for the first step. The CoM starts at rest above `p_world`.
    Standstill {
        /// Start point `[m]`.
        p_world: Point2,
        /// The first stance foot.
        first_stance: Side,
    },
    /// Replanning while walking: the path starts at the CoM, the current stance foot is `footsteps[0]` and
    /// has already been supporting for `time_in_step` `[s]`; the MPC starts from the given CoM state.
    Walking {
        /// Current stance foot.
        stance_side: Side,
        /// Its position `[m]`.
        p_world_stance: Point2,
        /// CoM x state `[m, m/s, m/s²]`.
        com_x: AxisState,
        /// CoM y state `[m, m/s, m/s²]`.
        com_y: AxisState,
        /// Time already spent on the stance foot `[s]`, in [0, step_time].
        time_in_step: f64,
    },
}

/// Errors of planning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Bad settings.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// An input number is NaN or infinite.
    #[error("{what} is not finite")]
    NotFinite {
        /// Which input.
        what: &'static str,
    },
    /// The start is off the map.
    #[error("start ({x}, {y}) is off the map")]
    StartOffMap {
        /// x `[m]`.
        x: f64,
        /// y `[m]`.
        y: f64,
    },
    /// The goal is off the map.
    #[error("goal ({x}, {y}) is off the map")]
    GoalOffMap {
        /// x `[m]`.
        x: f64,
        /// y `[m]`.
        y: f64,
    },
    /// The start is inside an (inflated) obstacle.
    #[error(
        "start ({x}, {y}) is inside an inflated obstacle: clearance {clearance:.3} m, the path needs > {needed:.3} m"
    )]
    StartInObstacle {
        /// x `[m]`.
        x: f64,
        /// y `[m]`.
        y: f64,
        /// Its clearance `[m]`.
        clearance: f64,
        /// The clearance the path needs `[m]`.
        needed: f64,
    },
    /// The goal is inside an (inflated) obstacle.
    #[error(
        "goal ({x}, {y}) is inside an inflated obstacle: clearance {clearance:.3} m, the path needs > {needed:.3} m"
    )]
    GoalInObstacle {
        /// x `[m]`.
        x: f64,
        /// y `[m]`.
        y: f64,
        /// Its clearance `[m]`.
        clearance: f64,
        /// The clearance the path needs `[m]`.
        needed: f64,
    },
    /// No path connects start and goal on the inflated grid.
    #[error("no path from ({}, {}) to ({}, {}) on the inflated map", start[0], start[1], goal[0], goal[1])]
    Unreachable {
        /// Start `[m]`.
        start: Point2,
        /// Goal `[m]`.
        goal: Point2,
    },
    /// Start and goal are closer than one map cell: there is no path to plan.
    #[error(
        "start ({:.3}, {:.3}) and goal ({:.3}, {:.3}) are {distance:.3} m apart, closer than one map cell ({cell} m): nothing to plan",
        start[0], start[1], goal[0], goal[1]
    )]
    StartIsGoal {
        /// Start `[m]`.
        start: Point2,
        /// Goal `[m]`.
        goal: Point2,
        /// Their distance `[m]`.
        distance: f64,
        /// The map's cell size `[m]`.
        cell: f64,
    },
    /// A foothold ended in a blocked cell of the inflated map.
    #[error("foothold {index} at ({x:.3}, {y:.3}) is not in free space")]
    FootholdBlocked {
        /// Its index.
        index: usize,
        /// x `[m]`.
        x: f64,
        /// y `[m]`.
        y: f64,
    },
}

/// A planner from a start to a goal on a map it owns.
pub trait FootstepPlanner {
    /// The error type of planning.
    type Error: std::error::Error;
    /// Plans a walk from `start` to `goal_world` `[m]`; a new, immutable plan each call.
    fn plan(&self, start: &PlanStart, goal_world: Point2) -> Result<WalkPlan, Self::Error>;
}

/// The high-level planner on one map: inflation (distance transform) and MPC gains are computed in
/// [`Planner::new`]; each [`FootstepPlanner::plan`] runs A*, the path with arcs, footholds (Eq. 5–6) and the
/// CoM reference (Eq. 1–4).
#[derive(Debug, Clone)]
pub struct Planner {
    settings: PlannerSettings,
    footholds_grid: InflatedGrid,
    path_grid: InflatedGrid,
    mpc: LipmMpc,
}

impl Planner {
    /// Sets the planner up on `map`.
    ///
    /// # Errors
    /// [`PlanError::Settings`] if the settings do not validate.
    pub fn new(map: &OccupancyGrid, settings: PlannerSettings) -> Result<Self, PlanError> {
        settings.validate()?;
        let footholds_grid =
            InflatedGrid::new(map, settings.inflation_radius, settings.unknown_is_occupied);
        let path_grid =
            footholds_grid.with_radius(Self::path_radius_for(&settings, map.resolution()));
        let mpc = LipmMpc::new(settings.mpc())?;
        Ok(Self {
            settings,
            footholds_grid,
            path_grid,
            mpc,
        })
    }

    /// The clearance the path keeps `[m]`: `inflation_radius + W/2 + √2·res`, so that a foothold half a step
    /// width off the path, in a cell within `√2·res` of the path cell's centre, keeps the inflation radius.
    pub fn path_radius_for(settings: &PlannerSettings, resolution: f64) -> f64 {
        settings.inflation_radius
            + 0.5 * settings.step_width
            + std::f64::consts::SQRT_2 * resolution
    }
    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }
    /// The map inflated by the inflation radius (footholds must lie in its free cells).
    pub fn inflated(&self) -> &InflatedGrid {
        &self.footholds_grid
    }
    /// The map inflated by the path clearance (A* runs on it).
    pub fn path_grid(&self) -> &InflatedGrid {
        &self.path_grid
    }
    /// The MPC (gains of Eq. 4).
    pub fn mpc(&self) -> &LipmMpc {
        &self.mpc
    }

    /// A* + shortcut + arcs between two world points.
    ///
    /// # Errors
    /// Off-map, in-obstacle or unreachable start/goal.
    pub fn plan_path(&self, start: Point2, goal: Point2) -> Result<(Vec<Point2>, Path), PlanError> {
        let g = &self.path_grid;
        if !start.iter().all(|v| v.is_finite()) {
            return Err(PlanError::NotFinite { what: "start" });
        }
        if !goal.iter().all(|v| v.is_finite()) {
            return Err(PlanError::NotFinite { what: "goal" });
        }
        let sc = g.world_to_cell(start).ok_or(PlanError::StartOffMap {
            x: start[0],
            y: start[1],
        })?;
        let gc = g.world_to_cell(goal).ok_or(PlanError::GoalOffMap {
            x: goal[0],
            y: goal[1],
        })?;
        let needed = g.radius();
        if g.is_blocked(sc.0 as i64, sc.1 as i64) {
            return Err(PlanError::StartInObstacle {
                x: start[0],
                y: start[1],
                clearance: g.clearance(sc.0, sc.1),
                needed,
            });
        }
        if g.is_blocked(gc.0 as i64, gc.1 as i64) {
            return Err(PlanError::GoalInObstacle {
                x: goal[0],
                y: goal[1],
                clearance: g.clearance(gc.0, gc.1),
                needed,
            });
        }
        let cells = astar(g.blocked(), g.width(), g.height(), sc, gc)
            .ok_or(PlanError::Unreachable { start, goal })?;
        let poly = shortcut(g, &cells.cells, start, goal);
        let path = with_arcs(g, &poly, self.settings.arc_length);
        Ok((poly, path))
    }
}

impl FootstepPlanner for Planner {
    type Error = PlanError;

    fn plan(&self, start: &PlanStart, goal_world: Point2) -> Result<WalkPlan, PlanError> {
        let st = &self.settings;
        let (p_start, first_side, ramp_up) = match *start {
            PlanStart::Standstill {
                p_world,
                first_stance,
            } => (p_world, first_stance, st.ramp_steps),
            PlanStart::Walking {
                stance_side,
                com_x,
                com_y,
                p_world_stance,
                time_in_step,
            } => {
                let all = [
                    com_x[0],
                    com_x[1],
                    com_x[2],
                    com_y[0],
                    com_y[1],
                    com_y[2],
                    p_world_stance[0],
                    p_world_stance[1],
                    time_in_step,
                ];
                if !all.iter().all(|v| v.is_finite()) {
                    return Err(PlanError::NotFinite {
                        what: "walking start state",
                    });
                }
                ([com_x[0], com_y[0]], stance_side, 0)
            }
        };
        let distance = (goal_world[0] - p_start[0]).hypot(goal_world[1] - p_start[1]);
        let cell = self.footholds_grid.resolution();
        if distance < cell {
            return Err(PlanError::StartIsGoal {
                start: p_start,
                goal: goal_world,
                distance,
                cell,
            });
        }
        let (poly, path) = self.plan_path(p_start, goal_world)?;
        let sigma = stations(path.length, st.step_length, ramp_up, st.ramp_steps);
        let n = sigma.len();
        let sides: Vec<Side> = (0..n)
            .map(|j| {
                if j % 2 == 0 {
                    first_side
                } else {
                    first_side.other()
                }
            })
            .collect();
        let mut feet: Vec<Point2> = (0..n)
            .map(|j| nominal_foothold(&path, sigma[j], sides[j], st.step_width))
            .collect();
        let mut extra = Vec::new();
        let (t0, initial_swing, before, com_x, com_y) = match *start {
            PlanStart::Standstill { p_world, .. } => {
                let swing = nominal_foothold(&path, 0.0, first_side.other(), st.step_width);
                (
                    st.initial_shift_time,
                    Some(swing),
                    p_world,
                    [p_world[0], 0.0, 0.0],
                    [p_world[1], 0.0, 0.0],
                )
            }
            PlanStart::Walking {
                p_world_stance,
                com_x,
                com_y,
                time_in_step,
                ..
            } => {
                feet[0] = p_world_stance;
                extra.push(1);
                (
                    -time_in_step.clamp(0.0, st.step_time),
                    None,
                    p_world_stance,
                    com_x,
                    com_y,
                )
            }
        };
        let windows = turn_windows(&sigma, &path.turn_spans(), st.step_length, &extra);
        let turn_windows = optimise_turns(
            &mut feet,
            &sides,
            &sigma,
            &path,
            &self.footholds_grid,
            st,
            &windows,
        );
        for (j, f) in feet.iter().enumerate() {
            let stance_given = j == 0 && matches!(start, PlanStart::Walking { .. });
            if !stance_given && !self.footholds_grid.is_free_world(*f) {
                return Err(PlanError::FootholdBlocked {
                    index: j,
                    x: f[0],
                    y: f[1],
                });
            }
        }
        let footsteps: Vec<Foothold> = (0..n)
            .map(|j| Foothold {
                x: feet[j][0],
                y: feet[j][1],
                side: sides[j],
                t: t0 + j as f64 * st.step_time,
                s: sigma[j],
            })
            .collect();
        let midpoints = (0..n.saturating_sub(1))
            .map(|j| {
                [
                    0.5 * (feet[j][0] + feet[j + 1][0]),
                    0.5 * (feet[j][1] + feet[j + 1][1]),
                ]
            })
            .collect();
        let t_end = footsteps.last().map_or(0.0, |f| f.t).max(0.0) + st.final_hold;
        let com = com_reference(&self.mpc, &footsteps, before, com_x, com_y, t_end);
        let start_heading = match poly.as_slice() {
            [a, b, ..] => (b[1] - a[1]).atan2(b[0] - a[0]),
            _ => 0.0,
        };
        let mut plan = WalkPlan {
            path: poly,
            path_length: path.length,
            segments: path.elements,
            footsteps,
            initial_swing_foot: initial_swing.map(|p| Foothold {
                x: p[0],
                y: p[1],
                side: first_side.other(),
                t: 0.0,
                s: 0.0,
            }),
            midpoints,
            com,
            inflation_radius: st.inflation_radius,
            step_time: st.step_time,
            com_height: st.com_height,
            gravity: st.gravity,
            mpc_period: st.mpc_period,
            turn_windows,
            start_heading,
            headings: Vec::new(),
            xi_end: Vec::new(),
        };
        plan.derive_steps();
        Ok(plan)
    }
}
