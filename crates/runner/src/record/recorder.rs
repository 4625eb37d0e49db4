//! The record stage: each tick's row goes to the log files as it is produced ([`RowSink`]s), into the running
//! statistics of the summary ([`TickStats`]) and the decimated copy of the plots ([`PlotRows`]); the rows
//! themselves are kept only when asked (`keep_rows`, for tests and short analyses).

use std::path::Path;

use super::{PLOT_ROWS_CAPACITY, PlotRows, StepRecord, TickRow, TickStats};
use crate::error::RunError;

/// Where a run's rows are written as they are produced (`log.csv`, `log.parquet`).
pub trait RowSink: std::fmt::Debug + Send {
    /// Takes the next row (the sink decides which rows it keeps).
    ///
    /// # Errors
    /// [`RunError::Output`] when the row cannot be written.
    fn push(&mut self, row: &TickRow) -> Result<(), RunError>;

    /// Writes what is buffered and closes the file.
    ///
    /// # Errors
    /// [`RunError::Output`] when the file cannot be completed.
    fn finish(&mut self) -> Result<(), RunError>;

    /// The file written.
    fn path(&self) -> &Path;
}

/// Which per-tick log files a run writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogFormat {
    /// `log.csv` (the default).
    #[default]
    Csv,
    /// `log.parquet` (needs the `parquet` feature).
    Parquet,
    /// Both.
    Both,
    /// No per-tick log (`--no-log`): the summary, steps, plots and report only.
    None,
}

impl LogFormat {
    /// Whether `log.csv` is written.
    pub fn csv(self) -> bool {
        matches!(self, Self::Csv | Self::Both)
    }

    /// Whether `log.parquet` is written.
    pub fn parquet(self) -> bool {
        matches!(self, Self::Parquet | Self::Both)
    }

    /// The format of a name: `csv`, `parquet`, `both` or `none`.
    ///
    /// # Errors
    /// A message naming the accepted names.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name {
            "csv" => Ok(Self::Csv),
            "parquet" => Ok(Self::Parquet),
            "both" => Ok(Self::Both),
            "none" => Ok(Self::None),
            other => Err(format!(
                "unknown log format `{other}`: expected csv, parquet, both or none"
            )),
        }
    }
}

/// How a run's per-tick log is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogSettings {
    /// Rows per second in the log files `[Hz]`; default 1000 (every tick of the 1 kHz loop). Must divide the
    /// control rate (the log keeps every n-th tick, the first included). The summary and the plots do not
    /// depend on it: they see every tick.
    pub rate_hz: f64,
    /// The files written; default `log.csv`.
    pub format: LogFormat,
}

impl Default for LogSettings {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            format: LogFormat::Csv,
        }
    }
}

impl LogSettings {
    /// Every how many ticks of period `dt` `[s]` a row is logged.
    ///
    /// # Errors
    /// A message when the rate is not positive, exceeds the control rate or does not divide it.
    pub fn every_ticks(&self, dt: f64) -> Result<usize, String> {
        let control_hz = 1.0 / dt;
        let ratio = control_hz / self.rate_hz;
        let n = ratio.round();
        let positive = self.rate_hz > 0.0;
        if !positive || !ratio.is_finite() || n < 1.0 || (ratio - n).abs() > 1e-9 * n {
            return Err(format!(
                "log rate {} Hz: must be positive and divide the control rate {control_hz} Hz \
                 (e.g. 1000, 500, 200, 100, 10, 1)",
                self.rate_hz
            ));
        }
        Ok(n as usize)
    }
}

/// What the record stage does with each tick's row.
#[derive(Debug)]
pub struct Recorder {
    /// Keep every row in memory (`ClosedLoop::rows`): today's behaviour of the library, for tests and
    /// analyses of short runs; off for the `run-scenario` path, whose memory then stays bounded.
    pub keep_rows: bool,
    /// Running statistics of every tick (the summary's).
    pub stats: TickStats,
    /// The decimated copy the plots draw.
    pub plot: PlotRows,
    /// The rerun recording (`run.rrd`), fed every tick's row and sensed state ([`Recorder::observe_plant`]).
    #[cfg(feature = "rerun")]
    pub rerun: Option<super::RerunRecording>,
    sinks: Vec<Box<dyn RowSink>>,
    error: Option<RunError>,
    expected_rows: usize,
}

impl Recorder {
    /// A recorder for a run of about `expected_rows` rows and at most `max_steps` steps, keeping the rows
    /// (`keep_rows`) or not, without sinks. Everything it fills during the run is allocated up front (the kept
    /// rows at the first row), so that recording allocates nothing per tick.
    pub fn new(expected_rows: usize, max_steps: usize, keep_rows: bool) -> Self {
        Self {
            keep_rows,
            stats: TickStats::with_step_capacity(max_steps),
            plot: PlotRows::new(expected_rows, PLOT_ROWS_CAPACITY),
            #[cfg(feature = "rerun")]
            rerun: None,
            sinks: Vec::new(),
            error: None,
            expected_rows,
        }
    }

    /// Adds a file the rows are streamed to.
    pub fn add_sink(&mut self, sink: Box<dyn RowSink>) {
        self.sinks.push(sink);
    }

    /// Records one row: the statistics (with the steps recorded so far), the plot copy, the sinks, and
    /// `rows` when kept. A sink that fails is dropped, its error kept for [`Recorder::finish`].
    pub fn record(&mut self, row: TickRow, steps: &[StepRecord], rows: &mut Vec<TickRow>) {
        self.stats.push(&row, steps);
        self.plot.push(&row);
        let mut failed = None;
        for (k, s) in self.sinks.iter_mut().enumerate() {
            if let Err(e) = s.push(&row) {
                failed = Some((k, e));
                break;
            }
        }
        if let Some((k, e)) = failed {
            self.sinks.remove(k);
            self.error.get_or_insert(e);
        }
        if self.keep_rows {
            if rows.capacity() == 0 {
                rows.reserve_exact(self.expected_rows);
            }
            rows.push(row);
        }
    }

    /// Passes the tick's row and the plant's sensed state after it to the recordings that draw the robot
    /// (the rerun recording, feature `rerun`; nothing otherwise). A recording that fails is dropped, its
    /// error kept for [`Recorder::finish`].
    #[cfg_attr(not(feature = "rerun"), allow(unused_variables))]
    pub fn observe_plant(&mut self, row: &TickRow, sensed: &biped_sim::Sensed) {
        #[cfg(feature = "rerun")]
        if let Some(r) = self.rerun.as_mut()
            && let Err(e) = r.push(row, sensed)
        {
            self.rerun = None;
            self.error.get_or_insert(e);
        }
    }

    /// Completes every sink; returns the files written.
    ///
    /// # Errors
    /// The first error of a sink, during the run or now.
    pub fn finish(&mut self) -> Result<Vec<std::path::PathBuf>, RunError> {
        let mut files = Vec::new();
        for mut s in self.sinks.drain(..) {
            let done = s.finish();
            if let Err(e) = done {
                self.error.get_or_insert(e);
            } else {
                files.push(s.path().to_path_buf());
            }
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(files),
        }
    }
}
