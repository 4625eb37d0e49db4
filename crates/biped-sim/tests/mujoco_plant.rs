//! The MuJoCo plant against the URDF and against the rapier plant (feature `mujoco`): the model
//! MuJoCo compiles is the URDF's, the robot stands, falls, is pushed and faults as in rapier.
#![cfg(feature = "mujoco")]

mod common;

use biped_sim::{BuildError, InitialState, MujocoBiped, Plant, Push, SimError, SimSettings, World};
use common::*;
use nalgebra::Vector3;

fn mj(settings: SimSettings, world: &World, initial: &InitialState) -> MujocoBiped {
    MujocoBiped::from_urdf_path(&urdf_path(), settings, world, initial).expect("mujoco builds")
}

#[test]
fn mujoco_compiles_the_urdf_masses_inertias_and_joint_layout() {
    let p = mj(
        SimSettings::default(),
        &World::default(),
        &InitialState::biped_standing(),
    );
    let model = p.mj_data().model();
    let spec = p.robot();
    // Body 0 is MuJoCo's world; body i + 1 is link i.
    for (i, link) in spec.links.iter().enumerate() {
        let m = model.body_mass()[i + 1];
        assert!(
            (m - link.mass).abs() < 1e-12,
            "{}: mass {m} vs {}",
            link.name,
            link.mass
        );
        // MuJoCo stores the principal moments (with their frame); compare them as sorted sets.
        let mut mj_i = model.body_inertia()[i + 1];
        mj_i.sort_by(f64::total_cmp);
        let eig = link.inertia_link.symmetric_eigenvalues();
        let mut urdf_i = [eig[0], eig[1], eig[2]];
        urdf_i.sort_by(f64::total_cmp);
        for k in 0..3 {
            assert!(
                (mj_i[k] - urdf_i[k]).abs() < 1e-9 * urdf_i[2],
                "{}: principal inertia {mj_i:?} vs {urdf_i:?}",
                link.name
            );
        }
    }
    let names: Vec<&str> = p.joint_info().iter().map(|j| j.name.as_str()).collect();
    let urdf: Vec<&str> = spec.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, urdf);
    assert_eq!(model.ffi().nu, 6, "one motor per actuated joint");
    // No armature, damping or stiffness anywhere (the URDF has none).
    for k in 0..model.ffi().nv as usize {
        assert_eq!(model.dof_armature()[k], 0.0, "armature of dof {k}");
        assert_eq!(model.dof_damping()[k], 0.0, "damping of dof {k}");
    }
}

#[test]
fn both_plants_start_at_the_same_standing_height() {
    // The feet are lowered onto the ground by the same rule: the lowest point of the foot
    // geometry (the sole, 1 cm below the ankle axis) at z = 0.
    for shape in [
        biped_sim::FootShape::SoleLine,
        biped_sim::FootShape::UrdfBox,
        biped_sim::FootShape::SolePoint,
    ] {
        let settings = SimSettings {
            foot_shape: shape,
            ..Default::default()
        };
        let init = InitialState::biped_standing();
        let r = biped(settings.clone(), &World::default(), &init);
        let m = mj(settings, &World::default(), &init);
        let (zr, zm) = (r.sensed().p_world_torso.z, m.sensed().p_world_torso.z);
        assert!(
            (zr - zm).abs() < 1e-12,
            "{shape:?}: rapier {zr} m, MuJoCo {zm} m"
        );
    }
}

#[test]
fn free_fall_follows_gravity_exactly() {
    // In the air with zero torques the torso origin falls with g: after n steps of MuJoCo's
    // semi-implicit Euler, z drop = g dt² n(n+1)/2 (exact for the discrete scheme).
    let mut p = mj(
        SimSettings::default(),
        &World::empty(),
        &InitialState::biped_in_air(2.0),
    );
    let z0 = p.sensed().p_world_torso.z;
    let n = 200;
    for _ in 0..n {
        p.set_torques(&[0.0; 6]).expect("six torques");
        p.step().expect("steps");
    }
    let dt = p.dt();
    let expected = 9.81 * dt * dt * (n * (n + 1)) as f64 / 2.0;
    let drop = z0 - p.sensed().p_world_torso.z;
    assert!(
        (drop - expected).abs() < 1e-9,
        "drop {drop} m, expected {expected} m"
    );
    assert!((p.time() - n as f64 * dt).abs() < 1e-12);
}

#[test]
fn standing_feet_carry_the_weight_on_mujoco_too() {
    let settings = SimSettings::default();
    let init = balanced_stance(&settings);
    let mut p = mj(settings.clone(), &World::default(), &init);
    let q_ref = init.joint_positions.clone();
    let m_g = p.total_mass() * -settings.gravity_z;
    let (mut sum, mut n) = (0.0, 0);
    let mut first = None;
    for k in 0..600 {
        let tau = hold_torques(&p, &q_ref);
        p.set_torques(&tau).expect("six torques");
        let ev = p.step().expect("steps");
        if k == 0 {
            first = Some(ev.touchdown);
        }
        let s = p.sensed();
        assert!(
            s.feet.iter().all(|f| f.in_contact),
            "t = {}: a foot lost contact",
            s.time
        );
        assert!(!s.body_contact, "t = {}: torso touches the ground", s.time);
        if k > 0 {
            let a = p.applied_joint_torques();
            assert_eq!(
                [a[3], a[7]],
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
    // As in rapier: the first step reports both standing feet's touchdowns.
    assert_eq!(first.map(|m| m.iter().count()), Some(2));
    // Still after the landing transient: the vertical contact force is m g (2 % as for rapier).
    let mean = sum / n as f64;
    assert!(
        (mean - m_g).abs() < 0.02 * m_g,
        "mean vertical contact force {mean} N, expected m g = {m_g} N ± 2 %"
    );
    let s = p.sensed();
    let (l, r) = (s.feet[0].normal_force, s.feet[1].normal_force);
    assert!((l - r).abs() < 0.1 * (l + r), "left {l} N, right {r} N");
    // The torso stays at its standing height to within the contact's few-mm softness.
    assert!(
        (s.p_world_torso.z - 0.7617).abs() < 5e-3,
        "torso at {} m",
        s.p_world_torso.z
    );
}

/// Torso velocity after a push in the air on a plant, no gravity, zero torques.
fn pushed<P: Plant>(p: &mut P) -> (Vector3<f64>, Vector3<f64>) {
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
    (p.sensed().v_world_torso, p.sensed().w_world_torso)
}

#[test]
fn a_push_moves_the_torso_as_in_rapier() {
    // Same push, same robot, no gravity and no contact: the torso twists must agree to the
    // integrators' O(dt) difference (5 steps of a 4.2 N·s push on a free 30 kg multibody).
    let settings = SimSettings {
        gravity_z: 0.0,
        ..Default::default()
    };
    let init = InitialState::biped_in_air(2.0);
    let (vr, wr) = pushed(&mut biped(settings.clone(), &World::empty(), &init));
    let (vm, wm) = pushed(&mut mj(settings, &World::empty(), &init));
    assert!(vr.y > 0.05, "the push moved rapier's torso by {vr:?}");
    assert!(
        (vr - vm).norm() < 0.01 * vr.norm(),
        "v: rapier {vr:?}, MuJoCo {vm:?}"
    );
    assert!(
        (wr - wm).norm() < 0.01 * wr.norm(),
        "ω: rapier {wr:?}, MuJoCo {wm:?}"
    );
}

#[test]
fn bad_inputs_are_refused_naming_the_problem() {
    let mut p = mj(
        SimSettings::default(),
        &World::empty(),
        &InitialState::biped_in_air(2.0),
    );
    assert_eq!(
        p.set_torques(&[0.0; 5]),
        Err(SimError::TorqueLength {
            expected: 6,
            got: 5
        })
    );
    assert!(matches!(
        p.set_torques(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]),
        Err(SimError::NonFiniteTorque { .. })
    ));
    let clamped = p
        .set_torques(&[1e6, 0.0, 0.0, 0.0, 0.0, 0.0])
        .expect("clamps");
    assert!(clamped.contains(0) && !clamped.contains(1));
    assert!(matches!(
        p.push(&Push {
            link: "nose".into(),
            p_link_point: Vector3::zeros(),
            f_world: Vector3::x(),
            duration: 0.1
        }),
        Err(SimError::UnknownLink { .. })
    ));
    p.step().expect("a clamped torque is a fine step");
    let bad = MujocoBiped::from_urdf_path(
        &urdf_path(),
        SimSettings {
            dt: -1.0,
            ..Default::default()
        },
        &World::default(),
        &InitialState::biped_standing(),
    );
    assert!(matches!(bad, Err(BuildError::BadSetting(e)) if e.name == "dt"));
}

#[test]
fn mujoco_steps_are_deterministic() {
    let run = || {
        let mut p = mj(
            SimSettings::default(),
            &World::default(),
            &InitialState::biped_standing(),
        );
        let q_ref = p.sensed().joint_positions.clone();
        for _ in 0..300 {
            let tau = hold_torques(&p, &q_ref);
            p.set_torques(&tau).expect("six torques");
            p.step().expect("steps");
        }
        p.sensed().clone()
    };
    assert_eq!(run(), run());
}
