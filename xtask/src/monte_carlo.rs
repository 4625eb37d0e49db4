//! `cargo xtask monte-carlo SCENARIO --trials N [--seed S] [--shard I/N] [--trial i] [--out DIR] [--keep-logs
//! [--log-rate HZ]]`: Monte-Carlo
//! trials of a scenario's `[randomize]` table ([`runner::randomize`], [`runner::monte_carlo`]), in parallel
//! (rayon). Writes `trials.jsonl`, `monte_carlo.json` and `success_vs_parameters.png` into the output folder.
//! `cargo xtask monte-carlo-merge DIR... --out DIR` merges the folders of the shards of one batch.
//!
//! Exit code 0 when the trials ran (whatever their outcome: a success rate is a result), 2 for bad input.

mod plot;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use runner::monte_carlo::{self, Batch, MonteCarloSummary, TrialRecord};
use runner::randomize::Randomized;
use runner::shard::Shard;

/// Arguments of `cargo xtask monte-carlo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario name (`scenarios/<name>.toml`) or path to a scenario file with a [randomize] table.
    scenario: String,
    /// Trials of the whole batch (all shards together), ≥ 1.
    #[arg(long)]
    trials: u64,
    /// Base seed S: trial i draws from S + i.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run only shard I of N: the trials i with i mod N = I (default 0/1, all trials).
    #[arg(long, default_value = "0/1")]
    shard: Shard,
    /// Rerun trial i alone: writes its record (trials.jsonl, one line) and its drawn scenario
    /// (trial_<i>.toml, runnable with `run-scenario` for the full logs and report).
    #[arg(long, conflicts_with = "shard")]
    trial: Option<u64>,
    /// Output folder (default `runs/monte_carlo/<scenario>/`, or `.../shard_<I>_of_<N>/` for a shard).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also write each trial's per-tick log, `trial_<i>/log.csv` in the output folder (by default a trial
    /// leaves only its record).
    #[arg(long)]
    keep_logs: bool,
    /// Rows per second of the kept logs [Hz] (default 1000: every tick; must divide 1000).
    #[arg(long, default_value_t = 1000.0, requires = "keep_logs")]
    log_rate: f64,
}

/// Arguments of `cargo xtask monte-carlo-merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Output folders of the shards (each with trials.jsonl and monte_carlo.json).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Folder for the merged trials.jsonl, monte_carlo.json and plot.
    #[arg(long)]
    out: PathBuf,
}

fn bar(quiet: bool, len: usize, prefix: &str) -> ProgressBar {
    let b = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(len as u64)
    };
    b.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} trials ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b.set_prefix(prefix.to_owned());
    b
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    if args.trials == 0 {
        return crate::bad_input("--trials must be at least 1");
    }
    let path = match runner::scenario::locate(&args.scenario) {
        Ok(p) => p,
        Err(e) => return crate::bad_input(e),
    };
    let r = match Randomized::load(&path) {
        Ok(r) => r,
        Err(e) => return crate::bad_input(e),
    };
    if r.ranges().is_empty() {
        return crate::bad_input(format!(
            "{}: no [randomize] table: every trial would be the nominal run",
            path.display()
        ));
    }
    let batch = Batch::new(&r, args.seed, args.trials);
    let log = runner::LogSettings {
        rate_hz: args.log_rate,
        ..runner::LogSettings::default()
    };
    let default_out = runner::workspace_root()
        .join("runs/monte_carlo")
        .join(&batch.scenario);
    if let Some(i) = args.trial {
        let out = args
            .out
            .unwrap_or_else(|| default_out.join(format!("trial_{i}")));
        let keep_logs = args.keep_logs.then_some((out.as_path(), &log));
        return rerun_one(&r, &batch, i, &out, keep_logs);
    }
    let out = args.out.unwrap_or_else(|| {
        if args.shard.is_all() {
            default_out
        } else {
            default_out.join(format!(
                "shard_{}_of_{}",
                args.shard.index, args.shard.count
            ))
        }
    });
    let indices = batch.indices(args.shard);
    let b = bar(args.quiet, indices.len(), &batch.scenario);
    let start = Instant::now();
    let keep_logs = args.keep_logs.then_some((out.as_path(), &log));
    let records = match monte_carlo::run_trials_logged(&r, args.seed, &indices, keep_logs, &|n| {
        b.set_position(n as u64)
    }) {
        Ok(rs) => rs,
        Err(e) => return crate::bad_input(e),
    };
    b.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let summary = MonteCarloSummary::of(&batch, args.shard, &records);
    let code = write_all(&out, &records, &summary);
    println!(
        "wall time {wall:.1} s for {} trials ({:.2} s per trial, {} threads)",
        records.len(),
        wall / records.len().max(1) as f64,
        rayon::current_num_threads()
    );
    code
}

/// `--trial i`: one trial, its record and its drawn scenario.
fn rerun_one(
    r: &Randomized,
    batch: &Batch,
    i: u64,
    out: &Path,
    keep_logs: Option<(&Path, &runner::LogSettings)>,
) -> ExitCode {
    if i >= batch.trials_total {
        return crate::bad_input(format!(
            "--trial {i} is not below --trials {}",
            batch.trials_total
        ));
    }
    let scenario = match r.trial(batch.seed, i) {
        Ok((_, s)) => s,
        Err(e) => return crate::bad_input(e),
    };
    let record = match monte_carlo::run_trial_logged(r, batch.seed, i, keep_logs) {
        Ok(t) => t,
        Err(e) => return crate::bad_input(e),
    };
    let summary = MonteCarloSummary::of(batch, Shard::ALL, std::slice::from_ref(&record));
    if let Err(e) = monte_carlo::write_outputs(out, std::slice::from_ref(&record), &summary) {
        return crate::bad_input(e);
    }
    let toml_path = out.join(format!("trial_{i}.toml"));
    let mut s = scenario;
    s.name = format!("{}_trial_{i}", s.name);
    let text = match toml::to_string(&s) {
        Ok(t) => t,
        Err(e) => return crate::bad_input(format!("cannot write the trial's scenario: {e}")),
    };
    let header = format!(
        "# Trial {i} of seed {} of {} (cargo xtask monte-carlo ... --trial {i}); parameters: {:?}\n",
        batch.seed, batch.scenario, record.parameters
    );
    if let Err(e) = std::fs::write(&toml_path, header + &text) {
        return crate::bad_input(format!("cannot write {}: {e}", toml_path.display()));
    }
    println!("{}", serde_json::to_string(&record).unwrap_or_default());
    println!(
        "scenario of the trial: {} (run-scenario it for logs and report)",
        toml_path.display()
    );
    ExitCode::SUCCESS
}

/// Writes the outputs and prints the summary.
fn write_all(out: &Path, records: &[TrialRecord], summary: &MonteCarloSummary) -> ExitCode {
    if let Err(e) = monte_carlo::write_outputs(out, records, summary) {
        return crate::bad_input(e);
    }
    let png = out.join("success_vs_parameters.png");
    if let Err(e) = plot::success_vs_parameters(summary, records, &png) {
        return crate::bad_input(format!("cannot draw {}: {e}", png.display()));
    }
    println!(
        "{}{}: {} of {} trials succeeded ({:.1} %, Wilson 95 % [{:.3}, {:.3}])",
        summary.batch.scenario,
        summary
            .shard
            .map(|s| format!(" shard {s}"))
            .unwrap_or_default(),
        summary.successes,
        summary.trials,
        100.0 * summary.success_rate,
        summary.wilson95[0],
        summary.wilson95[1]
    );
    for (reason, n) in &summary.failures {
        println!("  {reason}: {n}");
    }
    println!("outputs: {}", out.display());
    ExitCode::SUCCESS
}

/// Runs `monte-carlo-merge`.
pub fn merge(args: MergeArgs) -> ExitCode {
    match monte_carlo::merge_dirs(&args.dirs) {
        Ok((summary, records)) => write_all(&args.out, &records, &summary),
        Err(e) => crate::bad_input(e),
    }
}
