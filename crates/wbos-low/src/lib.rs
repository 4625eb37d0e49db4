#![doc = include_str!("../README.md")]
#![deny(missing_docs)]
// Index loops are the clearest form of the small matrix kernels and recursions here.
#![allow(clippy::needless_range_loop)]

use nalgebra::DVector;

pub mod axis_rotation;
pub mod config;
pub mod controller;
pub mod deflation;
pub mod direct;
pub mod dynamics;
pub mod error;
pub mod foot_placement;
pub mod gait;
mod gram;
pub mod linalg;
pub mod load;
pub mod model;
mod momentum;
pub mod projection;
pub mod spatial;
pub mod step_over;
pub mod step_timing;
pub mod swing;
pub mod swing_contact;
pub mod tasks;

pub use config::{
    base_pose, integrate, integrate_into, q_from_world, set_base_acceleration_from_world,
    v_from_world, world_acceleration_of_base, world_twist_of_base,
};
pub use controller::{
    ControllerError, MAX_TASKS, WbosController, WbosOutput, WbosSettings, WbosStatus, wrap_angle,
};
pub use dynamics::{
    DynamicsData, bias_forces, center_of_mass, com_jacobian, compute_all_terms, crba,
    forward_kinematics, gravity_forces, kinematics, link_rotation, point_jacobian,
    point_jacobian_dot_v, point_jacobian_in_data, point_jacobian_linear_into, point_position,
    point_velocity, rnea,
};
pub use error::{DynamicsError, ModelError, SettingsError};
pub use foot_placement::{
    FootPlacement, FootPlacementInput, FootPlacementSettings, PlanTarget, place_foot,
    place_foot_on_plan,
};
pub use gait::{GaitEvent, GaitPhase, GaitSettings, GaitStateMachine};
pub use load::{LoadOptions, LoadWarning, LoadedModel, WarningKind};
pub use model::{Joint, JointKind, LinkId, RobotModel};
pub use projection::{FailReason, Projection, ProjectionSettings, Route, SolveStatus};
pub use step_over::{
    StepOverKind, StepOverSettings, clear_of_edge, step_over_landing, step_over_target,
};
pub use step_timing::{StepClock, StepTiming, StepTimingSettings, adapt_step_timing};
pub use swing::{SwingSettings, swing_target};
pub use swing_contact::{ContactScreen, Screened, SwingFootContact};
pub use tasks::{Pd, PointTarget, ScalarTarget, TaskGains, TaskTargets};

/// A whole-body controller: robot state `(q, v)`, contact state and task targets in; joint torques, a status
/// and diagnostics (task errors, implied contact force) out, as a reference into the controller.
pub trait WholeBodyController {
    /// Contact state: which feet carry the robot ([`biped_core::Support`]) for the WBOS controller.
    type Contact;
    /// Task targets.
    type Targets;
    /// Output: torques, status and diagnostics.
    type Output;

    /// One control tick. Never panics on bad input or numerical failure: the output's status says what
    /// happened.
    fn compute(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        contact: &Self::Contact,
        targets: &Self::Targets,
    ) -> &Self::Output;
}

impl WholeBodyController for WbosController {
    type Contact = biped_core::Support;
    type Targets = TaskTargets;
    type Output = WbosOutput;

    fn compute(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        contact: &biped_core::Support,
        targets: &TaskTargets,
    ) -> &WbosOutput {
        WbosController::compute(self, q, v, *contact, targets)
    }
}
