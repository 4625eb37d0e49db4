//! Sim-to-sim: the closed-loop scenarios that pass on rapier (their own tests) on the MuJoCo plant,
//! with the same controller settings (feature `mujoco`; `.ci/run` turns it on). All five pass with
//! their `[expect]` tables, and so does the hip-yaw robot's `indoor_walk_yaw` (docs/biped-sim.md,
//! "The two plants side by side"). `indoor_walk` was a known gap until the oscillation amplitude was
//! bounded by the stance load (docs/robustness.md): it fell at t ≈ 72 s on MuJoCo.
#![cfg(feature = "mujoco")]

use e2e_tests::assert_scenario_meets_expectations_on;
use runner::plant_choice::PlantKind;

fn on_mujoco(name: &str) {
    let s = assert_scenario_meets_expectations_on(name, Some(PlantKind::Mujoco));
    assert_eq!(s.plant, "mujoco", "summary.json names the plant");
    eprintln!("{}", runner::summary_table(&s));
}

#[test]
fn stepping_in_place_on_mujoco() {
    on_mujoco("stepping_in_place");
}

#[test]
fn walk_forward_on_mujoco() {
    on_mujoco("walk_forward");
}

#[test]
fn push_recovery_on_mujoco() {
    on_mujoco("push_recovery");
}

#[test]
fn unknown_obstacle_on_mujoco() {
    on_mujoco("unknown_obstacle");
}

/// The main job: the 6-joint robot on the depot route. It has no hip yaw, so its heading is set by how
/// the soles slip (1.35 rad off the plan at worst on both plants), and it fell on MuJoCo at t ≈ 72 s
/// until the stance-load cap; measured after it: goal 0.009 m, and the same with the start moved by
/// ±1–3 mm (6 of 6 on each plant).
#[test]
fn indoor_walk_on_mujoco() {
    on_mujoco("indoor_walk");
}

/// The hip-yaw variant of the robot (robots/biped_yaw.toml, issue 16) walks the same depot route on
/// MuJoCo, facing the path at every touchdown within the scenario's 0.2 rad (measured 0.192 rad, goal
/// 0.037 m): where the 6-joint robot crabs through the turns.
#[test]
fn indoor_walk_yaw_on_mujoco() {
    on_mujoco("indoor_walk_yaw");
}
