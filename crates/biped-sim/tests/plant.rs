//! Behaviour of the rapier plant: joint torques, free fall, standing contact forces, pushes,
//! bad inputs and determinism.

mod common;

use approx::assert_relative_eq;
use biped_sim::{
    AnkleSpring, BuildError, InitialState, Plant, Push, RapierBiped, SimError, SimSettings, World,
};
use common::*;
use nalgebra::Vector3;

/// One link hanging from a fixed base on a revolute joint about y, centre of mass 0.3 m from the
/// axis; gravity off so the joint sees only the applied torque.
const PENDULUM: &str = r#"<robot name="pendulum">
  <link name="base"><inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.3 0 0" rpy="0 0 0"/><mass value="2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial></link>
  <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit effort="100" velocity="10"/></joint>
</robot>"#;

#[test]
fn pendulum_under_constant_torque_accelerates_at_tau_over_inertia() {
    let settings = SimSettings {
        gravity_z: 0.0,
        foot_links: vec![],
        ..Default::default()
    };
    let initial = InitialState {
        iso_world_torso: nalgebra::Isometry3::identity(),
        joint_positions: vec![0.0],
        feet_on_ground: false,
        fixed_base: true,
        ..InitialState::biped_standing()
    };
    let mut p =
        RapierBiped::from_urdf_str(PENDULUM, settings, &World::empty(), &initial).expect("builds");
    let tau = 3.0;
    // Inertia about the axis: I_yy(com) + m d² = 0.05 + 2 · 0.3² = 0.23 kg·m².
    let inertia = 0.05 + 2.0 * 0.3 * 0.3;
    p.set_torques(&[tau]).expect("one torque");
    let steps = 200;
    for _ in 0..steps {
        p.step().expect("steps");
    }
    let t = p.time();
    let qd = p.sensed().joint_velocities[0];
    let q = p.sensed().joint_positions[0];
    // The rotation is about a principal axis through a fixed point: no Coriolis or gyroscopic
    // term, so the integrator is exact for q̇ up to rounding; q from symplectic Euler is exact up
    // to an O(dt) offset of ½·q̈·dt·t.
    let qdd = tau / inertia;
    assert_relative_eq!(qd / t, qdd, max_relative = 1e-9);
    let dt = p.settings().dt;
    assert!(
        (q - 0.5 * qdd * t * t).abs() <= qdd * dt * t,
        "q = {q}, expected ½ q̈ t² = {} within q̈·dt·t",
        0.5 * qdd * t * t
    );
}

#[test]
fn passive_robot_dropped_falls_at_g_until_its_feet_touch() {
    let settings = SimSettings::default();
    let mut p = biped(
        settings.clone(),
        &World::default(),
        &InitialState::biped_in_air(1.0),
    );
    let m = p.total_mass();
    let g = settings.gravity_z;
    let mut p_prev = p.linear_momentum();
    let mut steps_in_air = 0;
    loop {
        p.set_torques(&[0.0; 6]).expect("six torques");
        let ev = p.step().expect("steps");
        if !ev.touchdown.is_empty() || p.sensed().feet.iter().any(|f| f.in_contact) {
            break;
        }
        let p_now = p.linear_momentum();
        // Internal torques (the ankle spring) and joint motion cannot change the whole-body
        // momentum: dP/dt = m g exactly, up to rounding of the accumulated momenta.
        let a = (p_now - p_prev) / (m * settings.dt);
        assert!(
            (a - Vector3::new(0.0, 0.0, g)).norm() < 1e-6,
            "step {steps_in_air}: centre-of-mass acceleration {a:?}, expected (0, 0, {g})"
        );
        p_prev = p_now;
        steps_in_air += 1;
        assert!(steps_in_air < 1000, "never touched down");
    }
    // Free fall from a sole height of 1.0 − 0.762 = 0.238 m takes √(2·0.238/9.81) = 0.220 s; the
    // contact (or its prediction) comes a few steps earlier or later.
    let t = steps_in_air as f64 * settings.dt;
    assert!(
        (t - 0.220).abs() < 0.01,
        "touchdown after {t} s, expected ≈ 0.220 s"
    );
}

#[test]
fn standing_robot_feet_carry_its_weight() {
    let settings = SimSettings::default();
    let init = balanced_stance(&settings);
    let mut p = biped(settings.clone(), &World::default(), &init);
    let q_ref = init.joint_positions.clone();
    let m_g = p.total_mass() * -settings.gravity_z;
    let (mut sum, mut n) = (0.0, 0);
    for k in 0..600 {
        let tau = hold_torques(&p, &q_ref);
        p.set_torques(&tau).expect("six torques");
        p.step().expect("steps");
        let s = p.sensed();
        assert!(
            s.feet.iter().all(|f| f.in_contact),
            "t = {}: a foot lost contact",
            s.time
        );
        assert!(!s.body_contact, "t = {}: torso touches the ground", s.time);
        // Passive ankles: in stance the swing spring applies nothing (from the second step on: the
        // first step starts before any contact has been sensed).
        let ankle_tau = [p.applied_joint_torques()[3], p.applied_joint_torques()[7]];
        if k > 0 {
            assert_eq!(
                ankle_tau,
                [0.0, 0.0],
                "t = {}: ankle torque in stance",
                s.time
            );
        }
        if k >= 200 {
            sum += s.feet.iter().map(|f| f.f_world.z).sum::<f64>();
            n += 1;
        }
    }
    // After the 0.2 s landing transient the robot is still: the mean vertical contact force
    // equals m g (the issue's 2 % bound; we measure far closer).
    let mean = sum / n as f64;
    assert!(
        (mean - m_g).abs() < 0.02 * m_g,
        "mean vertical contact force {mean} N, expected m g = {m_g} N ± 2 %"
    );
    // The two feet share the load about equally (the stance is symmetric).
    let s = p.sensed();
    let (l, r) = (s.feet[0].normal_force, s.feet[1].normal_force);
    assert!((l - r).abs() < 0.1 * (l + r), "left {l} N, right {r} N");
}

#[test]
fn push_in_the_air_delivers_exactly_force_times_duration() {
    let settings = SimSettings {
        gravity_z: 0.0,
        ..Default::default()
    };
    let mut p = biped(settings, &World::empty(), &InitialState::biped_in_air(2.0));
    let p0 = p.linear_momentum();
    p.push(&Push {
        link: "torso".into(),
        p_link_point: Vector3::new(0.0, 0.0, 0.25),
        f_world: Vector3::new(0.0, 2100.0, 0.0),
        duration: 0.002,
    })
    .expect("push accepted");
    for _ in 0..5 {
        p.set_torques(&[0.0; 6]).expect("six torques");
        p.step().expect("steps");
    }
    let dp = p.linear_momentum() - p0;
    // No gravity, no contact: the only external impulse is the push, 2100 N × 2 ms = 4.2 N·s.
    // rapier's semi-implicit Coriolis term, (M + dt·C)⁻¹, does not conserve momentum exactly
    // while the pushed robot spins (we see ~3·10⁻⁵ relative): bound 10⁻³ relative.
    assert!(
        (dp - Vector3::new(0.0, 4.2, 0.0)).norm() < 1e-3 * 4.2,
        "Δp = {dp:?}, expected (0, 4.2, 0) N·s"
    );
}

#[test]
fn lateral_push_on_the_standing_robot_changes_its_momentum_by_4_2_newton_seconds() {
    let settings = SimSettings::default();
    let init = balanced_stance(&settings);
    let mut p = biped(settings.clone(), &World::default(), &init);
    let q_ref = init.joint_positions.clone();
    for _ in 0..200 {
        let tau = hold_torques(&p, &q_ref);
        p.set_torques(&tau).expect("six torques");
        p.step().expect("steps");
    }
    let p0 = p.linear_momentum();
    p.push(&Push {
        link: "torso".into(),
        p_link_point: Vector3::new(0.0, 0.0, 0.25),
        f_world: Vector3::new(0.0, 2100.0, 0.0),
        duration: 0.002,
    })
    .expect("push accepted");
    for _ in 0..2 {
        let tau = hold_torques(&p, &q_ref);
        p.set_torques(&tau).expect("six torques");
        p.step().expect("steps");
    }
    let dp = p.linear_momentum() - p0;
    // The feet's friction also acts during the 2 ms; the issue bounds the lateral change at 5 %.
    assert!(
        (dp.y - 4.2).abs() < 0.05 * 4.2,
        "Δp_y = {} N·s, expected 4.2 N·s ± 5 %",
        dp.y
    );
}

#[test]
fn bad_inputs_are_errors_and_leave_the_plant_usable() {
    let mut p = biped(
        SimSettings::default(),
        &World::default(),
        &InitialState::biped_standing(),
    );
    assert_eq!(
        p.set_torques(&[0.0; 8]),
        Err(SimError::TorqueLength {
            expected: 6,
            got: 8
        })
    );
    match p.set_torques(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]) {
        Err(SimError::NonFiniteTorque { joint, .. }) => assert_eq!(joint, "left_hip_pitch"),
        other => panic!("expected NonFiniteTorque(left_hip_pitch), got {other:?}"),
    }
    let push = |link: &str, duration: f64| Push {
        link: link.into(),
        p_link_point: Vector3::zeros(),
        f_world: Vector3::new(1.0, 0.0, 0.0),
        duration,
    };
    assert_eq!(
        p.push(&push("tail", 0.01)),
        Err(SimError::UnknownLink {
            name: "tail".into()
        })
    );
    assert!(matches!(
        p.push(&push("torso", -1.0)),
        Err(SimError::BadPush { .. })
    ));
    assert!(matches!(
        p.push(&push("torso", f64::NAN)),
        Err(SimError::BadPush { .. })
    ));
    p.step().expect("still steps after rejected inputs");
}

#[test]
fn torques_beyond_the_effort_limit_are_clamped_and_reported() {
    let mut p = biped(
        SimSettings::default(),
        &World::empty(),
        &InitialState::biped_in_air(2.0),
    );
    let clamped = p
        .set_torques(&[0.0, 200.0, -10.0, 0.0, 0.0, -151.0])
        .expect("finite torques");
    assert_eq!(clamped.iter().collect::<Vec<_>>(), [1, 5]);
    let ev = p.step().expect("steps");
    assert_eq!(ev.clamped, clamped);
    let applied = p.applied_joint_torques();
    assert_eq!((applied[1], applied[2], applied[6]), (150.0, -10.0, -150.0));
}

#[test]
fn bad_setup_is_an_error_naming_the_problem() {
    let w = World::default();
    let mut init = InitialState::biped_standing();
    init.joint_positions.pop();
    let r = RapierBiped::from_urdf_path(&urdf_path(), SimSettings::default(), &w, &init);
    assert!(
        matches!(
            r,
            Err(BuildError::InitialLength {
                expected: 8,
                got: 7
            })
        ),
        "{r:?}"
    );
    let mut init = InitialState::biped_standing();
    init.joint_positions[2] = 3.0; // knee range is [-0.1, 2.4]
    let r = RapierBiped::from_urdf_path(&urdf_path(), SimSettings::default(), &w, &init);
    assert!(
        matches!(&r, Err(BuildError::BadInitial { problem }) if problem.contains("left_knee")),
        "{r:?}"
    );
    let settings = SimSettings {
        foot_links: vec!["left_toe".into()],
        ..Default::default()
    };
    let r =
        RapierBiped::from_urdf_path(&urdf_path(), settings, &w, &InitialState::biped_standing());
    assert!(
        matches!(&r, Err(BuildError::UnknownLink { name }) if name == "left_toe"),
        "{r:?}"
    );
    let settings = SimSettings {
        foot_links: vec!["left_thigh".into()],
        ..Default::default()
    };
    let r =
        RapierBiped::from_urdf_path(&urdf_path(), settings, &w, &InitialState::biped_standing());
    assert!(
        matches!(&r, Err(BuildError::FootWithoutCollision { link }) if link == "left_thigh"),
        "{r:?}"
    );
}

/// Torques that exercise every joint, for the determinism check.
fn wobble(p: &RapierBiped, k: usize) -> Vec<f64> {
    let q_ref = InitialState::biped_standing().joint_positions;
    let mut tau = hold_torques(p, &q_ref);
    for (i, t) in tau.iter_mut().enumerate() {
        *t += 20.0 * ((k as f64) * 0.01 + i as f64).sin();
    }
    tau
}

#[test]
fn same_inputs_give_bit_identical_histories_over_2000_steps() {
    let run = || {
        let mut p = biped(
            SimSettings::default(),
            &World::default(),
            &InitialState::biped_standing(),
        );
        let mut history: Vec<u64> = Vec::new();
        for k in 0..2000 {
            if k == 500 {
                p.push(&Push {
                    link: "torso".into(),
                    p_link_point: Vector3::new(0.05, 0.0, 0.3),
                    f_world: Vector3::new(300.0, 200.0, 0.0),
                    duration: 0.01,
                })
                .expect("push");
            }
            let tau = wobble(&p, k);
            p.set_torques(&tau).expect("torques");
            p.step().expect("steps");
            let s = p.sensed();
            history.extend(s.p_world_torso.iter().map(|v| v.to_bits()));
            history.extend(s.q_world_torso.coords.iter().map(|v| v.to_bits()));
            history.extend(s.v_world_torso.iter().map(|v| v.to_bits()));
            history.extend(s.w_world_torso.iter().map(|v| v.to_bits()));
            history.extend(s.joint_positions.iter().map(|v| v.to_bits()));
            history.extend(s.joint_velocities.iter().map(|v| v.to_bits()));
            history.extend(
                s.feet
                    .iter()
                    .flat_map(|f| f.f_world.iter().map(|v| v.to_bits())),
            );
        }
        history
    };
    let (a, b) = (run(), run());
    assert_eq!(a.len(), b.len());
    let first_diff = a.iter().zip(&b).position(|(x, y)| x != y);
    assert_eq!(first_diff, None, "histories differ at entry {first_diff:?}");
}

#[test]
fn sensed_origin_velocity_matches_the_motion_of_the_origin() {
    // Two routes to the torso origin's velocity: the plant's conversion from the centre-of-mass
    // velocity, and the finite difference of the sensed origin position. With one solver
    // iteration the position update is symplectic Euler, so the trapezoidal finite difference
    // errs by O(a·dt) + O(ω²·r·dt); at dt = 10 µs that is ~10⁻⁴ m/s, while reporting the centre
    // of mass's velocity instead would be off by |ω × r| ≈ 0.5 m/s here.
    let settings = SimSettings {
        gravity_z: 0.0,
        dt: 1e-5,
        solver_iterations: 1,
        ..Default::default()
    };
    let mut p = biped(
        settings.clone(),
        &World::empty(),
        &InitialState::biped_in_air(2.0),
    );
    p.push(&Push {
        link: "torso".into(),
        p_link_point: Vector3::new(0.1, 0.1, 0.5),
        f_world: Vector3::new(40000.0, -30000.0, 20000.0),
        duration: 2e-4,
    })
    .expect("push");
    for _ in 0..30 {
        p.set_torques(&[0.0; 6]).expect("torques");
        p.step().expect("steps");
    }
    let s0 = p.sensed().clone();
    p.step().expect("steps");
    let s1 = p.sensed().clone();
    let fd = (s1.p_world_torso - s0.p_world_torso) / settings.dt;
    let avg = 0.5 * (s0.v_world_torso + s1.v_world_torso);
    assert!(
        s0.w_world_torso.norm() > 1.0,
        "the push should spin the torso: ω = {:?}",
        s0.w_world_torso
    );
    assert!(
        (fd - avg).norm() < 1e-3,
        "finite difference {fd:?}, sensed mean {avg:?}"
    );
}

#[test]
fn ankle_spring_levels_the_swing_foot_and_is_off_without_stiffness() {
    // In the air, start with the feet pitched 0.3 rad toe-down from level; the spring brings
    // them back to level within 0.3 s (19 Hz mode, about critically damped).
    let mut init = InitialState::biped_in_air(2.0);
    init.joint_positions[3] += 0.3;
    init.joint_positions[7] += 0.3;
    let settings = SimSettings {
        gravity_z: 0.0,
        ..Default::default()
    };
    let mut p = biped(settings.clone(), &World::empty(), &init);
    let q_ref = init.joint_positions.clone();
    for _ in 0..300 {
        let tau = hold_torques(&p, &q_ref);
        p.set_torques(&tau).expect("torques");
        p.step().expect("steps");
    }
    let x_foot = p.iso_world_link_named("left_foot").expect("foot").rotation * Vector3::x();
    assert!(
        x_foot.z.abs() < 0.01,
        "foot x axis z-component {} after 0.3 s, expected ≈ 0",
        x_foot.z
    );

    let off = SimSettings {
        ankle_spring: AnkleSpring {
            stiffness: 0.0,
            damping: 0.0,
        },
        ..settings
    };
    let mut p = biped(off, &World::empty(), &init);
    p.step().expect("steps");
    assert_eq!(p.applied_joint_torques()[3], 0.0);
}

#[test]
fn initial_velocities_are_sensed_back() {
    let mut init = InitialState::biped_in_air(2.0);
    init.iso_world_torso.rotation = nalgebra::UnitQuaternion::from_euler_angles(0.2, -0.1, 0.5);
    init.v_world_torso = Vector3::new(0.3, -0.2, 0.1);
    init.w_world_torso = Vector3::new(0.5, 1.0, -0.7);
    init.joint_velocities = (0..8).map(|i| 0.1 * i as f64 - 0.3).collect();
    let p = biped(SimSettings::default(), &World::empty(), &init);
    let s = p.sensed();
    // The plant stores the centre-of-mass velocity and converts back to the origin's.
    assert!(
        (s.v_world_torso - init.v_world_torso).norm() < 1e-12,
        "{:?}",
        s.v_world_torso
    );
    assert!(
        (s.w_world_torso - init.w_world_torso).norm() < 1e-12,
        "{:?}",
        s.w_world_torso
    );
    for (a, b) in s.joint_velocities.iter().zip(&init.joint_velocities) {
        assert!((a - b).abs() < 1e-12, "joint velocity {a}, set {b}");
    }
    assert!((s.q_world_torso.angle_to(&init.iso_world_torso.rotation)) < 1e-12);
}

/// Yaw of the right foot after 50 settling steps and after a yaw couple `torque` `[N·m]` held on
/// the torso for 0.2 s, the actuated joints held by the PD, from `init`.
fn foot_yaw_change_under_a_yaw_couple(init: &InitialState, torque: f64) -> f64 {
    let mut p = biped(SimSettings::default(), &World::default(), init);
    let q_ref = init.joint_positions.clone();
    let step = |p: &mut RapierBiped| {
        let tau = hold_torques(p, &q_ref);
        p.set_torques(&tau).expect("six torques");
        p.step().expect("steps");
    };
    for _ in 0..50 {
        step(&mut p);
    }
    let yaw = |p: &RapierBiped| {
        let r = p.iso_world_link_named("right_foot").expect("foot").rotation;
        let x = r * Vector3::x();
        x.y.atan2(x.x)
    };
    let yaw0 = yaw(&p);
    // A pure couple: ±F along y at x = ±0.1 m of the torso frame.
    let f = torque / 0.2;
    for (x, fy) in [(0.1, f), (-0.1, -f)] {
        p.push(&Push {
            link: "torso".into(),
            p_link_point: Vector3::new(x, 0.0, 0.25),
            f_world: Vector3::new(0.0, fy, 0.0),
            duration: 0.2,
        })
        .expect("push accepted");
    }
    for _ in 0..200 {
        step(&mut p);
    }
    yaw(&p) - yaw0
}

#[test]
fn foot_friction_holds_a_yaw_couple_below_its_capacity_and_slips_above() {
    // The robot has no hip yaw: only the feet's friction holds its heading. Standing on both
    // feet 0.2 m apart, their friction can hold μ·m g·0.1 m ≈ 29 N·m of yaw (μ = 1); a 3 N·m
    // couple must not turn the feet beyond the solver's creep (measured 6·10⁻⁴ rad in 0.2 s).
    let hold = foot_yaw_change_under_a_yaw_couple(&InitialState::biped_standing(), 3.0);
    assert!(
        hold.abs() < 2e-3,
        "3 N·m couple in double support turned the foot by {hold} rad in 0.2 s (bound 2e-3)"
    );
    // On one foot (left leg lifted) the sole line's 2 points, 5 cm apart, can hold at most
    // μ·(m g / 2)·0.05 m ≈ 7 N·m (equal toe and heel loads; less otherwise): 10 N·m must
    // turn it (measured 0.16 rad in 0.2 s).
    let mut one_leg = InitialState::biped_standing();
    one_leg.joint_positions[1..4].copy_from_slice(&[-0.6, 1.2, -0.6]);
    let slip = foot_yaw_change_under_a_yaw_couple(&one_leg, 10.0);
    assert!(
        slip > 0.05,
        "10 N·m couple on one foot turned it by only {slip} rad in 0.2 s (expected > 0.05)"
    );
}
