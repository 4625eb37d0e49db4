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

/// The cells of one row of an N-region map (one initial ẏ, every initial y): a shard's unit of work.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NRegionRow {
    /// Row index `i` (the initial state's `ydot[i]`).
    pub index: usize,
    /// Converged cycle of each cell `j` (see [`NRegionMap::cycles`]).
    pub cycles: Vec<Option<u32>>,
    /// Chattering measure of each cell `[m/s³]`, `None` where the simulation gave none.
    pub chattering: Vec<Option<f64>>,
}

/// Why rows cannot be assembled into a map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RowsError {
    /// A row index appears twice.
    #[error("row {0} of the N-region grid is given twice")]
    Duplicate(usize),
    /// Rows of the grid are missing (the first few listed).
    #[error("{count} of {grid} rows of the N-region grid are missing (first: {first:?})")]
    Missing {
        /// How many.
        count: usize,
        /// Rows of the grid.
        grid: usize,
        /// The first few missing rows.
        first: Vec<usize>,
    },
    /// A row outside the grid, or of the wrong length.
    #[error("row {0} does not fit the grid")]
    Misfit(usize),
}

/// The grid axes of `nr` around the nominal orbit of `sim` (left stance).
fn grid_of(
    sim: &LateralSimSettings,
    nr: &NRegionSettings,
) -> Result<(Grid, LateralState), SettingsError> {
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
    Ok((grid, LateralState::new(orbit.y0_rel, orbit.ydot0)))
}

/// Simulates the rows `i` of the grid for which `keep(i)` holds (a shard of the map, see [`n_region`]).
/// Rows run in parallel on the current rayon pool; returned in increasing index.
pub fn n_region_rows(
    kind: ControllerKind,
    set: &ControllerSet,
    sim: &LateralSimSettings,
    nr: &NRegionSettings,
    keep: &(dyn Fn(usize) -> bool + Sync),
) -> Result<Vec<NRegionRow>, SettingsError> {
    nr.validate()?;
    sim.validate()?;
    let proto = kind.build(set)?;
    let (grid, _) = grid_of(sim, nr)?;
    let picked: Vec<(usize, f64)> = grid
        .ydot
        .iter()
        .copied()
        .enumerate()
        .filter(|(i, _)| keep(*i))
        .collect();
    Ok(picked
        .par_iter()
        .map(|&(index, v)| {
            let (cycles, chattering) = grid
                .y
                .iter()
                .map(|&y| {
                    let mut c = proto.clone();
                    match simulate(&mut c, sim, LateralState::new(y, v), nr.max_cycles, &mut ()) {
                        Ok(s) => (s.converged_cycle.map(|k| k as u32), s.chattering),
                        Err(_) => (None, None),
                    }
                })
                .unzip();
            NRegionRow {
                index,
                cycles,
                chattering,
            }
        })
        .collect())
}

impl NRegionMap {
    /// Assembles the map of controller `kind` from its rows (every row of the grid exactly once, in any
    /// order): the same map as [`n_region`] computes in one go, bit for bit (the sums run in row order).
    pub fn from_rows(
        kind: ControllerKind,
        sim: &LateralSimSettings,
        nr: &NRegionSettings,
        mut rows: Vec<NRegionRow>,
    ) -> Result<Self, RowsError> {
        let n = nr.grid;
        rows.sort_by_key(|r| r.index);
        if let Some(w) = rows.windows(2).find(|w| w[0].index == w[1].index) {
            return Err(RowsError::Duplicate(w[0].index));
        }
        if let Some(r) = rows
            .iter()
            .find(|r| r.index >= n || r.cycles.len() != n || r.chattering.len() != n)
        {
            return Err(RowsError::Misfit(r.index));
        }
        if rows.len() != n {
            let missing: Vec<usize> = (0..n)
                .filter(|i| rows.binary_search_by_key(i, |r| r.index).is_err())
                .collect();
            return Err(RowsError::Missing {
                count: missing.len(),
                grid: n,
                first: missing.into_iter().take(8).collect(),
            });
        }
        let (grid, nominal) = grid_of(sim, nr).map_err(|_| RowsError::Misfit(0))?;
        let mut chat = (0.0, 0usize);
        let mut conv = 0usize;
        for r in &rows {
            for (c, ch) in r.cycles.iter().zip(&r.chattering) {
                if c.is_some() {
                    conv += 1;
                    if let Some(x) = ch {
                        chat.0 += x;
                        chat.1 += 1;
                    }
                }
            }
        }
        Ok(NRegionMap {
            controller: kind.name().to_string(),
            grid,
            cycles_index: "cycles[i][j] is the initial state (y[j], ydot[i])".to_string(),
            cycles: rows.into_iter().map(|r| r.cycles).collect(),
            converged_fraction: conv as f64 / (n * n) as f64,
            tube_radius: sim.tube_radius,
            max_cycles: nr.max_cycles,
            chattering: (chat.1 > 0).then(|| chat.0 / chat.1 as f64),
            chattering_definition: chattering_definition().to_string(),
            nominal,
            sim: *sim,
        })
    }
}

/// Maps the N-region of controller `kind` (settings from `set`) over the grid `nr`, simulating `sim`.
/// Rows run in parallel on the current rayon pool. Equal to [`NRegionMap::from_rows`] of the rows of any
/// partition of the grid computed by [`n_region_rows`].
pub fn n_region(
    kind: ControllerKind,
    set: &ControllerSet,
    sim: &LateralSimSettings,
    nr: &NRegionSettings,
) -> Result<NRegionMap, SettingsError> {
    let rows = n_region_rows(kind, set, sim, nr, &|_| true)?;
    // Every row once, of a grid whose orbit was just built: assembly cannot fail.
    Ok(NRegionMap::from_rows(kind, sim, nr, rows).expect("every row of a validated grid, once"))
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

    /// Two shards (even and odd rows) assembled give the one-go map exactly; a missing or repeated row is
    /// named.
    #[test]
    fn shards_of_rows_assemble_into_the_whole_map() {
        let (set, sim) = (ControllerSet::default(), LateralSimSettings::default());
        let nr = NRegionSettings {
            grid: 6,
            max_cycles: 4,
            ..Default::default()
        };
        let kind = ControllerKind::Hybrid;
        let whole = n_region(kind, &set, &sim, &nr).expect("valid");
        let even = n_region_rows(kind, &set, &sim, &nr, &|i| i % 2 == 0).expect("valid");
        let odd = n_region_rows(kind, &set, &sim, &nr, &|i| i % 2 == 1).expect("valid");
        let mut rows = odd.clone();
        rows.extend(even.clone());
        assert_eq!(NRegionMap::from_rows(kind, &sim, &nr, rows), Ok(whole));
        assert_eq!(
            NRegionMap::from_rows(kind, &sim, &nr, even.clone()).map(|_| ()),
            Err(RowsError::Missing {
                count: 3,
                grid: 6,
                first: vec![1, 3, 5]
            })
        );
        let mut twice = even.clone();
        twice.extend(even);
        twice.extend(odd);
        assert_eq!(
            NRegionMap::from_rows(kind, &sim, &nr, twice).map(|_| ()),
            Err(RowsError::Duplicate(0))
        );
    }
}
