//! The direct route of the square case (`ProjectionSettings::direct_route`, module `wbos_low::direct`)
//! against the operational-space route of Eq. 40–42 (`direct_route = false`): two independent computations
//! of the same torques. In single support (6 tasks on 6 actuated joints; 8 on 8 with the yaw tasks) they
//! agree on random states, and in double support (5 tasks on 6 joints, one internal force between the feet)
//! too; the direct route declines every state of a sweep to the straight knee that the general route damps,
//! and solves the bent-knee ones. A
//! wrong input (the bias off by 1 % in one entry) is told apart at the same tolerance: the negative control.

use std::f64::consts::PI;

use biped_core::Support;
use nalgebra::{DVector, Vector3};
use wbos_low::controller::{WbosController, WbosSettings};
use wbos_low::projection::{Projection, ProjectionInput, ProjectionSettings, Route, SolveStatus};
use wbos_low::tasks::{PointTarget, ScalarTarget, TaskTargets};
use wbos_low::{DynamicsData, RobotModel};

mod common;
use common::{Rng, model, state};

/// Relative agreement of the two routes (τ, q̈, f, each against its own largest entry). Both are
/// backward-stable solves of one linear problem; their difference is bounded by its conditioning times ε.
/// The route through `A⁻¹` carries cond(A) ≈ 1e6 (the 0.2 kg feet against the 30 kg body), times ε ≈ 2e-16
/// gives 2e-10; the task map adds up to two orders near the workspace's edge (random joints span their
/// whole range). 1e-8 leaves that margin and is still 1e6 times smaller than the negative control's 1 %.
const TOL: f64 = 1e-8;

fn targets(r: &mut Rng) -> TaskTargets {
    let s = |r: &mut Rng, p: f64| ScalarTarget {
        pos: r.sym(p),
        vel: r.sym(0.5),
        acc: r.sym(2.0),
    };
    TaskTargets {
        com_height: ScalarTarget::hold(0.78),
        swing_foot: PointTarget {
            pos: Vector3::new(r.sym(0.3), r.sym(0.3), 0.05 + r.sym(0.05)),
            ..PointTarget::default()
        },
        torso_pitch: s(r, 0.2),
        torso_roll: s(r, 0.2),
        torso_yaw: s(r, PI),
        swing_foot_yaw: s(r, PI),
        com_lateral: s(r, 0.05),
    }
}

fn with_route(settings: &WbosSettings, direct: bool) -> WbosSettings {
    WbosSettings {
        projection: ProjectionSettings {
            direct_route: direct,
            ..settings.projection
        },
        ..settings.clone()
    }
}

/// Largest |a − b| over the first `n` entries, relative to the largest |b|.
fn rel(a: &[f64], b: &[f64], n: usize) -> f64 {
    let scale = b[..n].iter().fold(f64::MIN_POSITIVE, |s, x| s.max(x.abs()));
    a[..n]
        .iter()
        .zip(&b[..n])
        .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
        / scale
}

/// Runs both routes on `cases` random states in `stance`; returns the largest relative difference and how
/// many states each route solved (direct, general).
fn compare(
    file: &str,
    settings: WbosSettings,
    stance: Support,
    cases: usize,
) -> (f64, usize, usize) {
    let m = model(file);
    let mut fast = WbosController::new(&m, with_route(&settings, true)).expect("direct");
    let mut slow = WbosController::new(&m, with_route(&settings, false)).expect("general");
    let mut r = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut worst, mut direct, mut general) = (0.0f64, 0, 0);
    for _ in 0..cases {
        let (q, v) = state(&m, &mut r);
        let t = targets(&mut r);
        let b = slow.compute(&q, &v, stance, &t).clone();
        let a = fast.compute(&q, &v, stance, &t).clone();
        // Damped states (a joint at a singular pose) are compared by the sweep test, not here.
        if !matches!(
            b.status.solve,
            SolveStatus::Exact | SolveStatus::PseudoInverse { .. }
        ) {
            continue;
        }
        assert_eq!(slow.projection().route, Route::OperationalSpace);
        match fast.projection().route {
            Route::Direct => direct += 1,
            Route::OperationalSpace => general += 1,
        }
        let k = fast.projection().contact_force.len();
        let e = rel(a.tau.as_slice(), b.tau.as_slice(), b.tau.len())
            .max(rel(a.qdd.as_slice(), b.qdd.as_slice(), m.nv()))
            .max(rel(
                fast.projection().contact_force.as_slice(),
                slow.projection().contact_force.as_slice(),
                k.min(if stance == Support::Double { 6 } else { 3 }),
            ));
        assert!(
            e < TOL,
            "{file} {stance:?}: routes differ by {e:e}: τ {} vs {}",
            a.tau,
            b.tau
        );
        worst = worst.max(e);
    }
    (worst, direct, general)
}

#[test]
fn single_support_routes_agree_on_random_states() {
    for stance in [Support::Left, Support::Right] {
        let (worst, direct, general) = compare("biped.urdf", WbosSettings::default(), stance, 300);
        println!("biped {stance:?}: worst {worst:e}, direct {direct}, general {general}");
        // The fallback is for near-singular states: almost every random state is solved directly.
        assert!(direct >= 270, "direct route solved only {direct} of 300");
    }
}

#[test]
fn single_support_with_the_yaw_contact_and_the_yaw_tasks_routes_agree() {
    let yaw_contact = WbosSettings {
        yaw_contact: true,
        ..WbosSettings::default()
    };
    let (worst, direct, _) = compare("biped.urdf", yaw_contact, Support::Left, 200);
    println!("yaw contact: worst {worst:e}, direct {direct}");
    assert!(direct >= 180, "direct route solved only {direct} of 200");
    let yaw_tasks = WbosSettings {
        yaw_tasks: true,
        ..WbosSettings::default()
    };
    let (worst, direct, _) = compare("biped_yaw.urdf", yaw_tasks, Support::Right, 200);
    println!("yaw tasks: worst {worst:e}, direct {direct}");
    assert!(direct >= 180, "direct route solved only {direct} of 200");
}

/// The small robot (no ankles: only the base is unactuated), with its pad's yaw contact.
#[test]
fn the_small_robots_routes_agree() {
    let small = WbosSettings {
        left_foot_link: "left_shank".into(),
        right_foot_link: "right_shank".into(),
        contact_point: Vector3::new(0.0, 0.0, -0.15),
        yaw_contact: true,
        ..WbosSettings::default()
    };
    for stance in [Support::Left, Support::Right] {
        let (worst, direct, _) = compare("small.urdf", small.clone(), stance, 200);
        println!("small {stance:?}: worst {worst:e}, direct {direct}");
        assert!(direct >= 180, "direct route solved only {direct} of 200");
    }
}

/// Double support (5 tasks on 6 actuated joints, one internal force between the feet): the direct route's
/// torques, orthogonal to the internal force's, are the pseudo-inverse's of the general route.
#[test]
fn double_support_routes_agree() {
    let (worst, direct, general) =
        compare("biped.urdf", WbosSettings::default(), Support::Double, 300);
    println!("biped double: worst {worst:e}, direct {direct}, general {general}");
    assert!(direct >= 270, "direct route solved only {direct} of 300");
    let small = WbosSettings {
        left_foot_link: "left_shank".into(),
        right_foot_link: "right_shank".into(),
        contact_point: Vector3::new(0.0, 0.0, -0.15),
        ..WbosSettings::default()
    };
    let (worst, direct, _) = compare("small.urdf", small, Support::Double, 200);
    println!("small double: worst {worst:e}, direct {direct}");
    assert!(direct >= 180, "direct route solved only {direct} of 200");
}

/// With the yaw tasks, double support has 4 rows per foot and 5 tasks on 8 joints: three free directions,
/// which the direct route does not take (it handles at most one internal force).
#[test]
fn the_yaw_robots_double_support_takes_the_general_route() {
    let yaw_tasks = WbosSettings {
        yaw_tasks: true,
        ..WbosSettings::default()
    };
    let (_, direct, general) = compare("biped_yaw.urdf", yaw_tasks, Support::Double, 50);
    assert_eq!(direct, 0);
    assert!(general >= 45, "general route solved only {general} of 50");
}

/// From bent knees to straight ones, in single and double support: wherever the general route damps `Λ*`, the direct
/// route declines (and the controller's result is the general route's, bit for bit); the bent knees are
/// solved directly.
#[test]
fn the_direct_route_declines_every_state_the_general_route_damps() {
    for stance in [Support::Left, Support::Double] {
        sweep_to_the_straight_knee(stance);
    }
}

fn sweep_to_the_straight_knee(stance: Support) {
    let m = model("biped.urdf");
    let mut fast = WbosController::new(&m, WbosSettings::default()).expect("direct");
    let mut slow =
        WbosController::new(&m, with_route(&WbosSettings::default(), false)).expect("general");
    let targets = TaskTargets {
        com_height: ScalarTarget::hold(0.8),
        ..TaskTargets::default()
    };
    let (mut damped, mut solved_directly) = (0, 0);
    let (mut first_damped, mut first_declined) = (None, None);
    for i in 0..=500 {
        // Both knees from 0.4 rad down to 4e-11 rad on a log scale, then 0 (straight), hips and ankles keeping
        // the feet flat: at the end no joint can change the CoM height (the singular pose of the test in
        // controller_exactness.rs).
        let knee = if i == 500 {
            0.0
        } else {
            0.4 * 10f64.powf(-(i as f64) / 50.0)
        };
        let mut q = m.neutral_q();
        q[2] = 0.81;
        q[6] = 1.0;
        let (h, a) = (-knee / 2.0, -knee / 2.0);
        let joints = [0.0, h, knee, a, 0.0, h, knee, a];
        for (j, x) in joints.iter().enumerate() {
            q[7 + j] = *x;
        }
        let v = DVector::zeros(m.nv());
        let b = slow.compute(&q, &v, stance, &targets).clone();
        let a = fast.compute(&q, &v, stance, &targets).clone();
        if fast.projection().route == Route::OperationalSpace && first_declined.is_none() {
            first_declined = Some(knee);
        }
        if matches!(b.status.solve, SolveStatus::Damped { .. }) {
            damped += 1;
            first_damped.get_or_insert(knee);
            assert_eq!(
                fast.projection().route,
                Route::OperationalSpace,
                "{stance:?}, knee {knee}: the general route damps, the direct route solved"
            );
            assert_eq!(a.tau, b.tau, "knee {knee}");
            assert_eq!(a.status, b.status, "knee {knee}");
        }
        if fast.projection().route == Route::Direct {
            solved_directly += 1;
        }
        if knee > 0.1 {
            assert_eq!(fast.projection().route, Route::Direct, "knee {knee}");
        }
    }
    println!(
        "{stance:?}: damped {damped} (from knee {first_damped:?} rad), solved directly {solved_directly} of 501 \
         (declined from knee {first_declined:?} rad)"
    );
    assert!(damped > 0, "the sweep never reached the singular pose");
    // With margin: the direct route already declines at a knee angle several times larger than the first
    // damped one (the pivot falls linearly with the knee angle near the singular pose).
    let (d0, d1) = (first_damped.unwrap_or(0.0), first_declined.unwrap_or(0.0));
    assert!(
        d1 > 5.0 * d0,
        "declined from {d1} rad, damped from {d0} rad: no margin"
    );
}

/// The negative control: the direct route given `h` off by 1 % in one entry differs from the general route on
/// the true input by far more than [`TOL`], while on the true input the two agree (the control's control).
/// The projection is fed directly: the left foot in contact (k = 3), and the controller's six tasks (CoM
/// height, the torso's body-frame roll and pitch rates, the right foot's position): m = 6 = n_a, the square
/// case.
#[test]
fn a_wrong_bias_is_told_apart() {
    let m = model("biped.urdf");
    let mut r = Rng(7);
    let (q, v) = state(&m, &mut r);
    let mut d = DynamicsData::new(&m);
    wbos_low::compute_all_terms(&m, &mut d, &q, &v).expect("terms");
    let act: Vec<usize> = m.actuated_joints().iter().map(|j| 6 + j).collect();
    let jc = foot_jacobian(&m, &d, "left_foot").rows(0, 3).into_owned();
    let swing = foot_jacobian(&m, &d, "right_foot");
    let jt = nalgebra::DMatrix::from_fn(6, m.nv(), |i, c| match i {
        0 => d.com_jacobian()[(2, c)],
        1 | 2 => f64::from(c == i + 2),
        _ => swing[(i - 3, c)],
    });
    let (zeros3, zeros6) = (DVector::zeros(3), DVector::zeros(6));
    let u = DVector::from_fn(6, |i, _| 0.5 - 0.3 * i as f64);
    let solve = |direct: bool, bias: &DVector<f64>| {
        let settings = ProjectionSettings {
            direct_route: direct,
            ..ProjectionSettings::default()
        };
        let mut p = Projection::new(m.nv(), &act, 3, 6, settings);
        let inp = ProjectionInput {
            mass_matrix: d.mass_matrix(),
            bias,
            gravity: d.gravity(),
            jc: &jc,
            jc_dot_v: &zeros3,
            k: 3,
            jt: &jt,
            jt_dot_v: &zeros6,
            u: &u,
            m: 6,
        };
        let s = p.solve(&inp);
        (s, p.route, p.tau.clone())
    };
    let (s_true, route_true, tau_true) = solve(false, d.bias());
    let (_, route_direct, tau_direct) = solve(true, d.bias());
    assert!(matches!(s_true, SolveStatus::Exact), "{s_true:?}");
    assert_eq!(
        (route_true, route_direct),
        (Route::OperationalSpace, Route::Direct)
    );
    let agree = rel(tau_direct.as_slice(), tau_true.as_slice(), 6);
    assert!(
        agree < TOL,
        "the routes differ by {agree:e} on the true input"
    );
    let mut wrong = d.bias().clone();
    wrong[2] *= 1.01;
    let (_, _, tau_wrong) = solve(true, &wrong);
    let e = rel(tau_wrong.as_slice(), tau_true.as_slice(), 6);
    assert!(e > 1e3 * TOL, "a 1 % wrong bias changes τ by only {e:e}");
}

/// A foot's contact-point Jacobian (6 × nv: linear rows, then angular).
fn foot_jacobian(m: &RobotModel, d: &DynamicsData, link: &str) -> nalgebra::DMatrix<f64> {
    let mut j = nalgebra::DMatrix::zeros(6, m.nv());
    let id = m.link_id(link).expect("link");
    wbos_low::point_jacobian(m, d, id, &Vector3::zeros(), &mut j).expect("jacobian");
    j
}

/// The controller computes `g(q)` only for ticks on the general route (the direct route does not read it):
/// there the gravity vector it hands the projection must be that of `q`, by an independent computation
/// (`gravity_forces`, RNEA at zero velocity), on random states with the direct route off, and on a state
/// where the direct route declines (straight knee) right after ticks it solved on other states.
#[test]
fn the_general_route_reads_the_gravity_vector_of_the_tick() {
    let m = model("biped.urdf");
    let mut r = Rng(11);
    let settings = WbosSettings::default();
    let mut general = WbosController::new(&m, with_route(&settings, false)).expect("general");
    let mut direct = WbosController::new(&m, settings).expect("direct");
    let mut fresh = DynamicsData::new(&m);
    let g_of = |fresh: &mut DynamicsData, q: &DVector<f64>| {
        wbos_low::dynamics::gravity_forces(&m, fresh, q)
            .expect("gravity")
            .clone()
    };
    for _ in 0..20 {
        let (q, v) = state(&m, &mut r);
        let t = targets(&mut r);
        general.compute(&q, &v, Support::Left, &t);
        assert_eq!(general.projection().route, Route::OperationalSpace);
        let g = g_of(&mut fresh, &q);
        let e = rel(
            general.dynamics().gravity().as_slice(),
            g.as_slice(),
            m.nv(),
        );
        assert!(e < 1e-12, "stale gravity on the general route: {e:e}");
        direct.compute(&q, &v, Support::Left, &t);
    }
    // Straight legs, the pose of the sweep's end: the direct route declines, the general route damps, with
    // the gravity of this q.
    let mut q = m.neutral_q();
    q[2] = 0.81;
    q[6] = 1.0;
    let hold = TaskTargets {
        com_height: ScalarTarget::hold(0.8),
        ..TaskTargets::default()
    };
    direct.compute(&q, &DVector::zeros(m.nv()), Support::Left, &hold);
    assert_eq!(direct.projection().route, Route::OperationalSpace);
    let g = g_of(&mut fresh, &q);
    let e = rel(direct.dynamics().gravity().as_slice(), g.as_slice(), m.nv());
    assert!(
        e < 1e-12,
        "stale gravity after the direct route declined: {e:e}"
    );
}
