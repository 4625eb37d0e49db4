//! The replay embedded in `report.html`: a compact JSON copy of the run (decimated to [`REPLAY_RATE_HZ`],
//! millimetre / milliradian precision) that the page's own script (`replay.js`) animates: a top view on the
//! map and an orthographic 3D view of a stick figure.
//!
//! The log has no joint angles, so the figure is reconstructed from what it has: the true base pose
//! (`base_true`: torso origin `[m]`, roll/pitch/yaw `[rad]`), and each foot's world position — the stance foot
//! at the stance CoP (`p_world_cop`), the swing foot at its target minus the tracking error
//! (`p_world_swing_target − task_err[3..6]`, since `task_err` is desired − measured), a resting foot at its last
//! touchdown (`steps.csv`). The knees follow from two-link inverse kinematics in the page, with segment
//! lengths estimated from the run (see [`leg_segment_m`]).

use std::fmt::Write as _;

use biped_core::{Side, Support};

use crate::map_plot::MapRaster;
use crate::record::{StepRecord, TickRow};

/// Samples per second of the embedded copy [1/s]: 50 Hz shows a 0.33 s step with ~16 frames.
pub const REPLAY_RATE_HZ: f64 = 50.0;

/// Lateral offset of each hip from the torso origin `[m]` (`robots/biped.urdf`: `left_hip_roll` at y = +0.1).
pub const HIP_OFFSET_M: f64 = 0.1;

/// What the replay draws.
#[derive(Debug, Clone, Copy)]
pub struct ReplayInputs<'a> {
    /// The rows the plots draw (the record stage's decimated copy or every row).
    pub rows: &'a [TickRow],
    /// Completed steps (the touchdowns).
    pub steps: &'a [StepRecord],
    /// Planned CoM path, world frame `[m]`.
    pub plan_com: &'a [[f64; 2]],
    /// Planned footholds, world frame `[m]`.
    pub plan_footholds: &'a [[f64; 2]],
    /// Push start times `[s]`.
    pub push_times: &'a [f64],
    /// The planner's map around the walk, when the run had one.
    pub map: Option<&'a MapRaster>,
    /// The run ended in a fall.
    pub fell: bool,
}

/// The rows kept for the replay: the first, then each at least `1 / rate_hz` `[s]` after the last kept one.
pub fn decimate(rows: &[TickRow], rate_hz: f64) -> Vec<&TickRow> {
    let dt = 1.0 / rate_hz.max(1e-6);
    let mut kept: Vec<&TickRow> = Vec::with_capacity(rows.len().min(1 << 16));
    for r in rows {
        match kept.last() {
            Some(last) if r.t - last.t < dt - 1e-9 => {}
            _ => kept.push(r),
        }
    }
    kept
}

/// World position of the `side` foot at row `r` `[m]`: the stance CoP while it supports, the measured swing
/// foot (target − tracking error) while its step is under way, else its last touchdown (z = 0), else the
/// hip's ground projection.
pub fn foot_world(r: &TickRow, side: Side, steps: &[StepRecord]) -> [f64; 3] {
    let supports = matches!(
        (r.support, side),
        (Support::Left, Side::Left) | (Support::Right, Side::Right)
    );
    if supports {
        return [r.p_world_cop[0], r.p_world_cop[1], 0.0];
    }
    let swinging = matches!(
        (r.support, side),
        (Support::Left, Side::Right) | (Support::Right, Side::Left)
    );
    if swinging {
        let e = &r.task_err;
        let p = r.p_world_swing_target;
        return [p[0] - e[3], p[1] - e[4], (p[2] - e[5]).max(0.0)];
    }
    if let Some(s) = steps
        .iter()
        .rev()
        .find(|s| s.swing == side && s.t_end <= r.t + 1e-9)
    {
        return [s.p_world_touchdown[0], s.p_world_touchdown[1], 0.0];
    }
    let b = &r.base_true;
    let sign = if side == Side::Left { 1.0 } else { -1.0 };
    let yaw = b.rpy[2];
    [
        b.p[0] - sign * HIP_OFFSET_M * yaw.sin(),
        b.p[1] + sign * HIP_OFFSET_M * yaw.cos(),
        0.0,
    ]
}

/// Length of each leg segment (thigh, shank) the page draws `[m]`: half the longest hip-to-foot distance
/// of the run, +2 % (a leg is never longer than its two segments; near-stretched stance legs make the
/// estimate tight). 0.4 m (`robots/biped.urdf`) when the run has no rows.
pub fn leg_segment_m(rows: &[&TickRow], steps: &[StepRecord]) -> f64 {
    let mut longest: f64 = 0.0;
    for r in rows {
        for side in [Side::Left, Side::Right] {
            let f = foot_world(r, side, steps);
            let hip = hip_world(r, side);
            let d = (0..3).map(|i| (hip[i] - f[i]).powi(2)).sum::<f64>().sqrt();
            if d.is_finite() {
                longest = longest.max(d);
            }
        }
    }
    if longest > 0.0 { 0.51 * longest } else { 0.4 }
}

/// The hip joint's world position: torso origin + R(roll, pitch, yaw) · (0, ±[`HIP_OFFSET_M`], 0) `[m]`.
fn hip_world(r: &TickRow, side: Side) -> [f64; 3] {
    let b = &r.base_true;
    let (sr, cr) = b.rpy[0].sin_cos();
    let (sp, cp) = b.rpy[1].sin_cos();
    let (sy, cy) = b.rpy[2].sin_cos();
    let y = if side == Side::Left {
        HIP_OFFSET_M
    } else {
        -HIP_OFFSET_M
    };
    // Second column of R = Rz(yaw) Ry(pitch) Rx(roll), times y.
    let col = [cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr];
    [
        b.p[0] + col[0] * y,
        b.p[1] + col[1] * y,
        b.p[2] + col[2] * y,
    ]
}

fn num(out: &mut String, v: f64, decimals: usize) {
    if v.is_finite() {
        let s = format!("{v:.decimals$}");
        // "-0.000" → "0", "1.500" → "1.5": fewer bytes, same value.
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        out.push_str(if s == "-0" { "0" } else { &s });
    } else {
        out.push_str("null");
    }
}

fn array(out: &mut String, values: impl Iterator<Item = f64>, decimals: usize) {
    out.push('[');
    for (i, v) in values.enumerate() {
        if i > 0 {
            out.push(',');
        }
        num(out, v, decimals);
    }
    out.push(']');
}

/// The replay's data as one JSON object (every array flat, 3 decimals): `t` `[s]`; per sample `base` (x, y,
/// z `[m]`, roll, pitch, yaw `[rad]`), `com` (x, y, z `[m]`), `lf`, `rf` (feet, x, y, z `[m]`), `sup`
/// (0 double, 1 left, 2 right), `z_des` `[m]`, `y_rel` `[m]`; the run's `plan` (x, y pairs), `footholds`,
/// `touch` (x, y, side 0 left / 1 right, t_end `[s]`), `push` `[s]`, `fell`, `leg` (segment length `[m]`),
/// `hip` `[m]`, and the `map` crop (origin, resolution, width, height, cells as a string of 0/1/2 digits).
/// The string never contains `</` (it is inlined in a script element).
pub fn replay_json(inp: &ReplayInputs<'_>) -> String {
    let rows = decimate(inp.rows, REPLAY_RATE_HZ);
    let feet: Vec<[[f64; 3]; 2]> = rows
        .iter()
        .map(|r| {
            [
                foot_world(r, Side::Left, inp.steps),
                foot_world(r, Side::Right, inp.steps),
            ]
        })
        .collect();
    let mut o = String::with_capacity(rows.len() * 120 + 4096);
    o.push_str("{\"hz\":");
    num(&mut o, REPLAY_RATE_HZ, 3);
    o.push_str(",\"t\":");
    array(&mut o, rows.iter().map(|r| r.t), 3);
    o.push_str(",\"base\":");
    array(
        &mut o,
        rows.iter().flat_map(|r| {
            let b = r.base_true;
            [b.p[0], b.p[1], b.p[2], b.rpy[0], b.rpy[1], b.rpy[2]]
        }),
        3,
    );
    o.push_str(",\"com\":");
    array(&mut o, rows.iter().flat_map(|r| r.p_world_com), 3);
    o.push_str(",\"lf\":");
    array(&mut o, feet.iter().flat_map(|f| f[0]), 3);
    o.push_str(",\"rf\":");
    array(&mut o, feet.iter().flat_map(|f| f[1]), 3);
    o.push_str(",\"sup\":");
    array(
        &mut o,
        rows.iter().map(|r| match r.support {
            Support::Double => 0.0,
            Support::Left => 1.0,
            Support::Right => 2.0,
        }),
        0,
    );
    o.push_str(",\"z_des\":");
    array(&mut o, rows.iter().map(|r| r.z_des), 3);
    o.push_str(",\"y_rel\":");
    array(&mut o, rows.iter().map(|r| r.y_rel), 3);
    o.push_str(",\"plan\":");
    array(&mut o, inp.plan_com.iter().flatten().copied(), 3);
    o.push_str(",\"footholds\":");
    array(&mut o, inp.plan_footholds.iter().flatten().copied(), 3);
    o.push_str(",\"touch\":");
    array(
        &mut o,
        inp.steps.iter().flat_map(|s| {
            [
                s.p_world_touchdown[0],
                s.p_world_touchdown[1],
                if s.swing == Side::Left { 0.0 } else { 1.0 },
                s.t_end,
            ]
        }),
        3,
    );
    o.push_str(",\"push\":");
    array(&mut o, inp.push_times.iter().copied(), 3);
    let _ = write!(o, ",\"fell\":{}", inp.fell);
    o.push_str(",\"leg\":");
    num(&mut o, leg_segment_m(&rows, inp.steps), 3);
    o.push_str(",\"hip\":");
    num(&mut o, HIP_OFFSET_M, 3);
    o.push_str(",\"map\":");
    match inp.map {
        Some(m) => {
            o.push_str("{\"origin\":");
            array(&mut o, m.origin.iter().copied(), 3);
            o.push_str(",\"res\":");
            num(&mut o, m.resolution, 4);
            let _ = write!(o, ",\"w\":{},\"h\":{},\"cells\":\"", m.width, m.height);
            o.extend(m.cells.iter().map(|c| char::from(b'0' + (*c).min(2))));
            o.push_str("\"}");
        }
        None => o.push_str("null"),
    }
    o.push('}');
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64) -> TickRow {
        TickRow {
            t,
            ..TickRow::default()
        }
    }

    /// 1 kHz rows decimate to 50 Hz: one row in 20, from the first.
    #[test]
    fn decimates_to_the_replay_rate() {
        let rows: Vec<TickRow> = (0..1000).map(|k| row(k as f64 * 1e-3)).collect();
        let kept = decimate(&rows, REPLAY_RATE_HZ);
        assert_eq!(kept.len(), 50);
        for (i, r) in kept.iter().enumerate() {
            assert!((r.t - i as f64 * 0.02).abs() < 1e-9, "{i}: {}", r.t);
        }
    }

    /// Each branch of the foot reconstruction: stance at the CoP, swing at target − error, resting at the
    /// last touchdown of that side.
    #[test]
    fn feet_come_from_cop_swing_error_and_touchdowns() {
        let mut r = row(1.0);
        r.support = Support::Left;
        r.p_world_cop = [0.5, 0.1];
        r.p_world_swing_target = [0.7, -0.1, 0.05];
        r.task_err = [0.0, 0.0, 0.0, 0.01, -0.02, 0.03];
        let steps = [StepRecord {
            swing: Side::Right,
            t_start: 0.3,
            t_end: 0.6,
            p_world_touchdown: [0.4, -0.1],
            p_world_target: [0.0; 2],
            p_world_planned: [0.0; 2],
            heading_rad: 0.0,
            in_free_space: None,
            clearance_m: None,
        }];
        assert_eq!(foot_world(&r, Side::Left, &steps), [0.5, 0.1, 0.0]);
        let sw = foot_world(&r, Side::Right, &steps);
        for (a, b) in sw.iter().zip([0.69, -0.08, 0.02]) {
            assert!((a - b).abs() < 1e-12, "{sw:?}");
        }
        r.support = Support::Double;
        assert_eq!(foot_world(&r, Side::Right, &steps), [0.4, -0.1, 0.0]);
    }

    /// The JSON parses, has one sample per kept row in each per-sample array, and cannot end its script.
    #[test]
    fn json_is_valid_and_consistent() {
        let rows: Vec<TickRow> = (0..500)
            .map(|k| {
                let mut r = row(k as f64 * 1e-3);
                r.base_true.p = [0.001 * k as f64, 0.0, 0.78];
                r
            })
            .collect();
        let map = MapRaster {
            origin: [0.0, 0.0],
            resolution: 0.05,
            width: 2,
            height: 1,
            cells: vec![0, 2],
            inflation_radius: 0.3,
        };
        let s = replay_json(&ReplayInputs {
            rows: &rows,
            steps: &[],
            plan_com: &[[0.0, 0.0], [1.0, 0.0]],
            plan_footholds: &[],
            push_times: &[0.2],
            map: Some(&map),
            fell: false,
        });
        assert!(!s.contains("</"));
        let v: serde_json::Value = serde_json::from_str(&s).expect("valid JSON");
        let n = v["t"].as_array().expect("t").len();
        assert_eq!(n, 25);
        assert_eq!(v["base"].as_array().expect("base").len(), 6 * n);
        assert_eq!(v["lf"].as_array().expect("lf").len(), 3 * n);
        assert_eq!(v["sup"].as_array().expect("sup").len(), n);
        assert_eq!(v["map"]["cells"], "02");
        assert_eq!(v["push"][0], 0.2);
    }
}
