//! Runs `scenarios/walk_forward.toml` through [`runner::run_scenario`], the code path of
//! `cargo xtask run-scenario walk_forward`, and asserts every expectation of its `[expect]` table.

#[test]
fn walk_forward_meets_its_expectations() {
    e2e_tests::assert_scenario_meets_expectations("walk_forward");
}
