//! Height command: com-mid's CoM-height controller on the lateral state relative to the stance CoP
//! (Sec. 4), in the heading frame of the step; a constant height over the feet while standing.

use biped_core::{GRAVITY, Heading, Side};
use com_mid::{AnyController, HeightController, LateralState, NominalOrbit, SettingsError};
use wbos_low::{GaitPhase, ScalarTarget};

use super::{GaitShape, HandoverHeight, HeightBlend, HeightCoupling, Kinematics, OrbitSource};

/// Below this half width `[m]` between the feet the measured orbit is not used (feet crossed or together).
const MIN_ORBIT_HALF_WIDTH: f64 = 0.03;

/// Largest deviation of com-mid's target from its own one-tick Taylor prediction that is not a jump: a
/// continuous command with |z̈| ≤ 2g and |z⃛| ≤ 1000 m/s³ (tests/tests/e2e/height_continuity.rs) deviates by at
/// most 10 µm and 0.5 mm/s in a 1 ms tick; the jumps to catch (a restart, a sign flip of Algorithm 1, the band
/// clamp zeroing ż) are millimetres and tenths of m/s.
const JUMP_POS_M: f64 = 1e-4;
/// See [`JUMP_POS_M`] `[m/s]`.
const JUMP_VEL_M_S: f64 = 5e-3;

/// Whether `b` is not the continuation of `a` after `dt` `[s]`.
fn is_jump(a: &ScalarTarget, b: &ScalarTarget, dt: f64) -> bool {
    (b.pos - a.pos - a.vel * dt).abs() > JUMP_POS_M
        || (b.vel - a.vel - a.acc * dt).abs() > JUMP_VEL_M_S
}

/// State of the ground low-pass: height `[m]`, rate `[m/s]`, time of the last update `[s]`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct GroundFilter {
    z: f64,
    zdot: f64,
    t: f64,
}

/// What the height stage gives the WBOS and the log.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeightOut {
    /// The CoM-height task's target, world z [m, m/s, m/s²].
    pub target: ScalarTarget,
    /// λ of the command, Eq. (13) [1/s²] (0 while standing).
    pub lambda: f64,
    /// Manifold distance s, Eq. (18) `[m²]`.
    pub s: f64,
    /// Lyapunov function V = s²/2, Eq. (21) `[m⁴]`.
    pub v_lyap: f64,
    /// Weight η of the hybrid blend, Eq. (38).
    pub eta: f64,
    /// com-mid limited its command (height band or λ bounds).
    pub limited: bool,
    /// The height controller's authority over the step, in [0, 1] (the hybrid's handover; 1 without one, 0
    /// while standing).
    pub authority: f64,
    /// Lateral CoM position relative to the stance CoP, heading frame: y − y_CoP `[m]`.
    pub y_rel: f64,
    /// The CoP: the stance foot, or the midpoint of the feet while standing, world frame `[m]`.
    pub p_world_cop: [f64; 2],
}

/// The height stage: com-mid's controller and the nominal orbit of the current step.
#[derive(Debug, Clone)]
pub struct HeightStage {
    controller: AnyController,
    orbit: NominalOrbit,
    z_nominal: f64,
    step_time: f64,
    half_width: f64,
    sole_depth: f64,
    coupling: HeightCoupling,
    orbit_source: OrbitSource,
    /// The correction of the last stance switch, and whether the next tick must start a new one.
    blend: HeightBlend,
    blend_pending: bool,
    /// The last commanded target, world z.
    last: ScalarTarget,
    /// The ground height the command is relative to, low-passed (none before the first tick).
    ground: Option<GroundFilter>,
    /// The height controller's authority over the current step ([`HeightCoupling::authority`]) and the
    /// height above the ground `[m]` it hands over to (the commanded height when the step started, held); none
    /// until the step's first tick.
    authority: Option<(f64, f64)>,
    /// The handover band of the controller's kind ([`HeightCoupling::handover_for`]).
    handover: Option<[f64; 2]>,
    /// com-mid's raw target of the last tick and its time `[s]` (none before the first tick).
    last_raw: Option<(ScalarTarget, f64)>,
}

impl HeightStage {
    /// The stage for `gait` (the periodic orbit of its steps) with `coupling`; the feet's contact points are
    /// `sole_depth` `[m]` above their soles.
    ///
    /// # Errors
    /// com-mid's settings error for an orbit that cannot be built.
    pub fn new(
        controller: AnyController,
        gait: GaitShape,
        sole_depth: f64,
        coupling: HeightCoupling,
    ) -> Result<Self, SettingsError> {
        let orbit = NominalOrbit::periodic(
            GRAVITY,
            gait.z_nominal,
            gait.step_time,
            gait.half_width,
            Side::Left,
        )?;
        Ok(Self {
            orbit_source: coupling.orbit_for(controller.kind()),
            handover: coupling.handover_for(controller.kind()),
            controller,
            orbit,
            z_nominal: gait.z_nominal,
            step_time: gait.step_time,
            half_width: gait.half_width,
            sole_depth,
            coupling,
            blend: HeightBlend::none(),
            blend_pending: false,
            last: ScalarTarget::hold(gait.z_nominal),
            ground: None,
            last_raw: None,
            authority: None,
        })
    }

    /// Name of the height controller.
    pub fn controller_name(&self) -> &'static str {
        self.controller.name()
    }

    /// A step starts on `stance`: the nominal orbit of the periodic gait on that foot, and the controller's
    /// per-step state.
    pub fn start_step(&mut self, stance: Side, kin: &Kinematics, heading: f64) {
        let half_width = self.orbit_half_width(stance, kin, heading);
        if let Ok(o) =
            NominalOrbit::periodic(GRAVITY, self.z_nominal, self.step_time, half_width, stance)
        {
            self.orbit = o;
        }
        self.controller.start_step(&self.orbit);
        self.blend_pending = self.coupling.blend_time_s > 0.0;
        self.authority = None;
    }

    /// The ground under the CoP, `raw` `[m]` at `t` `[s]`, through a critically damped second-order low-pass
    /// of natural frequency 1/τ (τ the coupling's time constant): g̈ = (raw − g)/τ² − 2ġ/τ, so g and ġ stay
    /// continuous when `raw` jumps at a stance switch. Returns (g, ġ, g̈) `[m, m/s, m/s²]`.
    fn ground(&mut self, raw: f64, t: f64) -> (f64, f64, f64) {
        let tau = self.coupling.ground_time_constant_s;
        let Some(mut g) = self.ground.filter(|_| tau > 0.0) else {
            self.ground = Some(GroundFilter {
                z: raw,
                zdot: 0.0,
                t,
            });
            return (raw, 0.0, 0.0);
        };
        let dt = (t - g.t).max(0.0);
        let acc = (raw - g.z) / (tau * tau) - 2.0 * g.zdot / tau;
        g.zdot += acc * dt;
        g.z += g.zdot * dt;
        g.t = t;
        self.ground = Some(g);
        (g.z, g.zdot, (raw - g.z) / (tau * tau) - 2.0 * g.zdot / tau)
    }

    /// Half the lateral distance between the feet at the stance switch, heading frame `[m]`: the periodic orbit
    /// of the footholds the placement actually chose (the planned half width when the feet are closer than
    /// [`MIN_ORBIT_HALF_WIDTH`]).
    fn orbit_half_width(&self, stance: Side, kin: &Kinematics, heading: f64) -> f64 {
        let (a, b) = (kin.foot(stance), kin.foot(stance.other()));
        let d = 0.5 * Heading::new(heading).left(a.x - b.x, a.y - b.y).abs();
        if self.orbit_source == OrbitSource::Planned || d < MIN_ORBIT_HALF_WIDTH {
            self.half_width
        } else {
            d
        }
    }

    /// The height command at time `t` `[s]` in `phase`, for a step of heading `heading` `[rad]`: com-mid's
    /// command, blended at a stance switch so that z and ż stay continuous ([`HeightBlend`]).
    pub fn update(
        &mut self,
        phase: &GaitPhase,
        heading: f64,
        kin: &Kinematics,
        t: f64,
    ) -> HeightOut {
        let mut out = self.command(phase, heading, kin, t);
        let jumped = self
            .last_raw
            .is_some_and(|(r, t_prev)| is_jump(&r, &out.target, t - t_prev));
        self.last_raw = Some((out.target, t));
        if (self.blend_pending || jumped) && self.coupling.blend_time_s > 0.0 {
            let tau = self.coupling.blend_time_s;
            self.blend = HeightBlend::new(self.last, out.target, t, tau);
            self.blend_pending = false;
        }
        out.target = self.blend.apply(out.target, t);
        self.last = out.target;
        out
    }

    /// com-mid's command (no blend).
    fn command(&mut self, phase: &GaitPhase, heading: f64, kin: &Kinematics, t: f64) -> HeightOut {
        let p = &kin.p_feet;
        match *phase {
            GaitPhase::Stand { .. } => {
                let (g, gd, gdd) = self.ground(0.5 * (p[0].z + p[1].z) - self.sole_depth, t);
                HeightOut {
                    target: ScalarTarget {
                        pos: g + self.z_nominal,
                        vel: gd,
                        acc: gdd,
                    },
                    p_world_cop: [0.5 * (p[0].x + p[1].x), 0.5 * (p[0].y + p[1].y)],
                    ..HeightOut::default()
                }
            }
            GaitPhase::Single {
                stance,
                t0,
                t_offset,
                ..
            } => {
                let ps = kin.foot(stance);
                let (g, gd, gdd) = self.ground(ps.z - self.sole_depth, t);
                let h = Heading::new(heading);
                let (c, c_dot) = (&kin.com, &kin.com_vel);
                let y_rel = h.left(c.x - ps.x, c.y - ps.y);
                let ydot = h.left(c_dot.x, c_dot.y);
                let cmd = self.controller.update(
                    LateralState::new(y_rel, ydot),
                    &self.orbit,
                    t - t0 + t_offset,
                );
                let d = self.controller.diagnostics();
                // The height a handed-over step is walked at (`handover_height`).
                let z_hold = self.last.pos - g;
                let z_handover = match self.coupling.handover_height {
                    HandoverHeight::Held => z_hold,
                    HandoverHeight::Nominal => self.z_nominal,
                };
                // The step's authority, fixed at its first tick; a step that leaves the handover band
                // mid-step (a push) is handed over at once (the jump is blended like a stance switch).
                let (w, z_ref) = match (self.authority, self.handover) {
                    (_, None) => (1.0, z_hold),
                    (Some((w, _)), Some([start, _])) if w > 0.0 && d.distance >= start => {
                        (0.0, z_handover)
                    }
                    (Some(a), _) => a,
                    (None, Some(band)) => (HeightCoupling::authority(band, d.distance), z_handover),
                };
                self.authority = Some((w, z_ref));
                let z = z_ref + w * (cmd.z - z_ref);
                let (zdot, zddot) = (w * cmd.zdot, w * cmd.zddot);
                HeightOut {
                    target: ScalarTarget {
                        pos: g + z,
                        vel: gd + zdot,
                        acc: gdd + zddot,
                    },
                    lambda: (zddot + GRAVITY) / z,
                    authority: w,
                    s: d.s,
                    v_lyap: d.v,
                    eta: d.eta,
                    limited: !d.status.is_nominal(),
                    y_rel,
                    p_world_cop: [ps.x, ps.y],
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use com_mid::{ControllerKind, ControllerSet};
    use nalgebra::Vector3;

    fn stage() -> HeightStage {
        let c = ControllerKind::Oscillation
            .build(&ControllerSet::default())
            .expect("controller");
        HeightStage::new(
            c,
            GaitShape {
                step_time: 0.33,
                half_width: 0.1,
                z_nominal: 0.78,
            },
            0.01,
            HeightCoupling {
                blend_time_s: 0.0,
                ..HeightCoupling::default()
            },
        )
        .expect("stage")
    }

    fn single(stance: Side) -> GaitPhase {
        GaitPhase::Single {
            stance,
            t0: 1.0,
            duration: 0.33,
            t_offset: 0.0,
            k: 3,
        }
    }

    /// The lateral state is taken in the heading frame: turning the whole robot (feet, CoM, velocity) and the
    /// heading by the same yaw gives the same command; the height is relative to the stance foot's sole.
    #[test]
    fn the_command_is_invariant_to_the_heading_and_relative_to_the_stance_sole() {
        let kin = |yaw: f64, dz: f64| {
            let r = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
            let shift = Vector3::new(0.0, 0.0, dz);
            Kinematics {
                com: r * Vector3::new(0.02, -0.06, 0.8) + shift,
                com_vel: r * Vector3::new(0.3, -0.2, 0.0),
                p_feet: [
                    r * Vector3::new(0.0, 0.1, 0.01) + shift,
                    r * Vector3::new(0.0, -0.1, 0.01) + shift,
                ],
            }
        };
        let (mut a, mut b) = (stage(), stage());
        a.start_step(Side::Right, &kin(0.0, 0.0), 0.0);
        b.start_step(Side::Right, &kin(1.1, 0.05), 1.1);
        for i in 0..50 {
            let t = 1.0 + f64::from(i) * 1e-3;
            let oa = a.update(&single(Side::Right), 0.0, &kin(0.0, 0.0), t);
            let ob = b.update(&single(Side::Right), 1.1, &kin(1.1, 0.05), t);
            assert!((oa.y_rel - 0.04).abs() < 1e-12, "y − y_CoP {}", oa.y_rel);
            assert!(
                (oa.y_rel - ob.y_rel).abs() < 1e-12,
                "{} vs {}",
                oa.y_rel,
                ob.y_rel
            );
            assert!(
                (oa.target.pos + 0.05 - ob.target.pos).abs() < 1e-9,
                "{oa:?} vs {ob:?}"
            );
            assert!((oa.lambda - ob.lambda).abs() < 1e-9);
            assert_eq!(oa.p_world_cop, [0.0, -0.1]);
        }
    }

    /// The hybrid's handover walks a pushed step at `handover_height`: with `nominal` the command of a step
    /// handed over mid-step is exactly z_n above the ground (the constant controller's; blend and ground
    /// low-pass off, so nothing else moves it); with `held` (the negative control) it stays at the last
    /// command before the handover, where the oscillation had taken it, more than 1 mm off z_n.
    /// Preconditions checked on the way: before the push the controller has full authority and η > 0 (the
    /// oscillation acts), the push takes the authority to 0, and both runs are identical until the push.
    #[test]
    fn a_handed_over_step_is_walked_at_the_handover_height() {
        let z_n = 0.78;
        let orbit = NominalOrbit::periodic(GRAVITY, z_n, 0.33, 0.1, Side::Right).expect("orbit");
        let kin = |dy: f64, dydot: f64| Kinematics {
            com: Vector3::new(0.0, -0.1 + orbit.y0_rel + dy, z_n),
            com_vel: Vector3::new(0.0, orbit.ydot0 + dydot, 0.0),
            p_feet: [Vector3::new(0.0, 0.1, 0.01), Vector3::new(0.0, -0.1, 0.01)],
        };
        let run = |height: HandoverHeight| {
            let mut set = ControllerSet::default();
            set.hybrid.oscillation.height.z_nominal = z_n;
            set.hybrid.smoothing.height.z_nominal = z_n;
            let c = ControllerKind::Hybrid.build(&set).expect("hybrid");
            let gait = GaitShape {
                step_time: 0.33,
                half_width: 0.1,
                z_nominal: z_n,
            };
            let coupling = HeightCoupling {
                blend_time_s: 0.0,
                ground_time_constant_s: 0.0,
                handover_height: height,
                ..HeightCoupling::default()
            };
            let mut st = HeightStage::new(c, gait, 0.01, coupling).expect("stage");
            st.start_step(Side::Right, &kin(0.0, 0.0), 0.0);
            let (mut before, mut after) = (HeightOut::default(), HeightOut::default());
            for i in 0..200 {
                let t = 1.0 + f64::from(i) * 1e-3;
                // 8 mm off the orbit laterally (η = 1, full authority), pushed by −0.6 m/s at 0.1 s.
                let k = if i < 100 {
                    kin(0.008, 0.0)
                } else {
                    kin(0.008, -0.6)
                };
                let o = st.update(&single(Side::Right), 0.0, &k, t);
                if i == 99 {
                    before = o;
                }
                after = o;
            }
            (before, after)
        };
        let (before, nominal) = run(HandoverHeight::Nominal);
        assert_eq!(before.authority, 1.0, "{before:?}");
        assert!(before.eta > 0.0, "{before:?}");
        assert!(
            (before.target.pos - z_n).abs() > 1e-3,
            "the oscillation moved the height: {before:?}"
        );
        assert_eq!(nominal.authority, 0.0, "{nominal:?}");
        assert!((nominal.target.pos - z_n).abs() < 1e-12, "{nominal:?}");
        assert_eq!((nominal.target.vel, nominal.target.acc), (0.0, 0.0));
        let (before_held, held) = run(HandoverHeight::Held);
        assert_eq!(before_held, before, "identical until the push");
        assert_eq!(held.authority, 0.0, "{held:?}");
        assert!(
            (held.target.pos - before.target.pos).abs() < 1e-12,
            "held at the last command: {held:?} vs {before:?}"
        );
    }

    /// Standing: the nominal height above the feet's soles, the CoP between the feet, no com-mid signals.
    #[test]
    fn standing_holds_the_nominal_height_over_the_feet() {
        let mut s = stage();
        let k = Kinematics {
            com: Vector3::new(0.0, 0.0, 0.8),
            com_vel: Vector3::zeros(),
            p_feet: [Vector3::new(0.1, 0.1, 0.03), Vector3::new(-0.1, -0.1, 0.05)],
        };
        let o = s.update(&GaitPhase::Stand { until: 0.5 }, 0.0, &k, 0.1);
        assert!((o.target.pos - (0.04 - 0.01 + 0.78)).abs() < 1e-12, "{o:?}");
        assert_eq!((o.target.vel, o.target.acc, o.lambda), (0.0, 0.0, 0.0));
        assert_eq!(o.p_world_cop, [0.0, 0.0]);
    }
}
