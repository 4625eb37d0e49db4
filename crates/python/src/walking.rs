//! `WalkingController`: the runner's whole closed loop (plan following, gait state, height command, foot
//! placement and swing, WBOS torques, actuation) around an [`ExternalPlant`], one tick per call, so that a
//! user's own simulator is the plant.

use biped_sim::Sensed;
use biped_sim::mujoco::{lowest_foot_point, write_mjcf};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use runner::closed_loop::ClosedLoop;

use crate::convert::{array1, vector};
use crate::errors::{run_error, runtime_error, value_error};
use crate::external_plant::ExternalPlant;
use crate::planner::PyWalkPlan;
use crate::scenario::{json_to_py, load_scenario, plant_inputs};

/// Per-foot contact forces (n_feet × 3, world axes [N]) of an optional numpy argument.
pub fn foot_forces(
    f: Option<&PyArrayLike2<'_, f64, AllowTypeChange>>,
    n_feet: usize,
) -> PyResult<Option<Vec<[f64; 3]>>> {
    let Some(f) = f else { return Ok(None) };
    let a = f.as_array();
    if a.shape() != [n_feet, 3] {
        return Err(value_error(format!(
            "foot_forces has shape {:?}, expected ({n_feet}, 3)",
            a.shape()
        )));
    }
    Ok(Some(
        a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect(),
    ))
}

/// The whole controller stack of a scenario (its plan, gait, height controller, placement and WBOS
/// settings) as one object driven from the caller's own simulation loop: call `step` once per control period
/// `dt` [s] with the simulated state; apply the returned torques for that period.
///
/// Coordinates are RobotModel's: q = [p_world_torso [m], quaternion world←torso (qx, qy, qz, qw), joints
/// [rad]], v = [torso origin velocity, TORSO axes [m/s], torso angular velocity, TORSO axes [rad/s], joints
/// [rad/s]], joints in `joint_names` order; `contacts` one flag per foot in `foot_links` order (left, right).
/// Contact events reach the gait state machine one period after the state that shows them (the runner's
/// loop reads a plant step's events on the next tick).
#[pyclass(name = "WalkingController", module = "biped_locomotion")]
#[derive(Debug)]
pub struct PyWalkingController {
    /// In a mutex only to make the class `Sync` (pyo3 requires it); every method holds `&mut self`, so it is
    /// reached with `get_mut`, never locked.
    lp: std::sync::Mutex<ClosedLoop<ExternalPlant>>,
    mjcf: String,
    foot_links: Vec<String>,
    /// MJCF geom name → foot index (−1: a body geom).
    geoms: Vec<(String, i64)>,
    settings: biped_sim::SimSettings,
    q0: Vec<f64>,
    v0: Vec<f64>,
}

impl PyWalkingController {
    fn lp(&mut self) -> &mut ClosedLoop<ExternalPlant> {
        self.lp
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

#[pymethods]
impl PyWalkingController {
    /// The controller of scenario `scenario` (name or path). Raises ValueError with the runner's message for
    /// a bad scenario, robot or settings.
    #[new]
    #[pyo3(signature = (scenario = "walk_forward"))]
    fn new(scenario: &str) -> PyResult<Self> {
        let (path, s) = load_scenario(scenario, None)?;
        let (spec, settings, world, initial) = plant_inputs(&s, &path)?;
        let mjcf = write_mjcf(&spec, &settings, &world, false).map_err(value_error)?;
        // The standing start with the feet on the ground, as the plants lower it.
        let mut iso = initial.iso_world_torso;
        let z = lowest_foot_point(&spec, &mjcf.geoms, &iso, &initial.joint_positions);
        iso.translation.vector.z += world.ground_height.unwrap_or(0.0) - z;
        let n = spec.joints.len();
        let sensed = Sensed {
            time: 0.0,
            p_world_torso: iso.translation.vector,
            q_world_torso: iso.rotation,
            v_world_torso: nalgebra::Vector3::zeros(),
            w_world_torso: nalgebra::Vector3::zeros(),
            joint_positions: initial.joint_positions.clone(),
            joint_velocities: vec![0.0; n],
            feet: vec![biped_sim::FootContact::default(); settings.foot_links.len()],
            body_contact: false,
        };
        let (q0, v0) = runner::convert::sensed_to_qv(&sensed).map_err(value_error)?;
        let plant = ExternalPlant::new(&spec, settings.dt, sensed);
        let mut lp = ClosedLoop::with_plant(&s, &path, plant).map_err(run_error)?;
        // Steps and statistics only: memory stays bounded however long the caller's loop runs.
        lp.stream_only();
        let geoms = mjcf
            .geoms
            .iter()
            .map(|g| (g.name.clone(), g.foot.map_or(-1, |f| f as i64)))
            .collect();
        Ok(Self {
            lp: std::sync::Mutex::new(lp),
            mjcf: mjcf.xml,
            foot_links: settings.foot_links.clone(),
            geoms,
            settings,
            q0: q0.as_slice().to_vec(),
            v0: v0.as_slice().to_vec(),
        })
    }

    /// One control tick at time `t` [s] in state (q, v) with foot `contacts`; optional `foot_forces`
    /// (n_feet × 3, world axes [N]) for scenarios that sense contact by force. Returns the actuated joint
    /// torques tau [N·m] (`actuated_joint_names` order), clamped to the URDF effort limits. The GIL is
    /// released during the tick.
    ///
    /// Raises ValueError for a state of the wrong shape, non-finite numbers or a time that goes back, and
    /// RuntimeError once the controller has stopped (a fall: see `stop_reason`).
    #[pyo3(signature = (t, q, v, contacts, foot_forces = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        v: PyArrayLike1<'py, f64, AllowTypeChange>,
        contacts: Vec<bool>,
        foot_forces: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n_feet = self.foot_links.len();
        let (nq, nv) = (self.q0.len(), self.v0.len());
        let lp = self.lp();
        if let Some(stop) = &lp.stop {
            return Err(runtime_error(format!("the controller has stopped: {stop}")));
        }
        let q = vector(&q, "q", Some(nq))?;
        let v = vector(&v, "v", Some(nv))?;
        let f = self::foot_forces(foot_forces.as_ref(), n_feet)?;
        lp.plant_mut()
            .set_state(t, &q, &v, &contacts, f.as_deref())
            .map_err(value_error)?;
        py.detach(|| lp.run_ticks(1));
        Ok(array1(py, lp.plant().torques()))
    }

    /// The standing start (q, v) the controller expects at t = 0: feet on the ground at the scenario's start.
    fn initial_state<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        (array1(py, &self.q0), array1(py, &self.v0))
    }

    /// Control period [s]: call `step` once per period.
    #[getter]
    fn dt(&mut self) -> f64 {
        use biped_sim::Plant;
        self.lp().plant().dt()
    }

    /// Moving joints, in q[7:] / v[6:] order.
    #[getter]
    fn joint_names(&mut self) -> Vec<String> {
        use biped_sim::Plant;
        self.lp()
            .plant()
            .joint_info()
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }

    /// Actuated joints, in the order of the returned torques.
    #[getter]
    fn actuated_joint_names(&mut self) -> Vec<String> {
        self.lp().actuated_joint_names()
    }

    /// Foot links, in the order of `contacts`.
    #[getter]
    fn foot_links(&self) -> Vec<String> {
        self.foot_links.clone()
    }

    /// The MJCF of the scenario's robot and world (biped-sim's MuJoCo export), to simulate it in MuJoCo.
    #[getter]
    fn mjcf(&self) -> String {
        self.mjcf.clone()
    }

    /// The robot's geoms in `mjcf`: name → foot index (`foot_links` order), −1 for a body geom (a fall when
    /// it touches the world).
    #[getter]
    fn robot_geoms(&self) -> std::collections::BTreeMap<String, i64> {
        self.geoms.iter().cloned().collect()
    }

    /// Summed normal force above which a foot is in contact in the built-in plants [N].
    #[getter]
    fn contact_force_threshold(&self) -> f64 {
        self.settings.contact_force_threshold
    }

    /// The passive ankles' swing spring of the built-in plants (stiffness [N·m], damping [N·m·s]): a torque
    /// −g (k h + c ḣ) on the ankle of a foot not in contact, h the height of the foot's unit x axis, g the
    /// ankle axis along x_foot × z (biped-sim's AnkleSpring).
    #[getter]
    fn ankle_spring(&self) -> (f64, f64) {
        let a = self.settings.ankle_spring;
        (a.stiffness, a.damping)
    }

    /// The plan being followed.
    #[getter]
    fn plan(&mut self) -> PyWalkPlan {
        PyWalkPlan {
            plan: self.lp().plan.clone(),
        }
    }

    /// Why the controller stopped (a fall), or None while it runs.
    #[getter]
    fn stop_reason(&mut self) -> Option<String> {
        self.lp().stop.as_ref().map(ToString::to_string)
    }

    /// Completed steps: dicts of swing ("left"/"right"), t_start [s], t_end [s], swing_time [s],
    /// p_world_touchdown (x, y) [m].
    fn steps<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.lp()
            .steps
            .iter()
            .map(|s| {
                let d = PyDict::new(py);
                d.set_item("swing", s.swing.name())?;
                d.set_item("t_start", s.t_start)?;
                d.set_item("t_end", s.t_end)?;
                d.set_item("swing_time", s.swing_time())?;
                d.set_item("p_world_touchdown", s.p_world_touchdown.to_vec())?;
                Ok(d)
            })
            .collect()
    }

    /// The run's summary so far (what summary.json would hold) as a dict.
    fn summary<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.lp().summary()).map_err(runtime_error)?;
        json_to_py(py, &v)
    }

    /// The scenario's pushes that started since the last call, for the caller to apply in its simulator:
    /// dicts of link, p_link_point (3,) [m, link frame], f_world (3,) [N], duration [s].
    fn take_pushes<'py>(&mut self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.lp()
            .plant_mut()
            .take_pushes()
            .into_iter()
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("link", p.link)?;
                d.set_item("p_link_point", p.p_link_point.as_slice().to_vec())?;
                d.set_item("f_world", p.f_world.as_slice().to_vec())?;
                d.set_item("duration", p.duration)?;
                Ok(d)
            })
            .collect()
    }
}
