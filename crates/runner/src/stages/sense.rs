//! Sense: what the controller's sensors report of the plant's true state ([`biped_sim::Sensed`]). Joint
//! encoders (Gaussian noise, then quantisation), joint velocities (the plant's, or the encoders differenced
//! through a first-order low-pass), an IMU on the torso (gyro and accelerometer, each with white noise and a
//! constant bias), the feet's force and contact.
//!
//! The model lives in the runner rather than in biped-sim's `measure` because it is a scenario setting
//! (`[sensing]`) and must work for every [`biped_sim::Plant`] alike (rapier today, others later); the plant
//! keeps reporting ground truth, which logging and the fall check go on reading.
//!
//! Frames: the IMU sits at the torso frame's origin, axes the torso's. The gyro reads
//! `ω_m = Rᵀ ω_world + b_g + n_g`, the accelerometer the specific force `f_m = Rᵀ (a − g) + b_a + n_a`, with
//! `R` world ← torso, `g = (0, 0, −9.81) m/s²` and `a` the torso origin's acceleration, the plant's true
//! velocity differenced between ticks, `a_k = (v_k − v_{k−1}) / dt` (0 at the first tick). Every noise is
//! white, one independent sample per control tick, the standard deviation per sample.

use biped_core::{ContactEvents, Range};
use biped_sim::Sensed;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::noise::Gaussian;

/// Where the controller's foot contact comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactSource {
    /// The plant's contact state and its touchdown / lift-off events (the default).
    #[default]
    Events,
    /// The measured normal force of each foot against `contact_force_threshold_n`.
    Force,
}

/// The scenario table `[sensing]`. The defaults are perfect sensors: every measurement equals the plant's
/// state, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensingSettings {
    /// Seed of the noise and of the drawn biases. Default 1.
    pub seed: u64,
    /// Standard deviation of the joint encoders' noise `[rad]`, in [0, 0.1]. Default 0.
    pub encoder_noise_rad: f64,
    /// Encoder resolution, the angle of one count `[rad]`, in [0, 0.1]; 0 (the default) is no quantisation.
    pub encoder_resolution_rad: f64,
    /// Corner frequency of the low-pass on the differenced encoders `[Hz]`, in (0, ∞] (∞ = raw differences).
    /// Absent (the default): the joint velocities are the plant's.
    pub joint_velocity_cutoff_hz: Option<f64>,
    /// Standard deviation of the gyro's noise, per axis `[rad/s]`, in [0, 1]. Default 0.
    pub gyro_noise_rad_s: f64,
    /// Constant gyro bias, torso axes `[rad/s]`, each in [−1, 1]. Default 0.
    pub gyro_bias_rad_s: [f64; 3],
    /// Standard deviation of an extra constant gyro bias drawn per axis from the seed `[rad/s]`, in [0, 1].
    /// Default 0.
    pub gyro_bias_std_rad_s: f64,
    /// Standard deviation of the accelerometer's noise, per axis `[m/s²]`, in [0, 10]. Default 0.
    pub accel_noise_m_s2: f64,
    /// Constant accelerometer bias, torso axes `[m/s²]`, each in [−5, 5]. Default 0.
    pub accel_bias_m_s2: [f64; 3],
    /// Standard deviation of an extra constant accelerometer bias drawn per axis from the seed `[m/s²]`, in
    /// [0, 5]. Default 0.
    pub accel_bias_std_m_s2: f64,
    /// Where foot contact comes from. Default `"events"`.
    pub contact: ContactSource,
    /// Normal force above which a foot is in contact with `contact = "force"` `[N]`, in (0, 10 000].
    /// Default 30 (a tenth of the robot's weight).
    pub contact_force_threshold_n: f64,
    /// Standard deviation of the feet's force sensors' noise, per axis `[N]`, in [0, 1000]. Default 0.
    pub foot_force_noise_n: f64,
}

impl Default for SensingSettings {
    fn default() -> Self {
        Self {
            seed: 1,
            encoder_noise_rad: 0.0,
            encoder_resolution_rad: 0.0,
            joint_velocity_cutoff_hz: None,
            gyro_noise_rad_s: 0.0,
            gyro_bias_rad_s: [0.0; 3],
            gyro_bias_std_rad_s: 0.0,
            accel_noise_m_s2: 0.0,
            accel_bias_m_s2: [0.0; 3],
            accel_bias_std_m_s2: 0.0,
            contact: ContactSource::Events,
            contact_force_threshold_n: 30.0,
            foot_force_noise_n: 0.0,
        }
    }
}

impl SensingSettings {
    /// Checks the documented ranges.
    ///
    /// # Errors
    /// [`biped_core::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), biped_core::OutOfRange> {
        let small = Range::closed(0.0, 0.1);
        small.check("encoder_noise_rad", self.encoder_noise_rad)?;
        small.check("encoder_resolution_rad", self.encoder_resolution_rad)?;
        if let Some(f) = self.joint_velocity_cutoff_hz {
            Range::open_closed(0.0, f64::INFINITY).check("joint_velocity_cutoff_hz", f)?;
        }
        Range::closed(0.0, 1.0).check("gyro_noise_rad_s", self.gyro_noise_rad_s)?;
        for b in self.gyro_bias_rad_s {
            Range::closed(-1.0, 1.0).check("gyro_bias_rad_s", b)?;
        }
        Range::closed(0.0, 1.0).check("gyro_bias_std_rad_s", self.gyro_bias_std_rad_s)?;
        Range::closed(0.0, 10.0).check("accel_noise_m_s2", self.accel_noise_m_s2)?;
        for b in self.accel_bias_m_s2 {
            Range::closed(-5.0, 5.0).check("accel_bias_m_s2", b)?;
        }
        Range::closed(0.0, 5.0).check("accel_bias_std_m_s2", self.accel_bias_std_m_s2)?;
        Range::open_closed(0.0, 1e4)
            .check("contact_force_threshold_n", self.contact_force_threshold_n)?;
        Range::closed(0.0, 1e3).check("foot_force_noise_n", self.foot_force_noise_n)?;
        Ok(())
    }
}

/// What the sensors report in one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    /// Time `[s]`.
    pub t: f64,
    /// Encoder angles of every moving joint, plant order `[rad]`.
    pub joint_positions: Vec<f64>,
    /// Joint velocities, plant order `[rad/s]`.
    pub joint_velocities: Vec<f64>,
    /// Gyro: angular velocity of the torso, torso axes `[rad/s]`.
    pub gyro: Vector3<f64>,
    /// Accelerometer: specific force of the torso origin, torso axes `[m/s²]`.
    pub accel: Vector3<f64>,
    /// Force on the left and right foot, world axes `[N]`.
    pub f_feet: [Vector3<f64>; 2],
    /// Contact of the left and right foot.
    pub contact: [bool; 2],
    /// With `contact = "force"`: the touchdowns and lift-offs of the force threshold since the last tick.
    pub force_events: ContactEvents,
}

/// The sensors: their settings, the noise stream, the biases drawn at setup and the filters' states.
#[derive(Debug, Clone)]
pub struct SensorModel {
    settings: SensingSettings,
    noise: Gaussian,
    gyro_bias: Vector3<f64>,
    accel_bias: Vector3<f64>,
    /// Gravity, world frame `[m/s²]`.
    g_world: Vector3<f64>,
    /// The plant's true torso velocity of the last tick (`None` before the first) `[m/s]`.
    last_v_world: Option<Vector3<f64>>,
    /// The encoders of the last tick (for differencing) `[rad]`.
    last_encoders: Option<Vec<f64>>,
    /// 1 − e^{−2π f dt} of the velocity low-pass (1 with no filter).
    alpha: f64,
    meas: Measurements,
}

impl SensorModel {
    /// Sensors with `settings` for `n_joints` moving joints, read every `dt` `[s]` under gravity `g_world`.
    /// The drawn biases take the first samples of the seed's stream.
    pub fn new(
        settings: &SensingSettings,
        n_joints: usize,
        dt: f64,
        g_world: Vector3<f64>,
    ) -> Self {
        let mut noise = Gaussian::new(settings.seed);
        let mut drawn = |std: f64| Vector3::from_fn(|_, _| noise.sample(std));
        let gyro_bias =
            Vector3::from(settings.gyro_bias_rad_s) + drawn(settings.gyro_bias_std_rad_s);
        let accel_bias =
            Vector3::from(settings.accel_bias_m_s2) + drawn(settings.accel_bias_std_m_s2);
        let alpha = match settings.joint_velocity_cutoff_hz {
            Some(f) if f.is_finite() => 1.0 - (-std::f64::consts::TAU * f * dt).exp(),
            _ => 1.0,
        };
        Self {
            settings: *settings,
            noise,
            gyro_bias,
            accel_bias,
            g_world,
            last_v_world: None,
            last_encoders: None,
            alpha,
            meas: Measurements {
                t: 0.0,
                joint_positions: vec![0.0; n_joints],
                joint_velocities: vec![0.0; n_joints],
                gyro: Vector3::zeros(),
                accel: Vector3::zeros(),
                f_feet: [Vector3::zeros(); 2],
                contact: [false; 2],
                force_events: ContactEvents::NONE,
            },
        }
    }

    /// The constant gyro bias (set plus drawn), torso axes `[rad/s]`.
    pub fn gyro_bias(&self) -> Vector3<f64> {
        self.gyro_bias
    }

    /// The constant accelerometer bias (set plus drawn), torso axes `[m/s²]`.
    pub fn accel_bias(&self) -> Vector3<f64> {
        self.accel_bias
    }

    /// The last measurements.
    pub fn measurements(&self) -> &Measurements {
        &self.meas
    }

    /// Measures the plant's true state `truth`, `dt` `[s]` after the last call (no allocation after the
    /// first call).
    pub fn measure(&mut self, truth: &Sensed, dt: f64) -> &Measurements {
        let first = self.last_v_world.is_none();
        let s = self.settings;
        let m = &mut self.meas;
        m.t = truth.time;
        let n = truth.joint_positions.len().min(m.joint_positions.len());
        for i in 0..n {
            let mut x = truth.joint_positions[i] + self.noise.sample(s.encoder_noise_rad);
            if s.encoder_resolution_rad > 0.0 {
                x = (x / s.encoder_resolution_rad).round() * s.encoder_resolution_rad;
            }
            m.joint_positions[i] = x;
        }
        match (s.joint_velocity_cutoff_hz, &mut self.last_encoders) {
            (None, _) => m.joint_velocities[..n].copy_from_slice(&truth.joint_velocities[..n]),
            (Some(_), Some(last)) => {
                for ((v, q), q0) in m.joint_velocities[..n]
                    .iter_mut()
                    .zip(&m.joint_positions[..n])
                    .zip(last.iter_mut())
                {
                    *v += self.alpha * ((q - *q0) / dt - *v);
                    *q0 = *q;
                }
            }
            (Some(_), last @ None) => {
                m.joint_velocities.fill(0.0);
                *last = Some(m.joint_positions.clone());
            }
        }
        let r = &truth.q_world_torso;
        let mut gyro = r.inverse_transform_vector(&truth.w_world_torso);
        if s.gyro_noise_rad_s > 0.0 || self.gyro_bias != Vector3::zeros() {
            gyro += self.gyro_bias + noise_vec(&mut self.noise, s.gyro_noise_rad_s);
        }
        let m = &mut self.meas;
        m.gyro = gyro;
        let a_world = match self.last_v_world {
            Some(v0) => (truth.v_world_torso - v0) / dt,
            None => Vector3::zeros(),
        };
        self.last_v_world = Some(truth.v_world_torso);
        let mut accel = r.inverse_transform_vector(&(a_world - self.g_world));
        if s.accel_noise_m_s2 > 0.0 || self.accel_bias != Vector3::zeros() {
            accel += self.accel_bias + noise_vec(&mut self.noise, s.accel_noise_m_s2);
        }
        self.meas.accel = accel;
        let mut events = ContactEvents::NONE;
        let was_contact = self.meas.contact;
        for (k, was_k) in was_contact.into_iter().enumerate() {
            let foot = truth.feet.get(k).copied().unwrap_or_default();
            let f = foot.f_world + noise_vec(&mut self.noise, s.foot_force_noise_n);
            let m = &mut self.meas;
            m.f_feet[k] = f;
            m.contact[k] = contact_of(&s, foot.in_contact, &f);
            let was = if first { m.contact[k] } else { was_k };
            events.touchdown[k] = !was && m.contact[k];
            events.liftoff[k] = was && !m.contact[k];
        }
        self.meas.force_events = events;
        &self.meas
    }

    /// The contact of the left and right foot in the true state `truth` as these sensors would report it,
    /// without noise (the walking state machine's initial contact).
    pub fn initial_contact(&self, truth: &Sensed) -> [bool; 2] {
        std::array::from_fn(|k| {
            let foot = truth.feet.get(k).copied().unwrap_or_default();
            contact_of(&self.settings, foot.in_contact, &foot.f_world)
        })
    }
}

/// Three independent N(0, σ²) samples (zeros, drawing nothing, when σ = 0).
fn noise_vec(noise: &mut Gaussian, std: f64) -> Vector3<f64> {
    if std == 0.0 {
        return Vector3::zeros();
    }
    Vector3::new(noise.sample(std), noise.sample(std), noise.sample(std))
}

/// A foot's contact: the plant's flag, or the force above the threshold.
fn contact_of(s: &SensingSettings, plant_contact: bool, f_world: &Vector3<f64>) -> bool {
    match s.contact {
        ContactSource::Events => plant_contact,
        ContactSource::Force => f_world.z > s.contact_force_threshold_n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);
    const DT: f64 = 1e-3;

    fn truth() -> Sensed {
        let plant = biped_sim::RapierBiped::from_urdf_path(
            &crate::workspace_root().join("robots/biped.urdf"),
            biped_sim::SimSettings::default(),
            &biped_sim::World::empty(),
            &biped_sim::InitialState::biped_in_air(1.0),
        )
        .expect("biped builds");
        use biped_sim::Plant;
        let mut s = plant.sensed().clone();
        s.q_world_torso = nalgebra::UnitQuaternion::from_euler_angles(0.1, -0.05, 0.4);
        s.w_world_torso = Vector3::new(0.3, -0.2, 0.1);
        s.joint_positions
            .iter_mut()
            .enumerate()
            .for_each(|(i, q)| *q = 0.1 * i as f64);
        s
    }

    /// Mean and standard deviation of `n` samples.
    fn stats(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    }

    /// Perfect sensing reports the plant's state bit for bit (and the accelerometer the specific force of a
    /// torso at rest, Rᵀ (0, 0, g)).
    #[test]
    fn perfect_sensing_is_the_truth() {
        let s = truth();
        let mut m = SensorModel::new(&SensingSettings::default(), s.joint_positions.len(), DT, G);
        m.measure(&s, DT);
        let r = m.measure(&s, DT);
        assert_eq!(r.joint_positions, s.joint_positions);
        assert_eq!(r.joint_velocities, s.joint_velocities);
        assert_eq!(
            r.gyro,
            s.q_world_torso.inverse_transform_vector(&s.w_world_torso)
        );
        let f = s
            .q_world_torso
            .inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        assert!((r.accel - f).norm() < 1e-12, "{} vs {f}", r.accel);
        assert_eq!(r.f_feet[0], s.feet[0].f_world);
        assert_eq!(r.force_events, ContactEvents::NONE);
    }

    /// Over n = 20 000 ticks the encoder, gyro and accelerometer errors have the set standard deviation
    /// and, for the IMU, the set bias as their mean. Tolerances: 4 standard errors — σ/√(2(n−1)) for the
    /// sample std, σ/√n for the mean.
    #[test]
    fn noise_and_bias_have_the_set_statistics() {
        let set = SensingSettings {
            encoder_noise_rad: 1e-3,
            gyro_noise_rad_s: 0.01,
            gyro_bias_rad_s: [0.02, -0.01, 0.005],
            accel_noise_m_s2: 0.1,
            accel_bias_m_s2: [0.05, 0.0, -0.1],
            ..SensingSettings::default()
        };
        let s = truth();
        let mut m = SensorModel::new(&set, s.joint_positions.len(), DT, G);
        let n = 20_000;
        let (mut enc, mut gyro, mut acc) = (vec![], vec![[0.0; 3]; 0], vec![[0.0; 3]; 0]);
        let w_true = s.q_world_torso.inverse_transform_vector(&s.w_world_torso);
        let f_true = s
            .q_world_torso
            .inverse_transform_vector(&Vector3::new(0.0, 0.0, 9.81));
        m.measure(&s, DT);
        for _ in 0..n {
            let r = m.measure(&s, DT);
            enc.push(r.joint_positions[2] - s.joint_positions[2]);
            gyro.push((r.gyro - w_true).into());
            acc.push((r.accel - f_true).into());
        }
        let nf = n as f64;
        let check = |name: &str, xs: &[f64], std: f64, mean: f64| {
            let (m, sd) = stats(xs);
            assert!(
                (sd - std).abs() < 4.0 * std / (2.0 * (nf - 1.0)).sqrt(),
                "{name}: std {sd} vs {std}"
            );
            assert!(
                (m - mean).abs() < 4.0 * std / nf.sqrt(),
                "{name}: mean {m} vs {mean}"
            );
        };
        check("encoder", &enc, 1e-3, 0.0);
        for a in 0..3 {
            let g: Vec<f64> = gyro.iter().map(|v| v[a]).collect();
            check("gyro", &g, 0.01, set.gyro_bias_rad_s[a]);
            let f: Vec<f64> = acc.iter().map(|v| v[a]).collect();
            check("accel", &f, 0.1, set.accel_bias_m_s2[a]);
        }
    }

    /// Quantisation: every reading is a whole number of counts, and with noise far below a count the error
    /// is the rounding error, uniform on ±res/2: its std res/√12 within 4 standard errors (the std of a
    /// uniform's sample std ≈ σ √(0.8/(4(n−1))), the kurtosis term of 1.8 − 1).
    #[test]
    fn quantisation_rounds_to_whole_counts() {
        let res = 0.01;
        let set = SensingSettings {
            encoder_resolution_rad: res,
            encoder_noise_rad: 1e-6,
            ..SensingSettings::default()
        };
        let mut s = truth();
        let mut m = SensorModel::new(&set, s.joint_positions.len(), DT, G);
        let n = 20_000;
        let mut errs = Vec::with_capacity(n);
        let mut u = super::super::noise::Gaussian::new(5);
        for _ in 0..n {
            // The true angle spread over many counts so that the rounding error is uniform.
            s.joint_positions[0] = 0.3 * u.standard();
            let r = m.measure(&s, DT);
            let counts = r.joint_positions[0] / res;
            assert!(
                (counts - counts.round()).abs() < 1e-9,
                "not whole counts: {counts}"
            );
            errs.push(r.joint_positions[0] - s.joint_positions[0]);
        }
        let (_, sd) = stats(&errs);
        let want = res / 12f64.sqrt();
        let se = want * (0.8 / (4.0 * (n as f64 - 1.0))).sqrt();
        assert!((sd - want).abs() < 4.0 * se, "std {sd} vs {want}");
    }

    /// Differenced encoders through the low-pass follow a joint turning at a constant rate: after ten time
    /// constants the velocity is the rate within e^{−10} (no noise, so rounding only).
    #[test]
    fn differenced_velocity_follows_a_ramp() {
        let set = SensingSettings {
            joint_velocity_cutoff_hz: Some(20.0),
            ..SensingSettings::default()
        };
        let mut s = truth();
        let mut m = SensorModel::new(&set, s.joint_positions.len(), DT, G);
        let rate = 0.7;
        let tau = 1.0 / (std::f64::consts::TAU * 20.0);
        let ticks = (10.0 * tau / DT).ceil() as usize;
        for k in 0..=ticks {
            s.joint_positions[1] = rate * k as f64 * DT;
            m.measure(&s, DT);
        }
        let v = m.measurements().joint_velocities[1];
        assert!((v - rate).abs() < 1e-3 * rate, "{v} vs {rate}");
    }

    /// Contact from the force: crossing the threshold is a touchdown, falling below a lift-off; the
    /// first call reports no events (the state it starts in).
    #[test]
    fn force_contact_gives_events_at_the_threshold() {
        let set = SensingSettings {
            contact: ContactSource::Force,
            contact_force_threshold_n: 30.0,
            ..SensingSettings::default()
        };
        let mut s = truth();
        let mut m = SensorModel::new(&set, s.joint_positions.len(), DT, G);
        s.feet[0].f_world.z = 100.0;
        assert_eq!(m.initial_contact(&s), [true, false]);
        assert_eq!(m.measure(&s, DT).force_events, ContactEvents::NONE);
        s.feet[0].f_world.z = 10.0;
        s.feet[1].f_world.z = 31.0;
        let e = m.measure(&s, DT).force_events;
        assert_eq!((e.liftoff, e.touchdown), ([true, false], [false, true]));
    }

    #[test]
    fn out_of_range_settings_name_the_field() {
        let bad = SensingSettings {
            gyro_noise_rad_s: -0.1,
            ..SensingSettings::default()
        };
        assert_eq!(
            bad.validate().expect_err("negative").name,
            "gyro_noise_rad_s"
        );
        let bad = SensingSettings {
            joint_velocity_cutoff_hz: Some(0.0),
            ..SensingSettings::default()
        };
        assert_eq!(
            bad.validate().expect_err("zero").name,
            "joint_velocity_cutoff_hz"
        );
        assert!(SensingSettings::default().validate().is_ok());
    }
}
