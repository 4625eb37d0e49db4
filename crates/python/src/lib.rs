//! # biped-locomotion-py — the Python module `biped_locomotion`
//!
//! pyo3 bindings of the workspace: [`planner`] (planner-high), [`height`] (com-mid), [`model`] (wbos-low's
//! RobotModel), [`scenario`] (runner's `run_scenario`, logs, the MJCF export), [`walking`] (the whole
//! controller around an [`external_plant::ExternalPlant`], for the user's own simulator) and [`simulator`]
//! (biped-sim's rapier plant). Build and install with `pip install ./crates/python` (maturin, abi3 wheel for
//! CPython ≥ 3.9); see docs/python.md. Everything is behind the feature `python` (maturin turns it on), so the
//! crate is empty in a plain `cargo build --workspace`, which then needs no Python.
#![deny(missing_docs)]
// The doc comments of the bound items are also their Python docstrings, where units read `[m]`, `[N·m]` as
// plain text; rustdoc would take each for an intra-doc link.
#![allow(rustdoc::broken_intra_doc_links)]

#[cfg(feature = "python")]
pub mod convert;
#[cfg(feature = "python")]
pub mod errors;
#[cfg(feature = "python")]
pub mod external_plant;
#[cfg(feature = "python")]
pub mod height;
#[cfg(feature = "python")]
pub mod model;
#[cfg(feature = "python")]
pub mod planner;
#[cfg(feature = "python")]
pub mod scenario;
#[cfg(feature = "python")]
pub mod simulator;
#[cfg(feature = "python")]
pub mod walking;

#[cfg(feature = "python")]
use pyo3::prelude::*;

/// The module `biped_locomotion`.
#[cfg(feature = "python")]
#[pymodule]
fn biped_locomotion(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::PyRobotModel>()?;
    m.add_class::<planner::PyPlanner>()?;
    m.add_class::<planner::PyWalkPlan>()?;
    m.add_class::<height::PyHeightController>()?;
    m.add_class::<walking::PyWalkingController>()?;
    m.add_class::<simulator::PySimulator>()?;
    m.add_function(wrap_pyfunction!(height::nominal_orbit, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_log, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::export_mjcf, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "REPOSITORY_ROOT",
        runner::workspace_root().display().to_string(),
    )?;
    Ok(())
}
