//! The contract of the middle level: the [`HeightController`] trait, its output and its per-tick status.

use crate::orbit::{LateralState, NominalOrbit};

/// The desired CoM height and its derivatives, and the equivalent λ = (z̈ + g)/z (Eq. 13).
///
/// Every controller of this crate returns a command with `lambda == (zddot + g) / z` (to rounding), z inside
/// its settings' band and z̈ + g ≥ 0 (Eq. 14).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct HeightCommand {
    /// z `[m]`, CoM height above the stance CoP.
    pub z: f64,
    /// ż `[m/s]`.
    pub zdot: f64,
    /// z̈ `[m/s²]`.
    pub zddot: f64,
    /// λ `[1/s²]`.
    pub lambda: f64,
}

impl HeightCommand {
    /// The constant-height command at `z` `[m]` under gravity `g` `[m/s²]`: ż = z̈ = 0, λ = g/z.
    pub fn constant(z: f64, g: f64) -> Self {
        Self {
            z,
            zdot: 0.0,
            zddot: 0.0,
            lambda: g / z,
        }
    }
}

/// What happened in one tick, besides the command. All `false` is the nominal case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct TickStatus {
    /// The state, orbit or time was NaN/infinite or the orbit had λ_n ≤ 0: the previous command was kept.
    pub input_rejected: bool,
    /// The height left its band and was held at the band's edge (z̈ limited accordingly).
    pub height_clamped: bool,
    /// The smoothing integrator λ_b hit its bounds.
    pub lambda_clamped: bool,
}

impl TickStatus {
    /// The status of a tick whose input was rejected (the previous command is kept).
    pub(crate) fn rejected() -> Self {
        Self {
            input_rejected: true,
            ..Self::default()
        }
    }

    /// Nothing was clamped or rejected.
    pub fn is_nominal(&self) -> bool {
        !(self.input_rejected || self.height_clamped || self.lambda_clamped)
    }
}

/// Named signals of the last tick, for logs (style: instrumentation is part of the design).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Diagnostics {
    /// s of Eq. (18) at the λ applied in the previous tick `[m²]`.
    pub s: f64,
    /// V = s²/2 of Eq. (21) `[m⁴]`.
    pub v: f64,
    /// Distance from the nominal orbit used for η `[m]` ([`crate::distance_to_nominal`]).
    pub distance: f64,
    /// Hybrid weight η of Eq. (38) (1 for the oscillation controller, 0 for smoothing and constant).
    pub eta: f64,
    /// σ of Eq. (33) (smoothing and hybrid; 0 otherwise).
    pub sigma: f64,
    /// The switching sign applied to the oscillation (±1; 0 when unused).
    pub switch_sign: f64,
    /// The tick's status.
    pub status: TickStatus,
}

/// A CoM-height controller (the middle level's public contract).
///
/// Called once per control tick (1 kHz in the closed loop) with the measured lateral state relative to the
/// stance CoP, the nominal orbit of the current step and the time since the step started. It never panics and
/// never returns NaN: bad input keeps the last command and is reported in [`Diagnostics::status`].
pub trait HeightController {
    /// Starts a new step (stance switch): resets the per-step state (time origin, height integrator).
    fn start_step(&mut self, orbit: &NominalOrbit);

    /// The height command for the lateral `state` at `t` `[s]` since the step started. Time must increase
    /// within a step; a time earlier than the previous call is taken as a new step.
    fn update(&mut self, state: LateralState, orbit: &NominalOrbit, t: f64) -> HeightCommand;

    /// Signals of the last [`Self::update`].
    fn diagnostics(&self) -> Diagnostics;

    /// Short name for logs and files: `constant`, `oscillation`, `smoothing`, `hybrid`.
    fn name(&self) -> &'static str;
}

/// Input checks shared by the controllers: finite state and time, usable orbit.
#[inline]
pub(crate) fn input_ok(state: LateralState, orbit: &NominalOrbit, t: f64) -> bool {
    state.is_finite() && orbit.is_usable() && t.is_finite()
}
