//! The robot-description part of `inspect-model` (a `robots/<name>.toml` instead of a URDF): the description's
//! checks (runner's `Robot::load`) and the scaling factors of docs/robot.md against the paper's robot.

use runner::robot::Robot;

/// Leg length of the paper's robot, hip pitch axis to ankle axis `[m]` (robots/biped.toml).
const REFERENCE_LEG_M: f64 = 0.80;
/// Mass of the paper's robot `[kg]` (docs/robot.md).
const REFERENCE_MASS_KG: f64 = 29.3;

/// The description as JSON, with its sole depth and the dynamic-similarity factors that scale the paper's
/// robot's settings to this one (λ = leg length / 0.80 m; lengths × λ, times × √λ, kp × 1/λ, kd × 1/√λ,
/// impulses × (m / 29.3 kg) √λ, torques × (m / 29.3 kg) λ).
pub fn describe(robot: &Robot, total_mass_kg: f64) -> serde_json::Value {
    let d = &robot.description;
    let lambda = d.leg_length_m / REFERENCE_LEG_M;
    let mass = total_mass_kg / REFERENCE_MASS_KG;
    let roles =
        |leg: &runner::robot::LegDescription| -> serde_json::Map<String, serde_json::Value> {
            leg.roles()
                .into_iter()
                .map(|(role, joint)| (role.to_owned(), joint.into()))
                .collect()
        };
    serde_json::json!({
        "name": d.name,
        "urdf": robot.urdf_path,
        "torso_link": d.torso_link,
        "feet": { "left": d.feet.left, "right": d.feet.right },
        "sole_depth_m": robot.sole_depth(biped_core::Side::Left).ok(),
        "legs": { "left": roles(&d.legs.left), "right": roles(&d.legs.right) },
        "standing_joint_positions_rad": d.standing.joint_positions_rad,
        "com_height_m": d.com_height_m,
        "leg_length_m": d.leg_length_m,
        "scaling_from_biped": {
            "length": lambda,
            "time": lambda.sqrt(),
            "speed": lambda.sqrt(),
            "kp": 1.0 / lambda,
            "kd": 1.0 / lambda.sqrt(),
            "impulse": mass * lambda.sqrt(),
            "torque": mass * lambda,
        },
    })
}
