//! Rust errors as Python exceptions, with the Rust message unchanged: bad input (settings, files, shapes,
//! unknown names) is a `ValueError`, a failure of a run that had good input (a simulator fault, a file that
//! cannot be written) a `RuntimeError`.

use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// A `ValueError` carrying `e`'s message.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `RuntimeError` carrying `e`'s message.
pub fn runtime_error(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A runner error: writing outputs is a `RuntimeError`, everything else (scenario, setup) bad input.
pub fn run_error(e: runner::RunError) -> PyErr {
    match e {
        runner::RunError::Output { .. } => runtime_error(e),
        _ => value_error(e),
    }
}
