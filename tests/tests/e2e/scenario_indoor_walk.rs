//! Runs `scenarios/indoor_walk.toml` (the depot map, (3, 12) → (25, 4.4), 4 arcs) through
//! [`runner::run_scenario`], the code path of `cargo xtask run-scenario indoor_walk`, and asserts every
//! expectation of its `[expect]` table: no fall, goal within 0.5 m, every touchdown in free space of the
//! planner's inflated map; and, as the negative control of `hip_yaw_walk`, that this robot without hip yaw
//! does not face the path at its touchdowns.

#[test]
fn indoor_walk_meets_its_expectations() {
    let s = e2e_tests::assert_scenario_meets_expectations("indoor_walk");
    // Every touchdown was checked against the map (not a vacuous expectation).
    assert_eq!(
        s.footholds_checked, s.steps,
        "touchdowns checked {} of {}",
        s.footholds_checked, s.steps
    );
    // The negative control of `hip_yaw_walk`: without hip yaw the torso cannot turn against its stance foot,
    // so the paper's robot crabs through the turns and misses the hip-yaw robot's 0.2 rad bound on the
    // heading at touchdowns (by more than a radian in the 90° turn into the aisle, docs/robot.md).
    assert!(
        s.heading_error_touchdown_max_abs_rad > 0.2,
        "heading error at touchdowns {} rad",
        s.heading_error_touchdown_max_abs_rad
    );
}
