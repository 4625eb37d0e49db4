//! Runs `scenarios/indoor_sandbox.toml` (the tb3_sandbox map, weaving between the posts, inflation 0.2 m)
//! through [`runner::run_scenario`], the code path of `cargo xtask run-scenario indoor_sandbox`, and asserts
//! every expectation of its `[expect]` table: no fall, goal within 0.5 m, every touchdown in free space.

#[test]
fn indoor_sandbox_meets_its_expectations() {
    let s = e2e_tests::assert_scenario_meets_expectations("indoor_sandbox");
    assert_eq!(
        s.footholds_checked, s.steps,
        "touchdowns checked {} of {}",
        s.footholds_checked, s.steps
    );
}
