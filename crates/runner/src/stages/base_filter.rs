//! The torso's position and velocity: a linear Kalman filter per world axis, driven by the accelerometer and
//! corrected by the leg kinematics of the feet in contact.
//!
//! Per axis the state is `x = (p, v)` (world frame `[m]`, `[m/s]`); the input the world acceleration
//! `a = R̂ f_m + g`. Prediction over `dt`:
//!
//! ```text
//! x ← F x + B a,   F = [1 dt; 0 1],   B = [dt²/2; dt],   P ← F P Fᵀ + σ_a² B Bᵀ,
//! ```
//!
//! with σ_a the acceleration's process noise (the accelerometer's noise plus what the orientation error
//! leaks of gravity, `|δθ| g`). A foot in contact gives the measurement `z = p_foot − R̂ p_torso_foot`
//! (the foot held where it touched down, minus the leg's forward kinematics in torso axes), `H = [1 0]`,
//! noise σ_k², and the textbook update `K = P Hᵀ / (H P Hᵀ + σ_k²)`, `x ← x + K (z − H x)`,
//! `P ← (I − K H) P`. The three axes share F, Q, H and R, so the 6-state filter splits into three 2-state
//! ones exactly (its covariance stays block-diagonal when it starts so).

use nalgebra::{Matrix2, Vector2, Vector3};

/// One axis: the state and its covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFilter {
    /// (position `[m]`, velocity `[m/s]`).
    pub x: Vector2<f64>,
    /// Covariance of `x` `[m², m²/s, m²/s²]`.
    pub p: Matrix2<f64>,
}

impl AxisFilter {
    /// Prediction over `dt` `[s]` with the acceleration `a` `[m/s²]` of process noise `sigma_a` `[m/s²]`.
    pub fn predict(&mut self, a: f64, sigma_a: f64, dt: f64) {
        let f = Matrix2::new(1.0, dt, 0.0, 1.0);
        let b = Vector2::new(0.5 * dt * dt, dt);
        self.x = f * self.x + b * a;
        self.p = f * self.p * f.transpose() + b * b.transpose() * (sigma_a * sigma_a);
    }

    /// Update with a position measurement `z` `[m]` of standard deviation `sigma` `[m]`.
    pub fn correct(&mut self, z: f64, sigma: f64) {
        let s = self.p[(0, 0)] + sigma * sigma;
        let k = Vector2::new(self.p[(0, 0)], self.p[(1, 0)]) / s;
        self.x += k * (z - self.x[0]);
        let i_kh = Matrix2::new(1.0 - k[0], 0.0, -k[1], 1.0);
        self.p = i_kh * self.p;
    }
}

/// The three axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseFilter {
    /// x, y, z (world).
    pub axes: [AxisFilter; 3],
}

impl BaseFilter {
    /// A filter at `p0` `[m]`, `v0` `[m/s]` with standard deviations `sigma_p0` `[m]`, `sigma_v0` `[m/s]`.
    pub fn new(p0: Vector3<f64>, v0: Vector3<f64>, sigma_p0: f64, sigma_v0: f64) -> Self {
        let p = Matrix2::new(sigma_p0 * sigma_p0, 0.0, 0.0, sigma_v0 * sigma_v0);
        Self {
            axes: std::array::from_fn(|i| AxisFilter {
                x: Vector2::new(p0[i], v0[i]),
                p,
            }),
        }
    }

    /// Prediction with the world acceleration `a` `[m/s²]`.
    pub fn predict(&mut self, a: &Vector3<f64>, sigma_a: f64, dt: f64) {
        for (f, a) in self.axes.iter_mut().zip(a.iter()) {
            f.predict(*a, sigma_a, dt);
        }
    }

    /// Update with a measured position `z` `[m]`.
    pub fn correct(&mut self, z: &Vector3<f64>, sigma: f64) {
        for (f, z) in self.axes.iter_mut().zip(z.iter()) {
            f.correct(*z, sigma);
        }
    }

    /// Position estimate `[m]`.
    pub fn position(&self) -> Vector3<f64> {
        Vector3::from_fn(|i, _| self.axes[i].x[0])
    }

    /// Velocity estimate `[m/s]`.
    pub fn velocity(&self) -> Vector3<f64> {
        Vector3::from_fn(|i, _| self.axes[i].x[1])
    }

    /// Standard deviation of the position estimate per axis `[m]`.
    pub fn position_std(&self) -> Vector3<f64> {
        Vector3::from_fn(|i, _| self.axes[i].p[(0, 0)].sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With exact inputs the filter reproduces a constant-acceleration motion (prediction is exact for a
    /// held acceleration), and a measurement equal to the truth leaves it there. Tolerance: rounding over
    /// 1000 steps.
    #[test]
    fn exact_inputs_give_the_exact_motion() {
        let mut f = BaseFilter::new(Vector3::zeros(), Vector3::new(0.3, 0.0, 0.0), 0.0, 0.0);
        let a = Vector3::new(0.5, -0.2, 0.1);
        let dt = 1e-3;
        for k in 1..=1000 {
            f.predict(&a, 0.1, dt);
            let t = k as f64 * dt;
            let truth = Vector3::new(0.3 * t, 0.0, 0.0) + 0.5 * a * t * t;
            f.correct(&truth, 0.01);
        }
        let want = Vector3::new(0.3 + 0.5, -0.2, 0.1);
        assert!((f.velocity() - want).norm() < 1e-9, "{}", f.velocity());
        assert!((f.position() - Vector3::new(0.55, -0.1, 0.05)).norm() < 1e-9);
    }

    /// A stationary body measured with white noise σ_k: the filter's error variance matches its own
    /// steady-state covariance P₀₀ (the filter is consistent). 4000 ticks after 1000 of settling; the
    /// errors are correlated over the filter's time constant, so the tolerance is a factor of 2 on the
    /// variance, far inside the factor 100 a filter that ignored the measurements would be off by.
    #[test]
    fn the_error_matches_the_filters_covariance() {
        let mut noise = crate::stages::noise::Gaussian::new(11);
        let (sigma_a, sigma_k, dt) = (0.1, 0.002, 1e-3);
        let mut f = BaseFilter::new(Vector3::zeros(), Vector3::zeros(), 0.01, 0.1);
        let mut sum = 0.0;
        let n = 4000;
        for k in 0..5000 {
            let a = Vector3::from_fn(|_, _| noise.sample(sigma_a));
            f.predict(&a, sigma_a, dt);
            let z = Vector3::from_fn(|_, _| noise.sample(sigma_k));
            f.correct(&z, sigma_k);
            if k >= 1000 {
                sum += f.position().norm_squared() / 3.0;
            }
        }
        let var = sum / n as f64;
        let p00 = f.axes[0].p[(0, 0)];
        assert!(
            var < 2.0 * p00 && var > 0.5 * p00,
            "error variance {var} vs P00 {p00}"
        );
    }
}
