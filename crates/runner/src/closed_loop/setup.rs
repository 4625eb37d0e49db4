//! Setting up the stages from a scenario: the levels' settings, the checks between plant and model, the
//! facts of the robot the stages need.

use std::path::Path;

use biped_sim::{Plant, RobotSpec};
use nalgebra::Vector3;
use wbos_low::{RobotModel, WbosSettings};

use biped_core::Side;

use crate::error::RunError;
use crate::robot::Robot;
use crate::scenario::Scenario;
use crate::stages::{
    Estimator, EstimatorKind, GroundTruth, KinematicInertial, KinematicInertialSettings,
};

/// A level's refusal of its setup.
pub(super) fn error(level: &'static str, e: impl std::fmt::Display) -> RunError {
    RunError::Setup {
        level,
        message: e.to_string(),
    }
}

/// The plant and the model must order the moving joints the same way.
pub(super) fn check_joint_order<P: Plant>(plant: &P, model: &RobotModel) -> Result<(), RunError> {
    let plant_names: Vec<&str> = plant.joint_info().iter().map(|j| j.name.as_str()).collect();
    let model_names: Vec<&str> = model.joint_names().iter().map(String::as_str).collect();
    if plant_names != model_names {
        return Err(error(
            "runner",
            format!("joint order differs: plant {plant_names:?}, model {model_names:?}"),
        ));
    }
    Ok(())
}

/// The scenario's estimator, started at the plant's initial state `s0` (the kinematic-inertial one on the
/// controller's model and its feet).
pub(super) fn estimator(
    s: &Scenario,
    model: &RobotModel,
    wbos: &wbos_low::WbosController,
    robot: &Robot,
    s0: &biped_sim::Sensed,
) -> Estimator {
    match s.estimator {
        EstimatorKind::GroundTruth => {
            Estimator::GroundTruth(GroundTruth::new(model.nq(), model.nv()))
        }
        EstimatorKind::KinematicInertial => {
            Estimator::KinematicInertial(Box::new(KinematicInertial::new(
                model,
                [wbos.foot_link(Side::Left), wbos.foot_link(Side::Right)],
                Vector3::from(robot.description.feet.left.contact_point_m),
                KinematicInertialSettings::default(),
                s0,
            )))
        }
    }
}

/// The WBOS settings of the scenario's robot: its feet and contact point (the robot description), the
/// scenario's task gains, else the robot's, else wbos-low's defaults; the yaw tasks as the scenario says, else
/// on for a robot with hip yaw.
pub(super) fn wbos_settings(s: &Scenario, robot: &Robot) -> WbosSettings {
    let d = &robot.description;
    WbosSettings {
        gains: s.gains.or(d.gains).unwrap_or_default(),
        left_foot_link: d.feet.left.link.clone(),
        right_foot_link: d.feet.right.link.clone(),
        contact_point: Vector3::from(d.feet.left.contact_point_m),
        yaw_tasks: s.yaw_tasks.unwrap_or(d.has_hip_yaw()),
        // A contact that carries a yaw moment (the ground's torsional friction) holds the stance foot's yaw.
        yaw_contact: s.ground.torsional_friction_m > 0.0,
        ..WbosSettings::default()
    }
}

/// Height of the feet's contact points above their soles `[m]` ([`Robot::sole_depth`]).
pub(super) fn sole_depth(robot: &Robot) -> Result<f64, RunError> {
    robot
        .sole_depth(biped_core::Side::Left)
        .map_err(|e| error("runner", e))
}

/// Every push names a link of the robot (else the push would only fail when it fires, mid-run).
pub(super) fn check_push_links(
    spec: &RobotSpec,
    s: &Scenario,
    scenario_path: &Path,
) -> Result<(), RunError> {
    for (k, p) in s.pushes.iter().enumerate() {
        let Some(link) = &p.link else { continue }; // The torso link, checked with the description.
        if spec.link_index(link).is_none() {
            let links: Vec<&str> = spec.links.iter().map(|l| l.name.as_str()).collect();
            return Err(crate::error::ScenarioError::Invalid {
                path: scenario_path.to_path_buf(),
                field: format!("push[{k}].link"),
                reason: format!(
                    "the robot has no link `{}`; its links: {}",
                    link,
                    links.join(", ")
                ),
            }
            .into());
        }
    }
    Ok(())
}

/// An upper bound of the steps of a run (each lasts at least `min_swing_fraction` of half a step time), so
/// that recording them allocates nothing after setup.
pub(super) fn step_capacity(s: &Scenario) -> usize {
    let shortest = (s.gait.min_swing_fraction * 0.5 * s.walking.step_time_s).max(1e-3);
    ((s.duration_s / shortest).ceil() as usize)
        .saturating_add(8)
        .min(1 << 22)
}
