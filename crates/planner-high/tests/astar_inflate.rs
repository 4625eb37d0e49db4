//! A* optimality (against an independent Dijkstra), the distance transform (against brute force), line of
//! sight and the path errors.

use biped_core::Side;
use planner_high::astar::{MOVES, astar, move_allowed};
use planner_high::{
    Cell, FootstepPlanner, InflatedGrid, OccupancyGrid, PlanError, PlanStart, Planner,
    PlannerSettings,
};
use proptest::prelude::*;

/// Plain Dijkstra over the same move set (no heuristic), an independent route to the optimal cost.
fn dijkstra(
    blocked: &[bool],
    w: usize,
    h: usize,
    s: (usize, usize),
    g: (usize, usize),
) -> Option<f64> {
    let n = w * h;
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[s.1 * w + s.0] = 0.0;
    loop {
        // O(n²) selection: slow but obviously right.
        let mut best = None;
        for i in 0..n {
            if !done[i] && dist[i].is_finite() && best.is_none_or(|b: usize| dist[i] < dist[b]) {
                best = Some(i);
            }
        }
        let i = best?;
        if i == g.1 * w + g.0 {
            return Some(dist[i]);
        }
        done[i] = true;
        let (c, r) = ((i % w) as i64, (i / w) as i64);
        for &(dc, dr, cost) in &MOVES {
            if move_allowed(blocked, w, h, c, r, dc, dr) {
                let j = (r + dr) as usize * w + (c + dc) as usize;
                dist[j] = dist[j].min(dist[i] + cost);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn astar_cost_equals_dijkstra(
        w in 3usize..14, h in 3usize..14, density in 0.0f64..0.45, seed in any::<u64>(),
    ) {
        // Random obstacles from a small LCG (reproducible from the seed).
        let mut state = seed | 1;
        let mut blocked: Vec<bool> = (0..w * h).map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 33) as f64 / (1u64 << 31) as f64) < density
        }).collect();
        let s = (0, 0);
        let g = (w - 1, h - 1);
        blocked[0] = false;
        blocked[w * h - 1] = false;
        let a = astar(&blocked, w, h, s, g);
        let d = dijkstra(&blocked, w, h, s, g);
        match (a, d) {
            (None, None) => {}
            (Some(p), Some(c)) => {
                // Both sum the same 1/√2 terms; only the summation order differs.
                prop_assert!((p.cost - c).abs() < 1e-9, "A* cost {} vs Dijkstra {}", p.cost, c);
                // The returned path is connected by allowed moves and its length is its cost.
                let mut len = 0.0;
                for k in 1..p.cells.len() {
                    let (c0, r0) = p.cells[k - 1];
                    let (c1, r1) = p.cells[k];
                    let (dc, dr) = (c1 as i64 - c0 as i64, r1 as i64 - r0 as i64);
                    prop_assert!(move_allowed(&blocked, w, h, c0 as i64, r0 as i64, dc, dr), "illegal move at {k}");
                    len += if dc != 0 && dr != 0 { std::f64::consts::SQRT_2 } else { 1.0 };
                }
                prop_assert!((len - p.cost).abs() < 1e-9);
            }
            (a, d) => prop_assert!(false, "A* {:?} vs Dijkstra {:?}", a.map(|p| p.cost), d),
        }
    }

    #[test]
    fn distance_transform_equals_brute_force(w in 1usize..12, h in 1usize..12, seed in any::<u64>()) {
        let mut state = seed | 1;
        let cells: Vec<Cell> = (0..w * h).map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            match (state >> 60) % 8 { 0 => Cell::Occupied, 1 => Cell::Unknown, _ => Cell::Free }
        }).collect();
        let g = OccupancyGrid::new(w, h, 0.1, [0.0; 3], cells.clone()).unwrap();
        let inf = InflatedGrid::new(&g, 0.15, true);
        for r in 0..h {
            for c in 0..w {
                let mut best = f64::INFINITY;
                for r2 in 0..h {
                    for c2 in 0..w {
                        if cells[r2 * w + c2] != Cell::Free {
                            best = best.min(0.1 * ((c as f64 - c2 as f64).powi(2) + (r as f64 - r2 as f64).powi(2)).sqrt());
                        }
                    }
                }
                let got = inf.clearance(c, r);
                prop_assert!(got == best || (got - best).abs() < 1e-12, "cell ({c},{r}): EDT {got}, brute {best}");
                prop_assert_eq!(inf.is_blocked(c as i64, r as i64), best <= 0.15);
            }
        }
    }
}

#[test]
fn no_corner_cutting() {
    // Two diagonal obstacles: the diagonal move between them is not allowed.
    let blocked = vec![false, true, true, false];
    assert!(!move_allowed(&blocked, 2, 2, 0, 0, 1, 1));
    assert!(
        astar(&blocked, 2, 2, (0, 0), (1, 1)).is_none(),
        "the only route cuts a corner"
    );
}

#[test]
fn segment_free_rejects_a_wall_and_accepts_open_space() {
    let g = OccupancyGrid::from_text(".....\n..#..\n.....\n", 1.0, [0.0; 3]).unwrap();
    let inf = InflatedGrid::new(&g, 0.0, true);
    assert!(
        !inf.segment_free([0.5, 1.5], [4.5, 1.5]),
        "through the wall"
    );
    assert!(inf.segment_free([0.5, 0.5], [4.5, 0.5]), "below the wall");
    assert!(
        !inf.segment_free([1.5, 0.5], [3.5, 2.5]),
        "diagonal through the corner cells of the wall"
    );
}

fn corridor_planner() -> Planner {
    // 12 m × 6 m room (0.1 m cells) with a wall at x = 6 m from the floor up to y = 3.5 m.
    let mut text = String::new();
    for row in 0..60 {
        for col in 0..120 {
            let wall = col == 0 || col == 119 || row == 0 || row == 59 || (col == 60 && row > 24);
            text.push(if wall { '#' } else { '.' });
        }
        text.push('\n');
    }
    let g = OccupancyGrid::from_text(&text, 0.1, [0.0; 3]).unwrap();
    Planner::new(&g, PlannerSettings::default()).unwrap()
}

#[test]
fn path_errors_are_distinct() {
    let p = corridor_planner();
    assert!(matches!(
        p.plan_path([-1.0, 1.0], [3.0, 1.0]),
        Err(PlanError::StartOffMap { .. })
    ));
    assert!(matches!(
        p.plan_path([3.0, 1.0], [3.0, 100.0]),
        Err(PlanError::GoalOffMap { .. })
    ));
    assert!(matches!(
        p.plan_path([6.05, 3.0], [3.0, 1.0]),
        Err(PlanError::StartInObstacle { .. })
    ));
    assert!(matches!(
        p.plan_path([3.0, 1.0], [0.1, 1.0]),
        Err(PlanError::GoalInObstacle { .. })
    ));
    assert!(matches!(
        p.plan_path([f64::NAN, 1.0], [3.0, 1.0]),
        Err(PlanError::NotFinite { .. })
    ));
    // A closed room is unreachable.
    let mut text = String::from("");
    for row in 0..30 {
        for col in 0..60 {
            text.push(
                if col == 30 || row == 0 || row == 29 || col == 0 || col == 59 {
                    '#'
                } else {
                    '.'
                },
            );
        }
        text.push('\n');
    }
    let g = OccupancyGrid::from_text(&text, 0.1, [0.0; 3]).unwrap();
    let p2 = Planner::new(&g, PlannerSettings::default()).unwrap();
    assert!(matches!(
        p2.plan_path([1.5, 1.5], [4.5, 1.5]),
        Err(PlanError::Unreachable { .. })
    ));
    // Start = goal is a clear error, not footholds near the origin (it used to fail with "foothold 1 at
    // (0.000, -0.100) is not in free space").
    let start = PlanStart::Standstill {
        p_world: [3.0, 1.0],
        first_stance: Side::Left,
    };
    match p.plan(&start, [3.0, 1.0]) {
        Err(e @ PlanError::StartIsGoal { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("(3.000, 1.000)") && msg.contains("nothing to plan"),
                "{msg}"
            );
        }
        other => panic!("expected StartIsGoal, got {other:?}"),
    }
    assert!(
        p.plan(&start, [3.3, 1.0]).is_ok(),
        "a short walk still plans"
    );
}

#[test]
fn path_goes_around_the_wall_in_free_space() {
    let p = corridor_planner();
    let (poly, path) = p.plan_path([3.0, 1.0], [9.0, 1.0]).unwrap();
    assert!(poly.len() >= 3, "must turn around the wall, got {poly:?}");
    assert!(
        path.length > 6.0 + 2.0 * 1.0,
        "length {} must exceed the straight 6 m by the detour",
        path.length
    );
    let top = path
        .sample(0.01)
        .iter()
        .map(|q| q[1])
        .fold(f64::MIN, f64::max);
    assert!(
        top > 3.5,
        "the path climbs above the wall end (y = 3.5 m): max y {top}"
    );
    for q in path.sample(0.01) {
        assert!(
            p.path_grid().is_free_world(q),
            "path point {q:?} not in free space"
        );
    }
}

/// A point's grid coordinate can round to just below a cell boundary (tb3_sandbox: origin −10 m, 5 cm cells,
/// the world corner (1.9, 0.6) is grid (238.0, 211.99999999999997)). A segment ending there must still be free
/// in open space: the traversal must not step diagonally past the end cell (the bug behind the backward last
/// segment on tb3_sandbox, docs/planner.md "Path with arcs").
#[test]
fn segment_ending_on_a_rounded_cell_corner_is_free_in_open_space() {
    let mut text = String::new();
    for _ in 0..20 {
        text.push_str(&".".repeat(20));
        text.push('\n');
    }
    let g = OccupancyGrid::from_text(&text, 0.05, [-0.1, -0.1, 0.0]).unwrap();
    let inf = InflatedGrid::new(&g, 0.0, true);
    let mut rounded = 0;
    for i in 2..18 {
        for j in 2..18 {
            // World corners and edge midpoints, written as decimal numbers (as a user would type a goal).
            let p = [
                -0.1 + 0.025 * (2 * i) as f64,
                -0.1 + 0.025 * (2 * j + 1) as f64,
            ];
            let q = [-0.1 + 0.05 * i as f64, -0.1 + 0.05 * j as f64];
            for end in [p, q] {
                let ge = inf.world_to_grid(end);
                if ge
                    .iter()
                    .any(|v| v.fract() > 0.5 && (v - v.round()).abs() < 1e-9)
                {
                    rounded += 1;
                }
                for from in [
                    [0.025, 0.025],
                    [0.725, 0.025],
                    [0.025, 0.725],
                    [0.725, 0.725],
                    [0.375, 0.375],
                ] {
                    assert!(
                        inf.segment_free(from, end) && inf.segment_free(end, from),
                        "open map: segment {from:?} ↔ {end:?} (grid {ge:?}) reported blocked"
                    );
                }
            }
        }
    }
    // The sweep must contain the rounding case, else it tests nothing new.
    assert!(
        rounded > 10,
        "only {rounded} end points round below a boundary"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Soundness of line of sight, by a second route: when `segment_free` says free, no point of the segment
    /// (sampled every 1/200 cell) lies in a blocked cell, and both end points lie in free cells. End points are
    /// drawn on cell corners, edge midpoints and centres (in decimal world coordinates, so they round to just
    /// below or above the boundaries) or anywhere in a cell.
    #[test]
    fn segment_free_never_passes_a_blocked_cell(
        seed in any::<u64>(),
        ends in proptest::collection::vec((0u8..4, 0usize..40, 0usize..40, 0.0f64..1.0, 0.0f64..1.0), 2),
    ) {
        let (w, h) = (20usize, 20usize);
        let mut s = seed | 1;
        let mut text = String::new();
        for _ in 0..h {
            for _ in 0..w {
                s ^= s << 13; s ^= s >> 7; s ^= s << 17;
                text.push(if s % 7 == 0 { '#' } else { '.' });
            }
            text.push('\n');
        }
        let g = OccupancyGrid::from_text(&text, 0.05, [-0.1, -0.1, 0.0]).unwrap();
        let inf = InflatedGrid::new(&g, 0.0, true);
        let pts: Vec<[f64; 2]> = ends.iter().map(|&(kind, i, j, u, v)| {
            let (x, y) = match kind {
                0 => (0.025 * i as f64, 0.025 * j as f64),                 // corners and edge midpoints
                1 => (0.05 * (i / 2) as f64 + 0.025, 0.05 * (j / 2) as f64 + 0.025), // cell centres
                2 => (0.05 * (i / 2) as f64, 0.025 * j as f64),
                _ => (0.05 * (i / 2) as f64 + 0.05 * u, 0.05 * (j / 2) as f64 + 0.05 * v),
            };
            [-0.1 + x.min(0.999), -0.1 + y.min(0.999)]
        }).collect();
        let (a, b) = (pts[0], pts[1]);
        if inf.segment_free(a, b) {
            let n = 200 * 40;
            for k in 1..n {
                let t = k as f64 / n as f64;
                let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                prop_assert!(inf.is_free_world(p), "segment {a:?} → {b:?} called free, but {p:?} (t = {t}) is blocked");
            }
            prop_assert!(inf.is_free_world(a) && inf.is_free_world(b));
        }
    }
}
