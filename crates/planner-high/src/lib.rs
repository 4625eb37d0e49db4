#![doc = include_str!("../README.md")]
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
