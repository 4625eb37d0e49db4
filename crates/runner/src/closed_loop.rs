//! The closed loop: the plan once, then every control period the stages of [`crate::stages`]:
//! estimate → kinematics → gait state → height command (com-mid) → foot placement and swing (wbos-low) →
//! WBOS torques → actuate → plant step (biped-sim) → record. Ends cleanly on a fall or a simulator fault.

use std::path::Path;
use std::time::Instant;

use biped_core::ContactEvents;
use biped_sim::{Plant, RapierBiped, SimSettings, World};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use planner_high::WalkPlan;
use wbos_low::{GaitStateMachine, RobotModel, SolveStatus, WbosController};

use crate::error::RunError;
use crate::plan::{RoutePlanner, make_plan};
use crate::plant_choice::{PlantKind, ScenarioPlant};
use crate::record::{Recorder, ReplanRecord, StepRecord, TickRow};
use crate::scenario::Scenario;
use crate::stages::{
    Actuator, ContactSource, Estimator, GaitShape, HeightStage, Kinematics, PushSchedule,
    SensorModel, TargetSettings, TargetStage, fall_check,
};

mod setup;
mod tracking;
mod truth;
pub use crate::stages::Stop;
pub use tracking::PlanTrace;

/// Everything the loop owns; generic over the plant (the scenario's, rapier or MuJoCo, by default).
#[derive(Debug)]
pub struct ClosedLoop<P: Plant = ScenarioPlant> {
    scenario: Scenario,
    /// The plan being followed.
    pub plan: WalkPlan,
    /// The planner, for replanning (walks with a plan only).
    pub route: Option<RoutePlanner>,
    /// Every plan followed, the first one first.
    pub plans: Vec<PlanTrace>,
    /// Every replanning attempt.
    pub replans: Vec<ReplanRecord>,
    last_replan_t: f64,
    plant: P,
    sensors: SensorModel,
    estimator: Estimator,
    /// The true CoM for the logs, when the controller's CoM is not the true one.
    true_com: Option<truth::TrueCom>,
    wbos: WbosController,
    gait: GaitStateMachine,
    height: HeightStage,
    targets: TargetStage,
    actuator: Actuator,
    pushes: PushSchedule,
    /// The contact events of the last plant step, for the next tick's gait state.
    last_events: ContactEvents,
    /// Per-tick rows, every one, when `record.keep_rows` (the default of [`ClosedLoop::new`]); empty
    /// otherwise (the rows then only stream to the recorder's files).
    pub rows: Vec<TickRow>,
    /// The record stage: running statistics, the plots' decimated copy, the streamed log files.
    pub record: Recorder,
    /// Completed steps.
    pub steps: Vec<StepRecord>,
    /// Ticks whose WBOS solve failed.
    pub controller_faults: usize,
    /// Why the run stopped early.
    pub stop: Option<Stop>,
    /// Wall time spent in `run` `[s]`.
    pub wall_time_s: f64,
}

impl ClosedLoop<ScenarioPlant> {
    /// Sets up the plan, the scenario's plant (`plant = "rapier" | "mujoco"`, [`scenario_plant`]), the
    /// model, the stages.
    ///
    /// # Errors
    /// [`RunError`] naming the level that refused its setup.
    pub fn new(s: &Scenario, scenario_path: &Path) -> Result<Self, RunError> {
        Self::with_plant(s, scenario_path, scenario_plant(s, scenario_path)?)
    }
}

/// The plant the scenario names, with its robot standing at the start pose, on flat ground with its boxes.
///
/// # Errors
/// [`RunError`] for a robot that cannot be found or built, or a plant this build does not have.
pub fn scenario_plant(s: &Scenario, scenario_path: &Path) -> Result<ScenarioPlant, RunError> {
    match s.plant {
        PlantKind::Rapier => Ok(ScenarioPlant::Rapier(rapier_plant(s, scenario_path)?)),
        #[cfg(feature = "mujoco")]
        PlantKind::Mujoco => {
            let (spec, settings, world, initial) = plant_inputs(s, scenario_path)?;
            biped_sim::MujocoBiped::new(spec, settings, &world, &initial)
                .map(ScenarioPlant::Mujoco)
                .map_err(|e| setup::error("biped-sim (MuJoCo)", e))
        }
        #[cfg(not(feature = "mujoco"))]
        PlantKind::Mujoco => Err(RunError::Setup {
            level: "biped-sim",
            message: crate::plant_choice::MUJOCO_DISABLED.into(),
        }),
    }
}

/// The rapier plant of a scenario: its robot standing at the start pose, on flat ground with its boxes.
///
/// # Errors
/// [`RunError`] for a robot that cannot be found or built.
pub fn rapier_plant(s: &Scenario, scenario_path: &Path) -> Result<RapierBiped, RunError> {
    let (spec, settings, world, initial) = plant_inputs(s, scenario_path)?;
    RapierBiped::new(spec, settings, &world, &initial).map_err(|e| setup::error("biped-sim", e))
}

/// What either plant is built from: the robot (with the scenario's model error), the settings, the world
/// (flat ground at z = 0 and the scenario's boxes) and the standing start at the scenario's start pose (the
/// plant lowers the feet onto the ground). Also what the Python bindings build their plants from.
///
/// # Errors
/// The robot cannot be loaded, or the model error names a link the robot does not have.
pub fn plant_inputs(
    s: &Scenario,
    scenario_path: &Path,
) -> Result<
    (
        biped_sim::RobotSpec,
        SimSettings,
        World,
        biped_sim::InitialState,
    ),
    RunError,
> {
    let robot = s.load_robot(scenario_path)?;
    let [x, y, yaw] = s.route.start_pose();
    // Any height: the feet are lowered onto the ground.
    let initial = robot.standing(Isometry3::from_parts(
        Translation3::new(x, y, robot.description.leg_length_m + 0.1),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    ));
    let foot_links = robot.foot_links();
    let mut spec = robot.spec;
    s.model_error.apply(&mut spec).map_err(|link| {
        RunError::Scenario(crate::error::ScenarioError::Invalid {
            path: scenario_path.to_path_buf(),
            field: format!("model_error.link_mass_scale.{link}"),
            reason: format!("the robot has no link `{link}`"),
        })
    })?;
    let settings = SimSettings {
        ground_friction: s.ground.friction,
        torsional_friction_m: s.ground.torsional_friction_m,
        foot_links,
        ..SimSettings::default()
    };
    Ok((spec, settings, world(s), initial))
}

/// The scenario's world: flat ground at z = 0 and its boxes.
fn world(s: &Scenario) -> World {
    World {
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
    }
}

impl<P: Plant> ClosedLoop<P> {
    /// Sets up the plan, the model and the stages around a plant that already holds the robot in its
    /// initial state (joints in the model's order).
    ///
    /// # Errors
    /// [`RunError`] naming the level that refused its setup.
    pub fn with_plant(s: &Scenario, scenario_path: &Path, plant: P) -> Result<Self, RunError> {
        let robot = s.load_robot(scenario_path)?;
        let (plan, route) = make_plan(s, scenario_path)?;
        let model = RobotModel::from_urdf_path(&robot.urdf_path)
            .map_err(|e| setup::error("wbos-low", e))?;
        setup::check_joint_order(&plant, &model)?;
        setup::check_push_links(&robot.spec, s, scenario_path)?;
        let ws = setup::wbos_settings(s, &robot);
        let sole_depth = setup::sole_depth(&robot)?;
        let wbos = WbosController::new(&model, ws).map_err(|e| setup::error("wbos-low", e))?;
        let w = &s.walking;
        let shape = GaitShape {
            step_time: w.step_time_s,
            half_width: 0.5 * w.step_width_m,
            z_nominal: w.com_height_m,
        };
        let height = HeightStage::new(
            crate::height::build(s, scenario_path)?,
            shape,
            sole_depth,
            s.height_controller.coupling,
        )
        .map_err(|e| setup::error("com-mid", e))?;
        let first_stance = plan.step(0).stance;
        let s0 = plant.sensed();
        let sensors = SensorModel::new(
            &s.sensing,
            s0.joint_positions.len(),
            plant.dt(),
            model.gravity(),
        );
        let contact = sensors.initial_contact(s0);
        let estimator = setup::estimator(s, &model, &wbos, &robot, s0);
        let perfect = s.sensing == crate::stages::SensingSettings::default()
            && matches!(estimator, Estimator::GroundTruth(_));
        let true_com = (!perfect).then(|| truth::TrueCom::new(&model));
        let gait = GaitStateMachine::new(s.gait, w.step_time_s, first_stance, contact)
            .map_err(|e| setup::error("wbos-low", e))?;
        let targets = TargetStage::new(
            TargetSettings {
                placement: s.placement,
                swing: s.swing,
                timing: s.gait.timing,
                foothold_integral_gain: w.foothold_integral_gain,
            },
            shape,
            sole_depth,
            first_stance,
            contact,
        );
        let efforts = Actuator::efforts(&plant).ok_or_else(|| {
            setup::error(
                "runner",
                format!(
                    "the robot has more than {} actuated joints",
                    crate::joint_values::MAX_ACTUATED
                ),
            )
        })?;
        let actuator = Actuator::new(&s.actuation, plant.dt(), efforts);
        let n = (s.duration_s / plant.dt()).ceil() as usize + 1;
        Ok(Self {
            scenario: s.clone(),
            plans: vec![PlanTrace::of(0.0, &plan)],
            plan,
            route,
            replans: Vec::new(),
            last_replan_t: f64::NEG_INFINITY,
            estimator,
            true_com,
            sensors,
            plant,
            wbos,
            gait,
            height,
            targets,
            actuator,
            pushes: PushSchedule::new(&s.pushes, &robot.description.torso_link),
            last_events: ContactEvents::NONE,
            rows: Vec::new(),
            record: Recorder::new(n, setup::step_capacity(s), true),
            steps: Vec::with_capacity(setup::step_capacity(s)),
            controller_faults: 0,
            stop: None,
            wall_time_s: 0.0,
        })
    }

    /// Streams the rows to the record stage only (its files, statistics and plot copy), without keeping
    /// them in [`ClosedLoop::rows`]: memory then stays bounded whatever the run's length. Call before the run.
    pub fn stream_only(&mut self) {
        self.record.keep_rows = false;
        self.rows = Vec::new();
    }

    /// Simulated time reached `[s]`.
    pub fn sim_time(&self) -> f64 {
        self.plant.time()
    }

    /// Step-overs of the swing foot so far (obstructions it stepped over instead of landing on them).
    pub fn step_overs(&self) -> usize {
        self.targets.step_overs()
    }

    /// Name of the height controller.
    pub fn controller_name(&self) -> &'static str {
        self.height.controller_name()
    }

    /// The estimator, to change its settings before the run (e.g. a negative control without the
    /// kinematic correction).
    pub fn estimator_mut(&mut self) -> &mut Estimator {
        &mut self.estimator
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The URDF names of the plant's actuated joints, plant order (the torque columns of the log).
    pub fn actuated_joint_names(&self) -> Vec<String> {
        self.plant
            .joint_info()
            .iter()
            .filter(|j| j.actuated)
            .map(|j| j.name.clone())
            .collect()
    }

    /// The summary of the run so far (what `summary.json` holds): outcome, metrics and expectations.
    pub fn summary(&self) -> crate::Summary {
        let reason = self.stop.as_ref().map(ToString::to_string);
        crate::summary::summarize(crate::RunFacts {
            scenario: &self.scenario,
            controller: self.controller_name(),
            fall_reason: reason.as_deref(),
            rows: &[],
            ticks: Some(&self.record.stats),
            steps: &self.steps,
            wall_time_s: self.wall_time_s,
            controller_faults: self.controller_faults,
            sim_time_s: self.sim_time(),
            replans: &self.replans,
            inflation_radius_m: self
                .route
                .as_ref()
                .filter(|r| r.has_map)
                .map(|r| r.inflated().radius()),
        })
    }

    /// One control tick and one plant step. Returns false when the run must stop.
    fn tick(&mut self) -> bool {
        let t_ctrl = Instant::now();
        let dt = self.plant.dt();
        let truth = self.plant.sensed();
        let meas = self.sensors.measure(truth, dt);
        let est = match self.estimator.update(truth, meas, dt) {
            Ok(e) => e,
            Err(e) => return self.stop_with(format!("state estimate: {e}")),
        };
        let (t, p_world_torso) = (est.t, est.p_world_torso);
        let base_est = truth::base_of_estimate(est);
        let base_true = truth::base_of_truth(truth);
        let true_com = self.true_com.as_mut().and_then(|c| c.of(truth));
        let kin = match Kinematics::prepare(&mut self.wbos, &est.q, &est.v) {
            Ok(k) => k,
            Err(e) => return self.stop_with(format!("kinematics: {e:?}")),
        };
        // The swing foot's contacts that are not landings (a toe against an unknown step's face) are hidden
        // from the walking state machine and start a step-over instead.
        let meas = self.sensors.measurements();
        let f_feet = meas.f_feet;
        let contact_events = match self.scenario.sensing.contact {
            ContactSource::Events => self.last_events,
            ContactSource::Force => meas.force_events,
        };
        let step_heading = self.plan.heading(self.gait.step_index());
        let events = self.targets.screen_contacts(
            &self.gait.phase(),
            step_heading,
            &contact_events,
            f_feet,
            &kin,
            t,
        );
        let event = self.gait.update(t, &events);
        let replanned = self.on_gait_event(event, &kin);
        let phase = self.gait.phase();
        let heading = self.plan.heading(self.gait.step_index());
        let height = self.height.update(&phase, heading, &kin, t);
        let tgt = self
            .targets
            .update(&phase, &self.plan, &height, &kin, &p_world_torso, t);
        let v = &self.estimator.estimate().v;
        let out = self
            .wbos
            .compute_prepared(v, self.gait.support(), &tgt.tasks);
        let failed = matches!(out.status.solve, SolveStatus::Failed(_));
        self.controller_faults += usize::from(failed);
        self.actuator
            .command((!failed).then_some(out.tau.as_slice()));
        let mut task_err = [0.0; 6];
        task_err.copy_from_slice(&out.task_error[..6]);
        let controller_us = t_ctrl.elapsed().as_secs_f64() * 1e6;

        let t_plant = Instant::now();
        let pushed = self.pushes.start_due(t, &mut self.plant);
        let stepped = self
            .actuator
            .apply(&mut self.plant)
            .and_then(|_| self.plant.step());
        let plant_us = t_plant.elapsed().as_secs_f64() * 1e6;

        let sensed = self.plant.sensed();
        let mut of_stages = TickRow::of_stages(&kin, &height, &tgt);
        if let Some((c, cd)) = true_com {
            (of_stages.p_world_com, of_stages.v_world_com) = (c, cd);
        }
        let row = TickRow {
            t,
            support: self.gait.support(),
            contact: self.gait.contact(),
            f_normal: [sensed.feet[0].normal_force, sensed.feet[1].normal_force],
            tau: *self.actuator.torques(),
            task_err,
            rpy_torso: base_true.rpy,
            replanned,
            controller_us,
            plant_us,
            base_true,
            base_est,
            ..of_stages
        };
        self.record.record(row, &self.steps, &mut self.rows);
        self.record.observe_plant(&row, self.plant.sensed());
        if let Err(e) = pushed {
            self.stop = Some(Stop::SimFault(format!("push: {e}")));
        }
        match stepped {
            Ok(events) => self.last_events = events.contact_events(),
            Err(e) => self.stop = Some(Stop::SimFault(e.to_string())),
        }
        if self.stop.is_none() {
            self.stop = fall_check(self.plant.sensed(), &self.scenario.fall);
        }
        self.stop.is_none()
    }

    fn stop_with(&mut self, message: String) -> bool {
        self.stop = Some(Stop::SimFault(message));
        false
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
        let n = (self.scenario.duration_s / self.plant.dt()).round() as usize;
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
