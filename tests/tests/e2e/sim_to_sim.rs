//! Sim-to-sim: the closed-loop scenarios that pass on rapier (their own tests) on the MuJoCo plant,
//! with the same controller settings (feature `mujoco`; `.ci/run` turns it on). Three of the five do
//! not pass on MuJoCo yet; they are ignored with the finding (docs/biped-sim.md, "The two plants side
//! by side") and run with `--ignored`.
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
#[ignore = "finding: on MuJoCo the 4.2 N·s push is recovered in 5.3 s, the scenario allows 5 s (rapier 2.4 s)"]
fn push_recovery_on_mujoco() {
    on_mujoco("push_recovery");
}

#[test]
#[ignore = "finding: on MuJoCo the robot falls at the unknown box (t ≈ 5 s); rapier steps over it"]
fn unknown_obstacle_on_mujoco() {
    on_mujoco("unknown_obstacle");
}

#[test]
#[ignore = "finding: on MuJoCo the indoor walk falls after 54 s and 19.6 m, before the goal"]
fn indoor_walk_on_mujoco() {
    on_mujoco("indoor_walk");
}
