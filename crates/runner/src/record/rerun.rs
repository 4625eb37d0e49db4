//! `run.rrd` (feature `rerun`): the run as a rerun recording, written with the `rerun` SDK as the run goes,
//! on the timeline [`TIMELINE`] in simulated seconds. Every `every`-th tick (default [`RERUN_RATE_HZ`]) it
//! logs the links' world poses (their URDF visuals are logged once, static), the CoM and capture point, the
//! contact forces as arrows and the scalar plots (joint torques, CoM height and its command). At the end of
//! the run it adds each plan at the time it was made (path and footholds), each touchdown at its time, the
//! map as an image with the plans drawn on it. Pushes are logged as events when the recording is created.
//! Entity paths are the `*_PATH` constants and [`link_path`]; docs/rerun.md says how to open the file.

use std::path::{Path, PathBuf};

use biped_sim::Sensed;
use nalgebra::Isometry3;
use rerun::RecordingStream;

use super::TickRow;
use super::rerun_robot::{RobotVisuals, VisualShape};
use crate::closed_loop::PlanTrace;
use crate::error::RunError;
use crate::map_plot::MapRaster;
use crate::record::StepRecord;

/// The recording's file name in the run's folder.
pub const RRD_FILE: &str = "run.rrd";
/// The timeline: simulated time `[s]` (a rerun duration timeline).
pub const TIMELINE: &str = "sim_time";
/// Default rate of the sampled signals `[Hz]`: 50 Hz shows a 0.33 s step in ~16 frames and keeps the
/// recording of an 80 s walk small.
pub const RERUN_RATE_HZ: f64 = 50.0;
/// Length of a contact-force arrow per newton `[m/N]`: the robot's weight (≈ 300 N) is drawn 0.3 m long.
pub const FORCE_ARROW_M_PER_N: f64 = 0.001;

/// The world (3D view), z up.
pub const WORLD_PATH: &str = "world";
/// The links: `world/robot/<link>` ([`link_path`]).
pub const ROBOT_PATH: &str = "world/robot";
/// The true CoM (Points3D) `[m]`.
pub const COM_PATH: &str = "world/com";
/// The capture point on the ground (Points3D) `[m]`.
pub const CAPTURE_POINT_PATH: &str = "world/capture_point";
/// The contact forces: `world/contact/left`, `world/contact/right` (Arrows3D from the foot).
pub const CONTACT_PATH: &str = "world/contact";
/// The planned path (LineStrips3D on the ground), each plan at the time it was made.
pub const PLAN_PATH: &str = "world/plan/path";
/// The planned footholds (Points3D), each plan at the time it was made.
pub const PLANNED_FOOTHOLDS_PATH: &str = "world/plan/footholds";
/// The walked footholds (Points3D): all touchdowns so far, at each touchdown.
pub const TOUCHDOWNS_PATH: &str = "world/touchdowns";
/// The scenario's boxes (Boxes3D, static).
pub const OBSTACLES_PATH: &str = "world/obstacles";
/// The events (TextLog): pushes, the fall.
pub const EVENTS_PATH: &str = "events";
/// The map (2D view): `map/image`, `map/plan`, `map/footholds`, `map/touchdowns`, in map pixels.
pub const MAP_PATH: &str = "map";
/// The joint torques: `plots/tau/<joint>` (Scalars) [N·m].
pub const TAU_PATH: &str = "plots/tau";
/// The CoM height `plots/com_height/z` and its command `plots/com_height/z_des` (Scalars) `[m]`.
pub const COM_HEIGHT_PATH: &str = "plots/com_height";

/// The entity path of a link's pose.
pub fn link_path(link: &str) -> String {
    format!("{ROBOT_PATH}/{link}")
}

/// A push as the recording shows it (from the scenario's `[[pushes]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct PushEvent {
    /// Start time `[s]`.
    pub t_s: f64,
    /// Duration `[s]`.
    pub duration_s: f64,
    /// Force, world frame `[N]`.
    pub force_n: [f64; 3],
    /// The pushed link (the torso when `None`).
    pub link: Option<String>,
}

/// What the recording adds at the end of the run.
#[derive(Debug, Clone, Copy)]
pub struct RunEnd<'a> {
    /// Every plan followed, the first one first.
    pub plans: &'a [PlanTrace],
    /// Completed steps.
    pub steps: &'a [StepRecord],
    /// The planner's map around the walk, when the run had one.
    pub map: Option<&'a MapRaster>,
    /// Why the run stopped early (a fall or a fault), with the time `[s]`.
    pub stop: Option<(f64, &'a str)>,
}

/// The streaming rerun recording.
pub struct RerunRecording {
    rec: RecordingStream,
    path: PathBuf,
    robot: RobotVisuals,
    /// Indices of the feet in the robot's links (left, right), in the sensed feet's order.
    feet: Vec<Option<usize>>,
    joints: Vec<String>,
    every: usize,
    seen: usize,
    samples: usize,
}

impl std::fmt::Debug for RerunRecording {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RerunRecording")
            .field("path", &self.path)
            .field("every", &self.every)
            .field("samples", &self.samples)
            .finish_non_exhaustive()
    }
}

fn output_error(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Output {
        path: path.to_path_buf(),
        message: format!("rerun: {e}"),
    }
}

fn f32x3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// The transform of a pose: translation `[m]` and unit quaternion.
fn transform(iso: &Isometry3<f64>) -> rerun::Transform3D {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    rerun::Transform3D::from_translation([t.x as f32, t.y as f32, t.z as f32]).with_quaternion(
        rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
    )
}

/// The instantaneous capture point on the ground `[m]`: ξ = c + ċ/ω with ω = √λ, λ the pendulum constant
/// of Eq. (13) as commanded (ÿ = λ (y − y_CoP)); g / z when λ is not positive.
pub fn capture_point(r: &TickRow) -> [f64; 3] {
    let [x, y, z] = r.p_world_com;
    let lambda = if r.lambda.is_finite() && r.lambda > 0.0 {
        r.lambda
    } else {
        biped_core::GRAVITY / z.max(1e-3)
    };
    let omega = lambda.sqrt();
    [
        x + r.v_world_com[0] / omega,
        y + r.v_world_com[1] / omega,
        0.0,
    ]
}

impl RerunRecording {
    /// Creates `path` for a run of `robot` (its visuals, its foot links in the sensed feet's order and its
    /// actuated `joints` in plant order), keeping every `every`-th tick (the first included); logs the static
    /// scene (coordinates, the visuals, the boxes given as (centre `[m]`, size `[m]`, yaw `[rad]`)) and the
    /// pushes as events.
    ///
    /// # Errors
    /// [`RunError::Output`] when the file cannot be created or `every` is 0.
    pub fn create(
        path: &Path,
        robot: RobotVisuals,
        foot_links: &[String],
        joints: &[String],
        every: usize,
        obstacles: &[([f64; 3], [f64; 3], f64)],
        pushes: &[PushEvent],
    ) -> Result<Self, RunError> {
        if every == 0 {
            return Err(output_error(
                path,
                "the sample period must be at least one tick",
            ));
        }
        let rec = rerun::RecordingStreamBuilder::new("biped_locomotion")
            .save(path)
            .map_err(|e| output_error(path, e))?;
        let feet = foot_links
            .iter()
            .map(|f| robot.link_names.iter().position(|l| l == f))
            .collect();
        let me = Self {
            rec,
            path: path.to_path_buf(),
            robot,
            feet,
            joints: joints.to_vec(),
            every,
            seen: 0,
            samples: 0,
        };
        me.log_scene(obstacles, pushes)
            .map_err(|e| output_error(path, e))?;
        Ok(me)
    }

    fn log_scene(
        &self,
        obstacles: &[([f64; 3], [f64; 3], f64)],
        pushes: &[PushEvent],
    ) -> rerun::RecordingStreamResult<()> {
        let rec = &self.rec;
        rec.log_static(WORLD_PATH, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        for (link, visuals) in self.robot.link_names.iter().zip(&self.robot.visuals) {
            for (k, v) in visuals.iter().enumerate() {
                let p = format!("{}/visual_{k}", link_path(link));
                rec.log_static(p.as_str(), &transform(&v.iso_link_shape))?;
                let color = v.rgba.map_or(rerun::Color::from_rgb(150, 160, 180), |c| {
                    let u = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
                    rerun::Color::from_unmultiplied_rgba(u(c[0]), u(c[1]), u(c[2]), u(c[3]))
                });
                match v.shape {
                    VisualShape::Box(size) => rec.log_static(
                        p.as_str(),
                        &rerun::Boxes3D::from_sizes([f32x3(size)])
                            .with_colors([color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                    VisualShape::Cylinder { radius, length } => rec.log_static(
                        p.as_str(),
                        &rerun::Cylinders3D::from_lengths_and_radii(
                            [length as f32],
                            [radius as f32],
                        )
                        .with_colors([color])
                        .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                    VisualShape::Sphere(radius) => rec.log_static(
                        p.as_str(),
                        &rerun::Ellipsoids3D::from_radii([radius as f32])
                            .with_colors([color])
                            .with_fill_mode(rerun::FillMode::Solid),
                    )?,
                }
            }
        }
        if !obstacles.is_empty() {
            rec.log_static(
                OBSTACLES_PATH,
                &rerun::Boxes3D::from_centers_and_sizes(
                    obstacles.iter().map(|o| f32x3(o.0)),
                    obstacles.iter().map(|o| f32x3(o.1)),
                )
                .with_quaternions(obstacles.iter().map(|o| {
                    let h = 0.5 * o.2;
                    rerun::Quaternion::from_xyzw([0.0, 0.0, h.sin() as f32, h.cos() as f32])
                }))
                .with_colors([rerun::Color::from_rgb(120, 90, 60)])
                .with_fill_mode(rerun::FillMode::Solid),
            )?;
        }
        for p in pushes {
            rec.set_duration_secs(TIMELINE, p.t_s);
            let link = p.link.as_deref().unwrap_or("torso");
            rec.log(
                EVENTS_PATH,
                &rerun::TextLog::new(format!(
                    "push on {link}: ({:.0}, {:.0}, {:.0}) N for {:.3} s",
                    p.force_n[0], p.force_n[1], p.force_n[2], p.duration_s
                ))
                .with_level(rerun::TextLogLevel::WARN),
            )?;
        }
        Ok(())
    }

    /// Takes the next tick: its row and the plant's sensed state after it. Every `every`-th tick (the first
    /// included) logs the links' poses, CoM, capture point, contact forces and scalars at `row.t`.
    ///
    /// # Errors
    /// [`RunError::Output`] when the data cannot be logged.
    pub fn push(&mut self, row: &TickRow, sensed: &Sensed) -> Result<(), RunError> {
        let due = self.seen.is_multiple_of(self.every);
        self.seen += 1;
        if !due {
            return Ok(());
        }
        self.samples += 1;
        self.log_sample(row, sensed)
            .map_err(|e| output_error(&self.path, e))
    }

    fn log_sample(&self, r: &TickRow, sensed: &Sensed) -> rerun::RecordingStreamResult<()> {
        let rec = &self.rec;
        // The plant's state is the one after the tick's step: its own time (the next row's `t`, whose
        // `base_true` it is).
        rec.set_duration_secs(TIMELINE, sensed.time);
        let poses = self.robot.link_poses(sensed);
        for (name, pose) in self.robot.link_names.iter().zip(&poses) {
            rec.log(link_path(name).as_str(), &transform(pose))?;
        }
        for (k, side) in ["left", "right"].iter().enumerate() {
            let foot = self.feet.get(k).copied().flatten();
            let contact = sensed.feet.get(k).filter(|c| c.in_contact);
            let arrows = match (foot, contact) {
                (Some(i), Some(c)) => {
                    let o = poses[i].translation.vector;
                    rerun::Arrows3D::from_vectors([f32x3((c.f_world * FORCE_ARROW_M_PER_N).into())])
                        .with_origins([[o.x as f32, o.y as f32, o.z as f32]])
                }
                _ => rerun::Arrows3D::from_vectors(std::iter::empty::<[f32; 3]>()),
            };
            rec.log(
                format!("{CONTACT_PATH}/{side}").as_str(),
                &arrows.with_colors([rerun::Color::from_rgb(20, 160, 60)]),
            )?;
        }
        // The row's signals at the row's time.
        rec.set_duration_secs(TIMELINE, r.t);
        rec.log(
            COM_PATH,
            &rerun::Points3D::new([f32x3(r.p_world_com)])
                .with_radii([0.03])
                .with_colors([rerun::Color::from_rgb(30, 90, 220)]),
        )?;
        rec.log(
            CAPTURE_POINT_PATH,
            &rerun::Points3D::new([f32x3(capture_point(r))])
                .with_radii([0.025])
                .with_colors([rerun::Color::from_rgb(230, 120, 0)]),
        )?;
        for (name, tau) in self.joints.iter().zip(r.tau.as_slice()) {
            rec.log(
                format!("{TAU_PATH}/{name}").as_str(),
                &rerun::Scalars::single(*tau),
            )?;
        }
        rec.log(
            format!("{COM_HEIGHT_PATH}/z").as_str(),
            &rerun::Scalars::single(r.p_world_com[2]),
        )?;
        rec.log(
            format!("{COM_HEIGHT_PATH}/z_des").as_str(),
            &rerun::Scalars::single(r.z_des),
        )?;
        Ok(())
    }

    /// The number of samples logged so far (ticks with poses).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Logs the end of the run (plans, touchdowns, map, the stop) and completes the file.
    ///
    /// # Errors
    /// [`RunError::Output`] when the data cannot be logged or the file cannot be completed.
    pub fn finish(self, end: &RunEnd<'_>) -> Result<PathBuf, RunError> {
        self.log_end(end).map_err(|e| output_error(&self.path, e))?;
        self.rec
            .flush_blocking()
            .map_err(|e| output_error(&self.path, e))?;
        let Self { rec, path, .. } = self;
        drop(rec);
        Ok(path)
    }

    fn log_end(&self, end: &RunEnd<'_>) -> rerun::RecordingStreamResult<()> {
        let rec = &self.rec;
        let ground = |p: &[f64; 2]| [p[0] as f32, p[1] as f32, 0.0];
        for plan in end.plans {
            rec.set_duration_secs(TIMELINE, plan.t);
            rec.log(
                PLAN_PATH,
                &rerun::LineStrips3D::new([plan.path.iter().map(ground).collect::<Vec<_>>()])
                    .with_colors([rerun::Color::from_rgb(200, 40, 40)]),
            )?;
            rec.log(
                PLANNED_FOOTHOLDS_PATH,
                &rerun::Points3D::new(plan.footholds.iter().map(ground))
                    .with_radii([0.02])
                    .with_colors([rerun::Color::from_rgb(200, 40, 40)]),
            )?;
        }
        for (k, s) in end.steps.iter().enumerate() {
            rec.set_duration_secs(TIMELINE, s.t_end);
            rec.log(
                TOUCHDOWNS_PATH,
                &rerun::Points3D::new(end.steps[..=k].iter().map(|s| ground(&s.p_world_touchdown)))
                    .with_radii([0.02])
                    .with_colors([rerun::Color::from_rgb(20, 20, 20)]),
            )?;
        }
        if let Some(map) = end.map {
            self.log_map(map, end)?;
        }
        if let Some((t, why)) = end.stop {
            rec.set_duration_secs(TIMELINE, t);
            rec.log(
                EVENTS_PATH,
                &rerun::TextLog::new(format!("stopped: {why}"))
                    .with_level(rerun::TextLogLevel::ERROR),
            )?;
        }
        Ok(())
    }

    /// The map as an RGB image (free white, inflation grey, obstacles black; image row 0 at the top, so
    /// +y is up) with the plans and the touchdowns drawn on it in pixel coordinates.
    fn log_map(&self, map: &MapRaster, end: &RunEnd<'_>) -> rerun::RecordingStreamResult<()> {
        let rec = &self.rec;
        let (w, h) = (map.width, map.height);
        let mut rgb = Vec::with_capacity(3 * w * h);
        for row in (0..h).rev() {
            for c in 0..w {
                let v = match map.cells.get(row * w + c) {
                    Some(2) => 0,
                    Some(1) => 190,
                    _ => 255,
                };
                rgb.extend_from_slice(&[v, v, v]);
            }
        }
        let px = |p: &[f64; 2]| {
            [
                ((p[0] - map.origin[0]) / map.resolution) as f32,
                (h as f64 - (p[1] - map.origin[1]) / map.resolution) as f32,
            ]
        };
        rec.log_static(
            format!("{MAP_PATH}/image").as_str(),
            &rerun::Image::from_rgb24(rgb, [w as u32, h as u32]),
        )?;
        for plan in end.plans {
            rec.set_duration_secs(TIMELINE, plan.t);
            rec.log(
                format!("{MAP_PATH}/plan").as_str(),
                &rerun::LineStrips2D::new([plan.path.iter().map(px).collect::<Vec<_>>()])
                    .with_colors([rerun::Color::from_rgb(200, 40, 40)]),
            )?;
            rec.log(
                format!("{MAP_PATH}/footholds").as_str(),
                &rerun::Points2D::new(plan.footholds.iter().map(px))
                    .with_radii([2.0])
                    .with_colors([rerun::Color::from_rgb(200, 40, 40)]),
            )?;
        }
        for (k, s) in end.steps.iter().enumerate() {
            rec.set_duration_secs(TIMELINE, s.t_end);
            rec.log(
                format!("{MAP_PATH}/touchdowns").as_str(),
                &rerun::Points2D::new(end.steps[..=k].iter().map(|s| px(&s.p_world_touchdown)))
                    .with_radii([2.0])
                    .with_colors([rerun::Color::from_rgb(20, 20, 20)]),
            )?;
        }
        Ok(())
    }
}
