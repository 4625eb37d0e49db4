//! The torso's orientation from the IMU: a Mahony complementary filter (Mahony, Hamel & Pflimlin 2008,
//! "explicit complementary filter") on the gyro and the accelerometer.
//!
//! The accelerometer's direction `d_m = f_m / |f_m|` is taken for the world's up axis in torso axes (true when
//! the torso does not accelerate); the estimate's up axis is `d̂ = R̂ᵀ e_z`. Their cross product
//! `e = d_m × d̂` is the tilt error, fed back proportionally and integrated into the gyro bias estimate:
//!
//! ```text
//! ω̂ = ω_m − b̂ + k_p e,     R̂ ← R̂ exp([ω̂ dt]×),     b̂ ← b̂ − k_i e dt.
//! ```
//!
//! The correction can be skipped while `|f_m|` is off g by more than `accel_gate`, the filter then integrating
//! the gyro alone; by default it never is (skipping the impacts biases the tilt, see [`AttitudeGains`]). Yaw is the gyro's integral: gravity says nothing about it.

use nalgebra::{UnitQuaternion, Vector3};

/// Gains of the attitude filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeGains {
    /// Proportional gain k_p `[rad/s]` (the tilt error's time constant is 1 / k_p). Default 0.1: the gait's
    /// sway accelerations (a few m/s² at ω ≈ 9.5 rad/s) reach the tilt attenuated by k_p / ω ≈ 1 %.
    pub kp: f64,
    /// Integral gain k_i `[rad/s²]` of the gyro bias estimate (roll and pitch axes only see it). Default
    /// 0.002 (the loop's damping ζ = k_p / (2√k_i) ≈ 1.1).
    pub ki: f64,
    /// Largest relative departure of `|f_m|` from g at which the accelerometer still corrects, in [0, ∞].
    /// Default ∞ (no gate): skipping the touchdown impacts (which a gate of 0.5 did) takes their horizontal
    /// impulse Δv out of the accelerometer's mean, so the tilt converges to a bias of ≈ Δv / (T g) — on
    /// walk_forward a pitch error of 6–7 mrad against 2.4 mrad without the gate; and with k_p = 0.1 rad/s an
    /// impact of a few g over ~20 ms turns the estimate by well under a milliradian (docs/estimation.md).
    pub accel_gate: f64,
}

impl Default for AttitudeGains {
    fn default() -> Self {
        Self {
            kp: 0.1,
            ki: 0.002,
            accel_gate: f64::INFINITY,
        }
    }
}

/// The filter's state: the orientation world ← torso and the gyro bias estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Attitude {
    gains: AttitudeGains,
    /// Gravity's magnitude `[m/s²]`.
    g: f64,
    /// R̂, world ← torso.
    pub q_world_torso: UnitQuaternion<f64>,
    /// b̂, torso axes `[rad/s]`.
    pub gyro_bias: Vector3<f64>,
    /// The last bias-corrected angular velocity `ω_m − b̂`, torso axes `[rad/s]`.
    pub omega: Vector3<f64>,
}

impl Attitude {
    /// A filter starting at `q0` with no bias estimate, under gravity of magnitude `g` `[m/s²]`.
    pub fn new(gains: AttitudeGains, g: f64, q0: UnitQuaternion<f64>) -> Self {
        Self {
            gains,
            g,
            q_world_torso: q0,
            gyro_bias: Vector3::zeros(),
            omega: Vector3::zeros(),
        }
    }

    /// Replaces the gains.
    pub fn set_gains(&mut self, gains: AttitudeGains) {
        self.gains = gains;
    }

    /// One step of `dt` `[s]` with the gyro `gyro` `[rad/s]` and the accelerometer `accel` `[m/s²]`.
    pub fn update(&mut self, gyro: &Vector3<f64>, accel: &Vector3<f64>, dt: f64) {
        let n = accel.norm();
        let mut e = Vector3::zeros();
        if n > 0.0 && (n - self.g).abs() <= self.gains.accel_gate * self.g {
            let d_meas = accel / n;
            let d_est = self.q_world_torso.inverse_transform_vector(&Vector3::z());
            e = d_meas.cross(&d_est);
        }
        self.gyro_bias -= self.gains.ki * dt * e;
        self.omega = gyro - self.gyro_bias;
        let w = self.omega + self.gains.kp * e;
        self.q_world_torso *= UnitQuaternion::from_scaled_axis(w * dt);
        self.q_world_torso.renormalize();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    /// At rest with a tilted start and no bias integrator, the tilt error decays like e^{−k_p t}: after 5
    /// time constants e^{−5} ≈ 0.7 % of the initial 0.2 rad remains (2 % allowed for the discretisation and
    /// the error's non-linearity). (With k_i the integrator would first absorb k_i e₀ / k_p of spurious
    /// bias, which decays on the slow pole k_i / k_p — the next test's subject.)
    #[test]
    fn a_tilt_error_decays_at_rest() {
        let truth = UnitQuaternion::from_euler_angles(0.05, -0.1, 0.3);
        let f = truth.inverse_transform_vector(&Vector3::new(0.0, 0.0, G));
        let start = UnitQuaternion::from_euler_angles(0.2, 0.0, 0.3) * truth;
        let gains = AttitudeGains {
            kp: 1.0,
            ki: 0.0,
            ..AttitudeGains::default()
        };
        let mut a = Attitude::new(gains, G, start);
        let dt = 1e-3;
        for _ in 0..5000 {
            a.update(&Vector3::zeros(), &f, dt);
        }
        let up_err = a
            .q_world_torso
            .inverse_transform_vector(&Vector3::z())
            .angle(&truth.inverse_transform_vector(&Vector3::z()));
        assert!(up_err < 0.02 * 0.2, "tilt error {up_err}");
    }

    /// A constant gyro bias on a roll axis is learned by the integrator (the tilt then stays right); a yaw
    /// bias is not observable from gravity and integrates into the yaw. With k_p = 1, k_i = 0.05 the loop is
    /// overdamped (ζ = k_p / (2√k_i) ≈ 2.2); its slow pole ≈ k_i / k_p = 0.05 /s leaves e^{−3} ≈ 5 % of the bias after
    /// 60 s, so 10 % is allowed; the yaw gets 5 % of b_z t.
    #[test]
    fn a_roll_pitch_gyro_bias_is_learned_and_a_yaw_bias_drifts() {
        let bias = Vector3::new(0.02, -0.01, 0.005);
        let f = Vector3::new(0.0, 0.0, G);
        let gains = AttitudeGains {
            kp: 1.0,
            ki: 0.05,
            ..AttitudeGains::default()
        };
        let mut a = Attitude::new(gains, G, UnitQuaternion::identity());
        let dt = 1e-3;
        let secs = 60.0;
        for _ in 0..(secs / dt) as usize {
            a.update(&bias, &f, dt);
        }
        assert!(
            (a.gyro_bias.x - bias.x).abs() < 0.1 * bias.x.abs(),
            "{}",
            a.gyro_bias
        );
        assert!(
            (a.gyro_bias.y - bias.y).abs() < 0.1 * bias.y.abs(),
            "{}",
            a.gyro_bias
        );
        let (r, p, y) = a.q_world_torso.euler_angles();
        assert!(r.abs() < 1e-3 && p.abs() < 1e-3, "tilt {r} {p}");
        assert!((y - bias.z * secs).abs() < 0.05 * bias.z * secs, "yaw {y}");
    }
}
