//! # planner-high — the high level of the hierarchy (paper, Section 3)
//!
//! Turns a known indoor occupancy map (ROS `map_server` YAML + image), a start and a goal into a
//! [`WalkPlan`]: an A* path on the inflated grid, straight segments joined by arcs (Fig. 4), footholds
//! (CoPs) and their midpoints (Eq. 5), optimised turning footholds (Eq. 6), and the CoM reference of the
//! LIPM jerk MPC (Eq. 1–4).
//!
//! Status: skeleton. The public trait below is the contract; its implementation is tracked in the
//! planner-high issue.
#![deny(missing_docs)]

/// A planar point in the world frame `[m]` (x forward, y left).
pub type Point2 = [f64; 2];

/// Immutable result of planning: path, footholds, midpoints and CoM reference.
///
/// Skeleton: the fields are defined by the planner-high issue.
#[derive(Debug, Clone, Default)]
pub struct WalkPlan {
    /// Path polyline in the world frame `[m]`.
    pub path_world: Vec<Point2>,
}

/// A planner from a start to a goal on a map it owns.
pub trait FootstepPlanner {
    /// The error type of planning (start or goal off the map, in an obstacle, unreachable, …).
    type Error: std::error::Error;

    /// Plans a walk from `start_world` to `goal_world` `[m]`.
    fn plan(&self, start_world: Point2, goal_world: Point2) -> Result<WalkPlan, Self::Error>;
}
