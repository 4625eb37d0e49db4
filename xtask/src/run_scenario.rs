//! `cargo xtask run-scenario <name | path> [--out DIR] [--plant rapier|mujoco] [--log-rate HZ] [--no-log]
//! [--log-format csv|parquet|both] [--rerun]`: runs one closed-loop scenario through
//! [`runner::run_scenario_recorded`] and writes `summary.json`, `log.csv` (streamed as the run goes), the plots
//! and `report.html`, and with `--rerun` the rerun recording `run.rrd`.
//!
//! Exit code 0 when every expectation of the scenario holds, 1 when one fails, 2 for bad input.

use std::path::PathBuf;
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressStyle};

/// Arguments of `cargo xtask run-scenario`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario name (`scenarios/<name>.toml`) or path to a scenario file.
    scenario: String,
    /// Output folder (default: `runs/<scenario>/` under the repository root).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar (for logs and CI).
    #[arg(long)]
    quiet: bool,
    /// Simulator: rapier or mujoco (default: the scenario's `plant`; mujoco needs a build with
    /// `--features mujoco`).
    #[arg(long)]
    plant: Option<String>,
    /// Rows per second in the per-tick log [Hz] (default 1000: every tick); must divide 1000, e.g. 100 for
    /// long soaks. The summary and plots still see every tick.
    #[arg(long, default_value_t = 1000.0)]
    log_rate: f64,
    /// Write no per-tick log (the summary, steps, plots and report only).
    #[arg(long, conflicts_with = "log_format")]
    no_log: bool,
    /// The per-tick log's format: csv (default), parquet, or both (parquet needs a build with
    /// `--features parquet`).
    #[arg(long)]
    log_format: Option<String>,
    /// Also write the run as a rerun recording, `run.rrd` (needs a build with `--features rerun`; open it
    /// with `rerun run.rrd`, see docs/rerun.md).
    #[arg(long)]
    rerun: bool,
}

impl Args {
    /// The log settings of the flags.
    fn log_settings(&self) -> Result<runner::LogSettings, String> {
        let format = match (&self.log_format, self.no_log) {
            (_, true) => runner::LogFormat::None,
            (Some(f), false) => runner::LogFormat::parse(f)?,
            (None, false) => runner::LogFormat::Csv,
        };
        Ok(runner::LogSettings {
            rate_hz: self.log_rate,
            format,
        })
    }
}

/// Runs the scenario, prints the summary as a short table and maps the outcome to the exit code.
pub fn run(args: Args) -> ExitCode {
    let path = match runner::scenario::locate(&args.scenario) {
        Ok(p) => p,
        Err(e) => return crate::bad_input(e),
    };
    let mut scenario = match runner::Scenario::load(&path) {
        Ok(s) => s,
        Err(e) => return crate::bad_input(e),
    };
    if let Err(e) = crate::plant_flag::apply(&mut scenario, args.plant.as_deref()) {
        return crate::bad_input(e);
    }
    let log = match args.log_settings() {
        Ok(l) => l,
        Err(e) => return crate::bad_input(e),
    };
    let out = args
        .out
        .unwrap_or_else(|| runner::workspace_root().join("runs").join(&scenario.name));
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(scenario.name.clone());
    let duration = scenario.duration_s;
    let mut progress = |t: f64| {
        bar.set_position(((t / duration).clamp(0.0, 1.0) * 1000.0) as u64);
        bar.set_message(format!("t = {t:.1} / {duration:.1} s"));
    };
    let result =
        runner::run_scenario_recorded(&path, &scenario, &out, &log, args.rerun, &mut progress);
    bar.finish_and_clear();
    let report = match result {
        Ok(r) => r,
        Err(e) => return crate::bad_input(e),
    };
    print!("{}", runner::summary_table(&report.summary));
    println!("outputs: {}", out.display());
    if let Some(rrd) = &report.rrd {
        println!(
            "rerun recording: {} (open with `rerun {}`)",
            rrd.display(),
            rrd.display()
        );
    }
    if report.summary.all_ok() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
