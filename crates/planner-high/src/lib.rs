//! # planner-high — the high level of the hierarchy (paper, Section 3)
//!
//! Turns a known indoor occupancy map (ROS `map_server` YAML + image, [`OccupancyGrid`]), a start and a goal
//! into a [`WalkPlan`]: an A* path on the inflated grid, straight segments joined by arcs (Fig. 4b), footholds
//! (CoPs) alternating left and right and their midpoints (Eq. 5), optimised turning footholds (Eq. 6, a convex
//! QP), and the CoM reference of the LIPM jerk MPC (Eq. 1–4; [`LipmMpc`] closed form, [`ConstrainedMpc`]
//! with CoP boxes and jerk bounds by a dual active-set method, [`ClarabelMpc`] its clarabel reference; all
//! three are a [`JerkMpc`] whose `solve` returns `Result<`[`MpcSolveInfo`]`, `[`MpcError`]`>`).
//! The [`Planner`] owns the inflated map and the MPC gains; each plan is a new immutable value.
//! The formulation of each step is written out in `docs/planner.md`.
#![deny(missing_docs)]
// Numeric loops index several parallel arrays at once; iterator chains would hide the equations.
#![allow(clippy::needless_range_loop)]

pub mod astar;
pub mod com_ref;
mod error;
pub mod footsteps;
pub mod inflate;
pub mod map;
pub mod mpc;
pub mod mpc_clarabel;
pub mod mpc_dual;
pub mod mpc_qp;
pub mod path;
mod planner;
mod settings;
mod steps;
mod walkplan;

/// A planar point in the world frame `[m]` (x forward, y left).
pub type Point2 = [f64; 2];

pub use error::SettingsError;
pub use inflate::InflatedGrid;
pub use map::{Cell, MapError, MapMeta, MapMode, OccupancyGrid};
pub use mpc::{
    AxisState, JerkMpc, LipmMpc, MpcConstraint, MpcError, MpcSettings, MpcSolveInfo, MpcStatus,
};
pub use mpc_clarabel::{ClarabelMpc, QpForm};
pub use mpc_dual::{ConstrainedMpc, ConstrainedMpcModel};
pub use mpc_qp::MpcBounds;
pub use path::{Path, PathElement};
pub use planner::{FootstepPlanner, PlanError, PlanStart, Planner};
pub use settings::PlannerSettings;
pub use steps::{PlannedStep, end_of_step_capture_points};
pub use walkplan::{ComSample, Foothold, TurnWindow, WalkPlan};
