//! The walk on the map (`walk_map.png`): the planner's inflated map (obstacles dark, inflation light grey),
//! the planned path of each plan (the first black, replans orange), the planned footholds, the footholds
//! actually walked, and the CoM path on top.

use std::path::Path;

use planner_high::InflatedGrid;
use plotters::prelude::*;

use crate::closed_loop::PlanTrace;
use crate::error::RunError;
use crate::record::{StepRecord, TickRow};

/// A crop of the planner's inflated map, one byte per cell: 0 free, 1 inflated, 2 obstacle (or unknown
/// counted as occupied). Cells are axis-aligned squares (both maps here have yaw 0).
#[derive(Debug, Clone, PartialEq)]
pub struct MapRaster {
    /// World position of the lower-left corner of cell (0, 0) `[m]`.
    pub origin: [f64; 2],
    /// Cell size `[m]`.
    pub resolution: f64,
    /// Columns.
    pub width: usize,
    /// Rows (row 0 at the bottom).
    pub height: usize,
    /// Cell classes, row-major.
    pub cells: Vec<u8>,
    /// Inflation radius `[m]`.
    pub inflation_radius: f64,
}

impl MapRaster {
    /// Crops `grid` to the box `[lo, hi]` (world `[m]`).
    pub fn crop(grid: &InflatedGrid, lo: [f64; 2], hi: [f64; 2]) -> Self {
        let res = grid.resolution();
        let clamp_cell = |p: [f64; 2]| {
            let g = grid.world_to_grid(p);
            (
                (g[0].floor().max(0.0) as usize).min(grid.width().saturating_sub(1)),
                (g[1].floor().max(0.0) as usize).min(grid.height().saturating_sub(1)),
            )
        };
        let (c0, r0) = clamp_cell(lo);
        let (c1, r1) = clamp_cell(hi);
        let (width, height) = (c1.saturating_sub(c0) + 1, r1.saturating_sub(r0) + 1);
        let mut cells = Vec::with_capacity(width * height);
        for r in r0..r0 + height {
            for c in c0..c0 + width {
                cells.push(if grid.clearance(c, r) <= 0.0 {
                    2
                } else if grid.is_blocked(c as i64, r as i64) {
                    1
                } else {
                    0
                });
            }
        }
        let corner = grid.cell_center_world(c0, r0);
        Self {
            origin: [corner[0] - 0.5 * res, corner[1] - 0.5 * res],
            resolution: res,
            width,
            height,
            cells,
            inflation_radius: grid.radius(),
        }
    }

    /// The crop around everything a run drew: its plans, its CoM path, with `margin` `[m]`.
    pub fn around(grid: &InflatedGrid, plans: &[PlanTrace], rows: &[TickRow], margin: f64) -> Self {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let pts = plans
            .iter()
            .flat_map(|p| p.path.iter().chain(&p.footholds).copied())
            .chain(rows.iter().map(|r| [r.p_world_com[0], r.p_world_com[1]]));
        for p in pts.filter(|p| p[0].is_finite() && p[1].is_finite()) {
            for i in 0..2 {
                lo[i] = lo[i].min(p[i] - margin);
                hi[i] = hi[i].max(p[i] + margin);
            }
        }
        if !lo[0].is_finite() {
            lo = [0.0; 2];
            hi = [1.0; 2];
        }
        Self::crop(grid, lo, hi)
    }
}

fn out_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Output {
        path: path.to_path_buf(),
        message: format!("plot: {e}"),
    }
}

/// Draws `walk_map.png`.
pub fn draw(
    map: &MapRaster,
    plans: &[PlanTrace],
    steps: &[StepRecord],
    rows: &[TickRow],
    path: &Path,
) -> Result<(), RunError> {
    let res = map.resolution;
    let (x0, y0) = (map.origin[0], map.origin[1]);
    let (x1, y1) = (x0 + map.width as f64 * res, y0 + map.height as f64 * res);
    // Equal scales on both axes: 1400 px wide, the height to match (within [300, 1400] px).
    let w_px = 1400u32;
    let plot_w = f64::from(w_px - 90);
    let plot_h = (plot_w * (y1 - y0) / (x1 - x0)).clamp(300.0, 1400.0);
    let h_px = plot_h as u32 + 90;
    let root = BitMapBackend::new(path, (w_px, h_px)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| out_err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Walk on the map (inflation {:.2} m): path, planned footholds o, walked x, CoM (blue)",
                map.inflation_radius
            ),
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| out_err(path, e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()
        .map_err(|e| out_err(path, e))?;
    let (obst, infl) = (RGBColor(40, 40, 40), RGBColor(215, 215, 215));
    chart
        .draw_series(
            map.cells
                .iter()
                .enumerate()
                .filter(|(_, c)| **c != 0)
                .map(|(i, c)| {
                    let (col, row) = ((i % map.width) as f64, (i / map.width) as f64);
                    let (ax, ay) = (x0 + col * res, y0 + row * res);
                    Rectangle::new(
                        [(ax, ay), (ax + res, ay + res)],
                        if *c == 2 { obst } else { infl }.filled(),
                    )
                }),
        )
        .map_err(|e| out_err(path, e))?;
    for (i, p) in plans.iter().enumerate() {
        let color = if i == 0 {
            RGBColor(0, 0, 0)
        } else {
            RGBColor(255, 140, 0)
        };
        chart
            .draw_series(LineSeries::new(
                p.path.iter().map(|q| (q[0], q[1])),
                color.stroke_width(2),
            ))
            .map_err(|e| out_err(path, e))?;
        chart
            .draw_series(
                p.footholds
                    .iter()
                    .map(|q| Circle::new((q[0], q[1]), 3, color.mix(0.8))),
            )
            .map_err(|e| out_err(path, e))?;
    }
    let k = (rows.len() / 5000).max(1);
    chart
        .draw_series(LineSeries::new(
            rows.iter()
                .step_by(k)
                .map(|r| (r.p_world_com[0], r.p_world_com[1])),
            BLUE.stroke_width(2),
        ))
        .map_err(|e| out_err(path, e))?;
    chart
        .draw_series(steps.iter().map(|s| {
            let bad = s.in_free_space == Some(false);
            Cross::new(
                (s.p_world_touchdown[0], s.p_world_touchdown[1]),
                4,
                if bad { MAGENTA } else { RED }.stroke_width(2),
            )
        }))
        .map_err(|e| out_err(path, e))?;
    root.present().map_err(|e| out_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use planner_high::OccupancyGrid;

    /// A 10 × 6 map at 0.1 m with one obstacle cell, inflated by 0.15 m: the crop classifies the obstacle (2),
    /// its 4- and 8-neighbours within 0.15 m (1) and the rest free (0), and keeps the grid's geometry.
    #[test]
    fn crop_classifies_obstacle_inflation_and_free_cells() {
        let text = "..........\n..........\n..........\n....#.....\n..........\n..........";
        let map = OccupancyGrid::from_text(text, 0.1, [1.0, 2.0, 0.0]).expect("map");
        let grid = InflatedGrid::new(&map, 0.15, true);
        let r = MapRaster::crop(&grid, [1.0, 2.0], [1.99, 2.59]);
        assert_eq!((r.width, r.height), (10, 6));
        assert!((r.origin[0] - 1.0).abs() < 1e-12 && (r.origin[1] - 2.0).abs() < 1e-12);
        // Row 3 from the top is row 2 from the bottom; column 4.
        let at = |c: usize, row: usize| r.cells[row * r.width + c];
        assert_eq!(at(4, 2), 2);
        // Distance 0.1 and 0.141 m (≤ 0.15): inflated; 0.2 m: free.
        assert_eq!((at(5, 2), at(5, 3), at(6, 2)), (1, 1, 0));
        assert_eq!(r.cells.iter().filter(|&&c| c == 1).count(), 8);
        assert!((r.inflation_radius - 0.15).abs() < 1e-12);
    }
}
