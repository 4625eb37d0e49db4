//! Runs `scenarios/stepping_in_place.toml` through [`runner::run_scenario`], the code path of
//! `cargo xtask run-scenario stepping_in_place`, and asserts every expectation of its `[expect]` table.

#[test]
fn stepping_in_place_meets_its_expectations() {
    let s = e2e_tests::assert_scenario_meets_expectations("stepping_in_place");
    // The placement tracks the planned footholds, so stepping in place holds its position: 20 s of stepping
    // drifted 0.9 m forward with the plain capture-point rule (velocity feedback only); with position feedback
    // it stays within a few centimetres. 0.1 m leaves room for the first step (it lands ~15 cm ahead, the CoM
    // having tipped forward during the weight shift) without admitting a drift.
    assert!(
        s.distance_m.abs() < 0.1 && s.lateral_drift_m.abs() < 0.1,
        "position drift: forward {} m, lateral {} m (limit 0.1 m)",
        s.distance_m,
        s.lateral_drift_m
    );
}
