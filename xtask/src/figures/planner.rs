//! Figures of this level. Not implemented yet.

use std::path::{Path, PathBuf};

/// Writes this level's figures into `out` and returns their paths.
pub fn write_all(out: &Path) -> Result<Vec<PathBuf>, String> {
    let _ = out;
    Ok(Vec::new())
}
