//! Sim-to-sim: the closed-loop scenarios that pass on rapier (their own tests) on the MuJoCo plant,
//! with the same controller settings (feature `mujoco`; `.ci/run` turns it on). Four of the five
//! pass with their `[expect]` tables, and so does the hip-yaw robot's `indoor_walk_yaw`; the one that does not is in [`KNOWN_GAPS`] with the finding
//! (docs/biped-sim.md, "The two plants side by side"), and its test fails once it passes, so that
//! the gap is closed on purpose rather than forgotten.
#![cfg(feature = "mujoco")]

use e2e_tests::{assert_scenario_meets_expectations_on, repo_path};
use runner::plant_choice::PlantKind;

/// Scenarios that do not meet their `[expect]` table on MuJoCo with rapier's controller settings,
/// with the reason.
const KNOWN_GAPS: &[(&str, &str)] = &[(
    "indoor_walk",
    "the robot has no hip yaw: its heading is set by how the soles slip, and after the last corner \
     it steps in place 2 rad off the plan's heading on MuJoCo (1.2 rad on rapier) and falls at \
     t ≈ 72 s, 0.16 m from the goal; the outcome flips with a 0.1 % change of the contact time \
     constant (passes in 5 of 12 contact settings), a controller limit the plant exposes, not a \
     plant discrepancy",
)];

fn on_mujoco(name: &str) {
    assert!(
        KNOWN_GAPS.iter().all(|(gap, _)| *gap != name),
        "{name} is listed as a known gap"
    );
    let s = assert_scenario_meets_expectations_on(name, Some(PlantKind::Mujoco));
    assert_eq!(s.plant, "mujoco", "summary.json names the plant");
    eprintln!("{}", runner::summary_table(&s));
}

#[test]
fn stepping_in_place_on_mujoco() {
    on_mujoco("stepping_in_place");
}

#[test]
fn walk_forward_on_mujoco() {
    on_mujoco("walk_forward");
}

#[test]
fn push_recovery_on_mujoco() {
    on_mujoco("push_recovery");
}

#[test]
fn unknown_obstacle_on_mujoco() {
    on_mujoco("unknown_obstacle");
}

/// The hip-yaw variant of the robot (robots/biped_yaw.toml, issue 16) walks the same depot route on
/// MuJoCo, facing the path at every touchdown within the scenario's 0.2 rad (measured 0.192 rad, goal
/// 0.037 m): the 6-joint robot's gap on `indoor_walk` above is its missing hip yaw, not the plant.
#[test]
fn indoor_walk_yaw_on_mujoco() {
    on_mujoco("indoor_walk_yaw");
}

/// Each known gap still misses at least one of its expectations on MuJoCo (and still meets them
/// on rapier, which its own test asserts): when one starts passing, move it to the tests above.
#[test]
fn known_gaps_still_fail_on_mujoco() {
    for (name, reason) in KNOWN_GAPS {
        let path = repo_path(&format!("scenarios/{name}.toml"));
        let mut scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        scenario.plant = PlantKind::Mujoco;
        let out = std::env::temp_dir().join(format!("e2e-gap-{name}-{}", std::process::id()));
        let report = runner::run_scenario(&path, &scenario, &out, &mut |_| {})
            .unwrap_or_else(|e| panic!("{name}: run: {e}"));
        let s = report.summary;
        assert_eq!(s.plant, "mujoco");
        assert!(
            !s.expectations.is_empty(),
            "{name}: the scenario states expectations"
        );
        let failed: Vec<&str> = s
            .expectations
            .iter()
            .filter(|e| !e.ok)
            .map(|e| e.name.as_str())
            .collect();
        assert!(
            !failed.is_empty(),
            "{name} now meets its expectations on MuJoCo (known gap: {reason}); assert it with \
             on_mujoco and remove it from KNOWN_GAPS\n{}",
            runner::summary_table(&s)
        );
        eprintln!("{name}: still fails {failed:?} on MuJoCo ({reason})");
    }
}
