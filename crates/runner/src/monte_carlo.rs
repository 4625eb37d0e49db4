//! Monte-Carlo trials of a scenario with a `[randomize]` table ([`crate::randomize`]): each trial draws its
//! parameters, runs the closed loop headless and leaves one [`TrialRecord`]; the records of a run (or of the
//! merged shards of a run) make its [`MonteCarloSummary`].
//!
//! Outputs of a run in its folder: `trials.jsonl` (one record a line, sorted by trial index) and
//! `monte_carlo.json` (the summary). Both depend on the scenario, the seed and the trial indices only (no wall
//! times), so merged shards are byte-equal to one unsharded run.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::closed_loop::ClosedLoop;
use crate::error::RunError;
use crate::randomize::{Draw, Randomized};
use crate::shard::Shard;
use crate::stages::Stop;

mod merge;
mod wilson;

pub use merge::{MergeError, merge_dirs, read_dir};
pub use wilson::{Z95, wilson};

/// The trials file of a run's folder.
pub const TRIALS_FILE: &str = "trials.jsonl";
/// The summary file of a run's folder.
pub const SUMMARY_FILE: &str = "monte_carlo.json";

/// One line of `trials.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Trial index `i` (its draws come from seed `S + i`).
    pub trial: u64,
    /// The generator's seed of this trial, `S + i`.
    pub seed: u64,
    /// The drawn parameters: dotted path → value.
    pub parameters: Draw,
    /// Every expectation of the scenario's `[expect]` held.
    pub success: bool,
    /// The run ended by a fall or a simulator fault.
    pub fell: bool,
    /// The fall check that ended the run, as in `summary.json`.
    pub fall_reason: Option<String>,
    /// Why the trial failed, as a category: `fall: too_low | tilted | body_contact | sim_fault`, or
    /// `expect: <first failed key>`; `null` on success.
    pub failure: Option<String>,
    /// The keys of `[expect]` that failed.
    pub failed_expectations: Vec<String>,
    /// Simulated time reached `[s]`.
    pub sim_time_s: f64,
    /// Forward distance of the CoM `[m]`.
    pub distance_m: f64,
    /// Lateral drift of the CoM at the end `[m]`.
    pub lateral_drift_m: f64,
    /// Distance of the final CoM from the goal `[m]`; `null` without a goal.
    pub goal_error_m: Option<f64>,
    /// Completed steps.
    pub steps: usize,
}

/// The failure category of a fall.
fn fall_category(stop: &Stop) -> &'static str {
    match stop {
        Stop::TooLow(_) => "too_low",
        Stop::Tilted(_) => "tilted",
        Stop::BodyContact => "body_contact",
        Stop::SimFault(_) => "sim_fault",
    }
}

/// Runs trial `trial` of seed `seed` to its end (duration or fall), headless, without a per-tick log:
/// [`run_trial_logged`].
///
/// # Errors
/// A drawn scenario that is invalid, or a closed loop that cannot be set up.
pub fn run_trial(r: &Randomized, seed: u64, trial: u64) -> Result<TrialRecord, RunError> {
    run_trial_logged(r, seed, trial, None)
}

/// Runs trial `trial` of seed `seed` to its end (duration or fall), headless; its rows are not kept (the
/// record comes from the running statistics), so a trial's memory does not grow with its length. With
/// `keep_logs = Some((dir, log))` the trial's per-tick log is streamed into `dir/trial_<trial>/`
/// (`--keep-logs`); by default a trial writes no file.
///
/// # Errors
/// A drawn scenario that is invalid, a closed loop that cannot be set up, a log that cannot be written.
pub fn run_trial_logged(
    r: &Randomized,
    seed: u64,
    trial: u64,
    keep_logs: Option<(&Path, &crate::LogSettings)>,
) -> Result<TrialRecord, RunError> {
    let (parameters, scenario) = r.trial(seed, trial)?;
    let mut sim = ClosedLoop::new(&scenario, &r.path)?;
    sim.stream_only();
    if let Some((dir, log)) = keep_logs {
        crate::log_files::attach(&mut sim, log, &dir.join(format!("trial_{trial}")))?;
    }
    sim.run(&mut |_| {});
    sim.record.finish()?;
    let s = sim.summary();
    let failed: Vec<String> = s
        .expectations
        .iter()
        .filter(|e| !e.ok)
        .map(|e| e.name.clone())
        .collect();
    let failure = match (&sim.stop, failed.first()) {
        (Some(stop), _) if s.fell => Some(format!("fall: {}", fall_category(stop))),
        (_, Some(name)) => Some(format!("expect: {name}")),
        _ => None,
    };
    Ok(TrialRecord {
        trial,
        seed: seed.wrapping_add(trial),
        parameters,
        success: failed.is_empty(),
        fell: s.fell,
        fall_reason: s.fall_reason,
        failure,
        failed_expectations: failed,
        sim_time_s: s.sim_time_s,
        distance_m: s.distance_m,
        lateral_drift_m: s.lateral_drift_m,
        goal_error_m: s.goal_error_m,
        steps: s.steps,
    })
}

/// Runs the trials `indices` in parallel (rayon); `done` is called after each trial. Records sorted by index.
///
/// # Errors
/// The first trial that cannot run (see [`run_trial`]).
pub fn run_trials(
    r: &Randomized,
    seed: u64,
    indices: &[u64],
    done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<TrialRecord>, RunError> {
    run_trials_logged(r, seed, indices, None, done)
}

/// [`run_trials`], each trial's per-tick log kept as [`run_trial_logged`] says.
///
/// # Errors
/// The first trial that cannot run.
pub fn run_trials_logged(
    r: &Randomized,
    seed: u64,
    indices: &[u64],
    keep_logs: Option<(&Path, &crate::LogSettings)>,
    done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<TrialRecord>, RunError> {
    let count = AtomicUsize::new(0);
    let mut out = indices
        .par_iter()
        .map(|&i| {
            let rec = run_trial_logged(r, seed, i, keep_logs);
            done(count.fetch_add(1, Ordering::Relaxed) + 1);
            rec
        })
        .collect::<Result<Vec<_>, _>>()?;
    out.sort_by_key(|t| t.trial);
    Ok(out)
}

/// The batch a run belongs to: what every shard of it shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Batch {
    /// Scenario name.
    pub scenario: String,
    /// FNV-1a 64 digest (hex) of the nominal scenario's value tree as TOML: shards of one batch ran the same
    /// scenario.
    pub scenario_digest: String,
    /// Base seed `S`.
    pub seed: u64,
    /// Trials of the whole batch (`--trials N`).
    pub trials_total: u64,
    /// The ranges drawn from: dotted path → `[lo, hi]`.
    pub parameters: BTreeMap<String, [f64; 2]>,
}

impl Batch {
    /// The batch of `trials_total` trials of `r` from seed `seed`.
    pub fn new(r: &Randomized, seed: u64, trials_total: u64) -> Self {
        Self {
            scenario: r.nominal.name.clone(),
            scenario_digest: format!("{:016x}", fnv1a64(r.nominal_toml().as_bytes())),
            seed,
            trials_total,
            parameters: r.ranges().clone(),
        }
    }

    /// The trial indices of shard `shard`.
    pub fn indices(&self, shard: Shard) -> Vec<u64> {
        shard
            .indices(self.trials_total as usize)
            .into_iter()
            .map(|k| k as u64)
            .collect()
    }
}

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// `monte_carlo.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloSummary {
    /// The batch (its `scenario` name first) (scenario digest, seed, total trials, ranges).
    #[serde(flatten)]
    pub batch: Batch,
    /// The shard these trials are (`"I/N"`); absent for a whole batch (unsharded or merged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Trials in this output.
    pub trials: u64,
    /// Trials where every expectation held.
    pub successes: u64,
    /// `successes / trials` (0 without trials).
    pub success_rate: f64,
    /// Wilson score interval of the success rate at 95 % ([`wilson`]).
    pub wilson95: [f64; 2],
    /// Failed trials by [`TrialRecord::failure`] category.
    pub failures: BTreeMap<String, u64>,
}

impl MonteCarloSummary {
    /// The summary of `records` (trials of `batch`, shard `shard`).
    pub fn of(batch: &Batch, shard: Shard, records: &[TrialRecord]) -> Self {
        let n = records.len() as u64;
        let k = records.iter().filter(|t| t.success).count() as u64;
        let mut failures = BTreeMap::new();
        for f in records.iter().filter_map(|t| t.failure.as_ref()) {
            *failures.entry(f.clone()).or_insert(0) += 1;
        }
        Self {
            batch: batch.clone(),
            shard: (!shard.is_all()).then_some(shard),
            trials: n,
            successes: k,
            success_rate: if n == 0 { 0.0 } else { k as f64 / n as f64 },
            wilson95: wilson(k, n, Z95),
            failures,
        }
    }
}

/// Writes `trials.jsonl` (records in the given order) and `monte_carlo.json` into `dir` (created).
///
/// # Errors
/// A file that cannot be written (named).
pub fn write_outputs(
    dir: &Path,
    records: &[TrialRecord],
    summary: &MonteCarloSummary,
) -> Result<(), RunError> {
    let out_err = |path: &Path, e: String| RunError::Output {
        path: path.to_path_buf(),
        message: e,
    };
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e.to_string()))?;
    let mut text = String::new();
    for r in records {
        let line = serde_json::to_string(r).map_err(|e| out_err(dir, e.to_string()))?;
        text.push_str(&line);
        text.push('\n');
    }
    let trials = dir.join(TRIALS_FILE);
    std::fs::write(&trials, text).map_err(|e| out_err(&trials, e.to_string()))?;
    crate::json::write_pretty_json(&dir.join(SUMMARY_FILE), summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(trial: u64, failure: Option<&str>) -> TrialRecord {
        TrialRecord {
            trial,
            seed: trial,
            parameters: Draw::new(),
            success: failure.is_none(),
            fell: failure.is_some_and(|f| f.starts_with("fall")),
            fall_reason: None,
            failure: failure.map(str::to_owned),
            failed_expectations: Vec::new(),
            sim_time_s: 1.0,
            distance_m: 0.0,
            lateral_drift_m: 0.0,
            goal_error_m: None,
            steps: 0,
        }
    }

    /// Successes, the rate, the interval and the failure counts come from the records.
    #[test]
    fn the_summary_counts_the_records() {
        let batch = Batch {
            scenario: "s".into(),
            scenario_digest: "0".into(),
            seed: 3,
            trials_total: 4,
            parameters: BTreeMap::new(),
        };
        let recs = [
            record(0, None),
            record(1, Some("fall: tilted")),
            record(2, Some("fall: tilted")),
            record(3, Some("expect: min_distance_m")),
        ];
        let s = MonteCarloSummary::of(&batch, Shard::ALL, &recs);
        assert_eq!((s.trials, s.successes, s.success_rate), (4, 1, 0.25));
        assert_eq!(s.failures["fall: tilted"], 2);
        assert_eq!(s.failures["expect: min_distance_m"], 1);
        assert_eq!(s.wilson95, wilson(1, 4, Z95));
        assert!(s.shard.is_none());
        let json = serde_json::to_value(&s).expect("serialises");
        for key in [
            "scenario",
            "trials",
            "successes",
            "success_rate",
            "wilson95",
            "failures",
            "parameters",
        ] {
            assert!(
                json.get(key).is_some(),
                "monte_carlo.json has `{key}`: {json}"
            );
        }
    }

    /// FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c (the published test vector).
    #[test]
    fn fnv1a_matches_its_test_vector() {
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    }
}
