//! Choosing a controller by name: [`ControllerKind`], the settings of all four ([`ControllerSet`]) and the
//! enum [`AnyController`] that dispatches to the chosen one without allocation.

use crate::constant::ConstantHeight;
use crate::controller::{Diagnostics, HeightCommand, HeightController};
use crate::error::SettingsError;
use crate::height::HeightSettings;
use crate::hybrid::{HybridController, HybridSettings};
use crate::orbit::{LateralState, NominalOrbit};
use crate::oscillation::{OscillationController, OscillationSettings};
use crate::smoothing::{SmoothingController, SmoothingSettings};

/// The four height controllers of this crate (default: the constant-height LIPM baseline).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Constant height (LIPM baseline).
    #[default]
    Constant,
    /// Oscillation controller, Algorithm 1.
    Oscillation,
    /// Smoothing controller, Algorithm 2.
    Smoothing,
    /// Hybrid controller, Eq. (38)–(39).
    Hybrid,
}

impl ControllerKind {
    /// All kinds, in the paper's order of presentation.
    pub const ALL: [ControllerKind; 4] = [
        Self::Constant,
        Self::Oscillation,
        Self::Smoothing,
        Self::Hybrid,
    ];

    /// Lower-case name (`constant`, `oscillation`, `smoothing`, `hybrid`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Oscillation => "oscillation",
            Self::Smoothing => "smoothing",
            Self::Hybrid => "hybrid",
        }
    }

    /// The kind of a name; `None` for an unknown name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Builds the controller of this kind from its settings in `set`.
    pub fn build(self, set: &ControllerSet) -> Result<AnyController, SettingsError> {
        Ok(match self {
            Self::Constant => AnyController::Constant(ConstantHeight::new(set.constant)?),
            Self::Oscillation => {
                AnyController::Oscillation(OscillationController::new(set.oscillation)?)
            }
            Self::Smoothing => AnyController::Smoothing(SmoothingController::new(set.smoothing)?),
            Self::Hybrid => AnyController::Hybrid(HybridController::new(set.hybrid)?),
        })
    }
}

/// Settings of every controller (each has its own `Default`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ControllerSet {
    /// Constant-height baseline.
    pub constant: HeightSettings,
    /// Oscillation controller.
    pub oscillation: OscillationSettings,
    /// Smoothing controller.
    pub smoothing: SmoothingSettings,
    /// Hybrid controller.
    pub hybrid: HybridSettings,
}

impl ControllerSet {
    /// Validates all four.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.constant.validate()?;
        self.oscillation.validate()?;
        self.smoothing.validate()?;
        self.hybrid.validate()
    }
}

/// One of the four controllers, dispatched by `match`.
#[derive(Debug, Clone)]
pub enum AnyController {
    /// Constant height.
    Constant(ConstantHeight),
    /// Oscillation.
    Oscillation(OscillationController),
    /// Smoothing.
    Smoothing(SmoothingController),
    /// Hybrid.
    Hybrid(HybridController),
}

impl AnyController {
    /// The kind of the controller held.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Self::Constant(_) => ControllerKind::Constant,
            Self::Oscillation(_) => ControllerKind::Oscillation,
            Self::Smoothing(_) => ControllerKind::Smoothing,
            Self::Hybrid(_) => ControllerKind::Hybrid,
        }
    }
}

impl HeightController for AnyController {
    fn start_step(&mut self, orbit: &NominalOrbit) {
        match self {
            Self::Constant(c) => c.start_step(orbit),
            Self::Oscillation(c) => c.start_step(orbit),
            Self::Smoothing(c) => c.start_step(orbit),
            Self::Hybrid(c) => c.start_step(orbit),
        }
    }

    #[inline]
    fn update(&mut self, state: LateralState, orbit: &NominalOrbit, t: f64) -> HeightCommand {
        match self {
            Self::Constant(c) => c.update(state, orbit, t),
            Self::Oscillation(c) => c.update(state, orbit, t),
            Self::Smoothing(c) => c.update(state, orbit, t),
            Self::Hybrid(c) => c.update(state, orbit, t),
        }
    }

    fn diagnostics(&self) -> Diagnostics {
        match self {
            Self::Constant(c) => c.diagnostics(),
            Self::Oscillation(c) => c.diagnostics(),
            Self::Smoothing(c) => c.diagnostics(),
            Self::Hybrid(c) => c.diagnostics(),
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Self::Constant(c) => c.name(),
            Self::Oscillation(c) => c.name(),
            Self::Smoothing(c) => c.name(),
            Self::Hybrid(c) => c.name(),
        }
    }
}
