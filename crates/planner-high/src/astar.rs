//! A* on the inflated grid: 8-connected, octile heuristic (admissible and consistent for these moves), no
//! corner cutting (a diagonal move needs both side cells free). Costs are in cells (1 and √2).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

const SQRT2: f64 = std::f64::consts::SQRT_2;

/// The 8 moves `(dcol, drow, cost)`.
pub const MOVES: [(i64, i64, f64); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, SQRT2),
    (1, -1, SQRT2),
    (-1, 1, SQRT2),
    (-1, -1, SQRT2),
];

/// Whether the move `(dc, dr)` from `(c, r)` is allowed on `blocked` (`w` columns, `h` rows): the target is
/// free and, for a diagonal, both side cells are free.
#[inline]
pub fn move_allowed(
    blocked: &[bool],
    w: usize,
    h: usize,
    c: i64,
    r: i64,
    dc: i64,
    dr: i64,
) -> bool {
    let free = |c: i64, r: i64| {
        c >= 0
            && r >= 0
            && (c as usize) < w
            && (r as usize) < h
            && !blocked[r as usize * w + c as usize]
    };
    free(c + dc, r + dr) && (dc == 0 || dr == 0 || (free(c + dc, r) && free(c, r + dr)))
}

/// Octile distance `[cells]` between two cells.
#[inline]
pub fn octile(a: (usize, usize), b: (usize, usize)) -> f64 {
    let dx = (a.0 as f64 - b.0 as f64).abs();
    let dy = (a.1 as f64 - b.1 as f64).abs();
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    (hi - lo) + SQRT2 * lo
}

#[derive(PartialEq)]
struct Open {
    f: f64,
    g: f64,
    idx: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on f, ties broken towards larger g (deeper nodes first).
        other.f.total_cmp(&self.f).then(self.g.total_cmp(&other.g))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The result of a search: the cell path from start to goal (both included) and its cost `[cells]`.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPath {
    /// Cells `(col, row)` from start to goal.
    pub cells: Vec<(usize, usize)>,
    /// Path cost in cells (1 per straight move, √2 per diagonal).
    pub cost: f64,
}

/// A* from `start` to `goal` on a `w × h` grid of `blocked` flags (row-major). `None` if unreachable or if
/// start or goal is blocked or off the grid.
pub fn astar(
    blocked: &[bool],
    w: usize,
    h: usize,
    start: (usize, usize),
    goal: (usize, usize),
) -> Option<GridPath> {
    let n = w * h;
    if blocked.len() != n || start.0 >= w || start.1 >= h || goal.0 >= w || goal.1 >= h {
        return None;
    }
    let si = start.1 * w + start.0;
    let gi = goal.1 * w + goal.0;
    if blocked[si] || blocked[gi] {
        return None;
    }
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut closed = vec![false; n];
    let mut open = BinaryHeap::new();
    g[si] = 0.0;
    open.push(Open {
        f: octile(start, goal),
        g: 0.0,
        idx: si,
    });
    while let Some(Open { g: gc, idx, .. }) = open.pop() {
        if closed[idx] {
            continue;
        }
        closed[idx] = true;
        if idx == gi {
            let mut cells = vec![(gi % w, gi / w)];
            let mut k = gi;
            while k != si {
                k = parent[k] as usize;
                cells.push((k % w, k / w));
            }
            cells.reverse();
            return Some(GridPath { cells, cost: gc });
        }
        let (c, r) = ((idx % w) as i64, (idx / w) as i64);
        for &(dc, dr, cost) in &MOVES {
            if !move_allowed(blocked, w, h, c, r, dc, dr) {
                continue;
            }
            let ni = (r + dr) as usize * w + (c + dc) as usize;
            if closed[ni] {
                continue;
            }
            let ng = gc + cost;
            if ng < g[ni] {
                g[ni] = ng;
                parent[ni] = idx as u32;
                let cell = (ni % w, ni / w);
                open.push(Open {
                    f: ng + octile(cell, goal),
                    g: ng,
                    idx: ni,
                });
            }
        }
    }
    None
}
