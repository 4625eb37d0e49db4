//! Helpers shared by the controller's random-state tests (`yaw_tasks.rs`, `direct_route.rs`): the robots of
//! `robots/`, a small deterministic generator and a random state.

use std::f64::consts::PI;
use std::path::Path;

use nalgebra::{DVector, UnitQuaternion};
use wbos_low::RobotModel;

/// A robot of the workspace's `robots/` folder, by URDF file name.
pub fn model(file: &str) -> RobotModel {
    RobotModel::from_urdf_path(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots")
            .join(file),
    )
    .expect("loads")
}

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.next() - 1.0)
    }
}

/// A random state: base within ±1 m at 0.7–0.9 m, roll and pitch ±0.2 rad, any yaw; joints uniform within
/// their limits; base velocity ±0.3 m/s and angular velocity ±0.5 rad/s per axis, joint rates ±1 rad/s.
pub fn state(m: &RobotModel, r: &mut Rng) -> (DVector<f64>, DVector<f64>) {
    let mut q = m.neutral_q();
    let (x, y, z) = (r.sym(1.0), r.sym(1.0), 0.8 + r.sym(0.1));
    let rot = UnitQuaternion::from_euler_angles(r.sym(0.2), r.sym(0.2), r.sym(PI));
    q[0] = x;
    q[1] = y;
    q[2] = z;
    q[3] = rot.i;
    q[4] = rot.j;
    q[5] = rot.k;
    q[6] = rot.w;
    for (j, joint) in m.joints().iter().enumerate() {
        q[7 + j] = joint.lower + (joint.upper - joint.lower) * r.next();
    }
    let mut v = DVector::zeros(m.nv());
    for i in 0..3 {
        v[i] = r.sym(0.3);
        v[3 + i] = r.sym(0.5);
    }
    for i in 6..m.nv() {
        v[i] = r.sym(1.0);
    }
    (q, v)
}
