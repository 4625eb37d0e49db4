//! The kinematic-inertial estimator (`estimator = "kinematic_inertial"`): the torso's orientation from the
//! IMU ([`Attitude`]), its position and velocity from the accelerometer corrected by the leg kinematics of
//! the feet in contact ([`BaseFilter`]), in the spirit of Bloesch et al. (2013), simplified: each foot in
//! contact is held where it was when its contact began, `p_foot = p̂ + R̂ p_torso_foot`, and from then on
//! `p_foot − R̂ p_torso_foot(q_enc)` measures the torso's position. The leg's forward kinematics
//! `p_torso_foot(q_enc)` is the controller's own URDF model (wbos-low) with the torso at the origin and the
//! encoder angles. The start state is known (the run begins at the scenario's start pose, at rest). A new
//! anchor's height is fused with the last anchor's by a gated flat-ground prior (`ground_prior.rs`),
//! which keeps the vertical estimate from ratcheting up by the contact's sinking step after step.
//!
//! The controller's coordinates (wbos-low layout): `q = (p̂, R̂, q_enc)`, `v = (R̂ᵀ v̂, ω_m − b̂, q̇_enc)`.

use biped_sim::Sensed;
use nalgebra::{DVector, UnitQuaternion, Vector3};
use wbos_low::{DynamicsData, LinkId, RobotModel};

use super::attitude::{Attitude, AttitudeGains};
use super::base_filter::BaseFilter;
use super::estimate::Estimate;
use super::ground_prior::anchor_height;
use super::sense::Measurements;

/// Noise parameters and gains of the estimator (defaults in `docs/estimation.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicInertialSettings {
    /// The attitude filter's gains.
    pub attitude: AttitudeGains,
    /// Process noise σ_a of the world acceleration `[m/s²]`. Default 1: the goal's accelerometer noise
    /// (0.1 m/s²) plus the gravity a tilt error of a few milliradians leaks (g · 5 mrad ≈ 0.05 m/s²) plus
    /// the impacts the 1 kHz differencing sees at touchdown, covered generously.
    pub sigma_accel: f64,
    /// Standard deviation σ_k of the kinematic position measurement `[m]`. Default 0.005: the leg's forward
    /// kinematics under 1 mrad encoder noise (≈ 0.8 m · 1 mrad · √3 ≈ 1.4 mm) plus the foot rolling and
    /// slipping about its contact point by millimetres.
    pub sigma_kin: f64,
    /// How long a foot must have been in contact before it is held and measures `[s]`. Default 0.05: a foot
    /// lands on an edge of its sole and rolls flat over the first tens of milliseconds, lowering its ankle
    /// (the contact point) by up to a centimetre; held at the first contact, every step would lift the
    /// estimate by that much.
    pub settle_s: f64,
    /// Whether the feet in contact correct the position (false only for the negative control: the filter
    /// then integrates the accelerometer alone).
    pub kinematic_correction: bool,
    /// The flat-ground prior on a new anchor's height (`ground_prior::anchor_height`): the standard
    /// deviation σ_g `[m]` of the height difference between consecutive anchors, `None` for none (the
    /// anchors' heights then come from the kinematics alone and drift up by the contact's sinking, ≈ 0.8 cm
    /// a step — the negative control). Default 0.5 mm: the prior leaves (1 − w) = σ_g² / (σ_k² + σ_g²) ≈ 1 %
    /// of each step's sinking in the anchors (≈ 0.1 mm a step); the true ankle height at the anchoring
    /// instant scatters by ≈ 1 mm from step to step on flat ground (the contact's depth), an error that a
    /// tight σ_g does not accumulate. An assumption: the ground is level within the gate.
    pub ground_prior_sigma_m: Option<f64>,
    /// The prior's gate γ (in standard deviations of the innovation): a new anchor further than
    /// γ √(σ_p² + σ_k² + σ_g²) from the last one in height (≈ 15 mm with the defaults) is a real step up
    /// or down and keeps its kinematic height. Default 3. Steps lower than the gate are taken for level
    /// ground: their height is lost (docs/estimation.md).
    pub ground_prior_gate: f64,
    /// Time constant τ `[s]` over which a held anchor's height moves from its kinematic value to the
    /// prior's (0: at once). Default 0.1: the correction of a few millimetres then changes the vertical
    /// velocity estimate by a few cm/s instead of a spike of ≈ 0.2 m/s, and is complete (e^{−3}) within the
    /// 0.3 s of a stance.
    pub ground_prior_tau_s: f64,
}

impl Default for KinematicInertialSettings {
    fn default() -> Self {
        Self {
            attitude: AttitudeGains::default(),
            sigma_accel: 1.0,
            sigma_kin: 0.005,
            settle_s: 0.05,
            kinematic_correction: true,
            ground_prior_sigma_m: Some(5e-4),
            ground_prior_gate: 3.0,
            ground_prior_tau_s: 0.1,
        }
    }
}

/// The estimator's state.
#[derive(Debug, Clone)]
pub struct KinematicInertial {
    settings: KinematicInertialSettings,
    model: RobotModel,
    data: DynamicsData,
    /// The left and right foot links and the contact point in their frames `[m]`.
    feet: [LinkId; 2],
    contact_point: Vector3<f64>,
    /// `q` with the torso at the origin and the encoder angles (the leg kinematics' input).
    q_local: DVector<f64>,
    g_world: Vector3<f64>,
    attitude: Attitude,
    filter: BaseFilter,
    /// Where each foot in contact is held, world frame `[m]` (`None` in the air or still settling).
    anchors: [Option<Vector3<f64>>; 2],
    /// Time each foot's contact began `[s]` (`None` in the air).
    contact_since: [Option<f64>; 2],
    /// Height of the last anchor set, either foot, after the prior, world frame `[m]` (`None` before the
    /// first).
    last_anchor_z: Option<f64>,
    /// The height each held anchor relaxes to (the prior's), world frame `[m]`.
    anchor_target_z: [f64; 2],
    est: Estimate,
}

impl KinematicInertial {
    /// An estimator on `model` with the feet `feet` (left, right) and their contact point `contact_point`
    /// `[m]` (link frame), started at the true state `truth0`.
    pub fn new(
        model: &RobotModel,
        feet: [LinkId; 2],
        contact_point: Vector3<f64>,
        settings: KinematicInertialSettings,
        truth0: &Sensed,
    ) -> Self {
        let g_world = model.gravity();
        let v0_world = truth0.v_world_torso;
        let mut q_local = model.neutral_q();
        q_local.fixed_rows_mut::<3>(0).fill(0.0);
        Self {
            settings,
            data: DynamicsData::new(model),
            model: model.clone(),
            feet,
            contact_point,
            q_local,
            g_world,
            attitude: Attitude::new(settings.attitude, g_world.norm(), truth0.q_world_torso),
            filter: BaseFilter::new(truth0.p_world_torso, v0_world, 1e-3, 1e-2),
            anchors: [None; 2],
            contact_since: [None; 2],
            last_anchor_z: None,
            anchor_target_z: [0.0; 2],
            est: Estimate {
                t: truth0.time,
                q: DVector::zeros(model.nq()),
                v: DVector::zeros(model.nv()),
                p_world_torso: truth0.p_world_torso,
                rpy_torso: [0.0; 3],
                v_world_torso: v0_world,
            },
        }
    }

    /// Replaces the settings (the state is kept; the attitude filter takes the new gains).
    pub fn set_settings(&mut self, settings: KinematicInertialSettings) {
        self.settings = settings;
        self.attitude.set_gains(settings.attitude);
    }

    /// The last estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.est
    }

    /// The filter's standard deviation of the torso position per world axis `[m]`.
    pub fn position_std(&self) -> Vector3<f64> {
        self.filter.position_std()
    }

    /// The estimated gyro bias, torso axes `[rad/s]`.
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.attitude.gyro_bias
    }

    /// One tick of `dt` `[s]` with the measurements `m` (no allocation).
    ///
    /// # Errors
    /// The model's refusal of the encoder angles (wrong count, not finite).
    pub fn update(
        &mut self,
        m: &Measurements,
        dt: f64,
    ) -> Result<&Estimate, wbos_low::DynamicsError> {
        self.attitude.update(&m.gyro, &m.accel, dt);
        let r = self.attitude.q_world_torso;
        let a_world = r * m.accel + self.g_world;
        self.filter.predict(&a_world, self.settings.sigma_accel, dt);

        let n = m.joint_positions.len();
        if self.q_local.len() != 7 + n {
            return Err(wbos_low::DynamicsError::DimensionMismatch {
                what: "encoder angles (nq − 7)",
                expected: self.q_local.len().saturating_sub(7),
                got: n,
            });
        }
        self.q_local
            .rows_mut(7, n)
            .copy_from_slice(&m.joint_positions);
        wbos_low::forward_kinematics(&self.model, &mut self.data, &self.q_local)?;
        for k in 0..2 {
            if !m.contact[k] {
                self.anchors[k] = None;
                self.contact_since[k] = None;
                continue;
            }
            let since = *self.contact_since[k].get_or_insert(m.t);
            if m.t - since < self.settings.settle_s {
                continue;
            }
            let p_torso_foot = wbos_low::point_position(
                &self.model,
                &self.data,
                self.feet[k],
                &self.contact_point,
            )?;
            let lever = r * p_torso_foot;
            match self.anchors[k].as_mut() {
                None => {
                    let anchor = self.filter.position() + lever;
                    let mut z_target = anchor.z;
                    if let (Some(sigma_g), Some(z_prev)) =
                        (self.settings.ground_prior_sigma_m, self.last_anchor_z)
                    {
                        let s =
                            self.filter.position_std()[2].powi(2) + self.settings.sigma_kin.powi(2);
                        z_target = anchor_height(
                            anchor.z,
                            s,
                            z_prev,
                            sigma_g,
                            self.settings.ground_prior_gate,
                        );
                    }
                    self.last_anchor_z = Some(z_target);
                    self.anchor_target_z[k] = z_target;
                    self.anchors[k] = Some(anchor);
                }
                Some(p_foot) => {
                    // The prior's correction enters over τ, not at once (a step of millimetres in the
                    // anchor would be a spike of decimetres per second in the filter's vertical velocity).
                    let tau = self.settings.ground_prior_tau_s;
                    let gain = if tau > 0.0 {
                        -(-dt / tau).exp_m1()
                    } else {
                        1.0
                    };
                    p_foot.z += gain * (self.anchor_target_z[k] - p_foot.z);
                    if self.settings.kinematic_correction {
                        self.filter
                            .correct(&(*p_foot - lever), self.settings.sigma_kin);
                    }
                }
            }
        }
        self.write_estimate(m, &r);
        Ok(&self.est)
    }

    fn write_estimate(&mut self, m: &Measurements, r: &UnitQuaternion<f64>) {
        let e = &mut self.est;
        let n = m.joint_positions.len();
        e.t = m.t;
        e.p_world_torso = self.filter.position();
        e.v_world_torso = self.filter.velocity();
        e.q.fixed_rows_mut::<3>(0).copy_from(&e.p_world_torso);
        let quat = r.quaternion();
        e.q[3] = quat.i;
        e.q[4] = quat.j;
        e.q[5] = quat.k;
        e.q[6] = quat.w;
        e.q.rows_mut(7, n).copy_from_slice(&m.joint_positions);
        e.v.fixed_rows_mut::<3>(0)
            .copy_from(&r.inverse_transform_vector(&e.v_world_torso));
        e.v.fixed_rows_mut::<3>(3).copy_from(&self.attitude.omega);
        e.v.rows_mut(6, n).copy_from_slice(&m.joint_velocities);
        let (roll, pitch, yaw) = r.euler_angles();
        e.rpy_torso = [roll, pitch, yaw];
    }
}
