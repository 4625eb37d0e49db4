//! Closed-loop outcomes other than a passing walk, through [`runner::run_scenario`] (the code path of
//! `cargo xtask run-scenario`): a fall ends the run cleanly with its outputs written and a failed
//! expectation (the exit-code-1 path); bad input is an error (the exit-code-2 path); replanning from the
//! robot's state is logged and keeps the walk going.

use std::path::{Path, PathBuf};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("runner-outcomes-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Writes `text` as `<dir>/<name>.toml` and loads it.
fn scenario(dir: &Path, name: &str, text: &str) -> (PathBuf, runner::Scenario) {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("scenario written");
    let s = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    (path, s)
}

const ROBOT: &str = "robot = \"robots/biped.urdf\"\n";

/// A 200 N·s sideways shove (2000 N for 0.1 s, ~7 m/s for a 29 kg robot) while stepping in place: the run
/// must end early with `fell = true` and a reason, every output still written, `no_fall` failed and
/// `all_ok()` false (what `cargo xtask run-scenario` turns into exit code 1).
#[test]
fn a_huge_push_is_a_fall_with_outputs_and_a_failed_expectation() {
    let dir = temp_dir("fall");
    let (path, s) = scenario(
        &dir,
        "shove",
        &format!(
            "{ROBOT}duration_s = 4.0\n[gait]\nstand_time = 0.3\n[[push]]\nt_s = 1.0\nforce_n = [0.0, 2000.0, 0.0]\nduration_s = 0.1\n[expect]\nno_fall = true\nmin_steps = 5\n"
        ),
    );
    let out = dir.join("out");
    let report = runner::run_scenario(&path, &s, &out, &mut |_| {}).expect("a fall is an outcome");
    let m = &report.summary;
    assert!(m.fell, "fell: {m:?}");
    assert!(m.fall_reason.is_some(), "a reason is given");
    assert!(
        m.sim_time_s > 1.0 && m.sim_time_s < 4.0,
        "stopped after the push and before the end: {} s",
        m.sim_time_s
    );
    let no_fall = m.expectations.iter().find(|e| e.name == "no_fall");
    assert_eq!(no_fall.map(|e| e.ok), Some(false), "{:?}", m.expectations);
    assert!(!m.all_ok());
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&report.files.summary).expect("summary.json written"),
    )
    .expect("valid JSON");
    assert_eq!(json["fell"], true);
    let log = std::fs::read_to_string(&report.files.log).expect("log.csv written");
    // One row per tick up to the fall (header + rows).
    let rows = log.lines().count() - 1;
    let expected = (m.sim_time_s * 1000.0).round() as usize;
    assert!(
        rows.abs_diff(expected) <= 1,
        "{rows} rows for {} s",
        m.sim_time_s
    );
    assert!(report.files.report.is_file() && report.files.steps.is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad input is an error naming the problem, never an outcome: an unknown scenario name, a malformed file,
/// and a map that does not exist (what the xtask turns into exit code 2).
#[test]
fn bad_input_is_an_error_that_names_the_problem() {
    let err = runner::scenario::locate("no_such_scenario_at_all").expect_err("unknown name");
    assert!(err.to_string().contains("no_such_scenario_at_all"), "{err}");
    let dir = temp_dir("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        format!("{ROBOT}duration_s = 2.0\n[walking]\nstep_time = 0.3\n"),
    )
    .expect("written");
    let err = runner::Scenario::load(&bad).expect_err("unknown key");
    assert!(
        err.to_string().contains("step_time") && err.to_string().contains("bad.toml"),
        "{err}"
    );
    let (path, s) = scenario(
        &dir,
        "nomap",
        &format!(
            "{ROBOT}duration_s = 2.0\n[route]\nmap = \"maps/nowhere.yaml\"\ngoal = [1.0, 0.0]\n"
        ),
    );
    let err =
        runner::run_scenario(&path, &s, &dir.join("out"), &mut |_| {}).expect_err("missing map");
    assert!(
        err.to_string().contains("route.map") && err.to_string().contains("nowhere.yaml"),
        "{err}"
    );
    assert!(
        !dir.join("out").join("summary.json").exists(),
        "no outputs for bad input"
    );
    // A push on a link the robot does not have is bad input when the run is set up, not a fall when it fires.
    let (path, s) = scenario(
        &dir,
        "nose",
        &format!(
            "{ROBOT}duration_s = 2.0\n[[push]]\nt_s = 1.0\nlink = \"nose\"\nforce_n = [0.0, 10.0, 0.0]\nduration_s = 0.1\n"
        ),
    );
    let err =
        runner::run_scenario(&path, &s, &dir.join("out2"), &mut |_| {}).expect_err("unknown link");
    let msg = err.to_string();
    assert!(
        matches!(err, runner::RunError::Scenario(_))
            && msg.contains("push[0].link")
            && msg.contains("nose"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// With a 5 mm stance-foot threshold (below the ~6 mm the touchdowns keep from the plan) the loop replans at
/// (nearly) every allowed touchdown (at most one per second): each replan is logged (log.csv `replan` column,
/// `summary.replan_times_s`), and the walk goes on without falling and keeps walking forward on the new plans.
#[test]
fn replanning_is_logged_and_the_walk_goes_on() {
    let dir = temp_dir("replan");
    let (path, s) = scenario(
        &dir,
        "replan",
        &format!(
            "{ROBOT}duration_s = 8.0\n[walking]\nstep_length_m = 0.12\n[gait]\nstand_time = 0.3\n[replan]\nstance_foot_m = 0.005\ncom_m = 0.05\nmin_interval_s = 1.0\n[expect]\nno_fall = true\nmin_distance_m = 1.5\n"
        ),
    );
    let report = runner::run_scenario(&path, &s, &dir.join("out"), &mut |_| {}).expect("runs");
    let m = &report.summary;
    assert!(m.all_ok(), "{}", runner::summary_table(m));
    assert!(
        m.replans >= 4 && m.replan_failures == 0,
        "replans {} at {:?}, failures {}",
        m.replans,
        m.replan_times_s,
        m.replan_failures
    );
    assert!(
        m.replan_times_s
            .windows(2)
            .all(|w| w[1] - w[0] >= 1.0 - 1e-9),
        "at most one per second: {:?}",
        m.replan_times_s
    );
    let log = std::fs::read_to_string(&report.files.log).expect("log");
    let header: Vec<&str> = log.lines().next().expect("header").split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "replan")
        .expect("replan column");
    let marked: Vec<f64> = log
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[col] == "1").then(|| f[0].parse().expect("time"))
        })
        .collect();
    assert_eq!(marked.len(), m.replans, "rows marked {marked:?}");
    for (a, b) in marked.iter().zip(&m.replan_times_s) {
        assert!((a - b).abs() < 1e-9, "log {a} vs summary {b}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
