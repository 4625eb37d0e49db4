//! The per-tick log files of a run (`log.csv`, `log.parquet`), attached to the record stage as streaming
//! sinks before the run.

use std::path::Path;

use biped_sim::Plant;

use crate::closed_loop::ClosedLoop;
use crate::error::RunError;
use crate::record::{CsvSink, LogSettings};

/// The error of a log setting that cannot be used.
fn log_error(message: String) -> RunError {
    RunError::Setup {
        level: "runner (log)",
        message,
    }
}

/// Creates `out_dir` and the log files `log` asks for in it, and streams the loop's rows to them.
///
/// # Errors
/// A log rate that does not divide the control rate, Parquet asked of a build without the `parquet`
/// feature, or a file that cannot be created.
pub fn attach<P: Plant>(
    sim: &mut ClosedLoop<P>,
    log: &LogSettings,
    out_dir: &Path,
) -> Result<(), RunError> {
    let every = log.every_ticks(sim.plant().dt()).map_err(log_error)?;
    if log.format.parquet() && !cfg!(feature = "parquet") {
        return Err(log_error(
            "a Parquet log needs a build with the `parquet` feature (cargo xtask --features parquet)"
                .into(),
        ));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| RunError::Output {
        path: out_dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let joints = sim.actuated_joint_names();
    if log.format.csv() {
        let sink = CsvSink::create(&out_dir.join("log.csv"), &joints, every)?;
        sim.record.add_sink(Box::new(sink));
    }
    #[cfg(feature = "parquet")]
    if log.format.parquet() {
        let sink =
            crate::record::ParquetSink::create(&out_dir.join("log.parquet"), &joints, every)?;
        sim.record.add_sink(Box::new(sink));
    }
    Ok(())
}
