//! What a run records: one [`TickRow`] per control tick, one [`StepRecord`] per step, and the CSV log.

use std::fmt::Write as _;
use std::path::Path;

use biped_core::{Side, Support};

use crate::error::RunError;
use crate::joint_values::JointValues;
use crate::stages::{HeightOut, Kinematics, TargetsOut};

mod csv;
#[cfg(feature = "parquet")]
mod parquet;
mod plot_rows;
mod recorder;
#[cfg(feature = "rerun")]
pub mod rerun;
#[cfg(feature = "rerun")]
pub mod rerun_files;
#[cfg(feature = "rerun")]
pub mod rerun_read;
#[cfg(feature = "rerun")]
pub mod rerun_robot;
#[cfg(all(test, feature = "rerun"))]
mod rerun_tests;
mod stats;
pub mod units;

pub use csv::{CsvSink, PAPER_JOINTS, csv_header, format_csv_row, write_csv};
#[cfg(feature = "parquet")]
pub use parquet::{ParquetSink, ROW_GROUP_ROWS};
pub use plot_rows::{PLOT_ROWS_CAPACITY, PlotRows};
pub use recorder::{LogFormat, LogSettings, Recorder, RowSink};
#[cfg(feature = "rerun")]
pub use rerun::{RERUN_RATE_HZ, RRD_FILE, RerunRecording};
pub use stats::{PATH_SAMPLE_EVERY, TOUCHDOWN_STATE_DELAY_S, TickStats, TouchdownState};

/// The torso's (floating base's) state, world frame: one of the true or the estimated base states of a
/// [`TickRow`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaseState {
    /// Torso origin `[m]`.
    pub p: [f64; 3],
    /// Roll, pitch, yaw (ZYX Euler angles of world ← torso) `[rad]`.
    pub rpy: [f64; 3],
    /// Linear velocity of the torso origin `[m/s]`.
    pub v: [f64; 3],
}

/// The signals of one control tick (one row of `log.csv`). World frame, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickRow {
    /// Simulated time `[s]`.
    pub t: f64,
    /// CoM position, world frame `[m]`, true (the plant's; the controller's estimate when it is ground
    /// truth).
    pub p_world_com: [f64; 3],
    /// CoM velocity, world frame [m/s], true.
    pub v_world_com: [f64; 3],
    /// Commanded CoM height, world z `[m]`: com-mid's height above the (low-passed) stance CoP, blended at
    /// stance switches.
    pub z_des: f64,
    /// λ of the height command, Eq. (13) [1/s²].
    pub lambda: f64,
    /// Commanded CoM vertical velocity ż `[m/s]` (the target the WBOS tracks, after the continuity blend).
    pub zdot_des: f64,
    /// Commanded CoM vertical acceleration z̈ [m/s²] (after the continuity blend; 0 while standing).
    pub zddot_des: f64,
    /// Manifold distance s, Eq. (18) `[m²]`.
    pub s: f64,
    /// Lyapunov function V = s²/2, Eq. (21) `[m⁴]`.
    pub v_lyap: f64,
    /// Weight η of the hybrid blend, Eq. (38) (0 for the other controllers and in double support).
    pub eta: f64,
    /// The height controller's authority over the step (the hybrid's handover, [`crate::stages::HeightCoupling`]).
    pub height_authority: f64,
    /// com-mid limited its command this tick (height band or λ bounds; `TickStatus` not nominal).
    pub height_limited: bool,
    /// Lateral CoM state relative to the stance CoP: y − y_CoP `[m]`.
    pub y_rel: f64,
    /// Stance CoP (stance foot position), world frame `[m]`.
    pub p_world_cop: [f64; 2],
    /// Which foot supports.
    pub support: Support,
    /// Contact of the left and right foot.
    pub contact: [bool; 2],
    /// Vertical contact force of the left and right foot `[N]`.
    pub f_normal: [f64; 2],
    /// Torques of the actuated joints in plant order [N·m] (as many as the robot has).
    pub tau: JointValues,
    /// Task errors (desired − measured): CoM height `[m]`, torso pitch `[rad]`, torso roll `[rad]`, swing foot
    /// x, y, z `[m]`.
    pub task_err: [f64; 6],
    /// Swing-foot target, world frame `[m]`.
    pub p_world_swing_target: [f64; 3],
    /// Torso roll, pitch, yaw `[rad]`, true (the plant's).
    pub rpy_torso: [f64; 3],
    /// Heading of the planned step being walked `[rad]` (the torso has no hip yaw to follow it).
    pub heading_plan: f64,
    /// A new plan was made in this tick (replanning from the robot's state).
    pub replanned: bool,
    /// Wall time of the controller part of the tick `[µs]`.
    pub controller_us: f64,
    /// Wall time of the plant step `[µs]`.
    pub plant_us: f64,
    /// The torso's true state (the plant's).
    pub base_true: BaseState,
    /// The torso's state as the controller's estimator saw it.
    pub base_est: BaseState,
}

/// One completed step: a swing from lift-off to touchdown.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StepRecord {
    /// The swinging foot (it lands at the end of the step).
    pub swing: Side,
    /// Lift-off time `[s]`.
    pub t_start: f64,
    /// Touchdown time `[s]`.
    pub t_end: f64,
    /// Where the swing foot landed, world frame `[m]`.
    pub p_world_touchdown: [f64; 2],
    /// Where the placement rule aimed at the end of the swing, world frame `[m]`.
    pub p_world_target: [f64; 2],
    /// The planned foothold of this step, world frame `[m]`.
    pub p_world_planned: [f64; 2],
    /// The planned heading of this step (the path's tangent at its foothold, Eq. 6) `[rad]`: where a robot
    /// with hip yaw turns its torso by this touchdown.
    pub heading_rad: f64,
    /// Whether the touchdown lies in a free cell of the planner's inflated map (`None` without a map).
    pub in_free_space: Option<bool>,
    /// Distance of the touchdown's map cell from the nearest obstacle cell `[m]` (`None` without a map).
    pub clearance_m: Option<f64>,
}

/// One replanning (planner-high `PlanStart::Walking`) at a touchdown.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReplanRecord {
    /// Time `[s]`.
    pub t: f64,
    /// Distance of the new stance foot from its planned foothold `[m]`.
    pub stance_error_m: f64,
    /// Distance of the CoM from the plan's CoM at that foothold `[m]`.
    pub com_error_m: f64,
    /// Whether the planner returned a plan (otherwise the old plan is kept).
    pub ok: bool,
    /// The planner's error, if it failed.
    pub error: Option<String>,
}

impl TickRow {
    /// The signals of the kinematics, height and target stages; the rest of the row at its defaults.
    pub fn of_stages(kin: &Kinematics, height: &HeightOut, tgt: &TargetsOut) -> Self {
        let (c, cd) = (&kin.com, &kin.com_vel);
        Self {
            p_world_com: [c.x, c.y, c.z],
            v_world_com: [cd.x, cd.y, cd.z],
            z_des: height.target.pos,
            lambda: height.lambda,
            zdot_des: height.target.vel,
            zddot_des: height.target.acc,
            s: height.s,
            v_lyap: height.v_lyap,
            eta: height.eta,
            height_limited: height.limited,
            height_authority: height.authority,
            y_rel: height.y_rel,
            p_world_cop: height.p_world_cop,
            p_world_swing_target: tgt.p_world_swing_target,
            heading_plan: tgt.heading,
            ..Self::default()
        }
    }
}

impl StepRecord {
    /// Swing time `[s]`.
    pub fn swing_time(&self) -> f64 {
        self.t_end - self.t_start
    }
}

/// Writes one line per step: swing foot, times, touchdown, target, planned foothold, free-space check.
pub fn write_steps_csv(steps: &[StepRecord], path: &Path) -> Result<(), RunError> {
    let mut out = String::from(
        "swing,t_start,t_end,touchdown_x,touchdown_y,target_x,target_y,planned_x,planned_y,error_m,in_free_space,clearance_m\n",
    );
    for s in steps {
        let err = (s.p_world_touchdown[0] - s.p_world_planned[0])
            .hypot(s.p_world_touchdown[1] - s.p_world_planned[1]);
        let _ = writeln!(
            out,
            "{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{},{}",
            s.swing.name(),
            s.t_start,
            s.t_end,
            s.p_world_touchdown[0],
            s.p_world_touchdown[1],
            s.p_world_target[0],
            s.p_world_target[1],
            s.p_world_planned[0],
            s.p_world_planned[1],
            err,
            s.in_free_space
                .map_or(String::new(), |b| u8::from(b).to_string()),
            s.clearance_m.map_or(String::new(), |c| format!("{c:.3}")),
        );
    }
    std::fs::write(path, out).map_err(|e| RunError::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's robot keeps the header its logs always had (the literal of before the header was built
    /// from the joints), so that every existing log reader still finds its columns.
    #[test]
    fn the_paper_robots_header_is_unchanged() {
        let before = "t,com_x,com_y,com_z,com_vx,com_vy,com_vz,z_des,lambda,s,V,y_rel,cop_x,cop_y,\
stance,contact_left,contact_right,fz_left,fz_right,\
tau_left_hip_roll,tau_left_hip_pitch,tau_left_knee,tau_right_hip_roll,tau_right_hip_pitch,tau_right_knee,\
err_com_z,err_torso_pitch,err_torso_roll,err_swing_x,err_swing_y,err_swing_z,\
swing_target_x,swing_target_y,swing_target_z,torso_roll,torso_pitch,torso_yaw,plan_heading,replan,\
controller_us,plant_us,zddot_des,eta,height_limited,zdot_des,height_authority,\
base_x,base_y,base_z,base_roll,base_pitch,base_yaw,base_vx,base_vy,base_vz,\
base_est_x,base_est_y,base_est_z,base_est_roll,base_est_pitch,base_est_yaw,base_est_vx,base_est_vy,base_est_vz";
        assert_eq!(csv_header(&PAPER_JOINTS), before);
    }

    /// An eight-joint robot gets eight torque columns, named by its joints, each row filled; a row whose
    /// torques do not match the joints is refused with a message, not written misaligned.
    #[test]
    fn eight_joints_get_eight_named_columns() {
        let dir = std::env::temp_dir().join(format!("runner-csv8-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("log.csv");
        let joints = [
            "left_hip_yaw",
            "left_hip_roll",
            "left_hip_pitch",
            "left_knee",
            "right_hip_yaw",
            "right_hip_roll",
            "right_hip_pitch",
            "right_knee",
        ];
        let tau = JointValues::from_slice(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]).expect("fits");
        let row = TickRow {
            tau,
            ..TickRow::default()
        };
        write_csv(&[row], &joints, &path).expect("writes");
        let text = std::fs::read_to_string(&path).expect("reads");
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        let fields: Vec<&str> = lines.next().expect("row").split(',').collect();
        assert_eq!(header.len(), fields.len());
        let at = |name: &str| header.iter().position(|h| *h == name).expect(name);
        assert_eq!(fields[at("tau_left_hip_yaw")], "1.000000");
        assert_eq!(fields[at("tau_right_knee")], "8.000000");
        assert_eq!(
            fields[at("tau_right_knee") + 1],
            "0.000000",
            "err_com_z follows"
        );
        let err = write_csv(&[TickRow::default()], &joints, &path).expect_err("6 torques for 8");
        assert!(err.to_string().contains("6 torques for 8"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn every_row_has_as_many_fields_as_the_header() {
        let dir = std::env::temp_dir().join(format!("runner-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("log.csv");
        let rows = [
            TickRow::default(),
            TickRow {
                t: 0.001,
                support: Support::Left,
                contact: [true, false],
                ..TickRow::default()
            },
        ];
        write_csv(&rows, &PAPER_JOINTS, &path).expect("writes");
        let text = std::fs::read_to_string(&path).expect("reads");
        let n_header = csv_header(&PAPER_JOINTS).split(',').count();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "header + 2 rows, got {}", lines.len());
        for l in &lines[1..] {
            assert_eq!(l.split(',').count(), n_header, "row {l}");
        }
        assert!(
            lines[2].contains(",left,1,0,"),
            "stance and contacts written: {}",
            lines[2]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The record stage puts each stage's output in its column: the CoM of the kinematics, the height
    /// command and com-mid's signals, the swing target and the plan heading of the targets.
    #[test]
    fn a_row_takes_each_stage_output_in_its_column() {
        use nalgebra::Vector3;
        let kin = Kinematics {
            com: Vector3::new(1.0, 2.0, 0.8),
            com_vel: Vector3::new(0.3, -0.1, 0.05),
            p_feet: [Vector3::zeros(); 2],
        };
        let height = HeightOut {
            target: wbos_low::ScalarTarget {
                pos: 0.79,
                vel: 0.01,
                acc: -0.5,
            },
            lambda: 12.0,
            s: 1e-3,
            v_lyap: 5e-7,
            eta: 0.25,
            limited: true,
            authority: 0.5,
            y_rel: -0.04,
            p_world_cop: [0.9, 2.1],
        };
        let tgt = TargetsOut {
            tasks: wbos_low::TaskTargets::default(),
            heading: 0.7,
            p_world_swing_target: [1.1, 1.9, 0.05],
        };
        let r = TickRow::of_stages(&kin, &height, &tgt);
        assert_eq!(
            (r.p_world_com, r.v_world_com),
            ([1.0, 2.0, 0.8], [0.3, -0.1, 0.05])
        );
        assert_eq!((r.z_des, r.zddot_des, r.lambda), (0.79, -0.5, 12.0));
        assert_eq!((r.zdot_des, r.height_authority), (0.01, 0.5));
        assert_eq!(
            (r.s, r.v_lyap, r.eta, r.height_limited),
            (1e-3, 5e-7, 0.25, true)
        );
        assert_eq!((r.y_rel, r.p_world_cop), (-0.04, [0.9, 2.1]));
        assert_eq!(
            (r.heading_plan, r.p_world_swing_target),
            (0.7, [1.1, 1.9, 0.05])
        );
        assert_eq!(r.support, Support::Double, "the rest at its defaults");
    }
}
