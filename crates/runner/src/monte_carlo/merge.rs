//! `monte-carlo-merge`: the shards of one batch back into one run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{Batch, MonteCarloSummary, SUMMARY_FILE, TRIALS_FILE, TrialRecord};
use crate::shard::Shard;

/// Why shards cannot be merged; each names the folder or the trial.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// A file of a shard cannot be read or parsed.
    #[error("{}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Two folders are not shards of the same batch.
    #[error("{} and {} are not shards of one batch: {what} differs", a.display(), b.display())]
    Mismatch {
        /// The first folder.
        a: PathBuf,
        /// The folder that differs from it.
        b: PathBuf,
        /// The field that differs (`scenario`, `scenario_digest`, `seed`, `trials_total`, `parameters`).
        what: &'static str,
    },
    /// A trial is in two folders (or twice in one).
    #[error("trial {trial} is in both {} and {}", a.display(), b.display())]
    Duplicate {
        /// The trial index.
        trial: u64,
        /// The first folder holding it.
        a: PathBuf,
        /// The second.
        b: PathBuf,
    },
    /// Trials of the batch are in no folder.
    #[error(
        "{count} of {total} trials are missing (first: {first:?}); is a shard's folder left out?"
    )]
    Missing {
        /// How many.
        count: usize,
        /// Trials of the batch.
        total: u64,
        /// The first few missing indices.
        first: Vec<u64>,
    },
    /// A trial index outside the batch.
    #[error("{}: trial {trial} is outside the batch's {total} trials", dir.display())]
    OutOfBatch {
        /// The folder.
        dir: PathBuf,
        /// The index.
        trial: u64,
        /// Trials of the batch.
        total: u64,
    },
}

fn read_err(path: &Path, message: impl ToString) -> MergeError {
    MergeError::Read {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Reads a run's folder: its summary and its records.
///
/// # Errors
/// A missing or malformed `monte_carlo.json` or `trials.jsonl` (file and line named).
pub fn read_dir(dir: &Path) -> Result<(MonteCarloSummary, Vec<TrialRecord>), MergeError> {
    let sp = dir.join(SUMMARY_FILE);
    let text = std::fs::read_to_string(&sp).map_err(|e| read_err(&sp, e))?;
    let summary: MonteCarloSummary = serde_json::from_str(&text).map_err(|e| read_err(&sp, e))?;
    let tp = dir.join(TRIALS_FILE);
    let text = std::fs::read_to_string(&tp).map_err(|e| read_err(&tp, e))?;
    let records = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| {
            serde_json::from_str(l).map_err(|e| read_err(&tp, format!("line {}: {e}", n + 1)))
        })
        .collect::<Result<Vec<TrialRecord>, _>>()?;
    Ok((summary, records))
}

/// The first field in which two batches differ.
fn differs(a: &Batch, b: &Batch) -> Option<&'static str> {
    [
        (a.scenario != b.scenario, "scenario"),
        (a.scenario_digest != b.scenario_digest, "scenario_digest"),
        (a.seed != b.seed, "seed"),
        (a.trials_total != b.trials_total, "trials_total"),
        (a.parameters != b.parameters, "parameters"),
    ]
    .into_iter()
    .find_map(|(d, what)| d.then_some(what))
}

/// Merges the folders `dirs` (shards of one batch): checks they share the batch and that their trials are
/// disjoint and complete; returns the records sorted by trial index and their summary (as an unsharded run).
///
/// # Errors
/// See [`MergeError`].
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<(MonteCarloSummary, Vec<TrialRecord>), MergeError> {
    let mut batch: Option<(PathBuf, Batch)> = None;
    let mut owner: BTreeMap<u64, (PathBuf, TrialRecord)> = BTreeMap::new();
    for dir in dirs {
        let (summary, records) = read_dir(dir)?;
        match &batch {
            None => batch = Some((dir.clone(), summary.batch.clone())),
            Some((first, b)) => {
                if let Some(what) = differs(b, &summary.batch) {
                    return Err(MergeError::Mismatch {
                        a: first.clone(),
                        b: dir.clone(),
                        what,
                    });
                }
            }
        }
        for r in records {
            if r.trial >= summary.batch.trials_total {
                return Err(MergeError::OutOfBatch {
                    dir: dir.clone(),
                    trial: r.trial,
                    total: summary.batch.trials_total,
                });
            }
            if let Some((a, _)) = owner.get(&r.trial) {
                return Err(MergeError::Duplicate {
                    trial: r.trial,
                    a: a.clone(),
                    b: dir.clone(),
                });
            }
            owner.insert(r.trial, (dir.clone(), r));
        }
    }
    let Some((_, batch)) = batch else {
        return Err(MergeError::Missing {
            count: 0,
            total: 0,
            first: Vec::new(),
        });
    };
    let missing: Vec<u64> = (0..batch.trials_total)
        .filter(|i| !owner.contains_key(i))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            count: missing.len(),
            total: batch.trials_total,
            first: missing.into_iter().take(8).collect(),
        });
    }
    let records: Vec<TrialRecord> = owner.into_values().map(|(_, r)| r).collect();
    Ok((MonteCarloSummary::of(&batch, Shard::ALL, &records), records))
}
