//! The rerun recording of a short run, read back with rerun's decoder: its entities, its timeline's range,
//! its number of pose samples and the torso's pose against the log's `base_true`; with a negative control
//! (a recording with a link missing fails the same check).

use std::path::{Path, PathBuf};

use biped_sim::Plant;
use nalgebra::UnitQuaternion;

use super::rerun::{
    CAPTURE_POINT_PATH, COM_HEIGHT_PATH, COM_PATH, CONTACT_PATH, EVENTS_PATH, MAP_PATH, PLAN_PATH,
    PLANNED_FOOTHOLDS_PATH, RERUN_RATE_HZ, RRD_FILE, RerunRecording, TAU_PATH, TOUCHDOWNS_PATH,
    link_path,
};
use super::rerun_files::{self, sample_every};
use super::rerun_read::RrdContents;
use super::rerun_robot::RobotVisuals;
use crate::closed_loop::ClosedLoop;
use crate::map_plot::MapRaster;

/// Position tolerance of a logged pose `[m]`: rerun stores f32. The walk stays within 32 m of the origin,
/// where an f32 is spaced 2⁻¹⁹ m ≈ 1.9 µm apart, so rounding moves a coordinate by at most 0.95 µm; 2 µm
/// leaves room for both.
const POSITION_TOL_M: f64 = 2e-6;
/// Rotation tolerance `[rad]`: each f32 quaternion component is rounded by ≤ 6e-8 (half an ulp of a number
/// ≤ 1), which turns the rotation by ≤ 2·|δq| ≈ 2.4e-7 rad (plus the normalisation); 1e-6 rad is ample and
/// still far below the smallest tilt a wrong link would show.
const ROTATION_TOL_RAD: f64 = 1e-6;

/// `indoor_walk` (a map, a plan, replanning) shortened to `duration_s`, with a small push half-way so the
/// recording has an event: the scenario file in a fresh temp dir.
fn short_walk(tag: &str, duration_s: f64) -> (PathBuf, crate::Scenario) {
    let dir = std::env::temp_dir().join(format!("runner-rerun-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let mut text =
        std::fs::read_to_string(crate::workspace_root().join("scenarios/indoor_walk.toml"))
            .expect("scenario")
            .replace("duration_s = 80.0", &format!("duration_s = {duration_s}"));
    text.push_str(&format!(
        "\n[[push]]\nt_s = {}\nlink = \"torso\"\npoint_m = [0.0, -0.15, 0.25]\n\
         force_n = [0.0, 20.0, 0.0]\nduration_s = 0.002\n",
        0.5 * duration_s
    ));
    let path = dir.join("short.toml");
    std::fs::write(&path, text).expect("written");
    let s = crate::Scenario::load(&path).expect("loads");
    (path, s)
}

/// Runs `scenario` with every row kept and a recording in the scenario's folder; with `drop_last_link`, the
/// recording is made without the robot's last link (the negative control).
fn recorded_run(path: &Path, s: &crate::Scenario, drop_last_link: bool) -> (ClosedLoop, PathBuf) {
    let out = path.parent().expect("dir").join("out");
    let mut sim = ClosedLoop::new(s, path).expect("sets up");
    if drop_last_link {
        let robot = s.load_robot(path).expect("robot");
        let mut visuals = RobotVisuals::load(&robot.urdf_path, &robot.spec).expect("visuals");
        visuals.link_names.pop();
        visuals.visuals.pop();
        std::fs::create_dir_all(&out).expect("out");
        let rec = RerunRecording::create(
            &out.join(RRD_FILE),
            visuals,
            &robot.foot_links(),
            &sim.actuated_joint_names(),
            sample_every(sim.plant().dt(), RERUN_RATE_HZ),
            &[],
            &[],
        )
        .expect("created");
        sim.record.rerun = Some(rec);
    } else {
        rerun_files::attach(&mut sim, s, path, &out).expect("attached");
    }
    sim.run(&mut |_| {});
    let map = sim
        .route
        .as_ref()
        .filter(|r| r.has_map)
        .map(|r| MapRaster::around(r.inflated(), &sim.plans, &sim.rows, 1.0));
    let file = rerun_files::finish(&mut sim, map.as_ref())
        .expect("finished")
        .expect("a recording");
    sim.record.finish().expect("no sink failed");
    (sim, file)
}

/// What a recording of `sim`'s run must hold, derived from the run itself (its rows, steps, robot, joints):
/// `Err` names the first difference.
fn check(sim: &ClosedLoop, robot: &biped_sim::RobotSpec, got: &RrdContents) -> Result<(), String> {
    let dt = sim.plant().dt();
    let every = sample_every(dt, RERUN_RATE_HZ);
    let mut want: Vec<String> = robot.links.iter().map(|l| link_path(&l.name)).collect();
    want.extend(
        [
            COM_PATH,
            CAPTURE_POINT_PATH,
            PLAN_PATH,
            PLANNED_FOOTHOLDS_PATH,
            TOUCHDOWNS_PATH,
            EVENTS_PATH,
        ]
        .map(String::from),
    );
    want.extend(["left", "right"].map(|s| format!("{CONTACT_PATH}/{s}")));
    want.extend(["image", "plan", "footholds"].map(|s| format!("{MAP_PATH}/{s}")));
    want.extend(["z", "z_des"].map(|s| format!("{COM_HEIGHT_PATH}/{s}")));
    want.extend(
        sim.actuated_joint_names()
            .iter()
            .map(|j| format!("{TAU_PATH}/{j}")),
    );
    for w in &want {
        if !got.entities.contains(w) {
            return Err(format!(
                "entity {w} missing; the recording has {:?}",
                got.entities
            ));
        }
    }
    // Samples: ticks 0, every, 2·every, … of the run; the poses are the plant's state after each sampled
    // tick's step, i.e. at the next row's time.
    let rows = &sim.rows;
    let n_samples = rows.len().div_ceil(every);
    let last_sampled = &rows[(n_samples - 1) * every];
    let last_step = sim.steps.last().map_or(0.0, |s| s.t_end);
    let (lo, hi) = (rows[0].t, (last_sampled.t + dt).max(last_step));
    match got.time_range_s {
        Some((a, b)) if (a - lo).abs() < 1e-9 && (b - hi).abs() < 1e-9 => {}
        other => return Err(format!("timeline range {other:?}, expected ({lo}, {hi}) s")),
    }
    for l in &robot.links {
        let n = got.poses.get(&link_path(&l.name)).map_or(0, Vec::len);
        if n != n_samples {
            return Err(format!(
                "{}: {n} pose samples, expected {n_samples}",
                l.name
            ));
        }
    }
    // The torso (the floating base) at the middle sample: its pose is the log's true base at that time.
    let torso = &got.poses[&link_path(&robot.links[0].name)];
    let sample = torso[torso.len() / 2];
    let row = rows
        .iter()
        .find(|r| (r.t - sample.t).abs() < 0.5 * dt)
        .ok_or_else(|| format!("no row at t = {} s", sample.t))?;
    for i in 0..3 {
        let err = (f64::from(sample.translation[i]) - row.base_true.p[i]).abs();
        if err > POSITION_TOL_M {
            return Err(format!(
                "torso at t = {} s: translation {:?}, log {:?}",
                sample.t, sample.translation, row.base_true.p
            ));
        }
    }
    let q = sample
        .quaternion_xyzw
        .ok_or("torso pose without a rotation")?;
    let got_q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        f64::from(q[3]),
        f64::from(q[0]),
        f64::from(q[1]),
        f64::from(q[2]),
    ));
    let [r, p, y] = row.base_true.rpy;
    let angle = got_q.angle_to(&UnitQuaternion::from_euler_angles(r, p, y));
    if angle > ROTATION_TOL_RAD {
        return Err(format!(
            "torso at t = {} s: rotation off by {angle} rad",
            sample.t
        ));
    }
    Ok(())
}

#[test]
fn the_recording_holds_the_runs_entities_timeline_samples_and_poses() {
    let (path, s) = short_walk("ok", 1.5);
    let (sim, file) = recorded_run(&path, &s, false);
    assert!(sim.stop.is_none(), "the short walk stands: {:?}", sim.stop);
    assert!(!sim.steps.is_empty(), "1.5 s has touchdowns");
    let got = RrdContents::read(&file).expect("rerun decodes it");
    let robot = s.load_robot(&path).expect("robot").spec;
    check(&sim, &robot, &got).expect("the recording matches the run");
    // 1.5 s at 50 Hz: 75 samples of each link.
    assert_eq!(got.poses[&link_path("torso")].len(), 75);

    // Negative control: the same check on a recording without the last link fails, naming it.
    let (bad_path, bad_s) = short_walk("missing-link", 0.3);
    let (bad_sim, bad_file) = recorded_run(&bad_path, &bad_s, true);
    let bad = RrdContents::read(&bad_file).expect("decodes");
    let last = robot.links.last().expect("links").name.clone();
    let e = check(&bad_sim, &robot, &bad).expect_err("a link is missing");
    assert!(e.contains(&last), "{e}");
    let _ = std::fs::remove_dir_all(path.parent().expect("dir"));
    let _ = std::fs::remove_dir_all(bad_path.parent().expect("dir"));
}

/// The checker itself also trips on a shifted pose and a wrong sample count (the same good recording,
/// altered after decoding).
#[test]
fn the_check_trips_on_a_moved_pose_and_a_missing_sample() {
    let (path, s) = short_walk("altered", 0.8);
    let (sim, file) = recorded_run(&path, &s, false);
    let good = RrdContents::read(&file).expect("decodes");
    let robot = s.load_robot(&path).expect("robot").spec;
    check(&sim, &robot, &good).expect("the unaltered recording passes");
    let torso = link_path("torso");
    let mut moved = good.clone();
    let poses = moved.poses.get_mut(&torso).expect("torso poses");
    let mid = poses.len() / 2;
    poses[mid].translation[0] += 1e-4;
    assert!(
        check(&sim, &robot, &moved)
            .expect_err("moved")
            .contains("translation")
    );
    let mut fewer = good.clone();
    fewer.poses.get_mut(&torso).expect("torso poses").pop();
    assert!(
        check(&sim, &robot, &fewer)
            .expect_err("fewer")
            .contains("pose samples")
    );
    let _ = std::fs::remove_dir_all(path.parent().expect("dir"));
}

#[test]
fn run_scenario_recorded_writes_run_rrd_in_the_runs_folder() {
    let (path, s) = short_walk("cli", 0.2);
    let out = path.parent().expect("dir").join("run");
    let r = crate::run_scenario_recorded(
        &path,
        &s,
        &out,
        &crate::LogSettings::default(),
        true,
        &mut |_| {},
    )
    .expect("runs");
    assert_eq!(r.rrd.as_deref(), Some(out.join(RRD_FILE).as_path()));
    let got = RrdContents::read(&out.join(RRD_FILE)).expect("decodes");
    // 0.2 s at 50 Hz: 10 samples of the torso.
    assert_eq!(got.poses[&link_path("torso")].len(), 10);
    let _ = std::fs::remove_dir_all(path.parent().expect("dir"));
}
