//! The second robot (robots/small.toml: 2 kg, 0.30 m legs, no ankles) walks with the paper's scenarios scaled
//! by the rules of docs/robot.md and no other change: no level knows which robot it drives.

use e2e_tests::{assert_scenario_meets_expectations, run_scenario_edited};

/// Every expectation of `run` holds but `failing`, which fails (`why` says what its passing would mean); at
/// least `checked` expectations were checked.
fn only_this_expectation_fails(
    run: &runner::closed_loop::ClosedLoop,
    failing: &str,
    why: &str,
    checked: usize,
) {
    let summary = run.summary();
    for e in &summary.expectations {
        if e.name == failing {
            assert!(!e.ok, "{why}: {e:?}");
        } else {
            assert!(e.ok, "{}: {e:?}", summary.scenario);
        }
    }
    assert!(
        summary.expectations.len() >= checked,
        "{} expectations checked, {checked} expected",
        summary.expectations.len()
    );
}

#[test]
fn the_small_robot_steps_in_place() {
    assert_scenario_meets_expectations("small_stepping_in_place");
}

/// After the scaled push it is back in its recovery ball (1 cm, 3 cm/s) within the 3.06 s asked, on its foot of
/// one sphere centred on the controlled contact point with the pad's torsional friction. Negative control: the
/// same run on the foot it had before, two spheres 2 cm apart across the shank, does not fall but is not back
/// within 3.06 s: the stance foot rocks onto one sphere, the pivot moves up to 1 cm off the contact point the
/// placement models, and the gait drifts by ±10 cm about the plan (docs/robot.md, "The small robot's push
/// recovery").
#[test]
fn the_small_robot_recovers_from_the_scaled_push_but_not_on_a_pair_of_spheres() {
    assert_scenario_meets_expectations("small_push_recovery");
    let pair = with_sphere_pair_feet();
    let run = run_scenario_edited("small_push_recovery", "", |s| s.robot = pair);
    // no_fall, min_steps and the recovery.
    only_this_expectation_fails(
        &run,
        "recover_within_s",
        "the foot of two spheres recovered in time",
        3,
    );
}

/// A copy of robots/small.toml whose URDF has each foot's single sphere replaced by two 1 cm spheres 2 cm apart
/// across the shank (the foot until 2026-12-23), in a fresh temporary folder; returns the description's path.
fn with_sphere_pair_feet() -> std::path::PathBuf {
    let robots = e2e_tests::repo_path("robots");
    let urdf = std::fs::read_to_string(robots.join("small.urdf")).expect("read small.urdf");
    let one = "<collision>\n      <origin xyz=\"0 0 -0.15\" rpy=\"0 0 0\"/>\n      \
               <geometry><sphere radius=\"0.01\"/></geometry>\n    </collision>";
    let pair = one.replace("0 0 -0.15", "0 0.01 -0.15")
        + "\n    "
        + &one.replace("0 0 -0.15", "0 -0.01 -0.15");
    assert_eq!(
        urdf.matches(one).count(),
        2,
        "one foot sphere per shank expected"
    );
    let dir = std::env::temp_dir().join(format!("small-pair-feet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary folder");
    std::fs::write(dir.join("small.urdf"), urdf.replace(one, &pair)).expect("write URDF");
    std::fs::copy(robots.join("small.toml"), dir.join("small.toml")).expect("copy description");
    dir.join("small.toml")
}

/// Walking forward it covers the distance at the speed with little lateral drift and keeps its heading within
/// 0.3 rad, with the rubber pad's torsional friction (`[ground] torsional_friction_m = 0.01`). Negative control:
/// the same walk on a bare point foot (μ_t = 0) fails the heading, since a point contact carries no yaw moment
/// and without hip yaw the torso's yaw is not controllable in single support (docs/robot.md); everything else
/// still passes there.
#[test]
fn the_small_robot_walks_forward_and_keeps_its_heading_only_with_torsional_friction() {
    assert_scenario_meets_expectations("small_walk_forward");
    let bare = run_scenario_edited("small_walk_forward", "", |s| {
        s.ground.torsional_friction_m = 0.0;
    });
    // no_fall, distance, speed, lateral drift and heading.
    only_this_expectation_fails(
        &bare,
        "max_heading_drift_rad",
        "a bare point foot held its heading",
        5,
    );
}
