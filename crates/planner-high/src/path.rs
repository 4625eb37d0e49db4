//! The segmented path with arcs at the turning points (paper, Fig. 4b).
//!
//! The A* cell path is shortcut into straight segments by line of sight on the inflated grid. At each turning
//! point `B_i` the arc of the paper's construction is inserted: `A_i` and `C_i` lie a fixed length `L` before
//! and after `B_i` on the two segments (`|A_iB_i| = |B_iC_i| = L`), and the arc tangent to both segments at
//! `A_i` and `C_i` has radius `r = L / tan(|Δ|/2)` for a turn by `Δ`. `L` is capped at half of each adjacent
//! segment, and halved while the arc would leave free space; below one cell the corner is kept sharp.
//! An interior vertex next to the start or the goal is dropped or moved back ([`tidy_ends`]) so that no short
//! end segment turns sharply.

use serde::{Deserialize, Serialize};

use crate::Point2;
use crate::inflate::InflatedGrid;

/// One piece of the path, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PathElement {
    /// A straight segment from `a` to `b` `[m]`.
    Line {
        /// Start `[m]`.
        a: Point2,
        /// End `[m]`.
        b: Point2,
    },
    /// A circular arc, counter-clockwise when `sweep > 0`.
    Arc {
        /// Centre `[m]`.
        center: Point2,
        /// Radius `[m]`.
        radius: f64,
        /// Angle of the start point `A_i` seen from the centre `[rad]`.
        start_angle: f64,
        /// Signed swept angle `[rad]` (the turn angle Δ).
        sweep: f64,
        /// The turning point `B_i` of the polyline this arc replaces `[m]`.
        corner: Point2,
    },
}

impl PathElement {
    /// Length `[m]`.
    pub fn length(&self) -> f64 {
        match *self {
            PathElement::Line { a, b } => dist(a, b),
            PathElement::Arc { radius, sweep, .. } => radius * sweep.abs(),
        }
    }
    /// Point `[m]` and unit tangent at distance `s` `[m]` from the element's start (clamped).
    pub fn point_tangent(&self, s: f64) -> (Point2, Point2) {
        match *self {
            PathElement::Line { a, b } => {
                let l = dist(a, b);
                let t = if l > 0.0 {
                    [(b[0] - a[0]) / l, (b[1] - a[1]) / l]
                } else {
                    [1.0, 0.0]
                };
                let s = s.clamp(0.0, l);
                ([a[0] + s * t[0], a[1] + s * t[1]], t)
            }
            PathElement::Arc {
                center,
                radius,
                start_angle,
                sweep,
                ..
            } => {
                let s = s.clamp(0.0, radius * sweep.abs());
                let ang = start_angle + sweep.signum() * s / radius;
                let (sn, cs) = ang.sin_cos();
                let p = [center[0] + radius * cs, center[1] + radius * sn];
                let t = [-sn * sweep.signum(), cs * sweep.signum()];
                (p, t)
            }
        }
    }
    /// Distance `[m]` from `p` to this element.
    pub fn distance_to(&self, p: Point2) -> f64 {
        match *self {
            PathElement::Line { a, b } => {
                let d = [b[0] - a[0], b[1] - a[1]];
                let l2 = d[0] * d[0] + d[1] * d[1];
                let t = if l2 > 0.0 {
                    (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                dist(p, [a[0] + t * d[0], a[1] + t * d[1]])
            }
            PathElement::Arc {
                center,
                radius,
                start_angle,
                sweep,
                ..
            } => {
                let ang = (p[1] - center[1]).atan2(p[0] - center[0]);
                // Angle of p measured from the start, in the sweep direction, in [0, 2π).
                let rel = (sweep.signum() * (ang - start_angle)).rem_euclid(std::f64::consts::TAU);
                if rel <= sweep.abs() {
                    (dist(p, center) - radius).abs()
                } else {
                    let (a, _) = self.point_tangent(0.0);
                    let (c, _) = self.point_tangent(self.length());
                    dist(p, a).min(dist(p, c))
                }
            }
        }
    }
}

/// Euclidean distance `[m]`.
pub fn dist(a: Point2, b: Point2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The path: elements joined end to end, with arc-length stations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// The elements in order.
    pub elements: Vec<PathElement>,
    /// Station `[m]` at the start of each element (same length as `elements`).
    pub starts: Vec<f64>,
    /// Total length `[m]`.
    pub length: f64,
}

impl Path {
    /// A path from its elements.
    pub fn new(elements: Vec<PathElement>) -> Self {
        let mut starts = Vec::with_capacity(elements.len());
        let mut s = 0.0;
        for e in &elements {
            starts.push(s);
            s += e.length();
        }
        Self {
            elements,
            starts,
            length: s,
        }
    }
    /// Point `[m]` and unit tangent at station `s` `[m]` (clamped to the path).
    pub fn point_tangent(&self, s: f64) -> (Point2, Point2) {
        if self.elements.is_empty() {
            return ([0.0, 0.0], [1.0, 0.0]);
        }
        let k = self.starts.partition_point(|&st| st <= s).saturating_sub(1);
        self.elements[k].point_tangent(s - self.starts[k])
    }
    /// Distance `[m]` from `p` to the path.
    pub fn distance_to(&self, p: Point2) -> f64 {
        self.elements
            .iter()
            .map(|e| e.distance_to(p))
            .fold(f64::INFINITY, f64::min)
    }
    /// Station intervals `[m]` of the turns: each arc's span, and for a sharp corner a zero-length span.
    pub fn turn_spans(&self) -> Vec<(f64, f64)> {
        let mut spans = Vec::new();
        for (k, e) in self.elements.iter().enumerate() {
            match e {
                PathElement::Arc { .. } => {
                    spans.push((self.starts[k], self.starts[k] + e.length()))
                }
                PathElement::Line { .. } => {
                    // Sharp corner between two consecutive lines.
                    if let Some(PathElement::Line { a: a2, b: b2 }) = self.elements.get(k + 1)
                        && let PathElement::Line { a, b } = e
                    {
                        let d1 = [b[0] - a[0], b[1] - a[1]];
                        let d2 = [b2[0] - a2[0], b2[1] - a2[1]];
                        if (d1[0] * d2[1] - d1[1] * d2[0]).abs()
                            > 1e-9 * (e.length() * dist(*a2, *b2)).max(1e-300)
                        {
                            let s = self.starts[k + 1];
                            spans.push((s, s));
                        }
                    }
                }
            }
        }
        spans
    }
    /// The arcs of the path.
    pub fn arcs(&self) -> Vec<PathElement> {
        self.elements
            .iter()
            .copied()
            .filter(|e| matches!(e, PathElement::Arc { .. }))
            .collect()
    }
    /// Points `[m]` along the whole path, about `ds` apart (for plotting and checks).
    pub fn sample(&self, ds: f64) -> Vec<Point2> {
        let n = (self.length / ds.max(1e-6)).ceil().max(1.0) as usize;
        (0..=n)
            .map(|k| self.point_tangent(self.length * k as f64 / n as f64).0)
            .collect()
    }
}

/// Distance `[cells]` under which an interior vertex of the shortcut polyline counts as sitting on the start or
/// the goal: `1.5·√2`, the farthest the centre of a cell adjacent to the end point's cell can be from it.
pub const END_VERTEX_NEAR_CELLS: f64 = 1.5 * std::f64::consts::SQRT_2;

/// Shortcuts a cell path into a polyline by line of sight on `grid`: from each anchor the polyline goes to the
/// last cell before the first one not visible. The first and last vertices are the exact `start` and `goal`.
///
/// End rule (both ends): an interior vertex closer than [`END_VERTEX_NEAR_CELLS`] to the goal (start) is
/// dropped when the segment that skips it is free; otherwise it slides back along its other segment to the
/// farthest point (quarter-cell steps) from which the goal (start) is visible. A short end segment that turns
/// sharply would otherwise turn the closing (first) footholds by that angle. Every segment stays free.
pub fn shortcut(
    grid: &InflatedGrid,
    cells: &[(usize, usize)],
    start: Point2,
    goal: Point2,
) -> Vec<Point2> {
    let center = |k: usize| {
        let (c, r) = cells[k];
        [c as f64 + 0.5, r as f64 + 0.5]
    };
    let g_start = grid.world_to_grid(start);
    let g_goal = grid.world_to_grid(goal);
    let n = cells.len();
    // Interior vertices in grid coordinates [cells].
    let mut inner: Vec<Point2> = Vec::new();
    let mut anchor = g_start;
    let mut k = 1;
    while k < n {
        let target = |j: usize| if j + 1 == n { g_goal } else { center(j) };
        // Advance while visible.
        let mut last_visible = k - 1;
        let mut j = k;
        while j < n && grid.segment_free_grid(anchor, target(j)) {
            last_visible = j;
            j += 1;
        }
        if last_visible + 1 == n {
            break;
        }
        // The neighbour of the anchor on the cell path is always visible; guard against a stall anyway.
        let next = last_visible.max(k);
        let p = if next + 1 == n {
            center(next)
        } else {
            target(next)
        };
        inner.push(p);
        anchor = p;
        k = next + 1;
    }
    let mut poly = Vec::with_capacity(inner.len() + 2);
    poly.push(g_start);
    poly.extend(inner);
    poly.push(g_goal);
    tidy_ends(grid, &mut poly);
    let m = poly.len();
    poly.iter()
        .enumerate()
        .map(|(i, &g)| match i {
            0 => start,
            _ if i + 1 == m => goal,
            _ => grid_to_world(grid, g),
        })
        .collect()
}

/// The end rule of [`shortcut`] on a polyline in grid coordinates `[cells]` (first and last vertex = start
/// and goal, kept): an interior vertex closer than [`END_VERTEX_NEAR_CELLS`] to the goal is dropped when the
/// segment from the vertex before it to the goal is free; otherwise it moves back along that segment (at most
/// half-way, in quarter-cell steps) to the farthest point that sees the goal. The same at the start, with the
/// vertex after. Segments that were free stay free: every new segment is checked.
pub fn tidy_ends(grid: &InflatedGrid, poly: &mut Vec<Point2>) {
    tidy_goal_end(grid, poly);
    poly.reverse();
    tidy_goal_end(grid, poly);
    poly.reverse();
}

/// The end rule at the last vertex of `poly` (grid coordinates `[cells]`).
fn tidy_goal_end(grid: &InflatedGrid, poly: &mut Vec<Point2>) {
    while poly.len() >= 3 {
        let m = poly.len();
        let (prev, v, end) = (poly[m - 3], poly[m - 2], poly[m - 1]);
        if dist(v, end) >= END_VERTEX_NEAR_CELLS {
            return;
        }
        if grid.segment_free_grid(prev, end) {
            poly.remove(m - 2);
            continue;
        }
        // Slide back along prev → v, at most half-way (so that the vertex stays clear of the other end when the
        // polyline has a single interior vertex); the farthest point first.
        let steps = (4.0 * dist(prev, v)).ceil() as usize;
        for k in (1..=steps / 2).rev() {
            let u = k as f64 / steps as f64;
            let q = [v[0] + u * (prev[0] - v[0]), v[1] + u * (prev[1] - v[1])];
            if grid.segment_free_grid(prev, q) && grid.segment_free_grid(q, end) {
                poly[m - 2] = q;
                break;
            }
        }
        return;
    }
}

fn grid_to_world(grid: &InflatedGrid, g: Point2) -> Point2 {
    // Cell centres are exactly representable through cell_center_world.
    if (g[0] - g[0].floor() - 0.5).abs() < 1e-12 && (g[1] - g[1].floor() - 0.5).abs() < 1e-12 {
        let (c, r) = (g[0].floor() as usize, g[1].floor() as usize);
        grid.cell_center_world(c, r)
    } else {
        grid.grid_to_world(g)
    }
}

/// Whether an arc element lies in free space (checked at steps of a quarter cell, chord by chord).
pub fn arc_free(grid: &InflatedGrid, arc: &PathElement) -> bool {
    let len = arc.length();
    let n = (len / (0.25 * grid.resolution())).ceil().max(1.0) as usize;
    let mut prev = arc.point_tangent(0.0).0;
    for k in 1..=n {
        let p = arc.point_tangent(len * k as f64 / n as f64).0;
        if !grid.segment_free(prev, p) {
            return false;
        }
        prev = p;
    }
    true
}

/// Builds the path with arcs from a polyline (Fig. 4b construction with construction length `arc_length` `[m]`).
pub fn with_arcs(grid: &InflatedGrid, poly: &[Point2], arc_length: f64) -> Path {
    let m = poly.len();
    if m < 2 {
        return Path::new(Vec::new());
    }
    // Tangent lengths chosen per interior vertex.
    let mut arcs: Vec<Option<(Point2, Point2, PathElement)>> = vec![None; m];
    for i in 1..m - 1 {
        let (p0, b, p1) = (poly[i - 1], poly[i], poly[i + 1]);
        let (l_in, l_out) = (dist(p0, b), dist(b, p1));
        if l_in <= 0.0 || l_out <= 0.0 {
            continue;
        }
        let d_in = [(b[0] - p0[0]) / l_in, (b[1] - p0[1]) / l_in];
        let d_out = [(p1[0] - b[0]) / l_out, (p1[1] - b[1]) / l_out];
        let turn = (d_in[0] * d_out[1] - d_in[1] * d_out[0])
            .atan2(d_in[0] * d_out[0] + d_in[1] * d_out[1]);
        if turn.abs() < 1e-6 {
            continue;
        }
        let mut l = arc_length.min(0.5 * l_in).min(0.5 * l_out);
        while l >= grid.resolution() {
            let r = l / (0.5 * turn.abs()).tan();
            let a = [b[0] - l * d_in[0], b[1] - l * d_in[1]];
            let c = [b[0] + l * d_out[0], b[1] + l * d_out[1]];
            let n_left = [-d_in[1], d_in[0]];
            let sgn = turn.signum();
            let center = [a[0] + sgn * r * n_left[0], a[1] + sgn * r * n_left[1]];
            let start_angle = (a[1] - center[1]).atan2(a[0] - center[0]);
            let arc = PathElement::Arc {
                center,
                radius: r,
                start_angle,
                sweep: turn,
                corner: b,
            };
            if arc_free(grid, &arc) {
                arcs[i] = Some((a, c, arc));
                break;
            }
            l *= 0.5;
        }
    }
    let mut elements = Vec::new();
    let mut cursor = poly[0];
    for i in 1..m {
        let end = match &arcs[i] {
            Some((a, _, _)) if i < m - 1 => *a,
            _ => poly[i],
        };
        if dist(cursor, end) > 1e-12 {
            elements.push(PathElement::Line { a: cursor, b: end });
        }
        cursor = end;
        if i < m - 1
            && let Some((_, c, arc)) = &arcs[i]
        {
            elements.push(*arc);
            cursor = *c;
        }
    }
    Path::new(elements)
}
