//! The constant-height baseline (the LIPM template of Section 4.2): z = z_n, λ = g/z_n.

use crate::controller::{Diagnostics, HeightCommand, HeightController, input_ok};
use crate::error::SettingsError;
use crate::height::HeightSettings;
use crate::manifold::{distance_to_nominal, lyapunov_v, manifold_s};
use crate::orbit::{LateralState, NominalOrbit};

/// Constant CoM height: the LIPM baseline the other controllers are compared with.
#[derive(Debug, Clone)]
pub struct ConstantHeight {
    height: HeightSettings,
    diag: Diagnostics,
}

impl ConstantHeight {
    /// A controller holding `height.z_nominal`; fails on invalid settings.
    pub fn new(height: HeightSettings) -> Result<Self, SettingsError> {
        height.validate()?;
        Ok(Self {
            height,
            diag: Diagnostics::default(),
        })
    }
}

impl HeightController for ConstantHeight {
    fn start_step(&mut self, _orbit: &NominalOrbit) {}

    fn update(&mut self, state: LateralState, orbit: &NominalOrbit, t: f64) -> HeightCommand {
        let cmd = HeightCommand::constant(self.height.z_nominal, self.height.gravity);
        self.diag = Diagnostics::default();
        if input_ok(state, orbit, t) {
            self.diag.s = manifold_s(state, orbit, cmd.lambda);
            self.diag.v = lyapunov_v(self.diag.s);
            self.diag.distance = distance_to_nominal(state, orbit);
        } else {
            self.diag.status.input_rejected = true;
        }
        cmd
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "constant"
    }
}
