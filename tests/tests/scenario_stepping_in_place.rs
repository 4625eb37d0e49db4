//! Runs `scenarios/stepping_in_place.toml` through [`runner::run_scenario`], the code path of
//! `cargo xtask run-scenario stepping_in_place`, and asserts every expectation of its `[expect]` table.

#[test]
fn stepping_in_place_meets_its_expectations() {
    e2e_tests::assert_scenario_meets_expectations("stepping_in_place");
}
