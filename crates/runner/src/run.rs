//! One scenario from file to outputs: the code path shared by `cargo xtask run-scenario` and the tests.

use std::fmt::Write as _;
use std::path::Path;

use crate::closed_loop::ClosedLoop;
use crate::error::RunError;
use crate::outputs::{self, OutputFiles, OutputInputs};
use crate::scenario::Scenario;
use crate::summary::{RunFacts, Summary, summarize};

/// The result of a run: its summary and the files written.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// The summary (also in `summary.json`).
    pub summary: Summary,
    /// The files written.
    pub files: OutputFiles,
}

/// Runs `scenario` (read from `scenario_path`) and writes its outputs into `out_dir`. `progress` receives
/// the simulated time [s] as the run goes. A fall or a simulator fault is an outcome (`fell = true`), not an
/// error: the outputs are written all the same. Errors are bad input (scenario, robot, map, settings) or
/// outputs that cannot be written.
pub fn run_scenario(
    scenario_path: &Path,
    scenario: &Scenario,
    out_dir: &Path,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport, RunError> {
    let mut sim = ClosedLoop::new(scenario, scenario_path)?;
    sim.run(progress);
    let reason = sim.stop.as_ref().map(ToString::to_string);
    let summary = summarize(RunFacts {
        scenario,
        controller: sim.controller_name(),
        fall_reason: reason.as_deref(),
        rows: &sim.rows,
        steps: &sim.steps,
        wall_time_s: sim.wall_time_s,
        controller_faults: sim.controller_faults,
        sim_time_s: sim.sim_time(),
    });
    let push_times: Vec<f64> = scenario.pushes.iter().map(|p| p.t_s).collect();
    let footholds = sim
        .plan
        .footholds
        .iter()
        .take(sim.steps.len() + 2)
        .copied()
        .collect::<Vec<_>>();
    let files = outputs::write_all(
        &OutputInputs {
            summary: &summary,
            description: &scenario.description,
            rows: &sim.rows,
            steps: &sim.steps,
            plan_com: &sim.plan.com,
            plan_footholds: &footholds,
            push_times: &push_times,
        },
        out_dir,
    )?;
    Ok(RunReport { summary, files })
}

/// The summary as a short text table (what `cargo xtask run-scenario` prints).
pub fn summary_table(s: &Summary) -> String {
    let mut t = String::new();
    let mut row = |k: &str, v: String| {
        let _ = writeln!(t, "  {k:<22} {v}");
    };
    row("scenario", format!("{} ({})", s.scenario, s.controller));
    row(
        "fell",
        format!(
            "{}{}",
            s.fell,
            s.fall_reason
                .as_deref()
                .map(|r| format!(": {r}"))
                .unwrap_or_default()
        ),
    );
    row(
        "simulated",
        format!(
            "{:.2} s in {:.2} s wall (real-time factor {:.1})",
            s.sim_time_s, s.wall_time_s, s.realtime_factor
        ),
    );
    row(
        "distance",
        format!(
            "{:.3} m at {:.3} m/s; lateral drift {:.3} m",
            s.distance_m, s.mean_speed_mps, s.lateral_drift_m
        ),
    );
    if let Some(g) = s.goal_error_m {
        row("goal error", format!("{g:.3} m"));
    }
    row(
        "steps",
        format!(
            "{} (swing {:.3} ± {:.3} s)",
            s.steps, s.swing_time_mean_s, s.swing_time_std_s
        ),
    );
    row(
        "tick",
        format!(
            "mean {:.1} µs (controller {:.1}, plant {:.1}), max {:.0} µs",
            s.mean_tick_us, s.mean_controller_us, s.mean_plant_us, s.max_tick_us
        ),
    );
    for p in &s.pushes {
        row(
            "push",
            format!(
                "t {:.2} s, {:.2} N·s, recovered {}",
                p.t, p.impulse_ns, p.recovered
            ),
        );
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
