//! # runner — the closed loop
//!
//! Loads scenario files ([`Scenario`]) and wires planner-high, com-mid and wbos-low to the biped-sim plant
//! at 1 kHz; writes `summary.json`, `log.csv`, PNG plots and an offline `report.html` for each run.
#![deny(missing_docs)]

pub mod closed_loop;
pub mod convert;
pub mod error;
pub mod estimation_error;
pub mod height;
pub mod joint_values;
mod json;
pub mod log_files;
pub mod map_plot;
pub mod monte_carlo;
pub mod outputs;
pub mod plan;
pub mod plant_choice;
pub mod plant_error;
pub mod plot_window;
pub mod plots;
pub mod randomize;
pub mod record;
pub mod replay;
pub mod report;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod shard;
pub mod stages;
pub mod stance_load;
pub mod summary;
mod summary_rows;
pub mod sweep;

pub use error::{RunError, ScenarioError};
pub use joint_values::{JointValues, MAX_ACTUATED};
pub use outputs::{OutputFiles, OutputInputs};
pub use record::{BaseState, ReplanRecord, StepRecord, TickRow};
pub use record::{LogFormat, LogSettings};
pub use run::{RunReport, run_scenario, run_scenario_logged, run_scenario_recorded, summary_table};
pub use scenario::{Expect, Scenario};
pub use summary::{ExpectationResult, PushOutcome, RunFacts, Summary};
pub use sweep::{PushSweep, PushSweepReport, PushSweepSettings, SweepError};

/// Where the repository's top-level folders are, resolved from this crate's location at build time.
pub fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap_or_else(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}
