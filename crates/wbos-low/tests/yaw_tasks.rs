//! The yaw tasks of a hip-yaw robot (`WbosSettings::yaw_tasks`, robots/biped_yaw.urdf): in single support the
//! commanded torso yaw acceleration is `u = ψ̈_des + K_p e + K_d ė` with `e = wrap(ψ_des − ψ)` and
//! `ė = ψ̇_des − ω_z`, the swing foot's likewise, both computed here from forward kinematics only (ZYX yaw of
//! `link_rotation`, ω_z from central differences along `integrate`); the constrained model then realises them
//! (`J_ωz q̈ + J̇_ωz v = u`) and holds the stance foot's yaw (`ω̇_z = 0`). Off, the yaw targets do not reach
//! the torques at all (bit for bit), and the setting is refused on the 6-joint robot. The yaw contact alone
//! (`WbosSettings::yaw_contact`) holds a stance foot's yaw on a robot without hip yaw.

use std::f64::consts::{PI, TAU};

use biped_core::Support;
use nalgebra::{DMatrix, DVector, Rotation3, UnitQuaternion, Vector3};
use wbos_low::controller::{ControllerError, WbosController, WbosSettings};
use wbos_low::tasks::{Pd, PointTarget, ScalarTarget, TaskGains, TaskTargets};
use wbos_low::{DynamicsData, RobotModel, SolveStatus};

mod common;
use common::{Rng, model, state};

/// Step of the central differences `[s]`.
const H: f64 = 1e-5;

fn wrap(a: f64) -> f64 {
    let x = (a + PI).rem_euclid(TAU) - PI;
    if x <= -PI { x + TAU } else { x }
}

/// ZYX yaw and world angular velocity's z of a link at (q, v), from forward kinematics and central
/// differences of its rotation along `integrate(q, v, ±H)` (log of R₊ R₋ᵀ over 2H).
fn yaw_and_rate(m: &RobotModel, q: &DVector<f64>, v: &DVector<f64>, link: &str) -> (f64, f64) {
    let rot = |q: &DVector<f64>| {
        let mut d = DynamicsData::new(m);
        wbos_low::forward_kinematics(m, &mut d, q).expect("fk");
        let r = wbos_low::link_rotation(m, &d, m.link_id(link).expect("link")).expect("rotation");
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r))
    };
    let r0 = rot(q).to_rotation_matrix();
    let plus = rot(&wbos_low::integrate(m, q, v, H).expect("q+"));
    let minus = rot(&wbos_low::integrate(m, q, v, -H).expect("q-"));
    let w = (plus * minus.inverse()).scaled_axis() / (2.0 * H);
    (r0[(1, 0)].atan2(r0[(0, 0)]), w.z)
}

/// The terms of the state (q, v), for [`world_yaw_acceleration`].
fn terms(m: &RobotModel, q: &DVector<f64>, v: &DVector<f64>) -> DynamicsData {
    let mut d = DynamicsData::new(m);
    wbos_low::compute_all_terms(m, &mut d, q, v).expect("terms");
    d
}

/// A link's world-z angular acceleration `J_ωz q̈ + J̇_ωz v` `[rad/s²]` for the accelerations `qdd`, at the
/// state whose terms `d` holds ([`terms`]).
fn world_yaw_acceleration(m: &RobotModel, d: &DynamicsData, qdd: &DVector<f64>, link: &str) -> f64 {
    let mut j = DMatrix::zeros(6, m.nv());
    let id = m.link_id(link).expect("link");
    wbos_low::point_jacobian(m, d, id, &Vector3::zeros(), &mut j).expect("jacobian");
    let drift = wbos_low::point_jacobian_dot_v(m, d, id, &Vector3::zeros()).expect("drift")[5];
    (0..m.nv()).map(|k| j[(5, k)] * qdd[k]).sum::<f64>() + drift
}

fn targets(r: &mut Rng) -> TaskTargets {
    let s = |r: &mut Rng, p: f64, v: f64, a: f64| ScalarTarget {
        pos: r.sym(p),
        vel: r.sym(v),
        acc: r.sym(a),
    };
    TaskTargets {
        com_height: ScalarTarget::hold(0.78),
        swing_foot: PointTarget {
            pos: Vector3::new(0.2, 0.0, 0.1),
            ..PointTarget::default()
        },
        torso_pitch: s(r, 0.2, 0.5, 2.0),
        torso_roll: s(r, 0.2, 0.5, 2.0),
        torso_yaw: s(r, PI, 1.0, 5.0),
        swing_foot_yaw: s(r, PI, 1.0, 5.0),
        com_lateral: ScalarTarget::hold(0.0),
    }
}

fn yaw_settings() -> WbosSettings {
    WbosSettings {
        gains: TaskGains {
            torso_yaw: Pd::new(90.0, 17.0),
            swing_foot_yaw: Pd::new(350.0, 33.0),
            ..TaskGains::default()
        },
        yaw_tasks: true,
        ..WbosSettings::default()
    }
}

/// Torso yaw (task 6) and swing-foot yaw (task 7) feed back exactly the documented errors and rates.
///
/// Tolerances: angles agree to rounding of the rotations (|entries| ≤ 1, a few dozen flops: 1e-13 rad is
/// ~500 ε). Rates: the central difference errs by rounding 1e-16/H = 1e-11 plus the truncation H²/6 |ω'''|;
/// along `integrate` every link turns as a product of exponentials of rates ≤ Ω = |ω| + Σ|q̇| < 12 rad/s, so
/// |ω''| ≤ Ω³ ≈ 1.7e3 and the truncation is below 3e-8: 1e-7 rad/s. The torso's rate has no truncation at all
/// (its rotation is one exponential), but shares the bound. Commands: K_p·1e-13 + K_d·1e-7 + rounding.
#[test]
fn yaw_feedback_is_kp_e_plus_kd_e_dot() {
    let m = model("biped_yaw.urdf");
    let settings = yaw_settings();
    let g = settings.gains;
    let mut c = WbosController::new(&m, settings).expect("controller");
    let mut r = Rng(0x9E37_79B9_7F4A_7C15);
    let mut checked = 0;
    for _ in 0..40 {
        let (q, v) = state(&m, &mut r);
        let t = targets(&mut r);
        for (stance, swing_link) in [(Support::Left, "right_foot"), (Support::Right, "left_foot")] {
            let out = c.compute(&q, &v, stance, &t).clone();
            assert!(
                !matches!(out.status.solve, SolveStatus::Failed(_)),
                "{:?}",
                out.status
            );
            assert_eq!(out.n_tasks, 8, "single support with yaw: 8 tasks");
            for (task, link, target, pd) in [
                (6, "torso", t.torso_yaw, g.torso_yaw),
                (7, swing_link, t.swing_foot_yaw, g.swing_foot_yaw),
            ] {
                let (yaw, rate) = yaw_and_rate(&m, &q, &v, link);
                let e = wrap(target.pos - yaw);
                let e_dot = target.vel - rate;
                let u = target.acc + pd.kp * e + pd.kd * e_dot;
                let (tol_e, tol_r) = (1e-13, 1e-7);
                let tol_u = pd.kp * tol_e + pd.kd * tol_r + 1e-12 * u.abs().max(1.0);
                assert!(
                    (out.task_error[task] - e).abs() < tol_e,
                    "{link}: e {} vs {e}",
                    out.task_error[task]
                );
                assert!(
                    (out.task_error_rate[task] - e_dot).abs() < tol_r,
                    "{link}: ė {} vs {e_dot}",
                    out.task_error_rate[task]
                );
                assert!(
                    (out.u[task] - u).abs() < tol_u,
                    "{link}: u {} vs {u}",
                    out.u[task]
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 160);
}

/// The constrained model realises the yaw commands: the torso's and the swing foot's world-z angular
/// accelerations `J_ωz q̈ + J̇_ωz v` equal `u[6]`, `u[7]`, and the stance foot's is 0 (its yaw is held by the
/// contact). Tolerance: the projection works through A⁻¹ with cond(A) ≈ 1e6 (0.2 kg feet), so a result carries
/// ≈ 1e6 ε ≈ 2e-10 relative error of the magnitudes |u| + |drift| involved; 1e-7 relative leaves margin for
/// the damped cases, which are skipped (they meet the tasks only approximately by design).
#[test]
fn the_model_realises_the_yaw_commands_and_holds_the_stance_foot() {
    let m = model("biped_yaw.urdf");
    let mut c = WbosController::new(&m, yaw_settings()).expect("controller");
    let mut r = Rng(0x0DDB_1A5E_5BAD_5EED);
    let mut exact = 0;
    for _ in 0..40 {
        let (q, v) = state(&m, &mut r);
        let t = targets(&mut r);
        for (stance, stance_link, swing_link) in [
            (Support::Left, "left_foot", "right_foot"),
            (Support::Right, "right_foot", "left_foot"),
        ] {
            let out = c.compute(&q, &v, stance, &t).clone();
            if !matches!(
                out.status.solve,
                SolveStatus::Exact | SolveStatus::PseudoInverse { .. }
            ) {
                continue;
            }
            exact += 1;
            let d = terms(&m, &q, &v);
            let ang_z = |link: &str| world_yaw_acceleration(&m, &d, &out.qdd, link);
            let scale = 1.0 + out.u[6].abs() + out.u[7].abs() + out.qdd.amax();
            let tol = 1e-7 * scale;
            let (torso, swing, held) = (ang_z("torso"), ang_z(swing_link), ang_z(stance_link));
            assert!(
                (torso - out.u[6]).abs() < tol,
                "torso ω̇z {torso} vs u {}",
                out.u[6]
            );
            assert!(
                (swing - out.u[7]).abs() < tol,
                "swing ω̇z {swing} vs u {}",
                out.u[7]
            );
            assert!(held.abs() < tol, "stance foot ω̇z {held}");
        }
    }
    assert!(exact >= 60, "only {exact} of 80 cases solved exactly");
}

/// Off (the default), the yaw targets of single support never reach the torques: on both robots, changing
/// them leaves every torque bit for bit the same. The negative control, with the tasks on, shows that the same
/// change does move the torques (so the comparison can fail).
#[test]
fn off_the_yaw_targets_leave_the_torques_bit_for_bit() {
    for file in ["biped.urdf", "biped_yaw.urdf"] {
        let m = model(file);
        let mut c = WbosController::new(&m, WbosSettings::default()).expect("controller");
        let mut r = Rng(0x1234_5678_9ABC_DEF1);
        for _ in 0..10 {
            let (q, v) = state(&m, &mut r);
            let t = targets(&mut r);
            let moved = TaskTargets {
                torso_yaw: ScalarTarget {
                    pos: t.torso_yaw.pos + 0.5,
                    vel: 1.0,
                    acc: 3.0,
                },
                swing_foot_yaw: ScalarTarget {
                    pos: 1.0,
                    vel: -1.0,
                    acc: 2.0,
                },
                ..t
            };
            let a = c.compute(&q, &v, Support::Left, &t).clone();
            let b = c.compute(&q, &v, Support::Left, &moved).clone();
            assert_eq!(a.n_tasks, 6, "{file}: six tasks without yaw");
            assert_eq!(a.tau, b.tau, "{file}: yaw targets leaked into the torques");
        }
    }
    // Negative control from a calm state (standing pose at rest, all other targets met), where no torque is
    // at its effort limit: a 0.5 rad torso-yaw error commands K_p · 0.5 = 45 rad/s², which needs tens of N·m
    // at the hips (torso and upper body yaw inertia ≈ 1 kg·m²); 1 N·m is far below that and far above rounding.
    let m = model("biped_yaw.urdf");
    let mut c = WbosController::new(&m, yaw_settings()).expect("controller");
    let mut q = m.neutral_q();
    q[2] = 0.762;
    for (name, angle) in [("hip_pitch", -0.35), ("knee", 0.70), ("ankle", -0.35)] {
        for side in ["left", "right"] {
            q[7 + m.joint_id(&format!("{side}_{name}")).expect("joint")] = angle;
        }
    }
    let v = DVector::zeros(m.nv());
    let mut d = DynamicsData::new(&m);
    wbos_low::forward_kinematics(&m, &mut d, &q).expect("fk");
    let p_world_swing = wbos_low::point_position(
        &m,
        &d,
        m.link_id("right_foot").expect("link"),
        &Vector3::zeros(),
    )
    .expect("position");
    let t = TaskTargets {
        com_height: ScalarTarget::hold(wbos_low::center_of_mass(&m, &mut d, &q).expect("com").z),
        swing_foot: PointTarget {
            pos: p_world_swing,
            ..PointTarget::default()
        },
        torso_pitch: ScalarTarget::hold(0.0),
        torso_roll: ScalarTarget::hold(0.0),
        torso_yaw: ScalarTarget::hold(0.0),
        swing_foot_yaw: ScalarTarget::hold(0.0),
        com_lateral: ScalarTarget::hold(0.0),
    };
    let a = c.compute(&q, &v, Support::Left, &t).clone();
    assert!(
        !a.status.torque_clamped,
        "the calm state must not saturate: {:?}",
        a.status
    );
    let moved = TaskTargets {
        torso_yaw: ScalarTarget::hold(0.5),
        ..t
    };
    let b = c.compute(&q, &v, Support::Left, &moved).tau.clone();
    let d = (&a.tau - &b).amax();
    assert!(
        d > 1.0,
        "with the yaw tasks on a 0.5 rad yaw error must move the torques (moved {d} N·m)"
    );
}

/// The yaw tasks on a robot without hip yaw (6 actuated joints) are refused with an error naming the need.
#[test]
fn yaw_tasks_need_hip_yaw() {
    let err = WbosController::new(&model("biped.urdf"), yaw_settings()).expect_err("6 joints");
    assert_eq!(err, ControllerError::YawTasksNeedHipYaw { got: 6 });
    assert!(err.to_string().contains("hip yaw"), "{err}");
}

/// The yaw contact alone (`WbosSettings::yaw_contact`, for a foot with torsional friction on a robot without
/// hip yaw: the 6-joint small robot, whose feet are its shanks' ends): in single support the stance foot's
/// world-z angular acceleration is 0 in the constrained model (tolerance as above), with the six tasks of
/// today. Negative control: without it the same states yaw the stance foot (|ω̇z| > 1e-3 rad/s² in most of
/// them). Double support keeps 3 rows per foot, so its torques are the same bit for bit either way.
#[test]
fn the_yaw_contact_holds_the_stance_foot_of_a_robot_without_hip_yaw() {
    let m = model("small.urdf");
    let settings = |yaw_contact: bool| WbosSettings {
        left_foot_link: "left_shank".into(),
        right_foot_link: "right_shank".into(),
        contact_point: Vector3::new(0.0, 0.0, -0.15),
        yaw_contact,
        ..WbosSettings::default()
    };
    let mut on = WbosController::new(&m, settings(true)).expect("controller");
    let mut off = WbosController::new(&m, settings(false)).expect("controller");
    let mut r = Rng(0x5EED_F00D_5A11_B1D5);
    let (mut exact, mut yawing) = (0, 0);
    for _ in 0..40 {
        let (q, v) = state(&m, &mut r);
        let t = TaskTargets {
            com_height: ScalarTarget::hold(0.30),
            ..targets(&mut r)
        };
        for (stance, stance_link) in [
            (Support::Left, "left_shank"),
            (Support::Right, "right_shank"),
        ] {
            let held = on.compute(&q, &v, stance, &t).clone();
            let free = off.compute(&q, &v, stance, &t).clone();
            assert_eq!(held.n_tasks, 6, "the yaw contact adds no task");
            let solved = |o: &wbos_low::controller::WbosOutput| {
                matches!(
                    o.status.solve,
                    SolveStatus::Exact | SolveStatus::PseudoInverse { .. }
                )
            };
            if !(solved(&held) && solved(&free)) {
                continue;
            }
            exact += 1;
            let scale = 1.0 + held.qdd.amax();
            let d = terms(&m, &q, &v);
            let a_held = world_yaw_acceleration(&m, &d, &held.qdd, stance_link);
            assert!(
                a_held.abs() < 1e-7 * scale,
                "stance foot ω̇z {a_held} with the yaw contact"
            );
            let a_free = world_yaw_acceleration(&m, &d, &free.qdd, stance_link);
            yawing += usize::from(a_free.abs() > 1e-3);
        }
        let a = on.compute(&q, &v, Support::Double, &t).clone();
        let b = off.compute(&q, &v, Support::Double, &t).clone();
        assert_eq!(a.tau, b.tau, "double support changed");
    }
    assert!(exact >= 60, "only {exact} of 80 cases solved exactly");
    assert!(
        yawing * 10 >= exact * 9,
        "without the yaw contact only {yawing} of {exact} feet yawed"
    );
}
