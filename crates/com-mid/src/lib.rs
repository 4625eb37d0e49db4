//! # com-mid — the middle level of the hierarchy (paper, Section 4)
//!
//! CoM-height control of a variable-height point mass (Eq. 7–17) so that the lateral CoM motion returns to
//! its nominal orbit: the orbital-energy manifold s (Eq. 18–21), the oscillation controller (Eq. 23–32,
//! Algorithm 1), the smoothing controller (Eq. 33–37, Algorithm 2) and their hybrid (Eq. 38–39), all behind
//! the [`HeightController`] trait, plus a constant-height (LIPM) baseline. [`simulate`] runs the multi-step
//! lateral model that defines a "cycle"; [`n_region`] maps the N-regions of Fig. 10 in parallel.
//!
//! The crate depends on no other level: a user can take it alone (see `examples/`). See `docs/com-mid.md`.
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
pub use nregion::{Grid, NRegionMap, NRegionSettings, n_region};
pub use orbit::{LateralState, NominalOrbit};
pub use oscillation::{OscillationController, OscillationSettings};
pub use sim::{LateralSimSettings, Recorder, Sample, SimSummary, chattering_definition, simulate};
pub use smoothing::{SmoothingController, SmoothingSettings};
