//! Whole plans on the two real maps (maps/depot.yaml, maps/tb3_sandbox.yaml) between the documented start/goal
//! pairs (docs/planner.md), with every check of the issue: path and arcs in free space, footholds alternating,
//! in free space, within the step length and width bounds, midpoints on the path, the CoM reaching the goal.

use biped_core::Side;
use std::path::PathBuf;
use std::sync::OnceLock;

use planner_high::footsteps::{step_components, step_frame};
use planner_high::path::END_VERTEX_NEAR_CELLS;
use planner_high::{
    FootstepPlanner, OccupancyGrid, Path, PlanStart, Planner, PlannerSettings, WalkPlan,
};

fn map(name: &str) -> OccupancyGrid {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../maps")
        .join(name);
    OccupancyGrid::load_yaml(&p).expect("map loads")
}

/// The documented pairs: (map, inflation radius `[m]`, start, goal, minimum number of turns of the polyline).
/// tb3_sandbox is too tight for the default 0.3 m footprint (its posts leave ~0.9 m gaps and the path keeps
/// inflation + W/2 + √2·res): it is planned with 0.2 m, as documented in docs/planner.md.
type Pair = (&'static str, f64, [f64; 2], [f64; 2], usize);
const PAIRS: &[Pair] = &[
    ("depot.yaml", 0.3, [3.0, 12.0], [25.0, 4.4], 2),
    ("depot.yaml", 0.3, [2.0, 2.0], [28.0, 12.0], 2),
    ("depot.yaml", 0.3, [3.0, 12.0], [20.0, 1.5], 2),
    ("tb3_sandbox.yaml", 0.2, [-1.9, 0.6], [1.9, 0.6], 2),
    ("tb3_sandbox.yaml", 0.2, [-0.55, -1.8], [0.55, 1.9], 2),
];

/// All checks of one plan; returns the largest distance of a midpoint from the path `[m]`.
fn check_plan(planner: &Planner, plan: &WalkPlan, start: [f64; 2], goal: [f64; 2]) -> f64 {
    let st = planner.settings();
    let path = Path::new(plan.segments.clone());
    assert!((path.length - plan.path_length).abs() < 1e-9);
    // Path (lines and arcs) in free space of the path grid, sampled every centimetre (cells are 5 cm).
    for q in path.sample(0.01) {
        assert!(
            planner.path_grid().is_free_world(q),
            "path point {q:?} is not in free space"
        );
    }
    let ends = (path.point_tangent(0.0).0, path.point_tangent(path.length).0);
    assert!(
        dist(ends.0, start) < 1e-9 && dist(ends.1, goal) < 1e-9,
        "path ends {ends:?}, expected {start:?} → {goal:?}"
    );
    let f = &plan.footsteps;
    assert!(f.len() >= 3);
    for (j, w) in f.windows(2).enumerate() {
        assert_ne!(
            w[0].side,
            w[1].side,
            "footholds {j} and {} are on the same side",
            j + 1
        );
        assert!(
            (w[1].t - w[0].t - st.step_time).abs() < 1e-9,
            "step {j} lasts {} s",
            w[1].t - w[0].t
        );
    }
    for (j, h) in f.iter().enumerate() {
        assert!(
            planner.inflated().is_free_world(h.p_world()),
            "foothold {j} {:?} not in free space",
            h.p_world()
        );
    }
    // Step length and width in the frame of the midpoint direction (Eq. 6 constraints); 1e-6 m = solver tolerance.
    for j in 1..f.len() {
        let (t, n) = step_frame(&path, f[j - 1].s, f[j].s);
        let (fwd, lat) = step_components(f[j - 1].p_world(), f[j].p_world(), f[j].side, t, n);
        assert!(
            fwd >= -1e-6 && fwd <= st.max_step_length + 1e-6,
            "step {j}: forward {fwd} not in [0, {}]",
            st.max_step_length
        );
        assert!(
            lat >= st.min_step_width - 1e-6 && lat <= st.max_step_width + 1e-6,
            "step {j}: width {lat} not in [{}, {}]",
            st.min_step_width,
            st.max_step_width
        );
    }
    // Ramp from standstill: the first steps grow and stay below the nominal length.
    let first: Vec<f64> = (1..=st.ramp_steps + 1)
        .map(|j| f[j].s - f[j - 1].s)
        .collect();
    for k in 1..first.len() {
        assert!(first[k] > first[k - 1], "ramp steps must grow: {first:?}");
    }
    assert!(
        first[0] < 0.5 * st.step_length,
        "first step {} must be short (ramp)",
        first[0]
    );
    // Midpoints (Eq. 5): exactly the mean of consecutive CoPs, and on the path.
    assert_eq!(plan.midpoints.len(), f.len() - 1);
    let mut worst: f64 = 0.0;
    for (i, m) in plan.midpoints.iter().enumerate() {
        let mean = [0.5 * (f[i].x + f[i + 1].x), 0.5 * (f[i].y + f[i + 1].y)];
        assert!(dist(*m, mean) < 1e-12);
        worst = worst.max(path.distance_to(*m));
    }
    // Tolerance: on straight parts the midpoints are on the path to round-off; in turns the Eq. 6 trade-off
    // (and the chord of an arc between two stations) leaves a few centimetres; 5 cm is one map cell.
    assert!(worst < 0.05, "a midpoint is {worst} m from the path");
    // CoM: starts at the start at rest, ends at the goal at rest, stays between the feet (near the path).
    let c0 = plan.com[0];
    assert!(dist([c0.x, c0.y], start) < 1e-12 && c0.vx == 0.0 && c0.vy == 0.0);
    let c1 = plan.com.last().unwrap();
    // It settles over the last midpoint (the final reference CoP) to 1 cm after final_hold, and that midpoint is
    // the goal up to the midpoint tolerance (5 cm; exact when the last steps are straight).
    let last_mid = *plan.midpoints.last().unwrap();
    assert!(
        dist([c1.x, c1.y], last_mid) < 0.01,
        "final CoM ({}, {}) vs last midpoint {last_mid:?}",
        c1.x,
        c1.y
    );
    assert!(
        dist([c1.x, c1.y], goal) < 0.05,
        "final CoM ({}, {}) vs goal {goal:?}",
        c1.x,
        c1.y
    );
    assert!(
        c1.vx.hypot(c1.vy) < 0.01,
        "final CoM speed {}",
        c1.vx.hypot(c1.vy)
    );
    let max_off = plan
        .com
        .iter()
        .map(|c| path.distance_to([c.x, c.y]))
        .fold(0.0, f64::max);
    assert!(
        max_off < 0.5 * st.step_width,
        "CoM leaves the band between the feet: {max_off} m from the path"
    );
    // The lateral oscillation exists (wave-shaped CoM): somewhere the CoM is a few cm off the path.
    assert!(
        max_off > 0.01,
        "no lateral oscillation: max offset {max_off}"
    );
    worst
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The planner settings the runner uses for the indoor scenarios (crates/runner/src/scenario.rs::Scenario::planner_settings
/// with scenarios/indoor_{walk,sandbox}.toml): 0.12 m steps of 0.33 s, 0.2 m wide, 6 ramp steps.
fn runner_settings(inflation_radius: f64) -> PlannerSettings {
    PlannerSettings {
        step_length: 0.12,
        step_width: 0.2,
        step_time: 0.33,
        com_height: 0.78,
        ramp_steps: 6,
        initial_shift_time: 0.3,
        mpc_period: 0.033,
        inflation_radius,
        ..PlannerSettings::default()
    }
}

fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a + PI).rem_euclid(TAU) - PI
}

fn direction(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[1] - a[1]).atan2(b[0] - a[0])
}

/// The largest turn `[rad]` that an end segment of the polyline shorter than `END_VERTEX_NEAR_CELLS` cells
/// makes at its interior vertex (0 when both end segments are longer or the polyline has no interior vertex),
/// with a description for the assertion message.
fn short_end_turn(poly: &[[f64; 2]], res: f64) -> (f64, String) {
    let m = poly.len();
    if m < 3 {
        return (0.0, String::new());
    }
    let near = END_VERTEX_NEAR_CELLS * res;
    let ends = [
        (poly[1], poly[0], poly[2], "first"),
        (poly[m - 2], poly[m - 1], poly[m - 3], "last"),
    ];
    let mut worst = (0.0, String::new());
    for (v, end, other, which) in ends {
        let len = dist(v, end);
        // Turn at v between other → v and v → end (the same for both ends up to the sign).
        let turn = wrap(direction(v, end) - direction(other, v)).abs();
        if len < near && turn > worst.0 {
            worst = (
                turn,
                format!(
                    "{which} segment {v:?} → {end:?}: {len:.4} m long, turns {:.1}°",
                    turn.to_degrees()
                ),
            );
        }
    }
    worst
}

/// The walking headings the runner follows (crates/runner/src/plan.rs: the direction of the midpoints of
/// Eq. 5, `Mid[k+1] − Mid[k]`), over the standstill pair (initial swing foot, footsteps[0]) and the
/// footsteps; steps without motion keep the last heading.
fn midpoint_headings(plan: &WalkPlan) -> Vec<f64> {
    let mut feet: Vec<[f64; 2]> = plan
        .initial_swing_foot
        .iter()
        .map(|f| f.p_world())
        .collect();
    feet.extend(plan.footsteps.iter().map(|f| f.p_world()));
    let mids: Vec<[f64; 2]> = feet
        .windows(2)
        .map(|w| [0.5 * (w[0][0] + w[1][0]), 0.5 * (w[0][1] + w[1][1])])
        .collect();
    mids.windows(2)
        .filter(|w| dist(w[0], w[1]) > 1e-6)
        .map(|w| direction(w[0], w[1]))
        .collect()
}

/// The largest change `[rad]` of the walking heading from one step to the next over the first and the last
/// `ramp_steps + 2` steps (the standstill start, the ramps and the closing step), with its step index.
fn end_heading_change(plan: &WalkPlan, ramp_steps: usize) -> (f64, usize) {
    let h = midpoint_headings(plan);
    let k = (ramp_steps + 2).min(h.len());
    (1..k)
        .chain(h.len().saturating_sub(k).max(1)..h.len())
        .map(|i| (wrap(h[i] - h[i - 1]).abs(), i))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a })
}

/// Bound on a turn at an end segment shorter than `END_VERTEX_NEAR_CELLS` cells: 60°. The bug case turned by
/// 135° (the exact goal 3.5 cm behind the last vertex); a turn above 60° that close to the goal means the
/// polyline overshot the goal.
const MAX_SHORT_END_TURN_DEG: f64 = 60.0;
/// Bound on the change of the walking heading from one step to the next over the ramps and the closing step:
/// 20°. Why: the robot has no hip yaw, so it turns only by where it puts its feet, and the runner turns its
/// heading frame to the midpoint direction at every step; the ramp steps are short (down to ℓ'/7 with the
/// runner's settings) and the closing step has no length, so a large heading change there is a turn on the
/// spot in one step. Over the 550 plans of these tests (fixed code) the ends turn by at most 11.6° per step
/// and the walking parts by at most 26.5° (Eq. 6 on the tightest tb3_sandbox arcs, with full-length steps);
/// the bug case turned the closing steps by 161°.
const MAX_END_HEADING_CHANGE_DEG: f64 = 20.0;

/// The end checks of one plan: no sharply turning short end segment, bounded heading change at the ends.
fn check_ends(planner: &Planner, plan: &WalkPlan, what: &str) {
    let res = planner.path_grid().resolution();
    let (turn, desc) = short_end_turn(&plan.path, res);
    assert!(
        turn <= MAX_SHORT_END_TURN_DEG.to_radians(),
        "{what}: {desc} (bound {MAX_SHORT_END_TURN_DEG}° for an end segment under {:.3} m)",
        END_VERTEX_NEAR_CELLS * res
    );
    let (dh, i) = end_heading_change(plan, planner.settings().ramp_steps);
    assert!(
        dh <= MAX_END_HEADING_CHANGE_DEG.to_radians(),
        "{what}: the walking heading turns by {:.1}° at step {i} of {} (bound {MAX_END_HEADING_CHANGE_DEG}°)",
        dh.to_degrees(),
        midpoint_headings(plan).len()
    );
}

#[test]
fn documented_pairs_plan_and_pass_every_check() {
    for &(name, inflation_radius, start, goal, min_turns) in PAIRS {
        let settings = PlannerSettings {
            inflation_radius,
            ..PlannerSettings::default()
        };
        let planner = Planner::new(&map(name), settings).unwrap();
        let p = &planner;
        let plan = p
            .plan(
                &PlanStart::Standstill {
                    p_world: start,
                    first_stance: Side::Left,
                },
                goal,
            )
            .unwrap_or_else(|e| panic!("{name} {start:?} → {goal:?}: {e}"));
        assert!(
            plan.path.len() >= min_turns + 2,
            "{name}: {} polyline vertices, expected ≥ {} turns",
            plan.path.len(),
            min_turns
        );
        check_plan(p, &plan, start, goal);
        assert!(
            plan.turn_windows.iter().all(|w| w.solved),
            "{name}: an Eq. 6 window failed: {:?}",
            plan.turn_windows
        );
    }
}

#[test]
fn replan_from_a_walking_state_keeps_the_stance_foot() {
    let p = Planner::new(&map("depot.yaml"), PlannerSettings::default()).unwrap();
    let (start, goal) = ([3.0, 12.0], [25.0, 4.4]);
    let plan = p
        .plan(
            &PlanStart::Standstill {
                p_world: start,
                first_stance: Side::Right,
            },
            goal,
        )
        .unwrap();
    assert_eq!(plan.footsteps[0].side, Side::Right);
    // Mid-walk: 0.1 s into the support of foothold 20.
    let k = 20;
    let t = plan.footsteps[k].t + 0.1;
    let c = plan.com_at(t).unwrap();
    let stance = plan.footsteps[k];
    let replan = p
        .plan(
            &PlanStart::Walking {
                stance_side: stance.side,
                p_world_stance: stance.p_world(),
                com_x: [c.x, c.vx, c.ax],
                com_y: [c.y, c.vy, c.ay],
                time_in_step: 0.1,
            },
            goal,
        )
        .unwrap();
    let f0 = replan.footsteps[0];
    assert_eq!(
        (f0.x, f0.y, f0.side),
        (stance.x, stance.y, stance.side),
        "footsteps[0] must be the current stance foot"
    );
    assert!(
        (f0.t + 0.1).abs() < 1e-12,
        "its support began 0.1 s ago: t = {}",
        f0.t
    );
    assert_eq!(replan.footsteps[1].side, stance.side.other());
    assert!(replan.initial_swing_foot.is_none());
    let r0 = replan.com[0];
    assert!(
        (r0.x - c.x).abs() < 1e-12 && (r0.vy - c.vy).abs() < 1e-12,
        "the replan starts from the given CoM state"
    );
    let end = replan.com.last().unwrap();
    assert!(
        dist([end.x, end.y], goal) < 0.05,
        "replan ends at ({}, {})",
        end.x,
        end.y
    );
    // The remaining walk is shorter than the whole one.
    assert!(replan.duration() < plan.duration() - t + 2.0 * p.settings().step_time);
}

#[test]
fn com_at_interpolates_exactly_between_samples() {
    let p = Planner::new(&map("depot.yaml"), PlannerSettings::default()).unwrap();
    let plan = p
        .plan(
            &PlanStart::Standstill {
                p_world: [2.0, 2.0],
                first_stance: Side::Left,
            },
            [8.0, 2.5],
        )
        .unwrap();
    for s in plan.com.iter().step_by(37) {
        let q = plan.com_at(s.t).unwrap();
        assert!(
            (q.x - s.x).abs() < 1e-9 && (q.vy - s.vy).abs() < 1e-9,
            "com_at({}) = {q:?}, sample {s:?}",
            s.t
        );
    }
    // Mid-sample: constant jerk (Eq. 1) — the end of the interval is reached exactly from its start.
    let k = 100;
    let (a, b) = (plan.com[k], plan.com[k + 1]);
    let q = plan.com_at(b.t - 1e-12).unwrap();
    assert!(
        (q.x - b.x).abs() < 1e-9 && (q.vx - b.vx).abs() < 1e-9 && (q.ay - b.ay).abs() < 1e-9,
        "{q:?} vs {b:?}"
    );
    let m = plan.com_at(0.5 * (a.t + b.t)).unwrap();
    assert!(m.x >= a.x.min(b.x) - 1e-6 && m.x <= a.x.max(b.x) + 1e-6);
    // Support: before the first touchdown none, then the foothold whose time has come.
    assert_eq!(plan.support_index_at(0.0), None);
    assert_eq!(plan.support_index_at(plan.footsteps[3].t + 0.01), Some(3));
}

#[test]
fn plan_json_round_trips_and_has_the_schema() {
    let p = Planner::new(&map("depot.yaml"), PlannerSettings::default()).unwrap();
    let plan = p
        .plan(
            &PlanStart::Standstill {
                p_world: [2.0, 2.0],
                first_stance: Side::Left,
            },
            [6.0, 2.0],
        )
        .unwrap();
    let json = serde_json::to_string(&plan).unwrap();
    let back: WalkPlan = serde_json::from_str(&json).unwrap();
    assert_eq!(back, plan);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in ["path", "footsteps", "midpoints", "com", "inflation_radius"] {
        assert!(v.get(key).is_some(), "plan.json lacks `{key}`");
    }
    for key in ["x", "y", "side", "t"] {
        assert!(
            v["footsteps"][0].get(key).is_some(),
            "footsteps[0] lacks `{key}`"
        );
    }
    for key in ["t", "x", "y", "vx", "vy"] {
        assert!(v["com"][0].get(key).is_some(), "com[0] lacks `{key}`");
    }
    assert_eq!(v["footsteps"][0]["side"], "left");
}

#[test]
fn straight_walk_on_a_text_map_has_exact_midpoints_and_wave_com() {
    let mut text = String::new();
    for row in 0..40 {
        for col in 0..200 {
            text.push(if row == 0 || row == 39 || col == 0 || col == 199 {
                '#'
            } else {
                '.'
            });
        }
        text.push('\n');
    }
    let g = OccupancyGrid::from_text(&text, 0.05, [0.0; 3]).unwrap();
    let p = Planner::new(&g, PlannerSettings::default()).unwrap();
    let plan = p
        .plan(
            &PlanStart::Standstill {
                p_world: [1.0, 1.0],
                first_stance: Side::Left,
            },
            [9.0, 1.0],
        )
        .unwrap();
    assert_eq!(plan.path.len(), 2, "a straight corridor gives one segment");
    let w = p.settings().step_width;
    for (j, f) in plan.footsteps.iter().enumerate() {
        let expect_y = 1.0 + f.side.sign() * 0.5 * w;
        assert!(
            (f.y - expect_y).abs() < 1e-12,
            "foothold {j} at y {} vs {expect_y}",
            f.y
        );
    }
    // Constant step length ℓ' ≤ ℓ between the ramps.
    let st = p.settings();
    let lens: Vec<f64> = plan.footsteps.windows(2).map(|w| w[1].x - w[0].x).collect();
    let mid = &lens[st.ramp_steps..lens.len() - st.ramp_steps - 1];
    for l in mid {
        assert!(
            (l - mid[0]).abs() < 1e-9 && *l <= st.step_length + 1e-12,
            "step lengths {mid:?}"
        );
    }
    for m in &plan.midpoints[1..] {
        assert!(
            (m[1] - 1.0).abs() < 1e-12,
            "midpoint {m:?} off the path y = 1"
        );
    }
    // Lateral CoM oscillates between the feet, with an amplitude of a few cm (LIPM with T = 0.35 s).
    let ys: Vec<f64> = plan
        .com
        .iter()
        .filter(|c| c.t > 3.0 && c.t < plan.duration() - 3.0)
        .map(|c| c.y - 1.0)
        .collect();
    let amp = ys.iter().map(|y| y.abs()).fold(0.0, f64::max);
    assert!(
        amp > 0.01 && amp < 0.5 * w,
        "lateral amplitude {amp} m, expected in (0.01, {})",
        0.5 * w
    );
    let sign_changes = ys
        .windows(2)
        .filter(|p| p[0].signum() != p[1].signum())
        .count();
    assert!(
        sign_changes > 10,
        "the CoM must cross the path at every step: {sign_changes} crossings"
    );
}

/// The reported bug: on tb3_sandbox with the runner's settings, the goal (1.9, 0.6) lies on a cell corner; the
/// polyline used to end … (1.925, 0.575) → (1.9, 0.6), 3.5 cm turning by 135°, and the closing footholds turned
/// by that angle. Now the polyline ends with a long segment and the closing steps keep the walking heading;
/// every check of the documented pairs still holds.
#[test]
fn tb3_goal_on_a_cell_corner_ends_without_a_backward_segment() {
    let planner = Planner::new(&map("tb3_sandbox.yaml"), runner_settings(0.2)).unwrap();
    let (start, goal) = ([-1.9, 0.6], [1.9, 0.6]);
    let plan = planner
        .plan(
            &PlanStart::Standstill {
                p_world: start,
                first_stance: Side::Left,
            },
            goal,
        )
        .unwrap();
    let m = plan.path.len();
    let last = dist(plan.path[m - 2], goal);
    assert!(
        last >= END_VERTEX_NEAR_CELLS * 0.05,
        "last segment {:?} → {goal:?} is {last:.4} m",
        plan.path[m - 2]
    );
    check_ends(&planner, &plan, "tb3 (-1.9, 0.6) → (1.9, 0.6)");
    check_plan(&planner, &plan, start, goal);
}

/// The two maps with their inflation radii, set up once for the sweep (the distance transform is the slow part).
fn sweep_planners() -> &'static [(&'static str, Planner); 2] {
    static P: OnceLock<[(&'static str, Planner); 2]> = OnceLock::new();
    P.get_or_init(|| {
        ["depot.yaml", "tb3_sandbox.yaml"].map(|name| {
            let r = if name == "depot.yaml" { 0.3 } else { 0.2 };
            (name, Planner::new(&map(name), runner_settings(r)).unwrap())
        })
    })
}

/// Deterministic sweep: for every documented pair, in both directions, the goal (then the start) moved over a
/// 5 × 5 lattice of quarter-cell offsets (−½ … ½ cell), so that the points land on cell corners, edge midpoints
/// and quarter points, in decimal world coordinates (1.9 + 0.0125, as a user types them; the grid coordinates
/// then round to either side of the boundaries). Every plan passes the end checks and the checks of the
/// documented pairs.
#[test]
fn goals_and_starts_on_a_quarter_cell_lattice_never_turn_back() {
    let mut n = 0;
    for &(name, _, s0, g0, _) in PAIRS {
        let planner = &sweep_planners().iter().find(|(m, _)| *m == name).unwrap().1;
        let q = 0.25 * planner.path_grid().resolution();
        for (a, b) in [(s0, g0), (g0, s0)] {
            for move_goal in [true, false] {
                for i in -2..=2 {
                    for j in -2..=2 {
                        let d = [q * f64::from(i), q * f64::from(j)];
                        let (start, goal) = if move_goal {
                            (a, [b[0] + d[0], b[1] + d[1]])
                        } else {
                            ([a[0] + d[0], a[1] + d[1]], b)
                        };
                        let what = format!("{name} {start:?} → {goal:?}");
                        let plan = planner
                            .plan(
                                &PlanStart::Standstill {
                                    p_world: start,
                                    first_stance: Side::Left,
                                },
                                goal,
                            )
                            .unwrap_or_else(|e| panic!("{what}: {e}"));
                        check_ends(planner, &plan, &what);
                        check_plan(planner, &plan, start, goal);
                        n += 1;
                    }
                }
            }
        }
    }
    assert_eq!(n, PAIRS.len() * 2 * 2 * 25);
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config::with_cases(48))]
    /// Random sweep: starts and goals jittered together within a cell around the documented pairs (both
    /// directions), with the runner's settings, anywhere in the cell or on the quarter-cell lattice. Every plan
    /// passes the end checks and the checks of the documented pairs.
    #[test]
    fn jittered_ends_never_turn_back(
        pair in 0usize..PAIRS.len(),
        reverse in proptest::bool::ANY,
        lattice in proptest::bool::ANY,
        u in proptest::collection::vec(-0.5f64..0.5, 4),
        q in proptest::collection::vec(-2i32..=2, 4),
    ) {
        let (name, _, s0, g0, _) = PAIRS[pair];
        let planner = &sweep_planners().iter().find(|(n, _)| *n == name).unwrap().1;
        let res = planner.path_grid().resolution();
        let off: Vec<f64> = (0..4)
            .map(|i| if lattice { 0.25 * res * f64::from(q[i]) } else { res * u[i] })
            .collect();
        let (s0, g0) = if reverse { (g0, s0) } else { (s0, g0) };
        // Decimal world coordinates, as a user types them (1.9 + 0.025, not an exact grid value).
        let start = [s0[0] + off[0], s0[1] + off[1]];
        let goal = [g0[0] + off[2], g0[1] + off[3]];
        let plan = planner
            .plan(&PlanStart::Standstill { p_world: start, first_stance: Side::Left }, goal)
            .unwrap_or_else(|e| panic!("{name} {start:?} → {goal:?}: {e}"));
        let what = format!("{name} {start:?} → {goal:?}");
        check_ends(planner, &plan, &what);
        check_plan(planner, &plan, start, goal);
    }
}
