//! Foot placement and swing targets (Eq. 45 tracking the plan, contact-driven swing), the CoM shift of the
//! standing phase, and the torso targets: the task targets of the WBOS for one tick. The stage also screens
//! the swing foot's contacts before the walking state machine sees them ([`wbos_low::ContactScreen`]): a
//! contact that is not a landing (the toe against an unknown step's face) starts the step-over reflex
//! ([`wbos_low::step_over`]) instead of ending the swing.
//!
//! Points are those of the wbos-low tasks: the foot link origin on the ankle axis, `sole_depth` above the sole.

use biped_core::{ContactEvents, GRAVITY, Heading, Side};
use nalgebra::{Vector2, Vector3};
use planner_high::WalkPlan;
use wbos_low::{
    ContactScreen, FootPlacementInput, FootPlacementSettings, GaitPhase, PlanTarget, ScalarTarget,
    StepClock, StepOverKind, StepTimingSettings, SwingFootContact, SwingSettings, TaskTargets,
    adapt_step_timing, clear_of_edge, place_foot_on_plan, step_over_landing, step_over_target,
    swing_target,
};

use super::swing_clock::SwingClock;
use super::{GaitShape, HeightOut, Kinematics};

/// Fraction of the step's nominal duration after which the landing target is frozen (the last part of the
/// swing only descends onto it).
const FREEZE_FRACTION: f64 = 0.85;

/// The targets of one tick and what the log shows of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetsOut {
    /// The WBOS task targets.
    pub tasks: TaskTargets,
    /// Heading of the planned step being walked (the start heading while standing) `[rad]`.
    pub heading: f64,
    /// The swing-foot target, world frame `[m]` (zero while standing).
    pub p_world_swing_target: [f64; 3],
}

/// A step-over under way: where the swing foot was stopped and when.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StepOver {
    /// The swing foot's task point when the obstruction was reported, world frame `[m]`.
    p_world_obstructed: Vector3<f64>,
    /// Time of the obstruction `[s]`.
    t_start: f64,
    /// Over the obstacle or short of it.
    kind: StepOverKind,
    /// Whether the landing's lateral coordinate was placed again for the step-over's expected landing
    /// ([`wbos_low::StepOverSettings::replace_lateral`]).
    replaced: bool,
}

/// An edge an obstruction found: where the swing foot was stopped, in which direction it swung, and for
/// how many more swings landings keep clear of it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Edge {
    /// The stopped foot's task point, world frame `[m]`.
    p_world_obstructed: Vector3<f64>,
    /// Horizontal direction of the obstructed swing (unit, world frame).
    dir: Vector2<f64>,
    /// Swings left, the current one included.
    swings_left: u32,
}

/// The placement and swing of the current step, and the integral of the touchdown errors.
#[derive(Debug, Clone)]
pub struct TargetStage {
    placement: FootPlacementSettings,
    swing: SwingSettings,
    /// Swing reference duration per unit step time ([`SwingSettings::reference_duration`] of 1 s).
    swing_stretch: f64,
    step_time: f64,
    half_width: f64,
    z_nominal: f64,
    sole_depth: f64,
    first_stance: Side,
    swing_start: Vector3<f64>,
    land: Vector3<f64>,
    /// The integral of the touchdown errors in the heading frame (along, left) `[m]`, added to the planned
    /// foothold the placement aims at (one for both feet: per-foot integrators let the step width drift and
    /// fell in closed loop).
    foot_bias: Vector2<f64>,
    foothold_integral_gain: f64,
    timing: StepTimingSettings,
    clock: SwingClock,
    /// Landings vs obstructions of the swing foot.
    screen: ContactScreen,
    /// The step-over of this swing, if one is under way.
    step_over: Option<StepOver>,
    /// Step-overs started in this swing.
    step_overs_in_swing: u32,
    /// Step-overs started in the run.
    step_overs_total: usize,
    /// The last edge found, while landings keep clear of it.
    edge: Option<Edge>,
}

/// The settings of the target stage: the scenario's `[placement]`, `[swing]`, `[gait.timing]` and
/// `[walking] foothold_integral_gain`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetSettings {
    /// Foot placement (Eq. 45 tracking the plan).
    pub placement: FootPlacementSettings,
    /// Swing trajectory and its step-over reflex.
    pub swing: SwingSettings,
    /// Step-timing adaptation ([`wbos_low::step_timing`]).
    pub timing: StepTimingSettings,
    /// Gain of the integral of the touchdown errors (0: off).
    pub foothold_integral_gain: f64,
}

impl TargetStage {
    /// The stage with `settings` for `gait` (step time T `[s]`, half width d `[m]` and nominal CoM height z_n
    /// `[m]` above the ground), first stance `first_stance`, contact points `sole_depth` `[m]` above the soles;
    /// `contact` is the feet's contact state before the first plant step (per foot, [`Side::index`]), as the
    /// walking state machine starts.
    pub fn new(
        settings: TargetSettings,
        gait: GaitShape,
        sole_depth: f64,
        first_stance: Side,
        contact: [bool; 2],
    ) -> Self {
        let TargetSettings {
            placement,
            swing,
            timing,
            foothold_integral_gain,
        } = settings;
        Self {
            placement,
            swing,
            swing_stretch: swing.reference_duration(1.0),
            step_time: gait.step_time,
            half_width: gait.half_width,
            z_nominal: gait.z_nominal,
            sole_depth,
            first_stance,
            swing_start: Vector3::zeros(),
            land: Vector3::zeros(),
            foot_bias: Vector2::zeros(),
            foothold_integral_gain,
            timing,
            clock: SwingClock::new(f64::NAN, gait.step_time, 1.0),
            screen: ContactScreen::new(contact),
            step_over: None,
            step_overs_in_swing: 0,
            step_overs_total: 0,
            edge: None,
        }
    }

    /// The touchdown time of the current swing from lift-off (step-timing adaptation) `[s]`.
    pub fn touchdown_time(&self) -> f64 {
        self.clock.duration
    }

    /// A step starts on `stance`: the swing starts where the other foot is.
    pub fn start_step(&mut self, stance: Side, kin: &Kinematics) {
        self.swing_start = kin.foot(stance.other());
        self.land = self.swing_start;
        self.screen.start_swing(stance.other());
        self.step_over = None;
        self.step_overs_in_swing = 0;
        if let Some(e) = &mut self.edge {
            e.swings_left = e.swings_left.saturating_sub(1);
        }
        self.edge = self.edge.filter(|e| e.swings_left > 0);
    }

    /// Horizontal direction of the current swing (lift-off → landing; unit, world frame), or of `heading`
    /// `[rad]` for a swing in place.
    fn swing_dir(&self, heading: f64) -> Vector2<f64> {
        let d = Vector2::new(
            self.land.x - self.swing_start.x,
            self.land.y - self.swing_start.y,
        );
        if d.norm() > 1e-3 {
            d.normalize()
        } else {
            let h = Heading::new(heading);
            Vector2::new(h.cos, h.sin)
        }
    }

    /// Step-overs started so far in the run.
    pub fn step_overs(&self) -> usize {
        self.step_overs_total
    }

    /// The contact events of the last plant step as the walking state machine must see them at time `t`
    /// `[s]` in `phase` of a step of heading `heading` `[rad]`: a contact of the swing foot that is not a
    /// landing (its contact force `f_world_feet` (world frame `[N]`, per foot) pushing the foot back against
    /// its swing, [`wbos_low::swing_contact`]) is hidden, and starts a step-over from where the foot is, while
    /// the reflex has step-overs left in this swing.
    pub fn screen_contacts(
        &mut self,
        phase: &GaitPhase,
        heading: f64,
        events: &ContactEvents,
        f_world_feet: [Vector3<f64>; 2],
        kin: &Kinematics,
        t: f64,
    ) -> ContactEvents {
        let so = self.swing.step_over;
        let swing = match *phase {
            GaitPhase::Single { stance, .. } => Some(stance.other()),
            GaitPhase::Stand { .. } => None,
        };
        let dir = self.swing_dir(heading);
        let foot = match swing {
            Some(side) => SwingFootContact {
                f_world: f_world_feet[side.index()],
                height_above_landing: kin.foot(side).z - self.sole_depth - self.land.z,
                dir,
                step_over_available: so.enabled() && self.step_overs_in_swing < so.max_per_swing,
            },
            None => SwingFootContact {
                f_world: Vector3::zeros(),
                height_above_landing: 0.0,
                dir,
                step_over_available: false,
            },
        };
        let r = self.screen.screen(&so, events, &foot);
        let restart = self
            .step_over
            .is_none_or(|o| so.may_restart(o.kind, t - o.t_start));
        if let (
            true,
            true,
            GaitPhase::Single {
                stance,
                t0,
                duration,
                ..
            },
        ) = (r.obstruction, restart, *phase)
        {
            let p = kin.foot(stance.other());
            self.step_over = Some(StepOver {
                p_world_obstructed: p,
                t_start: t,
                kind: so.choose(t - t0, duration),
                replaced: false,
            });
            self.edge = Some(Edge {
                p_world_obstructed: p,
                dir,
                swings_left: so.edge_memory_swings + 1,
            });
            self.step_overs_in_swing += 1;
            self.step_overs_total += 1;
        }
        r.events
    }

    /// Where the placement aimed at the end of the last swing, world frame `[m]`.
    pub fn landing_target(&self) -> [f64; 2] {
        [self.land.x, self.land.y]
    }

    /// Integral action on the touchdown error at the end of a step of heading `heading` `[rad]` that landed at
    /// `td` instead of `planned` (world frame `[m]`): `β ← β + κ (touchdown − planned)` in the heading frame,
    /// `|β| ≤ 0.1 m`. The placement aims at `planned + β`; this removes the steady offset an unmodelled
    /// per-step bias leaves (docs/architecture.md).
    pub fn learn_foot_bias(&mut self, heading: f64, td: [f64; 2], planned: [f64; 2]) {
        let kappa = self.foothold_integral_gain;
        if kappa <= 0.0 {
            return;
        }
        let h = Heading::new(heading);
        let (ex, ey) = (td[0] - planned[0], td[1] - planned[1]);
        let e = Vector2::new(h.along(ex, ey), h.left(ex, ey));
        let b = &mut self.foot_bias;
        *b += e * kappa;
        let n = b.norm();
        if n > 0.1 {
            *b *= 0.1 / n;
        }
    }

    /// The task targets at time `t` `[s]` in `phase`, following `plan`, with the height command `height`.
    pub fn update(
        &mut self,
        phase: &GaitPhase,
        plan: &WalkPlan,
        height: &HeightOut,
        kin: &Kinematics,
        p_world_torso: &Vector3<f64>,
        t: f64,
    ) -> TargetsOut {
        let mut tasks = TaskTargets {
            torso_pitch: ScalarTarget::hold(0.0),
            torso_roll: ScalarTarget::hold(0.0),
            com_height: height.target,
            ..TaskTargets::default()
        };
        match *phase {
            GaitPhase::Stand { until } => {
                let heading = plan.start_heading;
                tasks.torso_yaw = ScalarTarget::hold(heading);
                tasks.com_lateral = ScalarTarget::hold(self.weight_shift(heading, kin, until, t));
                TargetsOut {
                    tasks,
                    heading,
                    p_world_swing_target: [0.0; 3],
                }
            }
            GaitPhase::Single {
                stance,
                t0,
                duration,
                k,
                ..
            } => {
                let step = plan.step(k);
                let heading = step.heading;
                let ps = kin.foot(stance);
                let cop_z = ps.z - self.sole_depth;
                let t_in = t - t0;
                if self.clock.t0 != t0 {
                    self.clock = SwingClock::new(t0, duration, self.swing_stretch);
                }
                let so = self.swing.step_over;
                let replacing = so.replace_lateral && self.step_over.is_some();
                let on_plan = |t_remaining: f64| {
                    // The learned offset of the touchdowns, heading frame → world.
                    let (bias, h) = (self.foot_bias, Heading::new(heading));
                    let (f, xi) = (step.p_world_foothold, step.xi_end);
                    let input = FootPlacementInput {
                        p_stance: Vector3::new(ps.x, ps.y, cop_z),
                        com: kin.com,
                        com_vel: kin.com_vel,
                        p_torso: *p_world_torso,
                        heading,
                        swing_side: stance.other(),
                        t_remaining,
                        step_time: self.step_time,
                        step_length: plan.step(k + 1).step_length,
                        half_width: self.half_width,
                        landing_z: cop_z + self.sole_depth,
                    };
                    let target = PlanTarget {
                        p_world_foothold: Vector2::new(f[0], f[1])
                            + Vector2::from(h.to_world(bias.x, bias.y)),
                        xi_end_nominal: Vector2::new(xi[0], xi[1]),
                    };
                    (input, target)
                };
                if t_in < FREEZE_FRACTION * self.clock.duration && !replacing {
                    let swing_now = kin.foot(stance.other());
                    let (input, target) = on_plan(duration - t_in);
                    let timing = adapt_step_timing(
                        &self.timing,
                        &self.placement,
                        &input,
                        &target,
                        &StepClock {
                            t_in,
                            nominal: duration,
                            current: self.clock.duration,
                            p_world_swing: swing_now.xy(),
                        },
                    );
                    self.clock
                        .retime(t_in, timing.duration, 1.0 / self.swing_stretch);
                    let p = timing.placement;
                    self.land = Vector3::new(p.target.x, p.target.y, cop_z);
                }
                if let Some(o) = self.step_over.as_mut().filter(|o| replacing && !o.replaced) {
                    // Once, at the obstruction: the lateral coordinate for the expected landing.
                    let (z_o, z_land) = (o.p_world_obstructed.z, cop_z + self.sole_depth);
                    let t_land = so.expected_landing_after(o.kind, z_o, z_land) - (t - o.t_start);
                    let (input, target) = on_plan(t_land.max(0.0));
                    let p = place_foot_on_plan(&self.placement, &input, &target).target;
                    let h = Heading::new(heading);
                    let [dx, dy] = h.to_world(0.0, h.left(p.x - self.land.x, p.y - self.land.y));
                    self.land += Vector3::new(dx, dy, 0.0);
                    o.replaced = true;
                }
                let mut target =
                    Vector3::new(self.land.x, self.land.y, self.land.z + self.sole_depth);
                let so = &self.swing.step_over;
                if let (Some(e), None) = (self.edge, self.step_over) {
                    target = clear_of_edge(so, &e.p_world_obstructed, &target, &e.dir);
                }
                let sw = match self.step_over {
                    Some(o) => {
                        let dir = self.swing_dir(heading);
                        let p_o = &o.p_world_obstructed;
                        let land = step_over_landing(so, o.kind, p_o, &target, &dir);
                        step_over_target(
                            so,
                            o.kind,
                            self.swing.end_depth,
                            p_o,
                            &land,
                            t - o.t_start,
                        )
                    }
                    // The swing reference at the clock's phase: time φ/rate of a reference lasting 1/rate.
                    None => {
                        let ref_duration = 1.0 / self.clock.rate;
                        swing_target(
                            &self.swing,
                            &self.swing_start,
                            &target,
                            self.clock.phase(t_in) * ref_duration,
                            ref_duration,
                        )
                    }
                };
                tasks.swing_foot = sw;
                // The yaw targets (used by the WBOS's yaw tasks of a hip-yaw robot only), ramped over the
                // swing to this step's heading: the torso's from the last step's heading (the stance foot's),
                // the swing foot's from the heading it landed with two steps ago, where it lifts off (starting
                // it at the stance foot's heading instead asks for a jump of a step's turn at lift-off, whose
                // reaction spins the stance foot).
                let heading_of =
                    |j: Option<usize>| j.map_or(plan.start_heading, |j| plan.step(j).heading);
                let (torso_from, foot_from) =
                    (heading_of(k.checked_sub(1)), heading_of(k.checked_sub(2)));
                let d = self.clock.duration;
                tasks.torso_yaw = super::heading_ramp(torso_from, heading, t_in, d);
                tasks.swing_foot_yaw = super::heading_ramp(foot_from, heading, t_in, d);
                TargetsOut {
                    tasks,
                    heading,
                    p_world_swing_target: [sw.pos.x, sw.pos.y, sw.pos.z],
                }
            }
        }
    }

    /// The CoM's lateral target while standing (heading frame): from between the feet toward the first
    /// stance foot, to the mid-stance point of the periodic orbit, `d / cosh(ωT/2)` from that foot, along a
    /// min-jerk ramp that ends at `until` `[s]`.
    fn weight_shift(&self, heading: f64, kin: &Kinematics, until: f64, t: f64) -> f64 {
        let h = Heading::new(heading);
        let lat = |p: &Vector3<f64>| h.left(p.x, p.y);
        let p = &kin.p_feet;
        let mid = 0.5 * (lat(&p[0]) + lat(&p[1]));
        let w = (GRAVITY / self.z_nominal).sqrt();
        let first = kin.foot(self.first_stance);
        let goal = lat(&first)
            - self.first_stance.sign() * self.half_width / (0.5 * w * self.step_time).cosh();
        let phi = (t / until.max(1e-3)).clamp(0.0, 1.0);
        let s = phi * phi * phi * (10.0 - 15.0 * phi + 6.0 * phi * phi);
        mid + (goal - mid) * s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::GRAVITY;

    const T: f64 = 0.33;
    const D: f64 = 0.1;
    const Z: f64 = 0.78;

    fn stage() -> TargetStage {
        TargetStage::new(
            TargetSettings {
                placement: FootPlacementSettings::default(),
                swing: SwingSettings::default(),
                timing: StepTimingSettings::default(),
                foothold_integral_gain: 0.05,
            },
            GaitShape {
                step_time: T,
                half_width: D,
                z_nominal: Z,
            },
            0.01,
            Side::Left,
            [true, true],
        )
    }

    /// Single support on the left foot from t = 1 s, step 0 of nominal duration T.
    fn left_stance() -> GaitPhase {
        GaitPhase::Single {
            stance: Side::Left,
            t0: 1.0,
            duration: T,
            t_offset: 0.0,
            k: 0,
        }
    }

    fn kin() -> Kinematics {
        Kinematics {
            com: Vector3::new(0.0, 0.0, 0.79),
            com_vel: Vector3::zeros(),
            p_feet: [Vector3::new(0.0, D, 0.01), Vector3::new(0.0, -D, 0.01)],
        }
    }

    fn plan() -> WalkPlan {
        WalkPlan::stepping_in_place(
            [([0.0, D], Side::Left), ([0.0, -D], Side::Right)],
            [0.0, 0.0],
            0.0,
            T,
            Z,
            GRAVITY,
        )
    }

    /// Standing, the CoM's lateral target moves from between the feet (t = 0) to the periodic orbit's
    /// mid-stance point d / cosh(ωT/2) inside the first stance foot (t ≥ until), half-way at half time
    /// (min-jerk); the torso keeps the start heading.
    #[test]
    fn standing_shifts_the_com_over_the_first_stance_foot() {
        let mut s = stage();
        let (p, k) = (plan(), kin());
        let stand = GaitPhase::Stand { until: 0.5 };
        let at = |s: &mut TargetStage, t: f64| {
            s.update(&stand, &p, &HeightOut::default(), &k, &k.com, t)
        };
        let w = (GRAVITY / Z).sqrt();
        let goal = D - D / (0.5 * w * T).cosh();
        assert!(at(&mut s, 0.0).tasks.com_lateral.pos.abs() < 1e-15);
        assert!((at(&mut s, 0.25).tasks.com_lateral.pos - 0.5 * goal).abs() < 1e-12);
        for t in [0.5, 0.7] {
            let o = at(&mut s, t);
            assert!((o.tasks.com_lateral.pos - goal).abs() < 1e-12, "{o:?}");
            assert_eq!(o.tasks.torso_yaw.pos, 0.0);
        }
        assert!(goal > 0.0 && goal < D, "inside the left foot: {goal}");
    }

    /// In single support the swing starts where the swing foot lifted off and aims at the landing point the
    /// placement chose; after the freeze fraction of the step the landing point no longer moves.
    #[test]
    fn the_swing_starts_at_lift_off_and_its_landing_freezes_late_in_the_step() {
        let mut s = stage();
        let (p, mut k) = (plan(), kin());
        s.start_step(Side::Left, &k);
        let phase = left_stance();
        let tick = |s: &mut TargetStage, k: &Kinematics, t_in: f64| {
            s.update(&phase, &p, &HeightOut::default(), k, &k.com, 1.0 + t_in)
        };
        let start = tick(&mut s, &k, 0.0).p_world_swing_target;
        assert!(
            (start[0]).abs() < 1e-12 && (start[1] + D).abs() < 1e-12,
            "{start:?}"
        );
        tick(&mut s, &k, 0.8 * T);
        let frozen = s.landing_target();
        k.com_vel = Vector3::new(0.0, -0.5, 0.0);
        tick(&mut s, &k, 0.9 * T);
        assert_eq!(
            s.landing_target(),
            frozen,
            "frozen after {FREEZE_FRACTION} of the step"
        );
        tick(&mut s, &k, 0.5 * T);
        assert!(
            s.landing_target()[1] < frozen[1] - 1e-3,
            "a push to the right moves the landing right"
        );
    }

    /// Early in a swing of the right foot (left stance), a push toward the stance side (+y, 0.5 m/s) brings the
    /// touchdown forward; undisturbed, or with the lever off (the negative control), the nominal time stays.
    #[test]
    fn a_push_toward_the_stance_side_brings_the_touchdown_forward() {
        let p = plan();
        let phase = left_stance();
        let run = |enabled: bool, vy: f64| {
            let mut s = stage();
            s.timing.enabled = enabled;
            let mut k = kin();
            k.com = Vector3::new(0.0, 0.05, 0.79);
            k.com_vel = Vector3::new(0.0, vy, 0.0);
            s.start_step(Side::Left, &k);
            s.update(&phase, &p, &HeightOut::default(), &k, &k.com, 1.05);
            s.touchdown_time()
        };
        let early = run(true, 0.5);
        assert!(early < 0.7 * T, "touchdown at {early} s of {T}");
        assert_eq!(run(false, 0.5), T);
        assert_eq!(run(true, 0.0), T);
    }

    /// A swing-foot contact 4 cm above the landing height that pushes the foot back is not passed on to the
    /// state machine; it starts a step-over from where the foot is, whose target rises by the lift. The
    /// lift-off's events pass unchanged, and the next step swings nominally.
    #[test]
    fn an_obstruction_is_hidden_and_the_swing_steps_over() {
        let mut s = stage();
        let (p, mut k) = (plan(), kin());
        s.start_step(Side::Left, &k);
        let phase = left_stance();
        let at = |s: &mut TargetStage, k: &Kinematics, t: f64| {
            s.update(&phase, &p, &HeightOut::default(), k, &k.com, t)
        };
        at(&mut s, &k, 1.0);
        let none = [Vector3::zeros(); 2];
        let lift_off = ContactEvents {
            touchdown: [false, false],
            liftoff: [false, true],
        };
        assert_eq!(
            s.screen_contacts(&phase, 0.0, &lift_off, none, &k, 1.001),
            lift_off
        );
        k.p_feet[1] = Vector3::new(0.05, -D, 0.05);
        let touch = ContactEvents {
            touchdown: [false, true],
            liftoff: [false, false],
        };
        // Pushed back against the swing at 6× the vertical force.
        let dir = s.swing_dir(0.0);
        let face = [
            Vector3::zeros(),
            Vector3::new(-300.0 * dir.x, -300.0 * dir.y, 50.0),
        ];
        let t_o = 1.15;
        let shown = s.screen_contacts(&phase, 0.0, &touch, face, &k, t_o);
        assert_eq!(shown, ContactEvents::NONE, "hidden from the state machine");
        assert_eq!(s.step_overs(), 1);
        let so = SwingSettings::default().step_over;
        let d = match so.choose(t_o - 1.0, T) {
            StepOverKind::Over { duration } => duration,
            other => panic!("{other:?}"),
        };
        let start = at(&mut s, &k, t_o).p_world_swing_target;
        assert!(
            (start[2] - 0.05).abs() < 1e-12,
            "from the stopped foot: {start:?}"
        );
        // End of the rise (σ = 0.35): the lift above the stopped foot (1e-9: the rounding of the blend).
        let risen = at(&mut s, &k, t_o + 0.35 * d).p_world_swing_target;
        assert!((risen[2] - 0.05 - so.lift).abs() < 1e-9, "{risen:?}");
        // A new swing forgets it: the nominal swing starts from the foot on the ground again.
        s.start_step(Side::Right, &kin());
        let next = GaitPhase::Single {
            stance: Side::Right,
            t0: 1.0,
            duration: T,
            t_offset: 0.0,
            k: 1,
        };
        let o = s.update(&next, &p, &HeightOut::default(), &kin(), &kin().com, 1.0);
        assert!((o.p_world_swing_target[2] - 0.01).abs() < 1e-12, "{o:?}");
    }

    /// The touchdown-error integral works in the heading frame and is bounded by 0.1 m.
    #[test]
    fn the_foot_bias_integrates_in_the_heading_frame_and_saturates() {
        let mut s = stage();
        s.learn_foot_bias(std::f64::consts::FRAC_PI_2, [0.0, 0.2], [0.0, 0.0]);
        assert!(
            (s.foot_bias.x - 0.01).abs() < 1e-15 && s.foot_bias.y.abs() < 1e-15,
            "{}",
            s.foot_bias
        );
        for _ in 0..100 {
            s.learn_foot_bias(0.0, [1.0, 1.0], [0.0, 0.0]);
        }
        assert!((s.foot_bias.norm() - 0.1).abs() < 1e-12, "{}", s.foot_bias);
    }
}
