//! Runs `scenarios/walk_forward.toml` through [`runner::run_scenario`], the code path of
//! `cargo xtask run-scenario walk_forward`, and asserts every expectation of its `[expect]` table.

#[test]
fn walk_forward_meets_its_expectations() {
    let s = e2e_tests::assert_scenario_meets_expectations("walk_forward");
    // The touchdowns follow the planned footholds by step index: the mean distance from the planned foothold
    // stays small (the first two steps land 10–20 cm off, the rest within a few centimetres; with the plain
    // capture-point rule the robot fell 2 m behind its footholds over the walk).
    assert!(
        s.foothold_error_mean_m < 0.08,
        "mean touchdown error {} m (max {} m), limit 0.08 m",
        s.foothold_error_mean_m,
        s.foothold_error_max_m
    );
}
