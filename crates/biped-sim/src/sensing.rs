//! What the plant reports: [`Sensed`] state, [`StepEvents`], static [`JointInfo`].
//!
//! The sensed state is ground truth for now. [`measure`] is the one place where sensor noise and
//! latency would be added.

use nalgebra::{UnitQuaternion, Vector3};

/// A set of indices (actuated joints or feet) as a 64-bit mask; allocation-free and `Copy`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IndexMask(pub u64);

impl IndexMask {
    /// Is index `i` in the set?
    pub fn contains(self, i: usize) -> bool {
        i < 64 && self.0 & (1u64 << i) != 0
    }
    /// Adds index `i` (< 64).
    pub fn insert(&mut self, i: usize) {
        debug_assert!(i < 64);
        self.0 |= 1u64 << i;
    }
    /// Is the set empty?
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// The indices in the set, ascending.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..64).filter(move |&i| self.contains(i))
    }
}

/// Events of one step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepEvents {
    /// Feet (indices into [`Sensed::feet`]) that made contact during this step.
    pub touchdown: IndexMask,
    /// Feet that lost contact during this step.
    pub liftoff: IndexMask,
    /// Actuated joints (indices into the torque vector) whose commanded torque was clamped to the
    /// URDF effort limit for this step.
    pub clamped: IndexMask,
}

impl IndexMask {
    /// The feet in contact.
    pub fn in_contact(feet: &[FootContact]) -> Self {
        let mut m = Self::default();
        for (f, c) in feet.iter().enumerate() {
            if c.in_contact {
                m.insert(f);
            }
        }
        m
    }
}

impl StepEvents {
    /// The events of one step of either plant: the feet whose contact began or ended against
    /// `was_in_contact` (the feet in contact before the step), and the joints clamped during it.
    pub fn of_step(was_in_contact: IndexMask, feet: &[FootContact], clamped: IndexMask) -> Self {
        let mut events = Self {
            clamped,
            ..Default::default()
        };
        for (f, c) in feet.iter().enumerate() {
            match (was_in_contact.contains(f), c.in_contact) {
                (false, true) => events.touchdown.insert(f),
                (true, false) => events.liftoff.insert(f),
                _ => {}
            }
        }
        events
    }

    /// The touchdowns and lift-offs of a biped's feet in the workspace's vocabulary: foot 0 of
    /// [`crate::SimSettings::foot_links`] is the left foot, foot 1 the right one (the default order).
    pub fn contact_events(&self) -> biped_core::ContactEvents {
        biped_core::ContactEvents {
            touchdown: [self.touchdown.contains(0), self.touchdown.contains(1)],
            liftoff: [self.liftoff.contains(0), self.liftoff.contains(1)],
        }
    }
}

/// Contact of one foot with the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootContact {
    /// Summed normal force above [`crate::SimSettings::contact_force_threshold`].
    pub in_contact: bool,
    /// Total contact force on the foot (normal + friction), world axes `[N]`: contact impulses of
    /// the step divided by dt.
    pub f_world: Vector3<f64>,
    /// Summed normal force `[N]` (≥ 0).
    pub normal_force: f64,
}

impl Default for FootContact {
    fn default() -> Self {
        Self {
            in_contact: false,
            f_world: Vector3::zeros(),
            normal_force: 0.0,
        }
    }
}

/// The sensed state of the robot, in the world frame (x forward, y left, z up).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensed {
    /// Simulated time `[s]`.
    pub time: f64,
    /// Position of the torso frame origin (middle of the hip line) `[m]`.
    pub p_world_torso: Vector3<f64>,
    /// Orientation world ← torso.
    pub q_world_torso: UnitQuaternion<f64>,
    /// Linear velocity of the torso frame ORIGIN (not of its centre of mass), world axes `[m/s]`.
    pub v_world_torso: Vector3<f64>,
    /// Angular velocity of the torso, world axes `[rad/s]`.
    pub w_world_torso: Vector3<f64>,
    /// Positions of all moving joints in the plant's joint order (depth-first pre-order of the
    /// URDF tree) `[rad]`.
    pub joint_positions: Vec<f64>,
    /// Velocities of all moving joints, same order `[rad/s]`.
    pub joint_velocities: Vec<f64>,
    /// Per foot, in the order of [`crate::SimSettings::foot_links`].
    pub feet: Vec<FootContact>,
    /// Some link other than a foot touches the world (a fall).
    pub body_contact: bool,
}

impl Sensed {
    pub(crate) fn zeroed(n_joints: usize, n_feet: usize) -> Self {
        Self {
            time: 0.0,
            p_world_torso: Vector3::zeros(),
            q_world_torso: UnitQuaternion::identity(),
            v_world_torso: Vector3::zeros(),
            w_world_torso: Vector3::zeros(),
            joint_positions: vec![0.0; n_joints],
            joint_velocities: vec![0.0; n_joints],
            feet: vec![FootContact::default(); n_feet],
            body_contact: false,
        }
    }
}

/// Static description of a moving joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointInfo {
    /// URDF name.
    pub name: String,
    /// Driven by an actuator (URDF effort > 0).
    pub actuated: bool,
    /// Torque limit `[N·m]`.
    pub effort: f64,
    /// Position limits `[rad]`, `None` for a continuous joint.
    pub limits: Option<(f64, f64)>,
}

/// Turns the ground-truth state into the sensed state. Identity today; sensor noise and latency
/// belong here (the plant calls it once per step, into a preallocated buffer).
pub(crate) fn measure(truth: &Sensed, out: &mut Sensed) {
    // Field by field into the existing buffers (the derived `clone_from` would allocate new
    // vectors every step).
    out.time = truth.time;
    out.p_world_torso = truth.p_world_torso;
    out.q_world_torso = truth.q_world_torso;
    out.v_world_torso = truth.v_world_torso;
    out.w_world_torso = truth.w_world_torso;
    out.joint_positions.clone_from(&truth.joint_positions);
    out.joint_velocities.clone_from(&truth.joint_velocities);
    out.feet.clone_from(&truth.feet);
    out.body_contact = truth.body_contact;
}
