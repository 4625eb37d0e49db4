//! A* on the inflated grid: 8-connected, octile heuristic (admissible and consistent for these moves), no
//! corner cutting (a diagonal move needs both side cells free). Costs are in cells (1 and √2).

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

/// An open-list entry: `g` `[cells]` and the padded cell index.
#[derive(Clone, Copy)]
struct Open {
    key: u64,
    g: f64,
    idx: u32,
}

/// A monotone radix heap on `f` `[cells]`: with a consistent heuristic the popped `f` never decreases, so
/// a key is filed by the highest bit in which it differs from the last popped key (65 buckets). Push is
/// O(1); a pop redistributes one bucket, each entry moving down at most 64 times overall. Non-negative
/// `f64` bit patterns order as the numbers do. A key below the last popped one (only possible by a rounding
/// of one ulp in `g + h`) is raised to it.
struct RadixHeap {
    buckets: Vec<Vec<Open>>,
    last: u64,
    len: usize,
}

impl RadixHeap {
    fn new() -> Self {
        Self {
            buckets: (0..65).map(|_| Vec::new()).collect(),
            last: 0,
            len: 0,
        }
    }
    #[inline]
    fn bucket(&self, key: u64) -> usize {
        if key == self.last {
            0
        } else {
            64 - (key ^ self.last).leading_zeros() as usize
        }
    }
    #[inline]
    fn push(&mut self, f: f64, g: f64, idx: u32) {
        let key = f.to_bits().max(self.last);
        let b = self.bucket(key);
        self.buckets[b].push(Open { key, g, idx });
        self.len += 1;
    }
    fn pop(&mut self) -> Option<Open> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
            let i = self.buckets.iter().position(|b| !b.is_empty())?;
            let moved = std::mem::take(&mut self.buckets[i]);
            self.last = moved.iter().map(|e| e.key).min()?;
            for &e in &moved {
                let b = self.bucket(e.key);
                self.buckets[b].push(e);
            }
            // Give the (now empty) vector back to keep its capacity.
            let mut moved = moved;
            moved.clear();
            if self.buckets[i].is_empty() {
                self.buckets[i] = moved;
            }
        }
        self.len -= 1;
        self.buckets[0].pop()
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
    // Work on a grid padded by one blocked cell on every side: neighbour tests need no bounds checks, and a
    // move is a constant offset of the flat index. Cell state: 0 = blocked, 1 = free, 2 = closed.
    let pw = w + 2;
    let pn = pw * (h + 2);
    if pn > u32::MAX as usize {
        return None;
    }
    let mut state = vec![0u8; pn];
    for r in 0..h {
        let row = &blocked[r * w..(r + 1) * w];
        let prow = &mut state[(r + 1) * pw + 1..(r + 1) * pw + 1 + w];
        for (s, &b) in prow.iter_mut().zip(row) {
            *s = u8::from(!b);
        }
    }
    let pad = |c: usize, r: usize| (r + 1) * pw + c + 1;
    let (psi, pgi) = (pad(start.0, start.1), pad(goal.0, goal.1));
    let (gcol, grow) = (goal.0 as i64, goal.1 as i64);
    let pwi = pw as isize;
    // Straight moves first (indices 0..4), then diagonals with the two side moves they need.
    let straight: [(isize, i64, i64); 4] = [(1, 1, 0), (-1, -1, 0), (pwi, 0, 1), (-pwi, 0, -1)];
    let diag: [(isize, i64, i64, usize, usize); 4] = [
        (pwi + 1, 1, 1, 0, 2),
        (-pwi + 1, 1, -1, 0, 3),
        (pwi - 1, -1, 1, 1, 2),
        (-pwi - 1, -1, -1, 1, 3),
    ];
    let heur = |c: i64, r: i64| {
        let dx = (c - gcol).unsigned_abs();
        let dy = (r - grow).unsigned_abs();
        let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
        (hi - lo) as f64 + SQRT2 * lo as f64
    };
    let mut g = vec![f64::INFINITY; pn];
    let mut parent = vec![u32::MAX; pn];
    let mut open = RadixHeap::new();
    g[psi] = 0.0;
    open.push(octile(start, goal), 0.0, psi as u32);
    while let Some(Open { g: gc, idx, .. }) = open.pop() {
        let idx = idx as usize;
        if state[idx] == 2 || gc > g[idx] {
            continue;
        }
        state[idx] = 2;
        if idx == pgi {
            let unpad = |k: usize| (k % pw - 1, k / pw - 1);
            let mut cells = vec![goal];
            let mut k = pgi;
            while k != psi {
                k = parent[k] as usize;
                cells.push(unpad(k));
            }
            cells.reverse();
            return Some(GridPath { cells, cost: gc });
        }
        let (c, r) = ((idx % pw) as i64 - 1, (idx / pw) as i64 - 1);
        let mut free_side = [false; 4];
        let mut relax = |ni: usize, cost: f64, dc: i64, dr: i64, open: &mut RadixHeap| {
            let ng = gc + cost;
            if ng < g[ni] {
                g[ni] = ng;
                parent[ni] = idx as u32;
                open.push(ng + heur(c + dc, r + dr), ng, ni as u32);
            }
        };
        for (k, &(off, dc, dr)) in straight.iter().enumerate() {
            let ni = idx.wrapping_add_signed(off);
            let s = state[ni];
            free_side[k] = s != 0;
            if s == 1 {
                relax(ni, 1.0, dc, dr, &mut open);
            }
        }
        for &(off, dc, dr, sa, sb) in &diag {
            if free_side[sa] && free_side[sb] {
                let ni = idx.wrapping_add_signed(off);
                if state[ni] == 1 {
                    relax(ni, SQRT2, dc, dr, &mut open);
                }
            }
        }
    }
    None
}
