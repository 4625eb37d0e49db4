//! End-to-end and cross-crate tests of the workspace live in `tests/tests/e2e/` (one test binary, `--test e2e`);
//! this library holds the helpers they share.
#![deny(missing_docs)]

/// The repository root (the folder holding `robots/`, `maps/` and `scenarios/`).
pub fn repo_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default()
}

/// Path of a file under the repository root.
pub fn repo_path(relative: &str) -> std::path::PathBuf {
    repo_root().join(relative)
}

/// Runs `scenarios/<name>.toml` with `extra` TOML appended (extra tables such as `[actuation]`) in the closed
/// loop, to its end or a fall, and returns the loop with its rows, steps and summary.
pub fn run_scenario_with(name: &str, extra: &str) -> runner::closed_loop::ClosedLoop {
    run_scenario_edited(name, extra, |_| {})
}

/// [`run_scenario_with`], with `edit` applied to the parsed scenario before the run (e.g. another height
/// controller, a shorter duration).
pub fn run_scenario_edited(
    name: &str,
    extra: &str,
    edit: impl FnOnce(&mut runner::Scenario),
) -> runner::closed_loop::ClosedLoop {
    let path = repo_path(&format!("scenarios/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("scenario file: {e}"))
        + "\n"
        + extra;
    let mut s =
        runner::Scenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("scenario: {e}"));
    edit(&mut s);
    let mut sim =
        runner::closed_loop::ClosedLoop::new(&s, &path).unwrap_or_else(|e| panic!("setup: {e}"));
    sim.run(&mut |_| {});
    sim
}

/// Runs `scenarios/<name>.toml` through [`runner::run_scenario`] — the code path of
/// `cargo xtask run-scenario <name>` — and panics, printing the summary table, unless the scenario states
/// expectations and every one of them holds and the report and log were written. Returns the summary.
pub fn assert_scenario_meets_expectations(name: &str) -> runner::Summary {
    assert_scenario_meets_expectations_on(name, None)
}

/// [`assert_scenario_meets_expectations`] on the plant `plant` (`None`: the scenario's), with the
/// scenario's controller settings unchanged.
pub fn assert_scenario_meets_expectations_on(
    name: &str,
    plant: Option<runner::plant_choice::PlantKind>,
) -> runner::Summary {
    let path = repo_path(&format!("scenarios/{name}.toml"));
    let mut scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    if let Some(p) = plant {
        scenario.plant = p;
    }
    let out = std::env::temp_dir().join(format!(
        "e2e-{name}-{}-{}",
        scenario.plant.name(),
        std::process::id()
    ));
    let report = runner::run_scenario(&path, &scenario, &out, &mut |_| {})
        .unwrap_or_else(|e| panic!("run: {e}"));
    let s = report.summary;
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
            runner::summary_table(&s)
        );
    }
    assert!(
        report.files.report.is_file() && report.files.log.is_file() && report.files.steps.is_file(),
        "outputs written: {:?}",
        report.files
    );
    if scenario.route.map.is_some() {
        // A walk on a map shows the map, the plan and the walked footholds, inlined in the report.
        let first = report.files.plots.first().and_then(|p| p.file_name());
        assert_eq!(
            first.and_then(|n| n.to_str()),
            Some("walk_map.png"),
            "plots: {:?}",
            report.files.plots
        );
        let html = std::fs::read_to_string(&report.files.report).unwrap_or_default();
        assert!(
            html.contains("<h3>walk_map.png</h3>"),
            "the report shows the walk on the map"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
    s
}
