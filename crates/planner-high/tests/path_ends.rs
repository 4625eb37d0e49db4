//! The end rule of the line-of-sight shortcut (`path::tidy_ends`, docs/planner.md "Path with arcs"): an interior
//! vertex next to the goal (start) is dropped when the segment skipping it is free, else moved back to where it
//! sees the goal, so that no short end segment turns sharply. On a 10 × 10 map of 1 m cells (grid = world).

use planner_high::path::{END_VERTEX_NEAR_CELLS, tidy_ends};
use planner_high::{InflatedGrid, OccupancyGrid};

/// 10 × 10 open map with the given cells (col, row) blocked; grid coordinates equal world coordinates.
fn grid(blocked: &[(usize, usize)]) -> InflatedGrid {
    let mut text = String::new();
    for row in (0..10).rev() {
        for col in 0..10 {
            text.push(if blocked.contains(&(col, row)) {
                '#'
            } else {
                '.'
            });
        }
        text.push('\n');
    }
    InflatedGrid::new(
        &OccupancyGrid::from_text(&text, 1.0, [0.0; 3]).unwrap(),
        0.0,
        true,
    )
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Turn `[rad]` at `v` between `a → v` and `v → b`.
fn turn(a: [f64; 2], v: [f64; 2], b: [f64; 2]) -> f64 {
    let d1 = [v[0] - a[0], v[1] - a[1]];
    let d2 = [b[0] - v[0], b[1] - v[1]];
    (d1[0] * d2[1] - d1[1] * d2[0])
        .atan2(d1[0] * d2[0] + d1[1] * d2[1])
        .abs()
}

// The case: along row 5 from (1.5, 5.5) to the vertex (8.5, 5.5), then back up-left to the goal (7.7, 6.3),
// 1.13 cells away, a 135° turn (the shape of the tb3_sandbox bug).
const PREV: [f64; 2] = [1.5, 5.5];
const V: [f64; 2] = [8.5, 5.5];
const GOAL: [f64; 2] = [7.7, 6.3];

#[test]
fn a_vertex_next_to_the_goal_is_dropped_when_the_skip_is_free() {
    let g = grid(&[]);
    assert!(g.segment_free_grid(PREV, V) && g.segment_free_grid(V, GOAL));
    assert!(dist(V, GOAL) < END_VERTEX_NEAR_CELLS && turn(PREV, V, GOAL) > 2.0);
    let mut poly = vec![PREV, V, GOAL];
    tidy_ends(&g, &mut poly);
    assert_eq!(
        poly,
        vec![PREV, GOAL],
        "open map: the vertex beside the goal goes"
    );
}

#[test]
fn a_vertex_next_to_the_goal_slides_back_when_the_skip_is_blocked() {
    // Cell (6, 6) blocks the straight line PREV → GOAL (it enters row 6 at x = 5.375) but not PREV → V → GOAL.
    let g = grid(&[(6, 6)]);
    assert!(
        !g.segment_free_grid(PREV, GOAL),
        "the skip must be blocked for this case"
    );
    assert!(g.segment_free_grid(PREV, V) && g.segment_free_grid(V, GOAL));
    let mut poly = vec![PREV, V, GOAL];
    tidy_ends(&g, &mut poly);
    assert_eq!(poly.len(), 3);
    let q = poly[1];
    assert_eq!((poly[0], poly[2]), (PREV, GOAL), "start and goal stay");
    // q lies on PREV → V (row 5), at most half-way back, and both new segments are free.
    assert!(
        (q[1] - 5.5).abs() < 1e-12 && q[0] >= 5.0 - 1e-12 && q[0] < V[0],
        "q = {q:?}"
    );
    assert!(
        g.segment_free_grid(PREV, q) && g.segment_free_grid(q, GOAL),
        "q = {q:?}"
    );
    // The farthest quarter-cell point that sees the goal: q → GOAL enters row 6 at x = q + 0.625 (7.7 − q),
    // which must be ≥ 7 (cell (6, 6) spans x < 7): q ≥ 5.833, so on the quarter-cell lattice from V, q = 6.0.
    assert!((q[0] - 6.0).abs() < 1e-9, "q = {q:?}, expected (6.0, 5.5)");
    let t = turn(PREV, q, GOAL);
    assert!(
        t < 30f64.to_radians(),
        "the turn at q is {:.1}° (was 135°)",
        t.to_degrees()
    );
}

#[test]
fn the_same_rule_holds_at_the_start() {
    // The mirrored polyline: the start is the point next to the first vertex.
    let g = grid(&[(6, 6)]);
    let mut poly = vec![GOAL, V, PREV];
    tidy_ends(&g, &mut poly);
    assert_eq!((poly[0], poly[2]), (GOAL, PREV));
    assert!(
        (poly[1][0] - 6.0).abs() < 1e-9 && (poly[1][1] - 5.5).abs() < 1e-12,
        "{poly:?}"
    );
    let g = grid(&[]);
    let mut poly = vec![GOAL, V, PREV];
    tidy_ends(&g, &mut poly);
    assert_eq!(poly, vec![GOAL, PREV]);
}

#[test]
fn vertices_away_from_the_ends_are_kept() {
    // A vertex 2.2 cells from the goal (> END_VERTEX_NEAR_CELLS) stays even though the skip is free; and a
    // polyline without interior vertices is unchanged.
    let g = grid(&[]);
    let goal = [8.5, 7.7];
    assert!(dist(V, goal) > END_VERTEX_NEAR_CELLS);
    let mut poly = vec![PREV, V, goal];
    tidy_ends(&g, &mut poly);
    assert_eq!(poly, vec![PREV, V, goal]);
    let mut two = vec![PREV, GOAL];
    tidy_ends(&g, &mut two);
    assert_eq!(two, vec![PREV, GOAL]);
}
