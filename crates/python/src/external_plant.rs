//! [`ExternalPlant`]: a [`Plant`] whose state the caller sets every tick (q, v, foot contacts from the user's
//! own simulator) and which only keeps the torques the controller commands. It lets the runner's unchanged
//! `ClosedLoop` be the controller of any simulator.
//!
//! Timing: the loop reads the contact events a plant step returns on the next tick. This plant learns the
//! contacts of a state when the caller sets it, so it reports them at the end of that tick: the walking
//! state machine sees a touchdown one control period (1 ms) later than with the built-in plants. The
//! contact flags themselves (and everything else in the state) are current.

use biped_sim::{FootContact, IndexMask, JointInfo, Plant, Push, RobotSpec, Sensed, StepEvents};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Why a state or a command was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExternalError(pub String);

impl std::fmt::Display for ExternalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ExternalError {}

/// The state and torques of a robot simulated elsewhere.
#[derive(Debug, Clone)]
pub struct ExternalPlant {
    sensed: Sensed,
    joint_info: Vec<JointInfo>,
    /// Moving-joint index of each actuated joint.
    actuated: Vec<usize>,
    dt: f64,
    /// The last command after clamping, one per actuated joint `[N·m]`.
    tau: Vec<f64>,
    clamped: IndexMask,
    /// The contact events of the last state set, reported by the next `step`.
    events: StepEvents,
    /// Pushes the loop started, for the caller to apply in its simulator.
    pushes: Vec<Push>,
}

impl ExternalPlant {
    /// A plant of `spec`'s joints at control period `dt` `[s]`, starting in `initial` (no foot in contact,
    /// as the built-in plants before their first step).
    pub fn new(spec: &RobotSpec, dt: f64, initial: Sensed) -> Self {
        let joint_info: Vec<JointInfo> = spec
            .joints
            .iter()
            .map(|j| JointInfo {
                name: j.name.clone(),
                actuated: j.is_actuated(),
                effort: j.effort,
                limits: j.limits,
            })
            .collect();
        let actuated: Vec<usize> = (0..joint_info.len())
            .filter(|&j| joint_info[j].actuated)
            .collect();
        let mut sensed = initial;
        sensed.feet.fill(FootContact::default());
        Self {
            tau: vec![0.0; actuated.len()],
            sensed,
            joint_info,
            actuated,
            dt,
            clamped: IndexMask::default(),
            events: StepEvents::default(),
            pushes: Vec::new(),
        }
    }

    /// Sets the state for the next tick from the model's coordinates (wbos-low convention):
    /// `q = [p_world_torso [m], quaternion world←torso (qx, qy, qz, qw), joints [rad]]`,
    /// `v = [torso origin velocity, TORSO axes [m/s], angular velocity, TORSO axes [rad/s], joints [rad/s]]`,
    /// one contact flag per foot (foot order of the robot description: left, right) and optionally each
    /// foot's contact force `f_world_feet` (world axes `[N]`; its z is the normal force).
    ///
    /// # Errors
    /// Wrong lengths, non-finite numbers, a zero quaternion, or a time that does not advance.
    pub fn set_state(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        contacts: &[bool],
        f_world_feet: Option<&[[f64; 3]]>,
    ) -> Result<(), ExternalError> {
        let n = self.joint_info.len();
        let n_feet = self.sensed.feet.len();
        let bad = |m: String| Err(ExternalError(m));
        if q.len() != 7 + n {
            return bad(format!("q has {} entries, expected {}", q.len(), 7 + n));
        }
        if v.len() != 6 + n {
            return bad(format!("v has {} entries, expected {}", v.len(), 6 + n));
        }
        if contacts.len() != n_feet {
            return bad(format!(
                "contacts has {} entries, expected {n_feet} (one per foot)",
                contacts.len()
            ));
        }
        if let Some(f) = f_world_feet
            && f.len() != n_feet
        {
            return bad(format!(
                "foot_forces has {} rows, expected {n_feet} (one per foot)",
                f.len()
            ));
        }
        if !t.is_finite() || q.iter().chain(v).any(|x| !x.is_finite()) {
            return bad("t, q or v has a non-finite entry".into());
        }
        if let Some(f) = f_world_feet
            && f.iter().flatten().any(|x| !x.is_finite())
        {
            return bad("foot_forces has a non-finite entry".into());
        }
        if t < self.sensed.time {
            return bad(format!(
                "time went back: t = {t} s after {} s",
                self.sensed.time
            ));
        }
        let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
        if quat.norm() < 1e-9 {
            return bad("q[3:7] is not a quaternion (norm 0)".into());
        }
        let r = UnitQuaternion::from_quaternion(quat);
        let was = IndexMask::in_contact(&self.sensed.feet);
        let s = &mut self.sensed;
        s.time = t;
        s.p_world_torso = Vector3::new(q[0], q[1], q[2]);
        s.q_world_torso = r;
        s.v_world_torso = r * Vector3::new(v[0], v[1], v[2]);
        s.w_world_torso = r * Vector3::new(v[3], v[4], v[5]);
        s.joint_positions.copy_from_slice(&q[7..]);
        s.joint_velocities.copy_from_slice(&v[6..]);
        for (k, foot) in s.feet.iter_mut().enumerate() {
            let f = f_world_feet.map_or(Vector3::zeros(), |f| Vector3::from(f[k]));
            *foot = FootContact {
                in_contact: contacts[k],
                f_world: f,
                normal_force: f.z.max(0.0),
            };
        }
        s.body_contact = false;
        self.events = StepEvents::of_step(was, &s.feet, IndexMask::default());
        Ok(())
    }

    /// Marks that a link other than a foot touches the world (the loop's fall check stops on it).
    pub fn set_body_contact(&mut self, touching: bool) {
        self.sensed.body_contact = touching;
    }

    /// The last torque command after clamping to the URDF effort limits, one per actuated joint `[N·m]`.
    pub fn torques(&self) -> &[f64] {
        &self.tau
    }

    /// The pushes the loop started since the last call (the caller applies them in its simulator).
    pub fn take_pushes(&mut self) -> Vec<Push> {
        std::mem::take(&mut self.pushes)
    }
}

impl Plant for ExternalPlant {
    type Error = ExternalError;

    fn sensed(&self) -> &Sensed {
        &self.sensed
    }

    fn joint_info(&self) -> &[JointInfo] {
        &self.joint_info
    }

    fn set_torques(&mut self, tau: &[f64]) -> Result<IndexMask, ExternalError> {
        if tau.len() != self.actuated.len() {
            return Err(ExternalError(format!(
                "{} torques for {} actuated joints",
                tau.len(),
                self.actuated.len()
            )));
        }
        let mut clamped = IndexMask::default();
        for (k, (&t, &j)) in tau.iter().zip(&self.actuated).enumerate() {
            let limit = self.joint_info[j].effort;
            if !t.is_finite() {
                return Err(ExternalError(format!("torque {k} is not finite")));
            }
            let c = t.clamp(-limit, limit);
            if c != t {
                clamped.insert(k);
            }
            self.tau[k] = c;
        }
        self.clamped = clamped;
        Ok(clamped)
    }

    fn step(&mut self) -> Result<StepEvents, ExternalError> {
        let mut e = std::mem::take(&mut self.events);
        e.clamped = self.clamped;
        Ok(e)
    }

    fn push(&mut self, push: &Push) -> Result<(), ExternalError> {
        self.pushes.push(push.clone());
        Ok(())
    }

    fn time(&self) -> f64 {
        self.sensed.time
    }

    fn dt(&self) -> f64 {
        self.dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plant() -> ExternalPlant {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        let spec = RobotSpec::from_urdf_path(&path).expect("robot");
        let n = spec.joints.len();
        let initial = Sensed {
            time: 0.0,
            p_world_torso: Vector3::zeros(),
            q_world_torso: UnitQuaternion::identity(),
            v_world_torso: Vector3::zeros(),
            w_world_torso: Vector3::zeros(),
            joint_positions: vec![0.0; n],
            joint_velocities: vec![0.0; n],
            feet: vec![FootContact::default(); 2],
            body_contact: false,
        };
        ExternalPlant::new(&spec, 1e-3, initial)
    }

    #[test]
    fn the_state_set_is_sensed_in_world_axes_and_contact_changes_are_events_once() {
        let mut p = plant();
        let n = p.joint_info().len();
        // Torso yawed by +90°: base-frame x velocity is world +y.
        let (s, c) = (
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        );
        let mut q = vec![0.0; 7 + n];
        q[..7].copy_from_slice(&[1.0, 2.0, 0.8, 0.0, 0.0, s, c]);
        let mut v = vec![0.0; 6 + n];
        v[0] = 0.5;
        v[5] = 0.1;
        p.set_state(0.001, &q, &v, &[true, false], None)
            .expect("good state");
        let sensed = p.sensed();
        assert!((sensed.v_world_torso - Vector3::new(0.0, 0.5, 0.0)).norm() < 1e-12);
        assert!((sensed.w_world_torso - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-12);
        let e = p.step().expect("step");
        assert!(e.touchdown.contains(0) && !e.touchdown.contains(1));
        assert!(
            p.step().expect("step").touchdown.is_empty(),
            "reported once"
        );
        p.set_state(0.002, &q, &v, &[false, false], None)
            .expect("state");
        assert!(p.step().expect("step").liftoff.contains(0));
    }

    #[test]
    fn bad_states_and_torques_are_refused_by_name() {
        let mut p = plant();
        let n = p.joint_info().len();
        let q = vec![0.0; 7 + n];
        let v = vec![0.0; 6 + n];
        let e = p
            .set_state(0.0, &q[1..], &v, &[true, true], None)
            .unwrap_err();
        assert!(e.0.contains("q has"), "{e}");
        let e = p.set_state(0.0, &q, &v, &[true], None).unwrap_err();
        assert!(e.0.contains("contacts has 1"), "{e}");
        let e = p.set_state(0.0, &q, &v, &[true, true], None).unwrap_err();
        assert!(e.0.contains("quaternion"), "{e}");
        let na = p.torques().len();
        let e = p.set_torques(&vec![0.0; na + 1]).unwrap_err();
        assert!(e.0.contains("actuated joints"), "{e}");
        let clamped = p.set_torques(&vec![1e6; na]).expect("clamps");
        assert_eq!(clamped.iter().count(), na);
        assert!(p.torques().iter().all(|&t| t < 1e6));
    }
}
