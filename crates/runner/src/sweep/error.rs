//! Errors of the sweeps: bad settings, a base scenario that cannot be swept, a run that cannot be set up.

use crate::error::RunError;

/// Why a sweep cannot run. Falls are outcomes, not errors.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A setting out of its range or not finite.
    #[error("sweep setting `{field}` = {value}: {reason}")]
    Invalid {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The pilot run (no push) fell: nothing to push.
    #[error(
        "the pilot run of `{scenario}` ({controller}) fell without a push at t = {t_s:.3} s: {reason}"
    )]
    PilotFell {
        /// Base scenario.
        scenario: String,
        /// Height controller.
        controller: String,
        /// Time of the fall `[s]`.
        t_s: f64,
        /// The fall check that fired.
        reason: String,
    },
    /// The pilot run has no swing of the pushed foot starting after `push_after_s`.
    #[error(
        "the pilot run of `{scenario}` has no left-foot swing starting at or after {after_s} s that ends within {pilot_s} s"
    )]
    NoStepToPush {
        /// Base scenario.
        scenario: String,
        /// `push_after_s` `[s]`.
        after_s: f64,
        /// Pilot duration `[s]`.
        pilot_s: f64,
    },
    /// The obstacle sweep needs a base scenario with at least one `[[obstacle]]`.
    #[error("scenario `{scenario}` has no [[obstacle]] whose height could be swept")]
    NoObstacle {
        /// Base scenario.
        scenario: String,
    },
    /// Shards that do not make one sweep (different settings, cells missing or repeated).
    #[error("cannot merge the shards: {0}")]
    Merge(String),
    /// A closed-loop run could not be set up.
    #[error(transparent)]
    Run(#[from] RunError),
}
