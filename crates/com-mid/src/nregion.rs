//! N-region analysis (Fig. 10): for a grid of initial lateral states around the nominal orbit's start, the
//! number of cycles after which the state stays inside the tube (for at least the last two simulated cycles:
//! see [`crate::SimSummary::converged_cycle`]), computed in parallel with rayon.

use rayon::prelude::*;

use biped_core::Side;

use crate::any::{ControllerKind, ControllerSet};
use crate::error::{SettingsError, in_range, positive};
use crate::orbit::LateralState;
use crate::sim::{LateralSimSettings, chattering_definition, simulate};

/// Settings of an N-region map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NRegionSettings {
    /// Grid points per axis, in [2, 2000]. Default 100.
    pub grid: usize,
    /// Half-span of the grid in y − y_CoP around the nominal y₀ − y_CoP `[m]`, > 0. Default 0.04.
    pub span_y: f64,
    /// Half-span of the grid in ẏ around the nominal ẏ₀ `[m/s]`, > 0. Default 0.25.
    pub span_ydot: f64,
    /// K, the number of cycles simulated, in [2, 1000] (convergence needs two cycles in the tube). Default 10.
    pub max_cycles: usize,
}

impl Default for NRegionSettings {
    fn default() -> Self {
        Self {
            grid: 100,
            span_y: 0.04,
            span_ydot: 0.25,
            max_cycles: 10,
        }
    }
}

impl NRegionSettings {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        in_range("grid", self.grid as f64, 2.0, 2000.0)?;
        positive("span_y", self.span_y)?;
        positive("span_ydot", self.span_ydot)?;
        in_range("max_cycles", self.max_cycles as f64, 2.0, 1000.0)?;
        Ok(())
    }
}

/// The grid axes: initial y − y_CoP `[m]` and ẏ `[m/s]` (left stance, CoP at +d).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Grid {
    /// y − y_CoP values `[m]`, increasing.
    pub y: Vec<f64>,
    /// ẏ values `[m/s]`, increasing.
    pub ydot: Vec<f64>,
}

/// An N-region map, serialisable to the `roa.json` schema.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NRegionMap {
    /// Controller name.
    pub controller: String,
    /// The grid axes.
    pub grid: Grid,
    /// How to index `cycles`.
    pub cycles_index: String,
    /// `cycles[i][j]`: converged cycle of the initial state (`y[j]`, `ydot[i]`), at most `max_cycles − 2` (the
    /// state stays in the tube for at least two cycles); `None` (null) if not converged within `max_cycles`.
    pub cycles: Vec<Vec<Option<u32>>>,
    /// Fraction of grid states that converged.
    pub converged_fraction: f64,
    /// Tube radius `[m]`.
    pub tube_radius: f64,
    /// K.
    pub max_cycles: usize,
    /// Mean chattering measure over the converged states `[m/s³]` (null if none converged).
    pub chattering: Option<f64>,
    /// What `chattering` measures.
    pub chattering_definition: String,
    /// The nominal start point (y₀ − y_CoP, ẏ₀).
    pub nominal: LateralState,
    /// Step time, half width and the other simulation settings.
    pub sim: LateralSimSettings,
}

impl NRegionMap {
    /// Number of converged states.
    pub fn converged_count(&self) -> usize {
        self.cycles.iter().flatten().filter(|c| c.is_some()).count()
    }
}

/// Maps the N-region of controller `kind` (settings from `set`) over the grid `nr`, simulating `sim`.
/// Rows run in parallel on the current rayon pool.
pub fn n_region(
    kind: ControllerKind,
    set: &ControllerSet,
    sim: &LateralSimSettings,
    nr: &NRegionSettings,
) -> Result<NRegionMap, SettingsError> {
    nr.validate()?;
    sim.validate()?;
    let proto = kind.build(set)?;
    let orbit = sim.orbit(Side::Left)?;
    let n = nr.grid;
    let axis = |c: f64, span: f64| -> Vec<f64> {
        (0..n)
            .map(|i| c - span + 2.0 * span * i as f64 / (n - 1) as f64)
            .collect()
    };
    let grid = Grid {
        y: axis(orbit.y0_rel, nr.span_y),
        ydot: axis(orbit.ydot0, nr.span_ydot),
    };
    let rows: Vec<Vec<(Option<u32>, Option<f64>)>> = grid
        .ydot
        .par_iter()
        .map(|&v| {
            grid.y
                .iter()
                .map(|&y| {
                    let mut c = proto.clone();
                    match simulate(&mut c, sim, LateralState::new(y, v), nr.max_cycles, &mut ()) {
                        Ok(s) => (s.converged_cycle.map(|k| k as u32), s.chattering),
                        Err(_) => (None, None),
                    }
                })
                .collect()
        })
        .collect();
    let mut chat = (0.0, 0usize);
    let mut conv = 0usize;
    let cycles: Vec<Vec<Option<u32>>> = rows
        .iter()
        .map(|r| {
            r.iter()
                .map(|&(c, ch)| {
                    if c.is_some() {
                        conv += 1;
                        if let Some(x) = ch {
                            chat.0 += x;
                            chat.1 += 1;
                        }
                    }
                    c
                })
                .collect()
        })
        .collect();
    Ok(NRegionMap {
        controller: kind.name().to_string(),
        grid,
        cycles_index: "cycles[i][j] is the initial state (y[j], ydot[i])".to_string(),
        cycles,
        converged_fraction: conv as f64 / (n * n) as f64,
        tube_radius: sim.tube_radius,
        max_cycles: nr.max_cycles,
        chattering: (chat.1 > 0).then(|| chat.0 / chat.1 as f64),
        chattering_definition: chattering_definition().to_string(),
        nominal: LateralState::new(orbit.y0_rel, orbit.ydot0),
        sim: *sim,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Convergence needs two cycles in the tube ([`crate::SimSummary::converged_cycle`]), so a map over one
    /// cycle could converge nothing: K = 1 is rejected.
    #[test]
    fn one_cycle_maps_are_rejected() {
        let nr = NRegionSettings {
            max_cycles: 1,
            ..Default::default()
        };
        assert_eq!(
            nr.validate(),
            Err(SettingsError::OutOfRange(biped_core::OutOfRange {
                name: "max_cycles",
                value: 1.0,
                range: biped_core::Range::closed(2.0, 1000.0),
            }))
        );
        let nr = NRegionSettings {
            max_cycles: 2,
            ..Default::default()
        };
        assert_eq!(nr.validate(), Ok(()));
    }
}
