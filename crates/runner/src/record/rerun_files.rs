//! `run.rrd` attached to a run: the recording is created in the run's folder before the run (its robot,
//! boxes and pushes from the scenario), fed by the record stage during it, and completed with the plans,
//! touchdowns and map after it.

use std::path::{Path, PathBuf};

use biped_sim::Plant;

use super::rerun::{PushEvent, RERUN_RATE_HZ, RRD_FILE, RerunRecording, RunEnd};
use super::rerun_robot::RobotVisuals;
use crate::closed_loop::ClosedLoop;
use crate::error::RunError;
use crate::map_plot::MapRaster;
use crate::scenario::Scenario;

/// Every how many ticks of period `dt` `[s]` the recording samples to give at most `rate_hz` `[Hz]` (at
/// least every tick).
pub fn sample_every(dt: f64, rate_hz: f64) -> usize {
    let n = (1.0 / (dt * rate_hz)).round();
    if n.is_finite() && n >= 1.0 {
        n as usize
    } else {
        1
    }
}

/// Creates `out_dir/run.rrd` for `scenario` (read from `scenario_path`) and streams the loop's ticks to it
/// at [`RERUN_RATE_HZ`].
///
/// # Errors
/// The robot or its URDF cannot be read, or the file cannot be created.
pub fn attach<P: Plant>(
    sim: &mut ClosedLoop<P>,
    scenario: &Scenario,
    scenario_path: &Path,
    out_dir: &Path,
) -> Result<(), RunError> {
    let robot = scenario.load_robot(scenario_path)?;
    let visuals = RobotVisuals::load(&robot.urdf_path, &robot.spec)?;
    std::fs::create_dir_all(out_dir).map_err(|e| RunError::Output {
        path: out_dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let obstacles: Vec<_> = scenario
        .obstacles
        .iter()
        .map(|o| {
            (
                [o.position_m[0], o.position_m[1], 0.5 * o.size_m[2]],
                o.size_m,
                o.yaw_rad,
            )
        })
        .collect();
    let pushes: Vec<_> = scenario
        .pushes
        .iter()
        .map(|p| PushEvent {
            t_s: p.t_s,
            duration_s: p.duration_s,
            force_n: p.force_n,
            link: p.link.clone(),
        })
        .collect();
    let recording = RerunRecording::create(
        &out_dir.join(RRD_FILE),
        visuals,
        &robot.foot_links(),
        &sim.actuated_joint_names(),
        sample_every(sim.plant().dt(), RERUN_RATE_HZ),
        &obstacles,
        &pushes,
    )?;
    sim.record.rerun = Some(recording);
    Ok(())
}

/// Completes the loop's recording, if it has one, with its plans, steps, map and stop; returns the file.
///
/// # Errors
/// The recording failed during the run, or cannot be completed.
pub fn finish<P: Plant>(
    sim: &mut ClosedLoop<P>,
    map: Option<&MapRaster>,
) -> Result<Option<PathBuf>, RunError> {
    let Some(recording) = sim.record.rerun.take() else {
        return Ok(None);
    };
    let why = sim.stop.as_ref().map(ToString::to_string);
    let end = RunEnd {
        plans: &sim.plans,
        steps: &sim.steps,
        map,
        stop: why.as_deref().map(|w| (sim.sim_time(), w)),
    };
    recording.finish(&end).map(Some)
}
