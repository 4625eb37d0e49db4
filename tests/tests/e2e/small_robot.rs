//! The second robot (robots/small.toml: 2 kg, 0.30 m legs, no ankles) walks with the paper's scenarios scaled
//! by the rules of docs/robot.md and no other change: no level knows which robot it drives.

use e2e_tests::{assert_scenario_meets_expectations, run_scenario_edited, run_scenario_with};

/// Every expectation of `run` holds but `failing`, which fails (`why` says what its passing would mean); at
/// least `checked` expectations were checked.
fn only_this_expectation_fails(
    run: &runner::closed_loop::ClosedLoop,
    failing: &str,
    why: &str,
    checked: usize,
) {
    let summary = run.summary();
    for e in &summary.expectations {
        if e.name == failing {
            assert!(!e.ok, "{why}: {e:?}");
        } else {
            assert!(e.ok, "{}: {e:?}", summary.scenario);
        }
    }
    assert!(
        summary.expectations.len() >= checked,
        "{} expectations checked, {checked} expected",
        summary.expectations.len()
    );
}

#[test]
fn the_small_robot_steps_in_place() {
    assert_scenario_meets_expectations("small_stepping_in_place");
}

/// After the scaled push it does not fall, but its lateral touchdown state does not come back into the recovery
/// ball (1 cm, 3 cm/s) within the 3.06 s asked: the feet wander by up to ±16 cm before settling. Without the
/// pad's torsional friction it did recover (2.8 s), but then it turned about its stance foot while walking
/// (below). A known gap: this test fails when the recovery starts to pass, so the gap is closed on purpose.
#[test]
fn the_small_robot_survives_the_scaled_push_but_recovers_late() {
    let run = run_scenario_with("small_push_recovery", "");
    // no_fall, min_steps and the recovery.
    only_this_expectation_fails(
        &run,
        "recover_within_s",
        "the recovery gap closed; make it a plain expectation",
        3,
    );
}

/// Walking forward it covers the distance at the speed with little lateral drift and keeps its heading within
/// 0.3 rad, with the rubber pad's torsional friction (`[ground] torsional_friction_m = 0.01`). Negative control:
/// the same walk on a bare point foot (μ_t = 0) fails the heading, since a point contact carries no yaw moment
/// and without hip yaw the torso's yaw is not controllable in single support (docs/robot.md); everything else
/// still passes there.
#[test]
fn the_small_robot_walks_forward_and_keeps_its_heading_only_with_torsional_friction() {
    assert_scenario_meets_expectations("small_walk_forward");
    let bare = run_scenario_edited("small_walk_forward", "", |s| {
        s.ground.torsional_friction_m = 0.0;
    });
    // no_fall, distance, speed, lateral drift and heading.
    only_this_expectation_fails(
        &bare,
        "max_heading_drift_rad",
        "a bare point foot held its heading",
        5,
    );
}
