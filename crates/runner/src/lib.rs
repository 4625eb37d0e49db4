//! # runner — the closed loop
//!
//! Loads scenario files and wires planner-high, com-mid and wbos-low to the biped-sim plant at 1 kHz;
//! writes logs, plots and reports.
//!
//! Status: skeleton; tracked in the runner issue.
#![deny(missing_docs)]

/// Where the repository's top-level folders are, resolved from this crate's location at build time.
pub fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap_or_else(|_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}
