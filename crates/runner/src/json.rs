//! The one JSON writer of the runner's outputs (summary, sweeps).

use std::path::Path;

use crate::error::RunError;

/// Writes `value` as pretty JSON (with a final newline) to `path`; errors name the file.
pub fn write_pretty_json<T: serde::Serialize + ?Sized>(
    path: &Path,
    value: &T,
) -> Result<(), RunError> {
    let err = |m: String| RunError::Output {
        path: path.to_path_buf(),
        message: m,
    };
    let text = serde_json::to_string_pretty(value).map_err(|e| err(e.to_string()))?;
    std::fs::write(path, text + "\n").map_err(|e| err(e.to_string()))
}
