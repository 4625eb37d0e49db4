//! Setup errors of the runner: a scenario that cannot be read, or a run that cannot be set up.

use std::path::PathBuf;

/// A scenario file that cannot be used; each variant names the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{}: cannot read: {message}", path.display())]
    Read {
        /// The scenario file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// Malformed TOML, an unknown or missing key, or a value of the wrong type (toml's message names the key).
    #[error("{}: {message}", path.display())]
    Parse {
        /// The scenario file.
        path: PathBuf,
        /// toml's error message, with line, column and key.
        message: String,
    },
    /// A value out of its range, non-finite, or inconsistent with another field.
    #[error("{}: field `{field}`: {reason}", path.display())]
    Invalid {
        /// The scenario file.
        path: PathBuf,
        /// The field, as a TOML path (`walking.step_time_s`, `push[0].t_s`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// No scenario of that name in `scenarios/`, and no such file.
    #[error("no scenario `{name}` (neither a file nor scenarios/{name}.toml); known: {}", known.join(", "))]
    NotFound {
        /// The name or path asked for.
        name: String,
        /// Scenarios found in `scenarios/`.
        known: Vec<String>,
    },
}

/// A run that cannot start (bad scenario, robot or map), or whose outputs cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario is unusable.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A level refused its setup (robot model, plan, controller settings, simulator).
    #[error("{level}: {message}")]
    Setup {
        /// Which level (`planner-high`, `com-mid`, `wbos-low`, `biped-sim`).
        level: &'static str,
        /// Its error message.
        message: String,
    },
    /// An output file cannot be written.
    #[error("cannot write {}: {message}", path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// The error message.
        message: String,
    },
}
