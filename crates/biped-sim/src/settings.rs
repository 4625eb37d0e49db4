//! [`SimSettings`]: every tunable of the plant, with units, ranges and defaults.

use crate::error::BuildError;
use biped_core::Range;

/// The passive ankle's swing spring-damper: while its foot has no contact, the ankle gets the
/// torque `τ = −g·(k·h + d·ḣ)` with `h = x̂_foot · ẑ_world` (how far the foot's x axis points up),
/// `g = â·(x̂_foot × ẑ_world)` (how much rotating about the ankle axis `â` changes `h`, ≈ −1 for a
/// level foot), which keeps the foot level in swing. In stance (foot in contact at the end of the
/// previous step) it applies nothing. It acts on every passive joint whose child is a foot link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnkleSpring {
    /// Stiffness `k` `[N·m/rad]`, ≥ 0 (0 disables the spring). Default 1.0: with the foot's
    /// 6.7·10⁻⁵ kg·m² about the ankle, a 19 Hz swing-foot mode.
    pub stiffness: f64,
    /// Damping `d` `[N·m·s/rad]`, ≥ 0. Default 0.016 (about critical for the default stiffness).
    pub damping: f64,
}

impl AnkleSpring {
    /// The spring-damper's torque on an ankle joint of axis `axis_world` (world axes, unit) whose foot is
    /// turned by `rot_world_foot` and spins at `w_world_foot` `[rad/s]`: `−g (k h + d ḣ)` with `h` the foot's
    /// x axis' height, `ḣ = ω·(x̂_foot × ẑ)` and `g = â·(x̂_foot × ẑ)` `[N·m]`. Both plants apply this law.
    pub fn torque(
        &self,
        rot_world_foot: &nalgebra::UnitQuaternion<f64>,
        axis_world: &nalgebra::Vector3<f64>,
        w_world_foot: &nalgebra::Vector3<f64>,
    ) -> f64 {
        let x_f = rot_world_foot * nalgebra::Vector3::x();
        let lever = x_f.cross(&nalgebra::Vector3::z());
        let h = x_f.z;
        let h_dot = w_world_foot.dot(&lever);
        let g = axis_world.dot(&lever);
        -g * (self.stiffness * h + self.damping * h_dot)
    }
}

impl Default for AnkleSpring {
    fn default() -> Self {
        Self {
            stiffness: 1.0,
            damping: 0.016,
        }
    }
}

/// The contact geometry the plant gives a foot whose URDF collision shape is a box.
///
/// The paper's robot has point feet; ours have a small sole (6 × 2 × 1 cm box) under a passive
/// ankle. On flat ground a box makes a 4-point contact manifold, and with a multibody every
/// contact point costs rapier three `M⁻¹ Jᵀ` solves (normal and two friction directions) per
/// substep, the second-largest cost of a step after the mass matrix (docs/biped-sim.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FootShape {
    /// The URDF box as it is: up to 4 contact points per foot on flat ground.
    UrdfBox,
    /// A capsule inscribed in the box along its longest edge, with the radius half its shortest
    /// edge: for our foot a 6 cm long, 1 cm thick rod along the sole's centre line whose bottom
    /// is the sole. 2 contact points (toe and heel) on flat ground: the foot keeps its length
    /// (yaw friction, fore-aft support of the flat foot) and carries no roll moment (the box's
    /// 2 cm width carried at most ±0.01 m · F_z).
    SoleLine,
    /// A ball of radius half the box's shortest edge at the box centre: its bottom is the sole
    /// centre. 1 contact point, a true point foot (no roll moment, no yaw friction torque).
    SolePoint,
}

/// Settings of the rapier plant.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSettings {
    /// Time step `[s]`, in (0, 0.01]. Default 0.001 (1 kHz, the control rate).
    pub dt: f64,
    /// rapier solver iterations per step (each one is a substep of `dt / n` with its own
    /// multibody mass matrix and factorisations), in 1..=64. Default 1: the model-vs-simulator
    /// residual and the standing contact forces are as good as with 2 (docs/biped-sim.md), and
    /// the step costs about 60 % of a 2-iteration step.
    pub solver_iterations: usize,
    /// Gravity along world z `[m/s²]`, finite. Default −[`biped_core::GRAVITY`] (−9.81).
    pub gravity_z: f64,
    /// Coulomb friction coefficient of the ground and obstacles (combined with the feet's
    /// coefficient 1 by rapier's default rule, the average), ≥ 0. Default 1.0.
    pub ground_friction: f64,
    /// The passive ankles' swing spring-damper.
    pub ankle_spring: AnkleSpring,
    /// Viscous damping added to every moving joint on top of the URDF's `<dynamics damping>`
    /// `[N·m·s/rad]`, ≥ 0. Default 0. (rapier's hidden default of 0.1 on free angular DoFs, the
    /// floating base's included, is always replaced: the base gets exactly 0.)
    pub extra_joint_damping: f64,
    /// Names of the foot links, whose contacts are sensed (in this order). Default
    /// `["left_foot", "right_foot"]`.
    pub foot_links: Vec<String>,
    /// A foot is "in contact" when its summed normal contact force exceeds this `[N]`, ≥ 0.
    /// Default 1.0 (below the weight of the foot itself, 2 N).
    pub contact_force_threshold: f64,
    /// Whether links other than the feet (the torso, if it has collision geometry) collide with
    /// the world, so that falls look like falls. Default true.
    pub body_collisions: bool,
    /// Contact geometry of foot boxes (other foot shapes are used as the URDF gives them).
    /// Default [`FootShape::SoleLine`].
    pub foot_shape: FootShape,
    /// Torsional friction of a foot's contact: the largest yaw moment it carries is `μ_t F_z`, with `μ_t`
    /// this length `[m]` and `F_z` the foot's normal force. It is what a real point foot's rubber patch
    /// gives; MuJoCo calls it the torsional friction coefficient (`condim="4"`, default 0.005 m there).
    /// In [0, 0.1]; default 0: no torsional friction, the plants as before. MuJoCo solves it in its
    /// contact (condim 4). rapier's multibody contacts have none, so the rapier plant adds
    /// [`torsional_friction_torque`] on each foot in contact.
    pub torsional_friction_m: f64,
}

/// The yaw slip rate of the rapier plant's torsional friction `ω_s` `[rad/s]`: below it the regularised
/// Coulomb law [`torsional_friction_torque`] is viscous. Small enough that a held yaw moment creeps by at
/// most a few degrees per second. Explicit stability needs `μ_t F_z / ω_s · dt / I_z < 2`, with `I_z` the
/// robot's yaw inertia about the contact. That holds for the 2 kg robot at μ_t = 0.005 m (F_z ≈ 20 N,
/// I_z ≈ 0.005 kg·m², dt = 1 ms: 0.4) and for the 30 kg robot (F_z ≈ 290 N, I_z ≈ 1 kg·m²: 0.03).
pub const TORSION_SLIP_RAD_S: f64 = 0.05;

/// The torsional friction moment about world z on a foot in contact `[N·m]`: `−μ_t F_z tanh(ω_z / ω_s)`, for a
/// normal force `normal_n` `[N]` and the foot's yaw rate `w_z` `[rad/s]` (regularised Coulomb friction,
/// bounded by `μ_t F_z`, [`TORSION_SLIP_RAD_S`]). 0 for μ_t = 0, no load or no spin.
pub fn torsional_friction_torque(mu_t_m: f64, normal_n: f64, w_z: f64) -> f64 {
    -mu_t_m * normal_n.max(0.0) * (w_z / TORSION_SLIP_RAD_S).tanh()
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            solver_iterations: 1,
            gravity_z: -biped_core::GRAVITY,
            ground_friction: 1.0,
            ankle_spring: AnkleSpring::default(),
            extra_joint_damping: 0.0,
            foot_links: vec!["left_foot".into(), "right_foot".into()],
            contact_force_threshold: 1.0,
            body_collisions: true,
            foot_shape: FootShape::SoleLine,
            torsional_friction_m: 0.0,
        }
    }
}

impl SimSettings {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`BuildError::BadSetting`] naming the first field outside its range.
    pub fn validate(&self) -> Result<(), BuildError> {
        let finite = Range::open(f64::NEG_INFINITY, f64::INFINITY);
        let non_negative = Range::closed_open(0.0, f64::INFINITY);
        Range::open_closed(0.0, 0.01).check("dt", self.dt)?;
        Range::closed(1.0, 64.0).check("solver_iterations", self.solver_iterations as f64)?;
        finite.check("gravity_z", self.gravity_z)?;
        non_negative.check("ground_friction", self.ground_friction)?;
        let s = self.ankle_spring;
        non_negative.check("ankle_spring.stiffness", s.stiffness)?;
        non_negative.check("ankle_spring.damping", s.damping)?;
        non_negative.check("extra_joint_damping", self.extra_joint_damping)?;
        non_negative.check("contact_force_threshold", self.contact_force_threshold)?;
        Range::closed(0.0, 0.1).check("torsional_friction_m", self.torsional_friction_m)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The regularised Coulomb law: opposes the spin, saturates at μ_t F_z (within 1e-9 relative above
    /// 20 ω_s, where tanh 20 = 1 − 8e-18), is linear with slope μ_t F_z / ω_s near rest, and vanishes without
    /// a coefficient, a load or a spin; a pulling (negative) normal force carries nothing.
    #[test]
    fn torsional_friction_opposes_the_spin_and_saturates() {
        let (mu, n) = (0.005, 20.0);
        let cap = mu * n;
        for w in [20.0 * TORSION_SLIP_RAD_S, 1.0, 10.0] {
            let t = torsional_friction_torque(mu, n, w);
            assert!((t + cap).abs() <= 1e-9 * cap, "{w}: {t}");
            assert_eq!(torsional_friction_torque(mu, n, -w), -t);
        }
        // Near rest: tanh x = x − x³/3, so at x = 1e-3 the slope is exact to 1e-6 relative.
        let w = 1e-3 * TORSION_SLIP_RAD_S;
        let t = torsional_friction_torque(mu, n, w);
        assert!((t + cap * 1e-3).abs() <= 1e-6 * cap * 1e-3, "{t}");
        assert_eq!(torsional_friction_torque(0.0, n, 1.0), 0.0);
        assert_eq!(torsional_friction_torque(mu, 0.0, 1.0), 0.0);
        assert_eq!(torsional_friction_torque(mu, -5.0, 1.0), 0.0);
        assert_eq!(torsional_friction_torque(mu, n, 0.0), 0.0);
    }

    #[test]
    fn default_settings_are_valid() {
        SimSettings::default().validate().expect("defaults valid");
    }

    #[test]
    fn out_of_range_settings_are_rejected_by_name() {
        let cases: [(&str, SimSettings); 6] = [
            (
                "torsional_friction_m",
                SimSettings {
                    torsional_friction_m: -0.001,
                    ..Default::default()
                },
            ),
            (
                "dt",
                SimSettings {
                    dt: 0.0,
                    ..Default::default()
                },
            ),
            (
                "dt",
                SimSettings {
                    dt: f64::NAN,
                    ..Default::default()
                },
            ),
            (
                "solver_iterations",
                SimSettings {
                    solver_iterations: 0,
                    ..Default::default()
                },
            ),
            (
                "ground_friction",
                SimSettings {
                    ground_friction: -1.0,
                    ..Default::default()
                },
            ),
            (
                "ankle_spring.stiffness",
                SimSettings {
                    ankle_spring: AnkleSpring {
                        stiffness: -1.0,
                        damping: 0.0,
                    },
                    ..Default::default()
                },
            ),
        ];
        for (name, s) in cases {
            match s.validate() {
                Err(BuildError::BadSetting(e)) => assert_eq!(e.name, name),
                other => panic!("{name}: expected BadSetting, got {other:?}"),
            }
        }
    }
}
