//! One scenario from file to outputs: the code path shared by `cargo xtask run-scenario` and the tests.

use std::fmt::Write as _;
use std::path::Path;

use crate::closed_loop::ClosedLoop;
use crate::error::RunError;
use crate::map_plot::MapRaster;
use crate::outputs::{self, LogOutput, OutputFiles, OutputInputs, ZoomInputs};
use crate::record::LogSettings;
use crate::scenario::Scenario;
use crate::summary::Summary;

/// The result of a run: its summary and the files written.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The summary (also in `summary.json`).
    pub summary: Summary,
    /// The files written.
    pub files: OutputFiles,
    /// The rerun recording (`run.rrd`), when asked for ([`run_scenario_recorded`]).
    pub rrd: Option<std::path::PathBuf>,
}

/// The error of `--rerun` in a build without the `rerun` feature.
pub const RERUN_DISABLED: &str = "a rerun recording (`--rerun`, run.rrd) needs a build with the `rerun` \
     feature (cargo xtask --features rerun run-scenario ...)";

/// Runs `scenario` (read from `scenario_path`) and writes its outputs into `out_dir`, with the default log
/// (`log.csv`, every tick): [`run_scenario_logged`].
pub fn run_scenario(
    scenario_path: &Path,
    scenario: &Scenario,
    out_dir: &Path,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport, RunError> {
    run_scenario_logged(
        scenario_path,
        scenario,
        out_dir,
        &LogSettings::default(),
        progress,
    )
}

/// Runs `scenario` (read from `scenario_path`) and writes its outputs into `out_dir`, the per-tick log as
/// `log` says. The rows stream to the log files as they are produced; the summary is computed from every
/// tick on the way and the plots from a bounded decimated copy, so memory does not grow with the length of
/// the run. `progress` receives the simulated time `[s]` as the run goes. A fall or a simulator fault is an
/// outcome (`fell = true`), not an error: the outputs are written all the same. Errors are bad input
/// (scenario, robot, map, settings, log rate) or outputs that cannot be written.
pub fn run_scenario_logged(
    scenario_path: &Path,
    scenario: &Scenario,
    out_dir: &Path,
    log: &LogSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport, RunError> {
    run_scenario_recorded(scenario_path, scenario, out_dir, log, false, progress)
}

/// [`run_scenario_logged`], and with `rerun` also the run as a rerun recording, `run.rrd` in `out_dir`
/// (feature `rerun`; docs/rerun.md).
///
/// # Errors
/// Those of [`run_scenario_logged`]; `rerun` asked of a build without the `rerun` feature (before the run).
pub fn run_scenario_recorded(
    scenario_path: &Path,
    scenario: &Scenario,
    out_dir: &Path,
    log: &LogSettings,
    rerun: bool,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport, RunError> {
    if rerun && !cfg!(feature = "rerun") {
        return Err(RunError::Setup {
            level: "runner (rerun)",
            message: RERUN_DISABLED.into(),
        });
    }
    let mut sim = ClosedLoop::new(scenario, scenario_path)?;
    sim.stream_only();
    crate::log_files::attach(&mut sim, log, out_dir)?;
    #[cfg(feature = "rerun")]
    if rerun {
        crate::record::rerun_files::attach(&mut sim, scenario, scenario_path, out_dir)?;
    }
    sim.run(progress);
    // A log that could not be written is reported after the other outputs, which are written all the same.
    let (logs, log_error) = match sim.record.finish() {
        Ok(files) => (files, None),
        Err(e) => (Vec::new(), Some(e)),
    };
    let summary = sim.summary();
    let push_times: Vec<f64> = scenario.pushes.iter().map(|p| p.t_s).collect();
    // The com_path plot shows the first plan's footholds as far as the walk got.
    let first = sim.plans.first();
    let footholds = first
        .map(|p| {
            p.footholds
                .iter()
                .take(sim.steps.len() + 2)
                .copied()
                .collect::<Vec<_>>()
        })
        .unwrap_or_default();
    let plan_com = first.map(|p| p.com.clone()).unwrap_or_default();
    let map = sim
        .route
        .as_ref()
        .filter(|r| r.has_map)
        .map(|r| MapRaster::around(r.inflated(), &sim.plans, sim.record.plot.rows(), 1.0));
    #[cfg(feature = "rerun")]
    let rrd = crate::record::rerun_files::finish(&mut sim, map.as_ref());
    #[cfg(not(feature = "rerun"))]
    let rrd: Result<Option<std::path::PathBuf>, RunError> = Ok(None);
    let files = outputs::write_all(
        &OutputInputs {
            summary: &summary,
            description: &scenario.description,
            rows: sim.record.plot.rows(),
            log: LogOutput::Streamed(&logs),
            steps: &sim.steps,
            plan_com: &plan_com,
            plan_footholds: &footholds,
            push_times: &push_times,
            map: map.as_ref(),
            plans: &sim.plans,
            joints: &sim.actuated_joint_names(),
            zoom: ZoomInputs::of(scenario),
        },
        out_dir,
    )?;
    let rrd = rrd?;
    match log_error {
        Some(e) => Err(e),
        None => Ok(RunReport {
            summary,
            files,
            rrd,
        }),
    }
}

/// The summary as a short text table (what `cargo xtask run-scenario` prints).
pub fn summary_table(s: &Summary) -> String {
    let mut t = String::new();
    let mut row = |k: &str, v: String| {
        let _ = writeln!(t, "  {k:<22} {v}");
    };
    for (k, v) in s.fact_rows() {
        row(&k, v);
    }
    for e in &s.expectations {
        row(
            &format!("expect {}", e.name),
            format!(
                "{} (value {}, limit {})",
                if e.ok { "ok" } else { "FAILED" },
                e.value,
                e.limit
            ),
        );
    }
    t
}

#[cfg(all(test, not(feature = "rerun")))]
mod tests {
    /// Without the `rerun` feature, asking for the recording is refused before the run, naming the feature.
    #[test]
    fn rerun_without_the_feature_is_refused_naming_it() {
        let path = crate::workspace_root().join("scenarios/stepping_in_place.toml");
        let s = crate::Scenario::load(&path).expect("loads");
        let out = std::env::temp_dir().join(format!("runner-no-rerun-{}", std::process::id()));
        let e = super::run_scenario_recorded(
            &path,
            &s,
            &out,
            &crate::LogSettings::default(),
            true,
            &mut |_| {},
        )
        .expect_err("refused");
        let msg = e.to_string();
        assert!(msg.contains("`rerun` feature"), "{msg}");
        assert!(!out.exists(), "refused before anything is written");
    }
}
