//! End-to-end and cross-crate tests of the workspace live in `tests/tests/`; this library holds the helpers
//! they share.
#![deny(missing_docs)]

/// The repository root (the folder holding `robots/`, `maps/` and `scenarios/`).
pub fn repo_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default()
}

/// Path of a file under the repository root.
pub fn repo_path(relative: &str) -> std::path::PathBuf {
    repo_root().join(relative)
}
