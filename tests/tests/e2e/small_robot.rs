//! The second robot (robots/small.toml: 2 kg, 0.30 m legs, no ankles) walks with the paper's scenarios scaled
//! by the rules of docs/robot.md and no other change: no level knows which robot it drives.

use e2e_tests::{assert_scenario_meets_expectations, run_scenario_with};

#[test]
fn the_small_robot_steps_in_place() {
    assert_scenario_meets_expectations("small_stepping_in_place");
}

#[test]
fn the_small_robot_recovers_from_the_scaled_push() {
    assert_scenario_meets_expectations("small_push_recovery");
}

/// Walking forward it covers the distance at the speed with little lateral drift, but its torso turns about
/// the stance foot: a point foot carries no yaw moment, the two 1 cm spheres only while both touch, and without
/// hip yaw the torso's yaw is not controllable in single support (docs/robot.md). The heading expectation is a
/// known gap: this test fails when it starts to pass, so that the gap is closed on purpose.
#[test]
fn the_small_robot_walks_forward_but_its_heading_drifts() {
    let run = run_scenario_with("small_walk_forward", "");
    let summary = run.summary();
    for e in &summary.expectations {
        if e.name == "max_heading_drift_rad" {
            assert!(
                !e.ok,
                "the heading gap closed; make it a plain expectation: {e:?}"
            );
        } else {
            assert!(e.ok, "small_walk_forward: {e:?}");
        }
    }
    assert!(
        summary.expectations.len() >= 5,
        "no_fall, distance, speed, lateral drift and heading were checked"
    );
}
