#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod any;
mod constant;
mod controller;
mod error;
mod height;
mod hybrid;
mod manifold;
mod model;
mod nregion;
mod orbit;
mod oscillation;
mod sim;
mod smoothing;
#[cfg(test)]
mod tally;

pub use any::{AnyController, ControllerKind, ControllerSet};
pub use constant::ConstantHeight;
pub use controller::{Diagnostics, HeightCommand, HeightController, TickStatus};
pub use error::SettingsError;
pub use height::HeightSettings;
pub use hybrid::{HybridController, HybridSettings};
pub use manifold::{
    distance_to_nominal, lyapunov_v, lyapunov_v_dot, lyapunov_v_sigma, lyapunov_v_sigma_dot,
    manifold_s, manifold_s_dot, manifold_sigma, manifold_sigma_dot,
};
pub use model::{is_unilateral, lambda_of, lipm_closed_form, lipm_invariant};
pub use nregion::{
    Grid, NRegionMap, NRegionRow, NRegionSettings, RowsError, n_region, n_region_rows,
};
pub use orbit::{LateralState, NominalOrbit};
pub use oscillation::{OscillationController, OscillationSettings};
pub use sim::{LateralSimSettings, Recorder, Sample, SimSummary, chattering_definition, simulate};
pub use smoothing::{SmoothingController, SmoothingSettings};
