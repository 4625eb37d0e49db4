//! The hip-yaw variant of the paper's robot (robots/biped_yaw.toml: 8 actuated joints; docs/robot.md, "The
//! hip-yaw variant") turns its torso with the path: on the depot map (`indoor_walk_yaw`, the route of
//! `indoor_walk` with its 90° turn into an aisle) it does not fall, ends within 0.5 m of the goal, and at every
//! touchdown its torso is within 0.2 rad of the landing step's planned heading (issue 16 item 4). The negative
//! control, the paper's 6-joint robot crabbing through the same turns past that bound, is in
//! `scenario_indoor_walk` (it already runs that walk). The straight scenarios run with it unchanged too.

use std::f64::consts::{PI, TAU};

use e2e_tests::{repo_path, run_scenario_edited, run_scenario_with};
use runner::closed_loop::ClosedLoop;

/// The bound on the heading error at a touchdown `[rad]` (about 11°).
const MAX_HEADING_ERROR_RAD: f64 = 0.2;

fn wrap(a: f64) -> f64 {
    let x = (a + PI).rem_euclid(TAU) - PI;
    if x <= -PI { x + TAU } else { x }
}

/// |true torso yaw − the landing step's planned heading| at each touchdown `[rad]`, from the run's own rows
/// (the first row at or after the touchdown), with the touchdown time `[s]`.
fn touchdown_heading_errors(run: &ClosedLoop) -> Vec<(f64, f64)> {
    run.steps
        .iter()
        .map(|s| {
            let k = run.rows.partition_point(|r| r.t < s.t_end);
            let row = run.rows.get(k).expect("a row at or after every touchdown");
            (s.t_end, wrap(row.rpy_torso[2] - s.heading_rad).abs())
        })
        .collect()
}

fn assert_faces_its_steps(name: &str, run: &ClosedLoop) -> f64 {
    let errors = touchdown_heading_errors(run);
    assert!(!errors.is_empty(), "{name}: no touchdowns");
    let (t_worst, worst) = errors
        .iter()
        .copied()
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    assert!(
        worst <= MAX_HEADING_ERROR_RAD,
        "{name}: torso {worst:.3} rad off the step's heading at the touchdown at {t_worst:.2} s"
    );
    // The summary's metric is the same quantity (what `max_heading_error_rad` bounds).
    let summary = run.summary();
    assert!(
        (summary.heading_error_touchdown_max_abs_rad - worst).abs() < 1e-12,
        "{name}: summary {} vs log {worst}",
        summary.heading_error_touchdown_max_abs_rad
    );
    worst
}

#[test]
fn the_hip_yaw_robot_faces_the_path_through_the_depot_turns() {
    let run = run_scenario_with("indoor_walk_yaw", "");
    assert_eq!(
        run.actuated_joint_names().len(),
        8,
        "{:?}",
        run.actuated_joint_names()
    );
    let s = run.summary();
    assert!(!s.fell, "fell: {:?}", s.fall_reason);
    let goal = s.goal_error_m.expect("the scenario has a goal");
    assert!(goal <= 0.5, "goal error {goal} m");
    for e in &s.expectations {
        assert!(e.ok, "indoor_walk_yaw: {e:?}");
    }
    assert!(
        s.expectations
            .iter()
            .any(|e| e.name == "max_heading_error_rad"),
        "the scenario bounds the heading error"
    );
    // Not vacuous: the torso really turned with the path (its 4 arcs turn the heading by about −1.25 rad from
    // the start's −0.33 rad), over the whole walk.
    assert!(
        s.heading_change_rad < -1.0,
        "torso turned {} rad",
        s.heading_change_rad
    );
    assert!(s.steps > 200, "{} steps", s.steps);
    assert_faces_its_steps("indoor_walk_yaw", &run);
}

/// The straight scenarios of the paper with the hip-yaw robot in place of the 6-joint one and nothing else
/// changed: every expectation of theirs holds, and the torso faces the steps' heading at every touchdown.
#[test]
fn the_hip_yaw_robot_steps_in_place_and_walks_forward() {
    for name in ["stepping_in_place", "walk_forward"] {
        let run = run_scenario_edited(name, "", |s| {
            s.robot = repo_path("robots/biped_yaw.toml");
        });
        assert_eq!(run.actuated_joint_names().len(), 8, "{name}");
        let s = run.summary();
        assert!(!s.expectations.is_empty(), "{name}: no expectations");
        for e in &s.expectations {
            assert!(e.ok, "{name} with hip yaw: {e:?}");
        }
        assert_faces_its_steps(name, &run);
    }
}

/// Asking for the yaw tasks on the paper's 6-joint robot is refused at setup with an error naming the need,
/// not a panic or a silent run without them.
#[test]
fn the_yaw_tasks_are_refused_on_the_six_joint_robot() {
    let path = repo_path("scenarios/stepping_in_place.toml");
    let mut s = runner::Scenario::load(&path).expect("scenario");
    s.yaw_tasks = Some(true);
    let Err(err) = ClosedLoop::new(&s, &path) else {
        panic!("accepted: yaw_tasks = true on a robot without hip yaw");
    };
    let message = err.to_string();
    assert!(
        message.contains("yaw_tasks") && message.contains("hip yaw"),
        "{message}"
    );
}
