//! The height band shared by every controller, and the integrator that realises a λ(t) as a height
//! trajectory z̈ = λ z − g (Algorithm 2's last lines).

use crate::controller::HeightCommand;
use crate::error::{SettingsError, positive};
use biped_core::GRAVITY;

/// Nominal CoM height and the band it must stay in (Eq. 22: |z − z_n| ≤ ε_max).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HeightSettings {
    /// Gravity g `[m/s²]`, > 0. Default 9.81.
    pub gravity: f64,
    /// Nominal CoM height z_n `[m]`, > 0. Default 0.79 (the workspace's biped, knees bent 0.7 rad).
    pub z_nominal: f64,
    /// Half-width ε_max of the height band `[m]`, in (0, z_n). Default 0.04: the biped's knee stays bent
    /// (a straight leg raises the CoM by ≈ 0.045 m).
    pub band: f64,
}

impl Default for HeightSettings {
    fn default() -> Self {
        Self {
            gravity: GRAVITY,
            z_nominal: 0.79,
            band: 0.04,
        }
    }
}

impl HeightSettings {
    /// Checks ranges: g > 0, z_n > 0, 0 < band < z_n.
    pub fn validate(&self) -> Result<(), SettingsError> {
        positive("gravity", self.gravity)?;
        positive("z_nominal", self.z_nominal)?;
        positive("band", self.band)?;
        crate::error::in_range("band", self.band, 0.0, 0.5 * self.z_nominal)?;
        Ok(())
    }

    /// λ_n = g / z_n `[1/s²]`.
    pub fn lambda_nominal(&self) -> f64 {
        self.gravity / self.z_nominal
    }
}

/// Realises a commanded λ(t) as a height trajectory by z̈ = λ z − g, with Algorithm 2's explicit update
/// z ← z + ż dt, ż ← ż + z̈ dt, z̈ ← z λ − g, and holds z inside the band: at an edge, the outward part of ż
/// and z̈ is removed (so λ is then (z̈ + g)/z of the held height, and the clamp is reported).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HeightIntegrator {
    pub z: f64,
    pub zdot: f64,
    pub zddot: f64,
}

impl HeightIntegrator {
    /// At the nominal height, at rest, realising `lambda`.
    pub fn at_nominal(h: &HeightSettings, lambda: f64) -> Self {
        Self {
            z: h.z_nominal,
            zdot: 0.0,
            zddot: h.z_nominal * lambda - h.gravity,
        }
    }

    /// One tick of length `dt` `[s]` realising `lambda` from now on; returns the command and whether the band
    /// clamp acted.
    pub fn step(&mut self, h: &HeightSettings, lambda: f64, dt: f64) -> (HeightCommand, bool) {
        self.z += self.zdot * dt;
        self.zdot += self.zddot * dt;
        self.zddot = self.z * lambda - h.gravity;
        let (lo, hi) = (h.z_nominal - h.band, h.z_nominal + h.band);
        let mut clamped = false;
        if self.z >= hi {
            clamped = self.z > hi || self.zdot > 0.0 || self.zddot > 0.0;
            self.z = hi;
            self.zdot = self.zdot.min(0.0);
            self.zddot = self.zddot.min(0.0);
        } else if self.z <= lo {
            clamped = self.z < lo || self.zdot < 0.0 || self.zddot < 0.0;
            self.z = lo;
            self.zdot = self.zdot.max(0.0);
            self.zddot = self.zddot.max(0.0);
        }
        // Eq. (14): λ ≥ 0 keeps z̈ ≥ −g; the callers clamp λ to a positive range.
        let lambda_out = (self.zddot + h.gravity) / self.z;
        (
            HeightCommand {
                z: self.z,
                zdot: self.zdot,
                zddot: self.zddot,
                lambda: lambda_out,
            },
            clamped,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrator_at_lambda_n_stays_at_rest() {
        let h = HeightSettings::default();
        let mut it = HeightIntegrator::at_nominal(&h, h.lambda_nominal());
        for _ in 0..1000 {
            let (c, clamped) = it.step(&h, h.lambda_nominal(), 1e-3);
            assert!(
                !clamped && (c.z - h.z_nominal).abs() < 1e-12,
                "z = {} should stay {}",
                c.z,
                h.z_nominal
            );
        }
    }

    #[test]
    fn integrator_holds_the_band_and_reports_it() {
        let h = HeightSettings::default();
        let lambda = 1.5 * h.lambda_nominal();
        let mut it = HeightIntegrator::at_nominal(&h, lambda);
        let mut any = false;
        for _ in 0..2000 {
            let (c, clamped) = it.step(&h, lambda, 1e-3);
            any |= clamped;
            assert!(
                c.z <= h.z_nominal + h.band + 1e-15,
                "z = {} above the band",
                c.z
            );
            let l = (c.zddot + h.gravity) / c.z;
            assert!(
                (l - c.lambda).abs() < 1e-12,
                "λ {} is not (z̈+g)/z = {l}",
                c.lambda
            );
        }
        assert!(any, "λ = 1.5 λ_n pushes z up: the clamp must have acted");
    }

    #[test]
    fn height_settings_reject_bad_values() {
        let bad = HeightSettings {
            z_nominal: 0.0,
            ..Default::default()
        };
        assert_eq!(
            bad.validate(),
            Err(SettingsError::OutOfRange(biped_core::OutOfRange {
                name: "z_nominal",
                value: 0.0,
                range: biped_core::Range::open(0.0, f64::INFINITY),
            }))
        );
        let bad = HeightSettings {
            band: -0.01,
            ..Default::default()
        };
        assert!(bad.validate().is_err());
        let bad = HeightSettings {
            gravity: f64::NAN,
            ..Default::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(SettingsError::OutOfRange(biped_core::OutOfRange {
                name: "gravity",
                ..
            }))
        ));
    }
}
