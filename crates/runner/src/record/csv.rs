//! `log.csv`: its columns, one row's text, the whole-log writer and the streaming [`CsvSink`].

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

use super::TickRow;
use super::recorder::RowSink;
use crate::error::RunError;

/// Column names of `log.csv` before the torques, in order.
pub(super) const CSV_HEAD: &str = "t,com_x,com_y,com_z,com_vx,com_vy,com_vz,z_des,lambda,s,V,y_rel,cop_x,cop_y,\
stance,contact_left,contact_right,fz_left,fz_right";

/// Column names of `log.csv` after the torques, in order.
pub(super) const CSV_TAIL: &str = "err_com_z,err_torso_pitch,err_torso_roll,err_swing_x,err_swing_y,err_swing_z,\
swing_target_x,swing_target_y,swing_target_z,torso_roll,torso_pitch,torso_yaw,plan_heading,replan,\
controller_us,plant_us,zddot_des,eta,height_limited,zdot_des,height_authority,\
base_x,base_y,base_z,base_roll,base_pitch,base_yaw,base_vx,base_vy,base_vz,\
base_est_x,base_est_y,base_est_z,base_est_roll,base_est_pitch,base_est_yaw,base_est_vx,base_est_vy,base_est_vz";

/// The actuated joints of the paper's robot, plant order (the torque columns of its logs).
pub const PAPER_JOINTS: [&str; 6] = [
    "left_hip_roll",
    "left_hip_pitch",
    "left_knee",
    "right_hip_roll",
    "right_hip_pitch",
    "right_knee",
];

/// Column names of `log.csv`, in order: one torque column `tau_<joint>` per actuated joint, named by the
/// URDF's joint names in plant order.
pub fn csv_header<S: AsRef<str>>(joints: &[S]) -> String {
    let mut h = String::with_capacity(CSV_HEAD.len() + CSV_TAIL.len() + 24 * joints.len() + 2);
    h.push_str(CSV_HEAD);
    for j in joints {
        h.push_str(",tau_");
        h.push_str(j.as_ref());
    }
    h.push(',');
    h.push_str(CSV_TAIL);
    h
}

/// Appends one row of `log.csv` to `out`, with its line end: positions, velocities and angles with 6
/// decimals, forces with 3, wall times with 2, flags as 0/1, the stance by name.
pub fn format_csv_row(r: &TickRow, out: &mut String) {
    let (t, scalars) = ([r.t], [r.z_des, r.lambda, r.s, r.v_lyap, r.y_rel]);
    let head = t
        .iter()
        .chain(&r.p_world_com)
        .chain(&r.v_world_com)
        .chain(&scalars)
        .chain(&r.p_world_cop);
    for (k, v) in head.enumerate() {
        if k > 0 {
            out.push(',');
        }
        let _ = write!(out, "{v:.6}");
    }
    let _ = write!(
        out,
        ",{},{},{},{:.3},{:.3}",
        r.support.name(),
        u8::from(r.contact[0]),
        u8::from(r.contact[1]),
        r.f_normal[0],
        r.f_normal[1]
    );
    for v in r
        .tau
        .iter()
        .chain(&r.task_err)
        .chain(&r.p_world_swing_target)
        .chain(&r.rpy_torso)
    {
        let _ = write!(out, ",{v:.6}");
    }
    let _ = write!(
        out,
        ",{:.6},{},{:.2},{:.2},{:.6},{:.6},{},{:.6},{:.3}",
        r.heading_plan,
        u8::from(r.replanned),
        r.controller_us,
        r.plant_us,
        r.zddot_des,
        r.eta,
        u8::from(r.height_limited),
        r.zdot_des,
        r.height_authority
    );
    for b in [&r.base_true, &r.base_est] {
        for v in b.p.iter().chain(&b.rpy).chain(&b.v) {
            let _ = write!(out, ",{v:.6}");
        }
    }
    out.push('\n');
}

/// The message for a row whose torques do not match the joints (`None` when they do).
fn torque_mismatch(r: &TickRow, joints: usize) -> Option<String> {
    (r.tau.len() != joints).then(|| {
        format!(
            "a row at t = {} s has {} torques for {} actuated joints",
            r.t,
            r.tau.len(),
            joints
        )
    })
}

/// Writes the rows as CSV (one line per tick, [`csv_header`] of the actuated `joints` first). Every row must
/// have one torque per joint.
///
/// # Errors
/// [`RunError::Output`] when the file cannot be written or a row's torques do not match `joints`.
pub fn write_csv<S: AsRef<str>>(
    rows: &[TickRow],
    joints: &[S],
    path: &Path,
) -> Result<(), RunError> {
    if let Some(m) = rows.iter().find_map(|r| torque_mismatch(r, joints.len())) {
        return Err(output_error(path, m));
    }
    let mut sink = CsvSink::create(path, joints, 1)?;
    for r in rows {
        sink.push(r)?;
    }
    sink.finish()
}

/// `log.csv` written as the run goes: each kept row is formatted into a reused line buffer and goes to the
/// file through a buffered writer, so that the log costs the same memory whatever the length of the run.
#[derive(Debug)]
pub struct CsvSink {
    path: PathBuf,
    out: BufWriter<File>,
    line: String,
    joints: usize,
    every: usize,
    seen: usize,
}

impl CsvSink {
    /// Creates `path` and writes the header of `joints`; every `every`-th row pushed (the first included) is
    /// written (1: every row).
    ///
    /// # Errors
    /// [`RunError::Output`] when the file cannot be created or written.
    pub fn create<S: AsRef<str>>(
        path: &Path,
        joints: &[S],
        every: usize,
    ) -> Result<Self, RunError> {
        let err = |e: std::io::Error| output_error(path, e.to_string());
        let file = File::create(path).map_err(err)?;
        let mut out = BufWriter::with_capacity(1 << 16, file);
        out.write_all(csv_header(joints).as_bytes())
            .and_then(|()| out.write_all(b"\n"))
            .map_err(err)?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            line: String::with_capacity(1024),
            joints: joints.len(),
            every: every.max(1),
            seen: 0,
        })
    }
}

fn output_error(path: &Path, message: String) -> RunError {
    RunError::Output {
        path: path.to_path_buf(),
        message,
    }
}

impl RowSink for CsvSink {
    fn push(&mut self, r: &TickRow) -> Result<(), RunError> {
        let keep = self.seen.is_multiple_of(self.every);
        self.seen += 1;
        if !keep {
            return Ok(());
        }
        if let Some(m) = torque_mismatch(r, self.joints) {
            return Err(output_error(&self.path, m));
        }
        self.line.clear();
        format_csv_row(r, &mut self.line);
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| output_error(&self.path, e.to_string()))
    }

    fn finish(&mut self) -> Result<(), RunError> {
        self.out
            .flush()
            .map_err(|e| output_error(&self.path, e.to_string()))
    }

    fn path(&self) -> &Path {
        &self.path
    }
}
