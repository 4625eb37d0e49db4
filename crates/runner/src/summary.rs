//! `summary.json`: the outcome of a run, and the check of the scenario's `[expect]` table.

use std::path::Path;

use serde::Serialize;

use crate::error::RunError;
use biped_core::Side;

use crate::record::{ReplanRecord, StepRecord, TickRow, TickStats, TouchdownState};
use crate::scenario::Scenario;

/// Outcome of one push.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PushOutcome {
    /// Start time of the push `[s]`.
    pub t: f64,
    /// Impulse ‖F‖ Δt [N·s].
    pub impulse_ns: f64,
    /// The lateral CoM state came back to its ball (see [`recovery_time`]) before the run ended.
    pub recovered: bool,
    /// Time from the end of the push to the recovery `[s]`, if it recovered.
    pub recovery_time_s: Option<f64>,
}

/// One checked expectation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExpectationResult {
    /// The key of the `[expect]` table.
    pub name: String,
    /// Whether it holds.
    pub ok: bool,
    /// The measured value.
    pub value: serde_json::Value,
    /// The limit of the scenario file.
    pub limit: serde_json::Value,
}

/// Everything `summary.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Height controller used.
    pub controller: String,
    /// The simulator: `"rapier"` or `"mujoco"` (the scenario's `plant`).
    pub plant: String,
    /// The run ended by a fall or a simulator fault.
    pub fell: bool,
    /// Why the run ended early, if it did.
    pub fall_reason: Option<String>,
    /// Simulated time reached `[s]`.
    pub sim_time_s: f64,
    /// Wall time of the loop `[s]`.
    pub wall_time_s: f64,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    /// Forward distance of the CoM along the start heading `[m]`.
    pub distance_m: f64,
    /// Length of the horizontal CoM path, sampled every 0.1 s (which averages out most of the sway) `[m]`.
    pub com_path_length_m: f64,
    /// Average forward speed after the standing phase [m/s].
    pub mean_speed_mps: f64,
    /// Lateral offset of the CoM from the start line at the end, averaged over the last second `[m]`.
    pub lateral_drift_m: f64,
    /// Change of the torso heading from start to end, unwrapped `[rad]`.
    pub heading_change_rad: f64,
    /// Torso yaw minus the heading of the planned step at the end of the run, wrapped to (−π, π] `[rad]`
    /// (the robot has no hip yaw: it follows the path by where it steps, not by turning its torso).
    pub heading_drift_final_rad: f64,
    /// Largest |torso yaw − planned step heading| over the walk `[rad]`.
    pub heading_drift_max_abs_rad: f64,
    /// Mean |torso yaw − planned step heading| over the walk `[rad]`.
    pub heading_drift_mean_abs_rad: f64,
    /// Largest |torso yaw − the landing step's planned heading| at a touchdown `[rad]` (the true torso yaw of
    /// the first tick at or after the touchdown; 0 without touchdowns).
    pub heading_error_touchdown_max_abs_rad: f64,
    /// Mean of the same over the touchdowns `[rad]`.
    pub heading_error_touchdown_mean_abs_rad: f64,
    /// Mean distance of the touchdowns from their planned footholds `[m]` (steps with a planned foothold).
    pub foothold_error_mean_m: f64,
    /// Largest distance of a touchdown from its planned foothold `[m]`.
    pub foothold_error_max_m: f64,
    /// Successful replans.
    pub replans: usize,
    /// Times of the successful replans `[s]`.
    pub replan_times_s: Vec<f64>,
    /// Replanning attempts the planner refused (the old plan was kept).
    pub replan_failures: usize,
    /// Touchdowns checked against the planner's inflated map (0 without a map).
    pub footholds_checked: usize,
    /// Touchdowns outside the free cells of the inflated map.
    pub footholds_outside_free_space: usize,
    /// Smallest distance of a touchdown's cell from an obstacle cell `[m]` (`null` without a map).
    pub min_foothold_clearance_m: Option<f64>,
    /// The planner's inflation radius `[m]` (`null` without a map).
    pub inflation_radius_m: Option<f64>,
    /// Distance of the final CoM from the goal `[m]`; `null` without a goal.
    pub goal_error_m: Option<f64>,
    /// Number of completed steps (touchdowns ending a swing).
    pub steps: usize,
    /// Swing time of each step `[s]`.
    pub swing_times_s: Vec<f64>,
    /// Mean and standard deviation of the swing times after the first two steps `[s]`.
    pub swing_time_mean_s: f64,
    /// See `swing_time_mean_s`.
    pub swing_time_std_s: f64,
    /// Pushes and whether the robot recovered.
    pub pushes: Vec<PushOutcome>,
    /// Largest wall time of one tick (controller + plant) `[µs]`.
    pub max_tick_us: f64,
    /// Mean wall time of one tick `[µs]`.
    pub mean_tick_us: f64,
    /// Mean wall time of the controller part `[µs]`.
    pub mean_controller_us: f64,
    /// Mean wall time of the plant step `[µs]`.
    pub mean_plant_us: f64,
    /// Ticks whose low-level solve did not succeed (the last safe torques were kept).
    pub controller_faults: usize,
    /// The `[expect]` table, checked.
    pub expectations: Vec<ExpectationResult>,
}

impl Summary {
    /// True when every expectation holds.
    pub fn all_ok(&self) -> bool {
        self.expectations.iter().all(|e| e.ok)
    }

    /// Writes `summary.json`.
    pub fn write_json(&self, path: &Path) -> Result<(), RunError> {
        crate::json::write_pretty_json(path, self)
    }
}

/// What the loop hands over to build a summary.
#[derive(Debug, Clone, Copy)]
pub struct RunFacts<'a> {
    /// Scenario.
    pub scenario: &'a Scenario,
    /// Height controller name.
    pub controller: &'a str,
    /// Why the run stopped early, if it did.
    pub fall_reason: Option<&'a str>,
    /// Per-tick rows (read only when `ticks` is `None`; empty for a streamed run).
    pub rows: &'a [TickRow],
    /// The running statistics of every tick (a streamed run's); `None`: computed from `rows`.
    pub ticks: Option<&'a TickStats>,
    /// Completed steps.
    pub steps: &'a [StepRecord],
    /// Wall time of the loop `[s]`.
    pub wall_time_s: f64,
    /// Low-level ticks that failed.
    pub controller_faults: usize,
    /// Simulated time reached at the end of the last step `[s]`.
    pub sim_time_s: f64,
    /// Replanning attempts.
    pub replans: &'a [ReplanRecord],
    /// The planner's inflation radius, when the run had a map `[m]`.
    pub inflation_radius_m: Option<f64>,
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n;
    (m, var.sqrt())
}

/// Half-sizes of the recovery ball: |Δ(y − y_CoP)| `[m]` and |Δẏ| `[m/s]` at touchdown. 0.03 m/s is a fifth of
/// the velocity change of the paper's 4.2 N·s push on the 29.3 kg robot (0.143 m/s), so a state that kept the
/// push's velocity cannot count as recovered, and 7× the step-to-step spread of the touchdown state while
/// stepping undisturbed (standard deviation ≤ 0.004 m/s and ≤ 0.002 m in `push_recovery` before its push).
pub const RECOVERY_BALL: (f64, f64) = (0.01, 0.03);

/// The time after the end of `push_end` `[s]` at which the lateral state at touchdown came back near its
/// pre-push value for two consecutive steps of the same walk: inside [`RECOVERY_BALL`]
/// against the mean of the touchdowns of the same stance side in the 2 s before the push. `None` if it
/// never did (or there were no touchdowns before the push to compare with). `touchdowns` are the lateral
/// states 5 ms after each touchdown ([`TickStats::touchdown_states`]).
pub fn recovery_time(touchdowns: &[TouchdownState], push_t: f64, push_end: f64) -> Option<f64> {
    let tagged: Vec<(f64, Side, f64, f64)> = touchdowns
        .iter()
        .map(|x| (x.t_end, x.stance, x.y_rel, x.vy))
        .collect();
    let reference = |side: Side| -> Option<(f64, f64)> {
        let pre: Vec<_> = tagged
            .iter()
            .filter(|x| x.1 == side && x.0 < push_t && x.0 > push_t - 2.0)
            .collect();
        if pre.is_empty() {
            return None;
        }
        let n = pre.len() as f64;
        Some((
            pre.iter().map(|x| x.2).sum::<f64>() / n,
            pre.iter().map(|x| x.3).sum::<f64>() / n,
        ))
    };
    let (rl, rr) = (reference(Side::Left)?, reference(Side::Right)?);
    let near = |x: &(f64, Side, f64, f64)| {
        let r = if x.1 == Side::Left { rl } else { rr };
        (x.2 - r.0).abs() <= RECOVERY_BALL.0 && (x.3 - r.1).abs() <= RECOVERY_BALL.1
    };
    let post: Vec<_> = tagged.iter().filter(|x| x.0 > push_end).collect();
    post.windows(2)
        .find(|w| near(w[0]) && near(w[1]))
        .map(|w| w[1].0 - push_end)
}

/// Builds the summary and checks the expectations.
pub fn summarize(f: RunFacts<'_>) -> Summary {
    let s = f.scenario;
    let computed;
    let ticks = match f.ticks {
        Some(t) => t,
        None => {
            computed = TickStats::of_rows(f.rows, f.steps);
            &computed
        }
    };
    let fell = f.fall_reason.is_some();
    let sim_time_s = f.sim_time_s;
    let [_, _, yaw0] = s.route.start_pose();
    let (c, sn) = (yaw0.cos(), yaw0.sin());
    let first = ticks.first_com();
    // Positions averaged over the last second remove the lateral sway of stepping.
    let (end, tail_len) = ticks.mean_com_xy_from(sim_time_s - 1.0);
    let last = ticks.last_com();
    let (dx, dy) = (last[0] - first[0], last[1] - first[1]);
    let distance_m = dx * c + dy * sn;
    let lateral_drift_m = if tail_len == 0 {
        0.0
    } else {
        -(end[0] - first[0]) * sn + (end[1] - first[1]) * c
    };
    let com_path_length_m = ticks.com_path_length_m();
    let walking_time = (sim_time_s - s.gait.stand_time).max(1e-9);
    let mean_speed_mps = if sim_time_s > s.gait.stand_time {
        distance_m / walking_time
    } else {
        0.0
    };
    // Unwrapped torso yaw change; heading drift against the planned step heading.
    let heading_change_rad = ticks.heading_change_rad();
    let (heading_drift_final_rad, heading_drift_max_abs_rad, heading_drift_mean_abs_rad) =
        ticks.heading_drift_rad();
    let td_heading = ticks.touchdown_heading_errors_rad();
    let heading_error_touchdown_max_abs_rad = td_heading.iter().copied().fold(0.0, f64::max);
    let heading_error_touchdown_mean_abs_rad =
        td_heading.iter().sum::<f64>() / td_heading.len().max(1) as f64;
    let errs: Vec<f64> = f
        .steps
        .iter()
        .filter(|s| s.p_world_planned.iter().all(|v| v.is_finite()))
        .map(|s| {
            (s.p_world_touchdown[0] - s.p_world_planned[0])
                .hypot(s.p_world_touchdown[1] - s.p_world_planned[1])
        })
        .collect();
    let foothold_error_mean_m = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
    let foothold_error_max_m = errs.iter().copied().fold(0.0, f64::max);
    let checked: Vec<&StepRecord> = f
        .steps
        .iter()
        .filter(|s| s.in_free_space.is_some())
        .collect();
    let footholds_outside_free_space = checked
        .iter()
        .filter(|s| s.in_free_space == Some(false))
        .count();
    let min_foothold_clearance_m = checked
        .iter()
        .filter_map(|s| s.clearance_m)
        .reduce(f64::min);
    let replan_times_s: Vec<f64> = f.replans.iter().filter(|r| r.ok).map(|r| r.t).collect();
    let goal_error_m = s
        .route
        .goal
        .map(|g| ((last[0] - g[0]).powi(2) + (last[1] - g[1]).powi(2)).sqrt());
    let swing_times_s: Vec<f64> = f.steps.iter().map(StepRecord::swing_time).collect();
    let (swing_time_mean_s, swing_time_std_s) = mean_std(swing_times_s.get(2..).unwrap_or(&[]));
    let pushes: Vec<PushOutcome> = s
        .pushes
        .iter()
        .map(|p| {
            let rt = if fell {
                None
            } else {
                recovery_time(ticks.touchdown_states(), p.t_s, p.t_s + p.duration_s)
            };
            PushOutcome {
                t: p.t_s,
                impulse_ns: p.impulse_ns(),
                recovered: rt.is_some(),
                recovery_time_s: rt,
            }
        })
        .collect();
    let (mean_controller_us, mean_plant_us, max_tick_us) = ticks.tick_times_us();
    let mut summary = Summary {
        scenario: s.name.clone(),
        controller: f.controller.to_owned(),
        plant: s.plant.name().to_owned(),
        fell,
        fall_reason: f.fall_reason.map(str::to_owned),
        sim_time_s,
        wall_time_s: f.wall_time_s,
        realtime_factor: if f.wall_time_s > 0.0 {
            sim_time_s / f.wall_time_s
        } else {
            0.0
        },
        distance_m,
        com_path_length_m,
        mean_speed_mps,
        lateral_drift_m,
        heading_change_rad,
        heading_drift_final_rad,
        heading_drift_max_abs_rad,
        heading_drift_mean_abs_rad,
        heading_error_touchdown_max_abs_rad,
        heading_error_touchdown_mean_abs_rad,
        foothold_error_mean_m,
        foothold_error_max_m,
        replans: replan_times_s.len(),
        replan_failures: f.replans.iter().filter(|r| !r.ok).count(),
        replan_times_s,
        footholds_checked: checked.len(),
        footholds_outside_free_space,
        min_foothold_clearance_m,
        inflation_radius_m: f.inflation_radius_m,
        goal_error_m,
        steps: f.steps.len(),
        swing_times_s,
        swing_time_mean_s,
        swing_time_std_s,
        pushes,
        max_tick_us,
        mean_tick_us: mean_controller_us + mean_plant_us,
        mean_controller_us,
        mean_plant_us,
        controller_faults: f.controller_faults,
        expectations: Vec::new(),
    };
    summary.expectations = check_expectations(s, &summary);
    summary
}

/// Checks each key of the `[expect]` table against the summary. A run that ended early fails every
/// expectation that needs the full duration (distance, speed, steps, goal, recovery).
pub fn check_expectations(s: &Scenario, m: &Summary) -> Vec<ExpectationResult> {
    use serde_json::json;
    let e = &s.expect;
    let complete = m.sim_time_s + 1e-6 >= s.duration_s;
    let mut out = Vec::new();
    let mut push = |name: &str, ok: bool, value: serde_json::Value, limit: serde_json::Value| {
        out.push(ExpectationResult {
            name: name.to_owned(),
            ok,
            value,
            limit,
        });
    };
    if let Some(want) = e.no_fall {
        push("no_fall", !want || !m.fell, json!(!m.fell), json!(want));
    }
    if let Some(lim) = e.min_distance_m {
        push(
            "min_distance_m",
            m.distance_m >= lim,
            json!(m.distance_m),
            json!(lim),
        );
    }
    if let Some(lim) = e.min_speed_mps {
        push(
            "min_speed_mps",
            complete && m.mean_speed_mps >= lim,
            json!(m.mean_speed_mps),
            json!(lim),
        );
    }
    if let Some(lim) = e.max_lateral_drift_m {
        push(
            "max_lateral_drift_m",
            complete && m.lateral_drift_m.abs() <= lim,
            json!(m.lateral_drift_m),
            json!(lim),
        );
    }
    if let Some(lim) = e.max_heading_drift_rad {
        push(
            "max_heading_drift_rad",
            complete && m.heading_drift_max_abs_rad <= lim,
            json!(m.heading_drift_max_abs_rad),
            json!(lim),
        );
    }
    if let Some(lim) = e.max_heading_error_rad {
        push(
            "max_heading_error_rad",
            complete && m.heading_error_touchdown_max_abs_rad <= lim,
            json!(m.heading_error_touchdown_max_abs_rad),
            json!(lim),
        );
    }
    if let Some(lim) = e.min_steps {
        push(
            "min_steps",
            m.steps >= lim as usize,
            json!(m.steps),
            json!(lim),
        );
    }
    if let Some(lim) = e.max_swing_time_std_s {
        let enough = m.swing_times_s.len() >= 4;
        push(
            "max_swing_time_std_s",
            complete && enough && m.swing_time_std_s <= lim,
            json!(m.swing_time_std_s),
            json!(lim),
        );
    }
    if let Some(lim) = e.goal_tolerance_m {
        let v = m.goal_error_m.unwrap_or(f64::INFINITY);
        push(
            "goal_tolerance_m",
            !m.fell && v <= lim,
            json!(m.goal_error_m),
            json!(lim),
        );
    }
    if let Some(want) = e.footholds_in_free_space {
        let ok = m.footholds_checked > 0 && m.footholds_outside_free_space == 0;
        push(
            "footholds_in_free_space",
            !want || (ok && complete),
            json!(m.footholds_outside_free_space),
            json!(0),
        );
    }
    if let Some(lim) = e.recover_within_s {
        let worst = m
            .pushes
            .iter()
            .map(|p| p.recovery_time_s.unwrap_or(f64::INFINITY))
            .fold(0.0, f64::max);
        let ok = !m.fell && m.pushes.iter().all(|p| p.recovered) && worst <= lim;
        push(
            "recover_within_s",
            ok,
            if worst.is_finite() {
                json!(worst)
            } else {
                json!(null)
            },
            json!(lim),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scenario(extra: &str) -> Scenario {
        let text = format!(
            "robot = \"robots/biped.urdf\"\nduration_s = 4.0\n[gait]\nstand_time = 1.0\n{extra}"
        );
        Scenario::from_toml_str(&text, Path::new("t.toml")).expect("test scenario parses")
    }

    /// The summary of a run without steps or replans that ended with the last row (by a fall if
    /// `fall_reason` says so).
    fn summarize_walk(s: &Scenario, rows: &[TickRow], fall_reason: Option<&str>) -> Summary {
        summarize(RunFacts {
            scenario: s,
            controller: "constant",
            fall_reason,
            rows,
            ticks: None,
            steps: &[],
            wall_time_s: 0.1,
            controller_faults: 0,
            sim_time_s: rows.last().map_or(0.0, |r| r.t),
            replans: &[],
            inflation_radius_m: None,
        })
    }

    /// A CoM moving straight at `speed` after 1 s of standing, one row per ms, until `t_end`.
    fn straight_rows(speed: f64, t_end: f64) -> Vec<TickRow> {
        (0..=(t_end * 1000.0).round() as usize)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let x = speed * (t - 1.0).max(0.0);
                TickRow {
                    t,
                    p_world_com: [x, 0.01, 0.78],
                    controller_us: 5.0,
                    plant_us: 20.0,
                    ..TickRow::default()
                }
            })
            .collect()
    }

    #[test]
    fn straight_walk_gives_distance_speed_and_timing() {
        let s = scenario(
            "[expect]\nno_fall = true\nmin_distance_m = 0.8\nmin_speed_mps = 0.3\nmax_lateral_drift_m = 0.05\n",
        );
        let rows = straight_rows(0.3, 4.0);
        let m = summarize_walk(&s, &rows, None);
        // 3 s at 0.3 m/s; rounding of the sample times only.
        assert!(
            (m.distance_m - 0.9).abs() < 1e-9,
            "distance {} expected 0.9",
            m.distance_m
        );
        assert!(
            (m.mean_speed_mps - 0.3).abs() < 1e-9,
            "speed {} expected 0.3",
            m.mean_speed_mps
        );
        assert!(
            (m.mean_tick_us - 25.0).abs() < 1e-9 && (m.max_tick_us - 25.0).abs() < 1e-9,
            "{m:?}"
        );
        assert!(
            (m.realtime_factor - 40.0).abs() < 1e-9,
            "4 s simulated in 0.1 s: {}",
            m.realtime_factor
        );
        assert!(m.all_ok(), "{:?}", m.expectations);
        assert_eq!(m.goal_error_m, None);
    }

    #[test]
    fn a_fall_fails_no_fall_and_the_distance_it_did_not_walk() {
        let s = scenario("[expect]\nno_fall = true\nmin_distance_m = 0.8\n");
        let rows = straight_rows(0.3, 2.0);
        let m = summarize_walk(&s, &rows, Some("torso too low"));
        assert!(m.fell);
        let by_name = |n: &str| m.expectations.iter().find(|e| e.name == n).map(|e| e.ok);
        assert_eq!(by_name("no_fall"), Some(false));
        assert_eq!(
            by_name("min_distance_m"),
            Some(false),
            "0.3 m walked < 0.8 m"
        );
        assert!(!m.all_ok());
    }

    #[test]
    fn swing_time_spread_ignores_the_first_two_steps() {
        let s = scenario("[expect]\nmax_swing_time_std_s = 0.01\n");
        let rows = straight_rows(0.0, 4.0);
        let mk = |t0: f64, dt: f64| StepRecord {
            swing: Side::Left,
            t_start: t0,
            t_end: t0 + dt,
            p_world_touchdown: [0.0; 2],
            p_world_target: [0.0; 2],
            p_world_planned: [0.0; 2],
            heading_rad: 0.0,
            in_free_space: None,
            clearance_m: None,
        };
        let steps = [
            mk(1.0, 0.5),
            mk(1.5, 0.2),
            mk(2.0, 0.33),
            mk(2.4, 0.33),
            mk(2.8, 0.33),
            mk(3.2, 0.33),
        ];
        let m = summarize(RunFacts {
            scenario: &s,
            controller: "constant",
            fall_reason: None,
            rows: &rows,
            ticks: None,
            steps: &steps,
            wall_time_s: 1.0,
            controller_faults: 0,
            sim_time_s: rows.last().map_or(0.0, |r| r.t),
            replans: &[],
            inflation_radius_m: None,
        });
        assert_eq!(m.steps, 6);
        assert!(
            (m.swing_time_mean_s - 0.33).abs() < 1e-12 && m.swing_time_std_s < 1e-12,
            "{} ± {}",
            m.swing_time_mean_s,
            m.swing_time_std_s
        );
        assert!(m.all_ok(), "{:?}", m.expectations);
    }

    #[test]
    fn goal_error_is_the_distance_to_the_goal() {
        let s = scenario("[route]\ngoal = [0.9, 0.41]\n[expect]\ngoal_tolerance_m = 0.5\n");
        let rows = straight_rows(0.3, 4.0);
        let m = summarize(RunFacts {
            scenario: &s,
            controller: "constant",
            fall_reason: None,
            rows: &rows,
            ticks: None,
            steps: &[],
            wall_time_s: 1.0,
            controller_faults: 0,
            sim_time_s: rows.last().map_or(0.0, |r| r.t),
            replans: &[],
            inflation_radius_m: None,
        });
        // The run ends at (0.9, 0.01): 0.4 m from the goal.
        let err = m.goal_error_m.expect("goal given");
        assert!((err - 0.4).abs() < 1e-9, "goal error {err} expected 0.4");
        assert!(m.all_ok());
    }

    fn step(
        planned: [f64; 2],
        touchdown: [f64; 2],
        free: Option<bool>,
        clearance: f64,
    ) -> StepRecord {
        StepRecord {
            swing: Side::Left,
            t_start: 1.0,
            t_end: 1.3,
            p_world_touchdown: touchdown,
            p_world_target: touchdown,
            p_world_planned: planned,
            heading_rad: 0.0,
            in_free_space: free,
            clearance_m: free.map(|_| clearance),
        }
    }

    fn facts_summary(s: &Scenario, rows: &[TickRow], steps: &[StepRecord]) -> Summary {
        summarize(RunFacts {
            scenario: s,
            controller: "constant",
            fall_reason: None,
            rows,
            ticks: None,
            steps,
            wall_time_s: 1.0,
            controller_faults: 0,
            sim_time_s: rows.last().map_or(0.0, |r| r.t),
            replans: &[
                ReplanRecord {
                    t: 1.5,
                    stance_error_m: 0.2,
                    com_error_m: 0.1,
                    ok: true,
                    error: None,
                },
                ReplanRecord {
                    t: 2.5,
                    stance_error_m: 0.2,
                    com_error_m: 0.1,
                    ok: false,
                    error: Some("start in obstacle".into()),
                },
            ],
            inflation_radius_m: Some(0.3),
        })
    }

    #[test]
    fn footholds_outside_free_space_fail_the_expectation_and_are_counted() {
        let s = scenario(
            "[route]\nmap = \"maps/depot.yaml\"\n[expect]\nfootholds_in_free_space = true\n",
        );
        let rows = straight_rows(0.0, 4.0);
        let good = [
            step([0.0, 0.1], [0.0, 0.13], Some(true), 0.5),
            step([0.1, -0.1], [0.14, -0.1], Some(true), 0.42),
        ];
        let m = facts_summary(&s, &rows, &good);
        assert_eq!(
            (m.footholds_checked, m.footholds_outside_free_space),
            (2, 0)
        );
        assert_eq!(m.min_foothold_clearance_m, Some(0.42));
        // Touchdown errors 0.03 and 0.04 m: mean 0.035, max 0.04 (rounding only).
        assert!(
            (m.foothold_error_mean_m - 0.035).abs() < 1e-12
                && (m.foothold_error_max_m - 0.04).abs() < 1e-12,
            "errors {} {}",
            m.foothold_error_mean_m,
            m.foothold_error_max_m
        );
        assert!(m.all_ok(), "{:?}", m.expectations);
        assert_eq!((m.replans, m.replan_failures), (1, 1));
        assert_eq!(m.replan_times_s, vec![1.5]);
        let bad = [good[0], step([0.2, 0.1], [0.2, 0.1], Some(false), 0.25)];
        let m = facts_summary(&s, &rows, &bad);
        assert_eq!(m.footholds_outside_free_space, 1);
        let e = m
            .expectations
            .iter()
            .find(|e| e.name == "footholds_in_free_space")
            .expect("checked");
        assert!(!e.ok, "{e:?}");
        // Nothing checked (no map information) is not a pass.
        let unchecked = [step([0.0, 0.1], [0.0, 0.1], None, 0.0)];
        let m = facts_summary(&s, &rows, &unchecked);
        assert!(!m.all_ok(), "vacuous check must fail: {:?}", m.expectations);
    }

    /// A torso yaw going from 3.0 rad through ±π to −3.0 rad turned by 2π − 6 ≈ 0.283 rad (unwrapped), and its
    /// drift from a planned heading of π is wrapped to (−π, π]. Tolerance: rounding.
    #[test]
    fn heading_change_is_unwrapped_and_drift_wrapped() {
        let s = scenario("");
        let rows: Vec<TickRow> = (0..=100)
            .map(|k| {
                let yaw = 3.0 + k as f64 * (std::f64::consts::TAU - 6.0) / 100.0;
                let wrapped = if yaw > std::f64::consts::PI {
                    yaw - std::f64::consts::TAU
                } else {
                    yaw
                };
                TickRow {
                    t: k as f64 * 0.04,
                    rpy_torso: [0.0, 0.0, wrapped],
                    heading_plan: std::f64::consts::PI,
                    ..TickRow::default()
                }
            })
            .collect();
        let m = facts_summary(&s, &rows, &[]);
        let turn = std::f64::consts::TAU - 6.0;
        assert!(
            (m.heading_change_rad - turn).abs() < 1e-9,
            "turned {} expected {turn}",
            m.heading_change_rad
        );
        // End: yaw −3.0 vs heading π: drift π − 3 − ... = −3 − π + 2π = π − 3.
        let want = std::f64::consts::PI - 3.0;
        assert!(
            (m.heading_drift_final_rad - want).abs() < 1e-9,
            "final drift {} expected {want}",
            m.heading_drift_final_rad
        );
        assert!(m.heading_drift_max_abs_rad <= std::f64::consts::PI - 3.0 + 1e-9);
    }

    /// `max_heading_drift_rad` bounds the largest |torso yaw − planned heading| over the run, from both sides:
    /// a torso turned 0.3 rad away from a heading of 0.1 rad (drift 0.3 at most) passes 0.35 and fails 0.25.
    #[test]
    fn heading_drift_expectation_bounds_the_largest_drift() {
        let mut rows = straight_rows(0.3, 4.0);
        for (k, r) in rows.iter_mut().enumerate() {
            r.heading_plan = 0.1;
            r.rpy_torso[2] = 0.1 + 0.3 * (k as f64 / 4000.0);
        }
        for (limit, ok) in [(0.35, true), (0.25, false)] {
            let s = scenario(&format!("[expect]\nmax_heading_drift_rad = {limit}\n"));
            let m = summarize_walk(&s, &rows, None);
            assert!(
                (m.heading_drift_max_abs_rad - 0.3).abs() < 1e-9,
                "{}",
                m.heading_drift_max_abs_rad
            );
            let e = m
                .expectations
                .iter()
                .find(|e| e.name == "max_heading_drift_rad")
                .expect("evaluated");
            assert_eq!(e.ok, ok, "limit {limit}: {e:?}");
        }
    }

    /// `max_heading_error_rad` bounds |torso yaw − the landing step's heading| at the touchdowns only: the torso
    /// is 0.5 rad off its heading between touchdowns (which must not count) and 0.15 rad (wrapped across ±π)
    /// at the one touchdown, so 0.2 passes and 0.1 fails; the run-wide drift sees the 0.5 rad.
    #[test]
    fn heading_error_expectation_looks_at_the_touchdowns() {
        use std::f64::consts::PI;
        let mut rows = straight_rows(0.3, 4.0);
        for r in &mut rows {
            r.heading_plan = PI - 0.05;
            // Off by 0.5 rad, except from the touchdown at 2.0 s on: −π + 0.1 is 0.15 rad from π − 0.05.
            r.rpy_torso[2] = if r.t < 2.0 { PI - 0.55 } else { -PI + 0.1 };
        }
        let td = StepRecord {
            t_start: 1.7,
            t_end: 2.0,
            heading_rad: PI - 0.05,
            ..step([0.0; 2], [0.0; 2], None, 0.0)
        };
        for (limit, ok) in [(0.2, true), (0.1, false)] {
            let s = scenario(&format!("[expect]\nmax_heading_error_rad = {limit}\n"));
            let m = facts_summary(&s, &rows, &[td]);
            assert!(
                (m.heading_error_touchdown_max_abs_rad - 0.15).abs() < 1e-9,
                "{}",
                m.heading_error_touchdown_max_abs_rad
            );
            assert!((m.heading_drift_max_abs_rad - 0.5).abs() < 1e-9);
            let e = m
                .expectations
                .iter()
                .find(|e| e.name == "max_heading_error_rad")
                .expect("evaluated");
            assert_eq!(e.ok, ok, "limit {limit}: {e:?}");
        }
    }
}
