//! Obstacle inflation by the robot's footprint radius with an exact Euclidean distance transform
//! (the separable lower-envelope algorithm of Felzenszwalb & Huttenlocher, linear in the cell count).
//!
//! The distance of a cell is measured between cell centres: a cell is *blocked* when the centre of an obstacle
//! cell lies within `radius` of its centre. Cells off the grid count as blocked.

use crate::Point2;
use crate::map::{Cell, OccupancyGrid};

/// The inflated grid: which cells the robot's centre may occupy, and the clearance of each cell.
#[derive(Debug, Clone)]
pub struct InflatedGrid {
    width: usize,
    height: usize,
    resolution: f64,
    origin: [f64; 3],
    radius: f64,
    blocked: Vec<bool>,
    clearance: Vec<f64>,
}

/// Squared Euclidean distance transform along one line, in place (`f` holds 0 or ∞ on entry).
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        if f[q].is_infinite() {
            continue;
        }
        if f[v[0]].is_infinite() {
            // The envelope so far holds only ∞ parabolas: restart it at q.
            v[0] = q;
            k = 0;
            z[1] = f64::INFINITY;
            continue;
        }
        loop {
            let p = v[k];
            let s =
                ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k] && k > 0 {
                k -= 1;
            } else if s <= z[k] {
                // k == 0 and z[0] = −∞ cannot happen; kept for clarity.
                break;
            } else {
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
        }
    }
    let mut k = 0usize;
    for (q, out) in d.iter_mut().enumerate().take(n) {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        *out = if f[p].is_infinite() {
            f64::INFINITY
        } else {
            (q as f64 - p as f64).powi(2) + f[p]
        };
    }
}

impl InflatedGrid {
    /// Inflates the obstacles of `grid` by `radius` `[m]`; unknown cells are obstacles when
    /// `unknown_is_occupied`.
    pub fn new(grid: &OccupancyGrid, radius: f64, unknown_is_occupied: bool) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let inf = f64::INFINITY;
        let is_obstacle =
            |c: Cell| c == Cell::Occupied || (unknown_is_occupied && c == Cell::Unknown);
        let mut sq: Vec<f64> = grid
            .cells()
            .iter()
            .map(|&c| if is_obstacle(c) { 0.0 } else { inf })
            .collect();
        let n = w.max(h);
        let (mut f, mut d, mut v, mut z) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0usize; n],
            vec![0.0; n + 1],
        );
        // Columns, then rows (separable).
        for col in 0..w {
            for row in 0..h {
                f[row] = sq[row * w + col];
            }
            edt_1d(&f[..h], &mut d[..h], &mut v, &mut z);
            for row in 0..h {
                sq[row * w + col] = d[row];
            }
        }
        for row in 0..h {
            f[..w].copy_from_slice(&sq[row * w..(row + 1) * w]);
            edt_1d(&f[..w], &mut d[..w], &mut v, &mut z);
            sq[row * w..(row + 1) * w].copy_from_slice(&d[..w]);
        }
        let res = grid.resolution();
        let clearance: Vec<f64> = sq.iter().map(|&s| s.sqrt() * res).collect();
        let blocked = clearance.iter().map(|&c| c <= radius).collect();
        Self {
            width: w,
            height: h,
            resolution: res,
            origin: grid.origin(),
            radius,
            blocked,
            clearance,
        }
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Cell size `[m]`.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    /// The inflation radius `[m]`.
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// Blocked flags, row-major, row 0 at the bottom.
    pub fn blocked(&self) -> &[bool] {
        &self.blocked
    }
    /// Whether cell `(col, row)` is blocked (off the grid: blocked).
    pub fn is_blocked(&self, col: i64, row: i64) -> bool {
        if col < 0 || row < 0 || col as usize >= self.width || row as usize >= self.height {
            return true;
        }
        self.blocked[row as usize * self.width + col as usize]
    }
    /// Distance `[m]` from the centre of cell `(col, row)` to the nearest obstacle centre (∞ if none).
    pub fn clearance(&self, col: usize, row: usize) -> f64 {
        self.clearance[row * self.width + col]
    }

    /// Continuous grid coordinates `[cells]` of a world point.
    pub fn world_to_grid(&self, p_world: Point2) -> Point2 {
        let dx = p_world[0] - self.origin[0];
        let dy = p_world[1] - self.origin[1];
        let (s, c) = self.origin[2].sin_cos();
        [
            (c * dx + s * dy) / self.resolution,
            (-s * dx + c * dy) / self.resolution,
        ]
    }
    /// World position `[m]` of continuous grid coordinates `[cells]` (the inverse of [`Self::world_to_grid`]).
    pub fn grid_to_world(&self, g: Point2) -> Point2 {
        let (gx, gy) = (g[0] * self.resolution, g[1] * self.resolution);
        let (s, c) = self.origin[2].sin_cos();
        [
            self.origin[0] + c * gx - s * gy,
            self.origin[1] + s * gx + c * gy,
        ]
    }
    /// World position `[m]` of the centre of cell `(col, row)`.
    pub fn cell_center_world(&self, col: usize, row: usize) -> Point2 {
        let gx = (col as f64 + 0.5) * self.resolution;
        let gy = (row as f64 + 0.5) * self.resolution;
        let (s, c) = self.origin[2].sin_cos();
        [
            self.origin[0] + c * gx - s * gy,
            self.origin[1] + s * gx + c * gy,
        ]
    }
    /// The cell containing a world point, if on the grid.
    pub fn world_to_cell(&self, p_world: Point2) -> Option<(usize, usize)> {
        let [gx, gy] = self.world_to_grid(p_world);
        if !(gx >= 0.0 && gy >= 0.0) {
            return None;
        }
        let (col, row) = (gx.floor() as usize, gy.floor() as usize);
        (col < self.width && row < self.height).then_some((col, row))
    }
    /// Whether a world point lies in a free (not blocked) cell of the inflated grid.
    pub fn is_free_world(&self, p_world: Point2) -> bool {
        self.world_to_cell(p_world)
            .is_some_and(|(c, r)| !self.blocked[r * self.width + c])
    }
    /// Clearance `[m]` of the cell containing a world point (0 off the grid).
    pub fn clearance_world(&self, p_world: Point2) -> f64 {
        self.world_to_cell(p_world)
            .map_or(0.0, |(c, r)| self.clearance(c, r))
    }

    /// Whether every cell the segment `a → b` (world `[m]`) passes through is free: an exact grid traversal
    /// (Amanatides–Woo), and when the segment crosses a cell corner exactly both side cells must be free.
    pub fn segment_free(&self, a: Point2, b: Point2) -> bool {
        let ga = self.world_to_grid(a);
        let gb = self.world_to_grid(b);
        self.segment_free_grid(ga, gb)
    }

    /// [`Self::segment_free`] in continuous grid coordinates.
    pub fn segment_free_grid(&self, ga: Point2, gb: Point2) -> bool {
        let (mut cx, mut cy) = (ga[0].floor() as i64, ga[1].floor() as i64);
        let (ex, ey) = (gb[0].floor() as i64, gb[1].floor() as i64);
        if self.is_blocked(cx, cy) || self.is_blocked(ex, ey) {
            return false;
        }
        let (dx, dy) = (gb[0] - ga[0], gb[1] - ga[1]);
        let step_x: i64 = if dx > 0.0 { 1 } else { -1 };
        let step_y: i64 = if dy > 0.0 { 1 } else { -1 };
        let t_dx = if dx != 0.0 {
            (1.0 / dx).abs()
        } else {
            f64::INFINITY
        };
        let t_dy = if dy != 0.0 {
            (1.0 / dy).abs()
        } else {
            f64::INFINITY
        };
        let next_x = if dx > 0.0 {
            cx as f64 + 1.0 - ga[0]
        } else {
            ga[0] - cx as f64
        };
        let next_y = if dy > 0.0 {
            cy as f64 + 1.0 - ga[1]
        } else {
            ga[1] - cy as f64
        };
        let mut t_x = if dx != 0.0 {
            next_x * t_dx
        } else {
            f64::INFINITY
        };
        let mut t_y = if dy != 0.0 {
            next_y * t_dy
        } else {
            f64::INFINITY
        };
        let max_steps = (ex - cx).abs() + (ey - cy).abs() + 2;
        for _ in 0..max_steps {
            if cx == ex && cy == ey {
                return true;
            }
            // The next boundary lies at (or, by rounding, within 1e-12 beyond) the end point: the rest of the
            // segment stays in the current cell, and the end point belongs to the end cell, checked above.
            // Without this, an end point on a cell corner (e.g. grid y = 211.99999999999997 for the world
            // corner y = 0.6 m) sends the traversal diagonally past the end cell, and a free segment is
            // reported blocked.
            if t_x.min(t_y) >= 1.0 - 1e-12 {
                return true;
            }
            if (t_x - t_y).abs() < 1e-12 {
                // Through a corner: both neighbours must be free (no corner cutting).
                if self.is_blocked(cx + step_x, cy) || self.is_blocked(cx, cy + step_y) {
                    return false;
                }
                cx += step_x;
                cy += step_y;
                t_x += t_dx;
                t_y += t_dy;
            } else if t_x < t_y {
                cx += step_x;
                t_x += t_dx;
            } else {
                cy += step_y;
                t_y += t_dy;
            }
            if self.is_blocked(cx, cy) {
                return false;
            }
        }
        cx == ex && cy == ey
    }
}

impl InflatedGrid {
    /// The same distance field thresholded at another radius `[m]` (no new distance transform).
    pub fn with_radius(&self, radius: f64) -> Self {
        let blocked = self.clearance.iter().map(|&c| c <= radius).collect();
        Self {
            blocked,
            radius,
            ..self.clone()
        }
    }
}
