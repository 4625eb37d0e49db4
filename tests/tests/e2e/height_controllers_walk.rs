//! Issue 14, item 1: each of the four CoM-height controllers walks in the closed loop. Every scenario of
//! `stepping_in_place`, `walk_forward`, `push_recovery` (4.2 N·s) and `indoor_walk` is run with each
//! controller other than the one its file names (that run is `scenario_<name>.rs`), and every expectation of
//! the scenario's `[expect]` table must hold (no fall, steps, speed, drift, recovery, goal, free space).

use com_mid::ControllerKind;
use e2e_tests::run_scenario_edited;

/// Expectations known to fail, as (scenario, controller, expectation), each with its reason; the test fails
/// if one of them passes (then remove it here and in issue 14's notes). None today: the oscillation's
/// push_recovery gap (its closed-loop gait was not periodic, so its touchdown state never came back into
/// `RECOVERY_BALL`) closed when its amplitude was bounded by the stance load (`runner::stance_load`).
const KNOWN_GAPS: &[(&str, &str, &str)] = &[];

fn walks_with_every_controller(name: &str) {
    let file = runner::Scenario::load(&e2e_tests::repo_path(&format!("scenarios/{name}.toml")))
        .unwrap_or_else(|e| panic!("scenario: {e}"))
        .height_controller
        .kind;
    let mut failures = Vec::new();
    for kind in ControllerKind::ALL.into_iter().filter(|&k| k != file) {
        let sim = run_scenario_edited(name, "", |s| s.height_controller.kind = kind);
        let summary = sim.summary();
        assert!(
            !summary.expectations.is_empty(),
            "{name} states expectations"
        );
        for e in &summary.expectations {
            let known = KNOWN_GAPS.contains(&(name, kind.name(), e.name.as_str()));
            if known && e.ok {
                failures.push(format!(
                    "{name} with {}: {} now holds; remove it from KNOWN_GAPS",
                    kind.name(),
                    e.name
                ));
            }
            if known || e.ok {
                continue;
            }
            failures.push(format!(
                "{name} with {}: {} = {} (limit {})",
                kind.name(),
                e.name,
                e.value,
                e.limit
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn stepping_in_place_walks_with_every_controller() {
    walks_with_every_controller("stepping_in_place");
}

#[test]
fn walk_forward_walks_with_every_controller() {
    walks_with_every_controller("walk_forward");
}

#[test]
fn push_recovery_recovers_with_every_controller() {
    walks_with_every_controller("push_recovery");
}

#[test]
fn indoor_walk_reaches_the_goal_with_every_controller() {
    walks_with_every_controller("indoor_walk");
}
