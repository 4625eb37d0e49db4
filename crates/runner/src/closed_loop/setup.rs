//! Setting up the stages from a scenario: the levels' settings, the checks between plant and model, the
//! facts of the robot the stages need.

use std::path::Path;

use biped_sim::{Plant, RobotSpec, ShapeSpec};
use wbos_low::{FootPlacementSettings, RobotModel, SwingSettings, WbosSettings, tasks::Pd};

use crate::error::RunError;
use crate::scenario::Scenario;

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

/// The WBOS settings with the scenario's task gains.
pub(super) fn wbos_settings(s: &Scenario) -> WbosSettings {
    let g = &s.gains;
    let mut ws = WbosSettings::default();
    ws.gains.com_height = Pd::new(g.com_kp, g.com_kd);
    ws.gains.torso_pitch = Pd::new(g.torso_kp, g.torso_kd);
    ws.gains.torso_roll = Pd::new(g.torso_kp, g.torso_kd);
    ws.gains.swing_foot = Pd::new(g.swing_kp, g.swing_kd);
    ws
}

/// The limits of Eq. (45)'s Ω from the scenario: reach l, no leg crossing (8 cm between the feet), the step
/// box; validated by wbos-low.
pub(super) fn placement_settings(s: &Scenario) -> Result<FootPlacementSettings, RunError> {
    let w = &s.walking;
    let placement = FootPlacementSettings {
        reach: w.reach_m,
        min_width: 0.08,
        max_width: w.max_width_m,
        max_step_length: w.max_step_m,
        position_decay: w.position_decay,
        ..FootPlacementSettings::default()
    };
    placement.validate().map_err(|e| error("wbos-low", e))?;
    Ok(placement)
}

/// The swing reference's settings from the scenario; validated by wbos-low.
pub(super) fn swing_settings(s: &Scenario) -> Result<SwingSettings, RunError> {
    let swing = SwingSettings {
        apex_height: s.walking.swing_height_m,
        end_depth: s.walking.touchdown_depth_m,
    };
    swing.validate().map_err(|e| error("wbos-low", e))?;
    Ok(swing)
}

/// Height of the feet's contact points (the foot link origins, on the ankle axes) above their soles [m]: the
/// depth of the lowest (axis-aligned) collision box below the link origin of the foot `foot_link`, from the
/// URDF.
pub(super) fn sole_depth(urdf: &Path, foot_link: &str) -> Result<f64, RunError> {
    let spec = RobotSpec::from_urdf_path(urdf).map_err(|e| error("biped-sim", e))?;
    let foot = spec
        .links
        .iter()
        .find(|l| l.name == foot_link)
        .ok_or_else(|| {
            error(
                "runner",
                format!("the robot has no foot link `{foot_link}`"),
            )
        })?;
    foot.collisions
        .iter()
        .filter_map(|c| match c.shape {
            ShapeSpec::Box { size } => {
                Some(-(c.iso_link_shape.translation.vector.z - 0.5 * size.z))
            }
            _ => None,
        })
        .reduce(f64::max)
        .ok_or_else(|| {
            error(
                "runner",
                format!("the foot link `{foot_link}` has no collision box"),
            )
        })
}

/// An upper bound of the steps of a run (each lasts at least `min_swing_fraction` of half a step time), so
/// that recording them allocates nothing after setup.
pub(super) fn step_capacity(s: &Scenario) -> usize {
    let w = &s.walking;
    let shortest = (w.min_swing_fraction * 0.5 * w.step_time_s).max(1e-3);
    ((s.duration_s / shortest).ceil() as usize)
        .saturating_add(8)
        .min(1 << 22)
}
