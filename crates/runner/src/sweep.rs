//! Robustness sweeps of the closed loop (issue 8): the largest push the robot survives per push direction and
//! swing phase ([`PushSweep`]), and the tallest unknown box it steps onto ([`obstacle_height_sweep`]).
//!
//! Every trial is one deterministic closed-loop run of a base scenario (its pushes and expectations removed)
//! with one push or one obstacle height; "survived" means the run's fall check never fired. Pushes are timed
//! from a pilot run without a push: the simulation is deterministic, so a trial repeats the pilot exactly up
//! to the push. Cells of a sweep run in parallel (rayon); the search inside a cell is a bisection or an upward scan
//! ([`SweepSearch`]).

mod bisect;
mod capture_bound;
mod error;
mod merge;
mod metrics;
mod obstacle;
mod push;
mod scan;
mod settings;

pub use bisect::{Bisection, bisect_largest};
pub use capture_bound::CaptureBound;
pub use error::SweepError;
pub use metrics::{HeightMetrics, height_metrics};
pub use obstacle::{
    ObstacleOutcome, ObstacleSweepReport, ObstacleSweepSettings, PositionOutcome,
    obstacle_height_sweep,
};
pub use push::{PilotFacts, PushResult, PushSweep, PushSweepReport, TrialOutcome, sweep_base};
pub use scan::{Scan, ScanLevel, decided_majority, scan_first_fall, scan_grid};
pub use settings::{PushSweepSettings, SweepSearch};
