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
}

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
    let mut sim = ClosedLoop::new(scenario, scenario_path)?;
    sim.stream_only();
    crate::log_files::attach(&mut sim, log, out_dir)?;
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
    match log_error {
        Some(e) => Err(e),
        None => Ok(RunReport { summary, files }),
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
