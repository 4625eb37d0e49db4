//! How far the controller's estimate of the torso was from the truth over a run (from the rows'
//! [`crate::BaseState`]s): the position error and its drift per metre walked, the orientation error.

use nalgebra::UnitQuaternion;

use crate::record::{BaseState, TickRow};

/// The estimation error of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EstimationError {
    /// Largest distance between the estimated and the true torso position `[m]`.
    pub position_max_m: f64,
    /// Largest horizontal (x, y) distance between them `[m]`.
    pub horizontal_max_m: f64,
    /// Vertical error (estimated − true z) at the end `[m]`.
    pub vertical_final_m: f64,
    /// Distance between them at the end `[m]`.
    pub position_final_m: f64,
    /// Horizontal path length of the true torso `[m]`.
    pub walked_m: f64,
    /// `position_final_m / walked_m` (0 before the robot has walked a centimetre) `[m/m]`.
    pub drift_per_metre: f64,
    /// Root mean square of the orientation error angle `[rad]`.
    pub orientation_rms_rad: f64,
    /// Largest orientation error angle `[rad]`.
    pub orientation_max_rad: f64,
    /// Root mean square and largest tilt error (roll and pitch: the angle between the true and the estimated
    /// up axes) `[rad]`.
    pub tilt_rms_rad: f64,
    /// Largest tilt error `[rad]`.
    pub tilt_max_rad: f64,
    /// Root mean square of the torso's velocity error `[m/s]`.
    pub velocity_rms_mps: f64,
}

/// The position error vector estimated − true `[m]`.
pub fn position_error(r: &TickRow) -> [f64; 3] {
    std::array::from_fn(|i| r.base_est.p[i] - r.base_true.p[i])
}

fn rotation(b: &BaseState) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(b.rpy[0], b.rpy[1], b.rpy[2])
}

/// The angle of the rotation between the true and the estimated orientation `[rad]`.
pub fn orientation_error(r: &TickRow) -> f64 {
    rotation(&r.base_true).angle_to(&rotation(&r.base_est))
}

/// The angle between the true and the estimated up axes `[rad]` (the yaw error does not count).
pub fn tilt_error(r: &TickRow) -> f64 {
    let up = |b: &BaseState| rotation(b).inverse_transform_vector(&nalgebra::Vector3::z());
    up(&r.base_true).angle(&up(&r.base_est))
}

/// The statistics of `rows` (zeros for no rows).
pub fn estimation_error(rows: &[TickRow]) -> EstimationError {
    if rows.is_empty() {
        return EstimationError::default();
    }
    let norm = |e: [f64; 3]| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let mut out = EstimationError::default();
    let (mut o2, mut t2, mut v2) = (0.0, 0.0, 0.0);
    for (k, r) in rows.iter().enumerate() {
        let pe = position_error(r);
        out.position_max_m = out.position_max_m.max(norm(pe));
        out.horizontal_max_m = out.horizontal_max_m.max(pe[0].hypot(pe[1]));
        let o = orientation_error(r);
        let t = tilt_error(r);
        out.orientation_max_rad = out.orientation_max_rad.max(o);
        out.tilt_max_rad = out.tilt_max_rad.max(t);
        o2 += o * o;
        t2 += t * t;
        v2 += norm(std::array::from_fn(|i| r.base_est.v[i] - r.base_true.v[i])).powi(2);
        if k > 0 {
            let p0 = rows[k - 1].base_true.p;
            out.walked_m += (r.base_true.p[0] - p0[0]).hypot(r.base_true.p[1] - p0[1]);
        }
    }
    let n = rows.len() as f64;
    out.orientation_rms_rad = (o2 / n).sqrt();
    out.tilt_rms_rad = (t2 / n).sqrt();
    out.velocity_rms_mps = (v2 / n).sqrt();
    out.position_final_m = rows.last().map_or(0.0, |r| norm(position_error(r)));
    out.vertical_final_m = rows.last().map_or(0.0, |r| position_error(r)[2]);
    out.drift_per_metre = if out.walked_m > 0.01 {
        out.position_final_m / out.walked_m
    } else {
        0.0
    };
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A known error: 2 cm off in x after walking 1 m, a constant 0.1 rad yaw error (no tilt).
    #[test]
    fn statistics_of_a_known_error() {
        let rows: Vec<TickRow> = (0..=100)
            .map(|k| {
                let x = k as f64 * 0.01;
                TickRow {
                    base_true: BaseState {
                        p: [x, 0.0, 0.8],
                        ..BaseState::default()
                    },
                    base_est: BaseState {
                        p: [x + 0.02 * k as f64 / 100.0, 0.0, 0.8],
                        rpy: [0.0, 0.0, 0.1],
                        v: [0.0; 3],
                    },
                    ..TickRow::default()
                }
            })
            .collect();
        let e = estimation_error(&rows);
        assert!((e.walked_m - 1.0).abs() < 1e-9, "{e:?}");
        assert!(
            (e.position_final_m - 0.02).abs() < 1e-9 && (e.drift_per_metre - 0.02).abs() < 1e-9
        );
        assert!(
            (e.orientation_rms_rad - 0.1).abs() < 1e-9
                && (e.orientation_max_rad - 0.1).abs() < 1e-9
        );
        assert!(e.tilt_max_rad < 1e-9, "a yaw error is no tilt: {e:?}");
        assert!((e.horizontal_max_m - 0.02).abs() < 1e-9 && e.vertical_final_m.abs() < 1e-12);
    }
}
