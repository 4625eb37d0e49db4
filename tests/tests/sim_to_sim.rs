//! Sim-to-sim: the closed-loop scenarios that pass on rapier (their own tests) pass on the MuJoCo
//! plant too, with the same controller settings (feature `mujoco`; `.ci/run` turns it on).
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

#[test]
fn indoor_walk_on_mujoco() {
    on_mujoco("indoor_walk");
}
