//! Writes all outputs of a run into one folder: `summary.json`, `log.csv` (unless it was streamed during the
//! run, see [`crate::record::Recorder`]), `steps.csv`, the PNG plots, `report.html`.

use std::path::{Path, PathBuf};

use crate::error::RunError;
use crate::plot_window::{self, RunEvents};
use crate::plots::{self, PlotInputs};
use crate::record::{self, StepRecord, TickRow};
use crate::report;
use crate::summary::Summary;

/// The files written for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputFiles {
    /// `summary.json`.
    pub summary: PathBuf,
    /// The per-tick log: `log.csv`, or `log.parquet` when only that was written (with no log at all, the
    /// path `log.csv` would have, absent).
    pub log: PathBuf,
    /// Every per-tick log file written (`log.csv`, `log.parquet`; none with `--no-log`).
    pub logs: Vec<PathBuf>,
    /// `steps.csv` (one line per step).
    pub steps: PathBuf,
    /// The PNG plots.
    pub plots: Vec<PathBuf>,
    /// `report.html`.
    pub report: PathBuf,
}

/// What the outputs are made of.
#[derive(Debug, Clone, Copy)]
pub struct OutputInputs<'a> {
    /// The summary.
    pub summary: &'a Summary,
    /// Scenario description (for the report).
    pub description: &'a str,
    /// The rows the plots draw: every row, or the record stage's decimated copy.
    pub rows: &'a [TickRow],
    /// The per-tick log: rows to write as `log.csv` now, or the files already streamed.
    pub log: LogOutput<'a>,
    /// Completed steps.
    pub steps: &'a [StepRecord],
    /// Planned CoM path `[m]`.
    pub plan_com: &'a [[f64; 2]],
    /// Planned footholds `[m]`.
    pub plan_footholds: &'a [[f64; 2]],
    /// Push times `[s]`.
    pub push_times: &'a [f64],
    /// The planner's map around the walk, when the run had one.
    pub map: Option<&'a crate::map_plot::MapRaster>,
    /// The plans followed (the first, then each replan).
    pub plans: &'a [crate::closed_loop::PlanTrace],
    /// The actuated joints, plant order (the torque columns of `log.csv`, the torque plot).
    pub joints: &'a [String],
    /// What the time series' zoom windows need besides the run ([`crate::plot_window`]).
    pub zoom: ZoomInputs<'a>,
}

/// The scenario's part in the zoom windows of the time series.
#[derive(Debug, Clone, Copy)]
pub struct ZoomInputs<'a> {
    /// `[output] zoom_window_s` `[s]`.
    pub setting_s: Option<[f64; 2]>,
    /// The nominal step time `[s]` (`walking.step_time_s`), the step period of a run with fewer than two steps.
    pub step_time_s: f64,
    /// The unknown obstacles (`[[obstacle]]`).
    pub obstacles: &'a [crate::scenario::BoxObstacle],
}

impl<'a> ZoomInputs<'a> {
    /// The scenario's zoom setting, step time and obstacles.
    pub fn of(scenario: &'a crate::Scenario) -> Self {
        Self {
            setting_s: scenario.output.zoom_window_s,
            step_time_s: scenario.walking.step_time_s,
            obstacles: &scenario.obstacles,
        }
    }
}

/// Where the per-tick log of a run comes from.
#[derive(Debug, Clone, Copy)]
pub enum LogOutput<'a> {
    /// Every row, to be written as `log.csv` in one go.
    Rows(&'a [TickRow]),
    /// The log files the record stage streamed during the run.
    Streamed(&'a [PathBuf]),
}

/// Writes every output into `dir` (created if needed). The summary is written first, so that it exists
/// even if a later file fails.
pub fn write_all(o: &OutputInputs<'_>, dir: &Path) -> Result<OutputFiles, RunError> {
    std::fs::create_dir_all(dir).map_err(|e| RunError::Output {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let summary = dir.join("summary.json");
    o.summary.write_json(&summary)?;
    let csv = dir.join("log.csv");
    let logs = match o.log {
        LogOutput::Rows(rows) => {
            record::write_csv(rows, o.joints, &csv)?;
            vec![csv.clone()]
        }
        LogOutput::Streamed(files) => files.to_vec(),
    };
    let log = logs.first().cloned().unwrap_or(csv);
    let steps = dir.join("steps.csv");
    record::write_steps_csv(o.steps, &steps)?;
    let plot_inputs = PlotInputs {
        rows: o.rows,
        steps: o.steps,
        plan_com: o.plan_com,
        plan_footholds: o.plan_footholds,
        push_times: o.push_times,
        map: o.map,
        plans: o.plans,
        joints: o.joints,
        events: RunEvents {
            t_first_s: o.rows.first().map_or(0.0, |r| r.t),
            t_last_s: o.rows.last().map_or(0.0, |r| r.t),
            setting_s: o.zoom.setting_s,
            fall_s: o.summary.fell.then_some(o.summary.sim_time_s),
            push_times_s: o.push_times,
            obstacle_touchdown_s: plot_window::first_obstacle_touchdown(o.steps, o.zoom.obstacles),
            step_period_s: plot_window::step_period(o.steps, o.zoom.step_time_s),
            walk_start_s: o
                .steps
                .first()
                .map_or(o.rows.first().map_or(0.0, |r| r.t), |s| s.t_start),
        },
    };
    let plot_files = plots::write_all(&plot_inputs, dir)?;
    let report = dir.join("report.html");
    let replay = crate::replay::replay_json(&crate::replay::ReplayInputs {
        rows: o.rows,
        steps: o.steps,
        plan_com: o.plan_com,
        plan_footholds: o.plan_footholds,
        push_times: o.push_times,
        map: o.map,
        fell: o.summary.fell,
    });
    report::write_html(
        o.summary,
        o.description,
        &plot_files,
        Some(&replay),
        &report,
    )?;
    let plots = plot_files.into_iter().map(|p| p.path).collect();
    Ok(OutputFiles {
        summary,
        log,
        logs,
        steps,
        plots,
        report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::{RunFacts, summarize};
    use biped_core::{Side, Support};

    #[test]
    fn a_synthetic_run_writes_every_file_and_a_self_contained_report() {
        let scenario = crate::Scenario::from_toml_str(
            "robot = \"robots/biped.urdf\"\nduration_s = 2.0\n[expect]\nno_fall = true\n",
            Path::new("synthetic.toml"),
        )
        .expect("parses");
        // A CoM swaying laterally as in stepping in place: y = 0.03 sin(πt/0.33).
        let rows: Vec<TickRow> = (0..2000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let w = std::f64::consts::PI / 0.33;
                TickRow {
                    t,
                    p_world_com: [0.0, 0.03 * (w * t).sin(), 0.78],
                    v_world_com: [0.0, 0.03 * w * (w * t).cos(), 0.0],
                    z_des: 0.78,
                    tau: crate::JointValues::from_slice(&[1.0, -20.0, 40.0, -1.0, -20.0, 40.0])
                        .expect("six joints"),
                    support: if (w * t).sin() > 0.0 {
                        Support::Left
                    } else {
                        Support::Right
                    },
                    ..TickRow::default()
                }
            })
            .collect();
        let steps: Vec<StepRecord> = (0..5)
            .map(|i| StepRecord {
                swing: if i % 2 == 0 { Side::Left } else { Side::Right },
                t_start: 0.33 * i as f64,
                t_end: 0.33 * (i + 1) as f64,
                p_world_touchdown: [0.0, if i % 2 == 0 { 0.1 } else { -0.1 }],
                p_world_target: [0.0; 2],
                p_world_planned: [0.0; 2],
                heading_rad: 0.0,
                in_free_space: None,
                clearance_m: None,
            })
            .collect();
        let summary = summarize(RunFacts {
            scenario: &scenario,
            controller: "constant",
            fall_reason: None,
            rows: &rows,
            ticks: None,
            steps: &steps,
            wall_time_s: 0.05,
            controller_faults: 0,
            sim_time_s: 2.0,
            replans: &[],
            inflation_radius_m: None,
        });
        let dir = std::env::temp_dir().join(format!("runner-outputs-{}", std::process::id()));
        let files = write_all(
            &OutputInputs {
                summary: &summary,
                description: "synthetic <test>",
                rows: &rows,
                log: LogOutput::Rows(&rows),
                steps: &steps,
                plan_com: &[[0.0, 0.0]],
                plan_footholds: &[[0.0, 0.1], [0.0, -0.1]],
                push_times: &[],
                map: None,
                plans: &[],
                joints: &crate::record::PAPER_JOINTS.map(String::from),
                zoom: ZoomInputs::of(&scenario),
            },
            &dir,
        )
        .expect("outputs written");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&files.summary).expect("summary"))
                .expect("valid JSON");
        for key in [
            "scenario",
            "fell",
            "sim_time_s",
            "wall_time_s",
            "realtime_factor",
            "distance_m",
            "goal_error_m",
            "steps",
            "swing_times_s",
            "pushes",
            "max_tick_us",
            "mean_tick_us",
            "expectations",
        ] {
            assert!(
                json.get(key).is_some(),
                "summary.json lacks `{key}`: {json}"
            );
        }
        assert_eq!(json["steps"], 5);
        assert_eq!(files.plots.len(), 7);
        for p in &files.plots {
            let bytes = std::fs::read(p).expect("plot");
            assert!(
                bytes.starts_with(b"\x89PNG"),
                "{} is not a PNG",
                p.display()
            );
        }
        let html = std::fs::read_to_string(&files.report).expect("report");
        assert_eq!(
            html.matches("data:image/png;base64,").count(),
            7,
            "every plot inlined"
        );
        assert!(
            !html.contains("http://") && !html.contains("https://"),
            "no external resource"
        );
        // The four time series name their zoom window. Every plotted signal of this run is constant (height,
        // torques, zero estimation errors) and there is no event, so each zooms on the run's middle.
        assert_eq!(
            html.matches("<p class=\"zoom\">Lower panel: zoom ").count(),
            4,
            "every time series names its zoom window"
        );
        assert_eq!(html.matches("middle of the run").count(), 4, "{html}");
        assert!(
            html.contains("synthetic &lt;test&gt;"),
            "description escaped"
        );
        assert!(
            html.contains(crate::report::CONTENT_SECURITY_POLICY),
            "the page forbids network requests"
        );
        // The replay's data is inlined and parses, one sample per 20 ms of the 2 s run.
        let data = html
            .split("<script id=\"rp-data\" type=\"application/json\">")
            .nth(1)
            .and_then(|rest| rest.split("</script>").next())
            .expect("replay data inlined");
        let replay: serde_json::Value = serde_json::from_str(data).expect("replay JSON");
        assert_eq!(replay["t"].as_array().map(Vec::len), Some(100));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
