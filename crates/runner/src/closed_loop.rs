//! The closed loop: the plan once, then every 1 ms: sense → stance logic from contact events → height
//! command (com-mid) from the lateral state relative to the stance CoP → foot placement and swing target →
//! WBOS torques (wbos-low) → plant step (biped-sim). Ends cleanly on a fall or a simulator fault.

use std::path::Path;
use std::time::Instant;

use biped_sim::{InitialState, Plant, RapierBiped, SimSettings, World};
use com_mid::{AnyController, HeightController, LateralState, NominalOrbit, StanceSide};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use wbos_low::controller::{Stance, WbosController, WbosSettings};
use wbos_low::tasks::{ScalarTarget, TaskTargets};
use wbos_low::{
    FootPlacementInput, FootPlacementSettings, PlannedStep, RobotModel, place_foot_on_plan,
};

use crate::error::RunError;
use crate::gait::{ANKLE_HEIGHT, Foot, GaitSettings};
use crate::plan::{RoutePlanner, StepPlan, make_plan};
use crate::record::{ReplanRecord, StepRecord, Support, TickRow};

mod tracking;
use crate::scenario::Scenario;
pub use tracking::PlanTrace;

/// Walking phase (a state machine whose transitions are contact events and the standing timer).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Double support until `until` [s], shifting the CoM over the first stance foot.
    Stand { until: f64 },
    /// Single support on `stance`; the swing started at `t0` [s] with nominal duration `duration` [s];
    /// `t_offset` is added to the step time given to com-mid (the first step starts at mid-stance).
    Single {
        stance: Foot,
        t0: f64,
        duration: f64,
        t_offset: f64,
        k: usize,
    },
}

/// Why a run ended before its duration.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The torso fell below the limit.
    TooLow(f64),
    /// The torso tilted beyond the limit [rad].
    Tilted(f64),
    /// A link other than a foot touched the world.
    BodyContact,
    /// The simulator reported a fault.
    SimFault(String),
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooLow(z) => write!(f, "torso too low (z = {z:.3} m)"),
            Self::Tilted(a) => write!(f, "torso tilted {a:.3} rad"),
            Self::BodyContact => write!(f, "a link other than a foot touched the ground"),
            Self::SimFault(m) => write!(f, "simulator fault: {m}"),
        }
    }
}

/// Everything the loop owns.
#[derive(Debug)]
pub struct ClosedLoop {
    scenario: Scenario,
    /// The plan being followed.
    pub plan: StepPlan,
    /// The planner, for replanning (walks with a plan only).
    pub route: Option<RoutePlanner>,
    /// Every plan followed, the first one first.
    pub plans: Vec<PlanTrace>,
    /// Every replanning attempt.
    pub replans: Vec<ReplanRecord>,
    last_replan_t: f64,
    placement: FootPlacementSettings,
    swing: wbos_low::SwingSettings,
    /// The integral of the touchdown errors in the heading frame (along, left) [m], added to the planned
    /// foothold the placement aims at (one for both feet: per-foot integrators let the step width drift and
    /// fell in closed loop).
    foot_bias: Vector2<f64>,
    /// Swing reference duration per unit step time (`SwingSettings::reference_duration(1)`).
    swing_stretch: f64,
    plant: RapierBiped,
    wbos: WbosController,
    height: AnyController,
    gait: GaitSettings,
    q: DVector<f64>,
    v: DVector<f64>,
    tau: [f64; 6],
    phase: Phase,
    orbit: NominalOrbit,
    swing_start: Vector3<f64>,
    land: Vector3<f64>,
    pushes_done: Vec<bool>,
    /// Per-tick rows.
    pub rows: Vec<TickRow>,
    /// Completed steps.
    pub steps: Vec<StepRecord>,
    /// Ticks whose WBOS solve failed.
    pub controller_faults: usize,
    /// Why the run stopped early.
    pub stop: Option<Stop>,
    /// Wall time spent in `run` [s].
    pub wall_time_s: f64,
}

fn setup(level: &'static str, e: impl std::fmt::Display) -> RunError {
    RunError::Setup {
        level,
        message: e.to_string(),
    }
}

impl ClosedLoop {
    /// Sets up the plan, the plant, the model, the controllers.
    pub fn new(s: &Scenario, scenario_path: &Path) -> Result<Self, RunError> {
        let robot = s.resolve(scenario_path, "robot", &s.robot)?;
        let (plan, route) = make_plan(s, scenario_path)?;
        let model = RobotModel::from_urdf_path(&robot).map_err(|e| setup("wbos-low", e))?;
        let [x, y, yaw] = s.route.start_pose();
        let mut initial = InitialState::biped_standing();
        initial.iso_world_torso = Isometry3::from_parts(
            Translation3::new(x, y, 0.8),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        );
        let world = World {
            ground_height: Some(0.0),
            obstacles: s
                .obstacles
                .iter()
                .map(|o| biped_sim::BoxObstacle {
                    iso_world_box: Isometry3::from_parts(
                        Translation3::new(o.position_m[0], o.position_m[1], 0.5 * o.size_m[2]),
                        UnitQuaternion::from_euler_angles(0.0, 0.0, o.yaw_rad),
                    ),
                    size: Vector3::from(o.size_m),
                })
                .collect(),
        };
        let plant = RapierBiped::from_urdf_path(&robot, SimSettings::default(), &world, &initial)
            .map_err(|e| setup("biped-sim", e))?;
        let plant_names: Vec<&str> = plant.joint_info().iter().map(|j| j.name.as_str()).collect();
        let model_names: Vec<&str> = model.joint_names().iter().map(String::as_str).collect();
        if plant_names != model_names {
            return Err(setup(
                "runner",
                format!("joint order differs: plant {plant_names:?}, model {model_names:?}"),
            ));
        }
        let g = &s.gains;
        let mut ws = WbosSettings::default();
        ws.gains.com_height = wbos_low::tasks::Pd::new(g.com_kp, g.com_kd);
        ws.gains.torso_pitch = wbos_low::tasks::Pd::new(g.torso_kp, g.torso_kd);
        ws.gains.torso_roll = wbos_low::tasks::Pd::new(g.torso_kp, g.torso_kd);
        ws.gains.swing_foot = wbos_low::tasks::Pd::new(g.swing_kp, g.swing_kd);
        let wbos = WbosController::new(&model, ws).map_err(|e| setup("wbos-low", e))?;
        let height = crate::height::build(s, scenario_path)?;
        for n in ["left_foot", "right_foot"] {
            if model.link_id(n).is_none() {
                return Err(setup("wbos-low", format!("no link {n}")));
            }
        }
        let w = &s.walking;
        let gait = GaitSettings {
            step_time: w.step_time_s,
            half_width: 0.5 * w.step_width_m,
            swing_height: w.swing_height_m,
            touchdown_depth: w.touchdown_depth_m,
            com_height: w.com_height_m,
            gravity: 9.81,
            min_swing_fraction: w.min_swing_fraction,
            freeze_fraction: 0.85,
        };
        let orbit = NominalOrbit::periodic(
            gait.gravity,
            gait.com_height,
            gait.step_time,
            gait.half_width,
            StanceSide::Left,
        )
        .map_err(|e| setup("com-mid", e))?;
        let placement = FootPlacementSettings {
            // The limits of Eq. (45)'s Ω: reach l, no leg crossing (8 cm between the feet), the step box.
            reach: w.reach_m,
            min_width: 0.08,
            max_width: w.max_width_m,
            max_step_length: w.max_step_m,
            position_decay: w.position_decay,
            gravity: gait.gravity,
            ..FootPlacementSettings::default()
        };
        placement.validate().map_err(|e| setup("wbos-low", e))?;
        let swing = gait.swing();
        swing.validate().map_err(|e| setup("wbos-low", e))?;
        let n = (s.duration_s / 1e-3).ceil() as usize + 1;
        Ok(Self {
            scenario: s.clone(),
            plans: vec![PlanTrace::of(0.0, &plan)],
            plan,
            route,
            replans: Vec::new(),
            last_replan_t: f64::NEG_INFINITY,
            placement,
            swing,
            swing_stretch: swing.reference_duration(1.0),
            foot_bias: Vector2::zeros(),
            q: DVector::zeros(model.nq()),
            v: DVector::zeros(model.nv()),
            plant,
            wbos,
            height,
            gait,
            tau: [0.0; 6],
            phase: Phase::Stand { until: w.stand_s },
            orbit,
            swing_start: Vector3::zeros(),
            land: Vector3::zeros(),
            pushes_done: vec![false; s.pushes.len()],
            rows: Vec::with_capacity(n),
            steps: Vec::new(),
            controller_faults: 0,
            stop: None,
            wall_time_s: 0.0,
        })
    }

    /// Simulated time reached [s].
    pub fn sim_time(&self) -> f64 {
        self.plant.time()
    }

    /// Name of the height controller.
    pub fn controller_name(&self) -> &'static str {
        self.height.name()
    }

    /// Sensed state → wbos-low's (q, v), through [`crate::convert`] (no allocation).
    fn sense_into_q_v(&mut self) -> Result<(), crate::convert::ConvertError> {
        crate::convert::sensed_to_qv_into(self.plant.sensed(), &mut self.q, &mut self.v)
    }

    /// Checks the fall criteria on the sensed state.
    fn fall_check(&self) -> Option<Stop> {
        let s = self.plant.sensed();
        let lim = &self.scenario.fall;
        let z = s.p_world_torso.z;
        if !z.is_finite() || z < lim.min_torso_height_m {
            return Some(Stop::TooLow(z));
        }
        let up = s.q_world_torso * Vector3::z();
        let tilt = up.z.clamp(-1.0, 1.0).acos();
        if tilt > lim.max_tilt_rad {
            return Some(Stop::Tilted(tilt));
        }
        if s.body_contact {
            return Some(Stop::BodyContact);
        }
        None
    }

    fn start_step(
        &mut self,
        stance: Foot,
        t: f64,
        duration: f64,
        t_offset: f64,
        k: usize,
        p_feet: &[Vector3<f64>; 2],
    ) {
        self.phase = Phase::Single {
            stance,
            t0: t,
            duration,
            t_offset,
            k,
        };
        let side = if stance == Foot::Left {
            StanceSide::Left
        } else {
            StanceSide::Right
        };
        if let Ok(o) = NominalOrbit::periodic(
            self.gait.gravity,
            self.gait.com_height,
            self.gait.step_time,
            self.gait.half_width,
            side,
        ) {
            self.orbit = o;
        }
        self.height.start_step(&self.orbit);
        self.swing_start = p_feet[stance.other().index()];
        self.land = self.swing_start;
    }

    /// One control tick and one plant step. Returns false when the run must stop.
    fn tick(&mut self) -> bool {
        let t_ctrl = Instant::now();
        if let Err(e) = self.sense_into_q_v() {
            self.stop = Some(Stop::SimFault(format!("state conversion: {e}")));
            return false;
        }
        let t = self.plant.time();
        // Kinematics of the sensed state, computed once: the WBOS's first half (compute_all_terms) gives the
        // CoM, its Jacobian (ċ = J v) and the feet, which the targets need; compute_prepared finishes the tick.
        let (c, c_dot) = match self.wbos.prepare(&self.q, &self.v) {
            Ok(d) => {
                let j = d.com_jacobian();
                let mut cd = Vector3::zeros();
                for r in 0..3 {
                    cd[r] = (0..self.v.len()).map(|k| j[(r, k)] * self.v[k]).sum();
                }
                (d.com(), cd)
            }
            Err(e) => {
                self.stop = Some(Stop::SimFault(format!("kinematics: {e:?}")));
                return false;
            }
        };
        let p_feet = [
            self.wbos.foot_position(true),
            self.wbos.foot_position(false),
        ];
        let contact = [
            self.plant.sensed().feet[0].in_contact,
            self.plant.sensed().feet[1].in_contact,
        ];
        let p_torso = self.plant.sensed().p_world_torso;
        let (roll, pitch, yaw) = self.plant.sensed().q_world_torso.euler_angles();

        // Phase transitions (contact events, standing timer).
        let mut replanned = false;
        match self.phase {
            Phase::Stand { until } if t >= until => {
                let half = 0.5 * self.gait.step_time;
                self.start_step(Foot::Left, t, half, half, 0, &p_feet);
            }
            Phase::Single {
                stance,
                t0,
                duration,
                k,
                ..
            } => {
                let swing = stance.other();
                if contact[swing.index()] && t - t0 > self.gait.min_swing_fraction * duration {
                    let planned = self
                        .plan
                        .footholds
                        .get(k + 1)
                        .copied()
                        .unwrap_or([f64::NAN; 2]);
                    let td = [p_feet[swing.index()].x, p_feet[swing.index()].y];
                    let (in_free_space, clearance_m) = match &self.route {
                        Some(r) if r.has_map => (
                            Some(r.inflated().is_free_world(td)),
                            Some(r.inflated().clearance_world(td)),
                        ),
                        _ => (None, None),
                    };
                    if planned.iter().all(|v| v.is_finite()) {
                        self.learn_foot_bias(k, td, planned);
                    }
                    self.steps.push(StepRecord {
                        swing: if swing == Foot::Left {
                            Support::Left
                        } else {
                            Support::Right
                        },
                        t_start: t0,
                        t_end: t,
                        p_world_touchdown: td,
                        p_world_target: [self.land.x, self.land.y],
                        p_world_planned: planned,
                        in_free_space,
                        clearance_m,
                    });
                    self.start_step(swing, t, self.gait.step_time, 0.0, k + 1, &p_feet);
                    replanned = self.maybe_replan(t, swing, k + 1, &p_feet, &c, &c_dot);
                }
            }
            Phase::Stand { .. } => {}
        }

        // Targets.
        let mut targets = TaskTargets {
            torso_pitch: ScalarTarget::hold(0.0),
            torso_roll: ScalarTarget::hold(0.0),
            ..TaskTargets::default()
        };
        let z_n = self.gait.com_height;
        let mut row = TickRow {
            t,
            ..TickRow::default()
        };
        let stance_mode;
        match self.phase {
            Phase::Stand { until } => {
                stance_mode = Stance::Double;
                let ground = 0.5 * (p_feet[0].z + p_feet[1].z) - ANKLE_HEIGHT;
                targets.com_height = ScalarTarget::hold(ground + z_n);
                targets.torso_yaw = ScalarTarget::hold(self.plan.start_heading);
                row.heading_plan = self.plan.start_heading;
                // Shift the CoM toward the first stance (left) foot to the mid-stance point of the periodic
                // orbit, d / cosh(ωT/2) from the foot, with a smooth (min-jerk) ramp.
                let h = self.plan.start_heading;
                let (ch, sh) = (h.cos(), h.sin());
                let lat = |p: &Vector3<f64>| -sh * p.x + ch * p.y;
                let mid = 0.5 * (lat(&p_feet[0]) + lat(&p_feet[1]));
                let w = self.gait.omega();
                let goal =
                    lat(&p_feet[0]) - self.gait.half_width / (0.5 * w * self.gait.step_time).cosh();
                let phi = (t / until.max(1e-3)).clamp(0.0, 1.0);
                let s = phi * phi * phi * (10.0 - 15.0 * phi + 6.0 * phi * phi);
                targets.com_lateral = ScalarTarget::hold(mid + (goal - mid) * s);
                row.z_des = ground + z_n;
                row.p_world_cop = [
                    0.5 * (p_feet[0].x + p_feet[1].x),
                    0.5 * (p_feet[0].y + p_feet[1].y),
                ];
            }
            Phase::Single {
                stance,
                t0,
                duration,
                t_offset,
                k,
            } => {
                stance_mode = if stance == Foot::Left {
                    Stance::Left
                } else {
                    Stance::Right
                };
                let swing = stance.other();
                let ps = p_feet[stance.index()];
                let cop_z = ps.z - ANKLE_HEIGHT;
                let heading = self.plan.heading(k);
                row.heading_plan = heading;
                let (ch, sh) = (heading.cos(), heading.sin());
                // Lateral state relative to the stance CoP, heading frame.
                let y_rel = -sh * (c.x - ps.x) + ch * (c.y - ps.y);
                let ydot = -sh * c_dot.x + ch * c_dot.y;
                let t_in = t - t0;
                let cmd = self.height.update(
                    LateralState::new(y_rel, ydot),
                    &self.orbit,
                    t_in + t_offset,
                );
                targets.com_height = ScalarTarget {
                    pos: cop_z + cmd.z,
                    vel: cmd.zdot,
                    acc: cmd.zddot,
                };
                let d = self.height.diagnostics();
                row.z_des = cop_z + cmd.z;
                row.lambda = cmd.lambda;
                row.zddot_des = cmd.zddot;
                row.s = d.s;
                row.v_lyap = d.v;
                row.eta = d.eta;
                row.height_limited = !d.status.is_nominal();
                row.y_rel = y_rel;
                row.p_world_cop = [ps.x, ps.y];
                if t_in < self.gait.freeze_fraction * duration {
                    // The learned offset of this foot's touchdowns, heading frame → world.
                    let bias = self.foot_bias;
                    let (fwd, left) = (Vector2::new(ch, sh), Vector2::new(-sh, ch));
                    let f = self
                        .plan
                        .footholds
                        .get(k + 1)
                        .or(self.plan.footholds.last())
                        .copied()
                        .unwrap_or([ps.x, ps.y]);
                    let xi = self
                        .plan
                        .xi_end
                        .get(k)
                        .or(self.plan.xi_end.last())
                        .copied()
                        .unwrap_or(f);
                    let p = place_foot_on_plan(
                        &self.placement,
                        &FootPlacementInput {
                            p_stance: Vector3::new(ps.x, ps.y, cop_z),
                            com: c,
                            com_vel: c_dot,
                            p_torso,
                            heading,
                            swing_side: if swing == Foot::Left {
                                wbos_low::Side::Left
                            } else {
                                wbos_low::Side::Right
                            },
                            t_remaining: duration - t_in,
                            step_time: self.gait.step_time,
                            step_length: self.plan.step_length(k + 1),
                            half_width: self.gait.half_width,
                            landing_z: cop_z + ANKLE_HEIGHT,
                        },
                        &PlannedStep {
                            p_world_foothold: Vector2::new(f[0], f[1])
                                + fwd * bias.x
                                + left * bias.y,
                            xi_end_nominal: Vector2::new(xi[0], xi[1]),
                        },
                    );
                    self.land = Vector3::new(p.target.x, p.target.y, cop_z);
                }
                let sw = wbos_low::swing_target(
                    &self.swing,
                    &self.swing_start,
                    &Vector3::new(self.land.x, self.land.y, self.land.z + ANKLE_HEIGHT),
                    t_in,
                    duration * self.swing_stretch,
                );
                targets.swing_foot = sw;
                row.p_world_swing_target = [sw.pos.x, sw.pos.y, sw.pos.z];
            }
        }
        let out = self.wbos.compute_prepared(&self.v, stance_mode, &targets);
        if matches!(
            out.status.solve,
            wbos_low::projection::SolveStatus::Failed(_)
        ) {
            self.controller_faults += 1;
        } else {
            for (i, tq) in out.tau.iter().take(6).enumerate() {
                self.tau[i] = *tq;
            }
        }
        row.task_err = out.task_error;
        let controller_us = t_ctrl.elapsed().as_secs_f64() * 1e6;

        // Pushes that start now.
        let t_plant = Instant::now();
        for (i, p) in self.scenario.pushes.iter().enumerate() {
            if !self.pushes_done[i] && t + 1e-9 >= p.t_s {
                self.pushes_done[i] = true;
                let push = biped_sim::Push {
                    link: p.link.clone(),
                    p_link_point: Vector3::from(p.point_m),
                    f_world: Vector3::from(p.force_n),
                    duration: p.duration_s,
                };
                if let Err(e) = self.plant.push(&push) {
                    self.stop = Some(Stop::SimFault(format!("push: {e}")));
                }
            }
        }
        let stepped = self
            .plant
            .set_torques(&self.tau)
            .and_then(|_| self.plant.step());
        let plant_us = t_plant.elapsed().as_secs_f64() * 1e6;

        let sensed = self.plant.sensed();
        row.p_world_com = [c.x, c.y, c.z];
        row.v_world_com = [c_dot.x, c_dot.y, c_dot.z];
        row.support = match stance_mode {
            Stance::Double => Support::Double,
            Stance::Left => Support::Left,
            Stance::Right => Support::Right,
        };
        row.contact = contact;
        row.f_normal = [sensed.feet[0].normal_force, sensed.feet[1].normal_force];
        row.tau = self.tau;
        row.rpy_torso = [roll, pitch, yaw];
        row.replanned = replanned;
        row.controller_us = controller_us;
        row.plant_us = plant_us;
        self.rows.push(row);
        if let Err(e) = stepped {
            self.stop = Some(Stop::SimFault(e.to_string()));
        }
        if self.stop.is_none() {
            self.stop = self.fall_check();
        }
        self.stop.is_none()
    }

    /// Runs at most `n` ticks (stops early on a fall); returns whether the run can go on.
    pub fn run_ticks(&mut self, n: usize) -> bool {
        for _ in 0..n {
            if self.stop.is_some() || !self.tick() {
                return false;
            }
        }
        true
    }

    /// Runs until the scenario's duration or a fall; `progress` gets the simulated time every 0.1 s.
    pub fn run(&mut self, progress: &mut dyn FnMut(f64)) {
        let start = Instant::now();
        let n = (self.scenario.duration_s / 1e-3).round() as usize;
        for k in 0..n {
            if !self.tick() {
                break;
            }
            if k % 100 == 0 {
                progress(self.plant.time());
            }
        }
        progress(self.plant.time());
        self.wall_time_s = start.elapsed().as_secs_f64();
    }
}
