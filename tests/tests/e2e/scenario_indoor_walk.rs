//! Runs `scenarios/indoor_walk.toml` (the depot map, (3, 12) → (25, 4.4), 4 arcs) through
//! [`runner::run_scenario`], the code path of `cargo xtask run-scenario indoor_walk`, and asserts every
//! expectation of its `[expect]` table: no fall, goal within 0.5 m, every touchdown in free space of the
//! planner's inflated map.

#[test]
fn indoor_walk_meets_its_expectations() {
    let s = e2e_tests::assert_scenario_meets_expectations("indoor_walk");
    // Every touchdown was checked against the map (not a vacuous expectation).
    assert_eq!(
        s.footholds_checked, s.steps,
        "touchdowns checked {} of {}",
        s.footholds_checked, s.steps
    );
}
