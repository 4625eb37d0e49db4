//! Runs `scenarios/walk_forward.toml` through [`runner::run_scenario`], the code path of
//! `cargo xtask run-scenario walk_forward`, and asserts every expectation of its `[expect]` table.

#[test]
fn walk_forward_meets_its_expectations() {
    let path = e2e_tests::repo_path("scenarios/walk_forward.toml");
    let scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    let out = std::env::temp_dir().join(format!("e2e-walk_forward-{}", std::process::id()));
    let report = runner::run_scenario(&path, &scenario, &out, &mut |_| {})
        .unwrap_or_else(|e| panic!("run: {e}"));
    let s = &report.summary;
    assert!(
        !s.expectations.is_empty(),
        "the scenario must state expectations"
    );
    for e in &s.expectations {
        assert!(
            e.ok,
            "expectation {} failed: value {}, limit {}\n{}",
            e.name,
            e.value,
            e.limit,
            runner::summary_table(s)
        );
    }
    assert!(
        report.files.report.is_file() && report.files.log.is_file(),
        "outputs written: {:?}",
        report.files
    );
    let _ = std::fs::remove_dir_all(&out);
}
