//! The crate's settings error. A leaf module: it imports nothing from the crate, so every module that
//! validates settings (settings, the MPC family, the planner) can use it without an import circle.

/// Errors of settings and of solver setup.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// A field lies outside its documented range, or is not finite: the workspace's one shape of a settings
    /// error ([`biped_core::OutOfRange`]: the field's name, its value and the range it must lie in).
    #[error(transparent)]
    OutOfRange(#[from] biped_core::OutOfRange),
    /// Two fields contradict each other.
    #[error("settings are inconsistent: {what}")]
    Inconsistent {
        /// Which relation fails, with the numbers.
        what: String,
    },
    /// A matrix that must be positive definite is not.
    #[error("{what} is not positive definite")]
    Singular {
        /// Which matrix.
        what: &'static str,
    },
    /// The QP solver refused the setup.
    #[error("QP solver setup failed: {reason}")]
    Solver {
        /// The solver's message.
        reason: String,
    },
}
