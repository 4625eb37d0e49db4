//! Property tests of the rigid-body algorithms on robots/biped.urdf over random (q, v, a): each identity is
//! checked against an independent route (finite differences, energy, URDF data read separately).

#![allow(clippy::needless_range_loop)]

use std::path::Path;

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use wbos_low::{DynamicsData, LinkId, RobotModel};

fn biped() -> (RobotModel, urdf_rs::Robot) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
    (
        RobotModel::from_urdf_path(&path).expect("loads"),
        urdf_rs::read_file(&path).expect("parses"),
    )
}

/// Random state: base anywhere near the origin, any orientation, joints within ±1.2 rad, velocities ±2.
fn state() -> impl Strategy<Value = (DVector<f64>, DVector<f64>, DVector<f64>)> {
    (
        prop::collection::vec(-1.0..1.0f64, 3),
        prop::collection::vec(-1.0..1.0f64, 4),
        prop::collection::vec(-1.2..1.2f64, 8),
        prop::collection::vec(-2.0..2.0f64, 14),
        prop::collection::vec(-3.0..3.0f64, 14),
    )
        .prop_filter("quaternion not too small", |(_, qu, ..)| {
            qu.iter().map(|x| x * x).sum::<f64>() > 0.05
        })
        .prop_map(|(p, qu, j, v, a)| {
            let n = qu.iter().map(|x| x * x).sum::<f64>().sqrt();
            let mut q = DVector::zeros(15);
            for i in 0..3 {
                q[i] = p[i];
            }
            for i in 0..4 {
                q[3 + i] = qu[i] / n;
            }
            for i in 0..8 {
                q[7 + i] = j[i];
            }
            (q, DVector::from_vec(v), DVector::from_vec(a))
        })
}

fn rot_of(pose: &wbos_low::spatial::Pose) -> Matrix3<f64> {
    pose.rot
}

/// Angular velocity in world axes from R(t+h), R(t−h): vee(log(R₊ R₋ᵀ)) / 2h. For the tiny angle θ ≈ 2hω the
/// skew part (R − Rᵀ)/2 = sin θ [n]× equals the log to O(θ³) and, unlike acos of the trace, keeps full precision.
fn fd_omega(r_plus: &Matrix3<f64>, r_minus: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let d = r_plus * r_minus.transpose();
    Vector3::new(
        d[(2, 1)] - d[(1, 2)],
        d[(0, 2)] - d[(2, 0)],
        d[(1, 0)] - d[(0, 1)],
    ) * 0.5
        / (2.0 * h)
}

/// Centres of mass and inertias (link frame) of every URDF link, read from the URDF, not from the model.
fn link_inertials(
    model: &RobotModel,
    urdf: &urdf_rs::Robot,
) -> Vec<(LinkId, f64, Vector3<f64>, Matrix3<f64>)> {
    urdf.links
        .iter()
        .map(|l| {
            let o = &l.inertial.origin;
            let r = Rotation3::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]);
            let i = &l.inertial.inertia;
            let ii = Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            (
                model.link_id(&l.name).expect("link"),
                l.inertial.mass.value,
                Vector3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
                r.matrix() * ii * r.matrix().transpose(),
            )
        })
        .collect()
}

// Finite-difference step: central differences have error O(h²)·|x'''| ≈ 1e-10 and rounding ≈ 1e-16/h ≈ 1e-11
// for h = 1e-5 on quantities of order 1-10, so 1e-6 tolerances are safe yet 4 orders below any real error.
const H: f64 = 1e-5;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite((q, _v, _a) in state()) {
        let (m, _) = biped();
        let mut d = DynamicsData::new(&m);
        let a = wbos_low::crba(&m, &mut d, &q).unwrap().clone();
        let asym = (&a - a.transpose()).norm();
        prop_assert!(asym < 1e-12, "asymmetry {}", asym);
        let eig = a.clone().symmetric_eigenvalues();
        prop_assert!(eig.min() > 1e-6, "smallest eigenvalue {}", eig.min());
        // The linear block is the total mass times identity, whatever q.
        let lin = a.fixed_view::<3, 3>(0, 0).into_owned();
        prop_assert!((lin - Matrix3::identity() * m.total_mass()).norm() < 1e-12, "linear block {}", lin);
    }

    #[test]
    fn crba_plus_bias_equals_rnea((q, v, acc) in state()) {
        let (m, _) = biped();
        let mut d = DynamicsData::new(&m);
        let a = wbos_low::crba(&m, &mut d, &q).unwrap().clone();
        let bias = wbos_low::bias_forces(&m, &mut d, &q, &v).unwrap().clone();
        let tau = wbos_low::rnea(&m, &mut d, &q, &v, &acc).unwrap().clone();
        let lhs = &a * &acc + &bias;
        let err = (&lhs - &tau).amax();
        prop_assert!(err < 1e-9, "A a + b + g = {} vs RNEA {} (err {})", lhs, tau, err);
        // compute_all_terms gives the same A and b + g as the separate calls.
        wbos_low::compute_all_terms(&m, &mut d, &q, &v).unwrap();
        prop_assert!((d.mass_matrix() - &a).amax() < 1e-12);
        prop_assert!((d.bias() - &bias).amax() < 1e-12);
    }

    #[test]
    fn gravity_is_rnea_at_rest_and_the_com_jacobian_transpose((q, _v, _a) in state()) {
        let (m, _) = biped();
        let mut d = DynamicsData::new(&m);
        let g = wbos_low::gravity_forces(&m, &mut d, &q).unwrap().clone();
        let zero = DVector::zeros(14);
        let r = wbos_low::rnea(&m, &mut d, &q, &zero, &zero).unwrap().clone();
        prop_assert!((&g - &r).amax() < 1e-10, "g {} vs RNEA(q,0,0) {}", g, r);
        // Route 2: g = ∂U/∂q = M J_comᵀ (−g_world), the gradient of the potential energy.
        let (jc, _) = wbos_low::com_jacobian(&m, &mut d, &q, &zero).unwrap();
        let g2 = jc.transpose() * (-m.gravity() * m.total_mass());
        prop_assert!((&g - &g2).amax() < 1e-10, "g {} vs M J_comᵀ g {}", g, g2);
    }

    #[test]
    fn kinetic_energy_matches_link_velocities((q, v, _a) in state()) {
        let (m, urdf) = biped();
        let mut d = DynamicsData::new(&m);
        let a = wbos_low::crba(&m, &mut d, &q).unwrap().clone();
        let ke_model = 0.5 * v.dot(&(&a * &v));
        // Link velocities by central differences of the link poses along q ⊕ ±h v.
        let qp = wbos_low::integrate(&m, &q, &v, H).unwrap();
        let qm = wbos_low::integrate(&m, &q, &v, -H).unwrap();
        let plus = wbos_low::forward_kinematics(&m, &mut d, &qp).unwrap().to_vec();
        let minus = wbos_low::forward_kinematics(&m, &mut d, &qm).unwrap().to_vec();
        let now = wbos_low::forward_kinematics(&m, &mut d, &q).unwrap().to_vec();
        let mut ke = 0.0;
        for (id, mass, c, i_link) in link_inertials(&m, &urdf) {
            let (p, mi, n) = (&plus[id.0], &minus[id.0], &now[id.0]);
            let vc = (p.transform_point(&c) - mi.transform_point(&c)) / (2.0 * H);
            let w = fd_omega(&rot_of(p), &rot_of(mi), H);
            let i_world = n.rot * i_link * n.rot.transpose();
            ke += 0.5 * mass * vc.norm_squared() + 0.5 * w.dot(&(i_world * w));
        }
        prop_assert!((ke - ke_model).abs() < 1e-6 * (1.0 + ke), "½vᵀAv = {} vs Σ link KE = {}", ke_model, ke);
    }

    #[test]
    fn point_jacobians_and_jdot_v_match_finite_differences((q, v, _a) in state(), px in -0.1..0.1f64, py in -0.1..0.1f64, pz in -0.3..0.1f64) {
        let (m, _) = biped();
        let mut d = DynamicsData::new(&m);
        let point = Vector3::new(px, py, pz);
        let qp = wbos_low::integrate(&m, &q, &v, H).unwrap();
        let qm = wbos_low::integrate(&m, &q, &v, -H).unwrap();
        let mut jac = DMatrix::zeros(6, 14);
        let mut jp = DMatrix::zeros(6, 14);
        let mut jm = DMatrix::zeros(6, 14);
        let mut lin5 = DMatrix::from_element(5, 14, 7.0);
        for l in 0..m.link_names().len() {
            let id = LinkId(l);
            wbos_low::kinematics(&m, &mut d, &qp, &v).unwrap();
            let pp = wbos_low::point_position(&m, &d, id, &point).unwrap();
            let rp = wbos_low::link_rotation(&m, &d, id).unwrap();
            wbos_low::point_jacobian(&m, &d, id, &point, &mut jp).unwrap();
            wbos_low::kinematics(&m, &mut d, &qm, &v).unwrap();
            let pm = wbos_low::point_position(&m, &d, id, &point).unwrap();
            let rm = wbos_low::link_rotation(&m, &d, id).unwrap();
            wbos_low::point_jacobian(&m, &d, id, &point, &mut jm).unwrap();
            wbos_low::kinematics(&m, &mut d, &q, &v).unwrap();
            wbos_low::point_jacobian(&m, &d, id, &point, &mut jac).unwrap();
            // The linear rows written in place (rows 2..5 of a 5-row buffer reused across links, rows 0..2
            // a sentinel): the same numbers as rows 0..3 of the full Jacobian, bit for bit, and nothing else
            // touched.
            wbos_low::point_jacobian_linear_into(&m, &d, id, &point, &mut lin5, 2).unwrap();
            for c in 0..14 {
                for i in 0..3 {
                    prop_assert_eq!(lin5[(2 + i, c)].to_bits(), jac[(i, c)].to_bits(), "link {} col {}", l, c);
                }
                prop_assert!(lin5[(0, c)] == 7.0 && lin5[(1, c)] == 7.0, "rows above row0 touched");
            }
            prop_assert!(wbos_low::point_jacobian_linear_into(&m, &d, id, &point, &mut lin5, 3).is_err());
            let jv = &jac * &v;
            let fd_lin = (pp - pm) / (2.0 * H);
            let fd_ang = fd_omega(&rp, &rm, H);
            let vel = wbos_low::point_velocity(&m, &d, id, &point).unwrap();
            for i in 0..3 {
                prop_assert!((jv[i] - fd_lin[i]).abs() < 1e-6, "link {} lin {}: J v {} vs FD {}", l, i, jv[i], fd_lin[i]);
                prop_assert!((jv[3 + i] - fd_ang[i]).abs() < 1e-6, "link {} ang {}: J v {} vs FD {}", l, i, jv[3 + i], fd_ang[i]);
                prop_assert!((jv[i] - vel[i]).abs() < 1e-10, "J v vs recursive point velocity");
            }
            let jdv = wbos_low::point_jacobian_dot_v(&m, &d, id, &point).unwrap();
            let fd_jdv = (&jp * &v - &jm * &v) / (2.0 * H);
            for i in 0..6 {
                prop_assert!((jdv[i] - fd_jdv[i]).abs() < 1e-5 * (1.0 + fd_jdv[i].abs()), "link {} row {}: J̇v {} vs FD {}", l, i, jdv[i], fd_jdv[i]);
            }
        }
    }

    #[test]
    fn com_position_jacobian_and_jdot_v((q, v, _a) in state()) {
        let (m, urdf) = biped();
        let mut d = DynamicsData::new(&m);
        // CoM from the URDF link data and link poses (route 1) vs the model's subtree sums (route 2).
        let poses = wbos_low::forward_kinematics(&m, &mut d, &q).unwrap().to_vec();
        let mut mc = Vector3::zeros();
        for (id, mass, c, _) in link_inertials(&m, &urdf) {
            mc += mass * poses[id.0].transform_point(&c);
        }
        let com_urdf = mc / m.total_mass();
        let com = wbos_low::center_of_mass(&m, &mut d, &q).unwrap();
        prop_assert!((com - com_urdf).norm() < 1e-12, "com {} vs {}", com, com_urdf);
        let qp = wbos_low::integrate(&m, &q, &v, H).unwrap();
        let qm = wbos_low::integrate(&m, &q, &v, -H).unwrap();
        let cp = wbos_low::center_of_mass(&m, &mut d, &qp).unwrap();
        let cm = wbos_low::center_of_mass(&m, &mut d, &qm).unwrap();
        let (jp, _) = wbos_low::com_jacobian(&m, &mut d, &qp, &v).unwrap();
        let jpv = jp * &v;
        let (jm, _) = wbos_low::com_jacobian(&m, &mut d, &qm, &v).unwrap();
        let jmv = jm * &v;
        let (j, jdv) = wbos_low::com_jacobian(&m, &mut d, &q, &v).unwrap();
        let jv = j * &v;
        let fd = (cp - cm) / (2.0 * H);
        let fd_jdv = (jpv - jmv) / (2.0 * H);
        for i in 0..3 {
            prop_assert!((jv[i] - fd[i]).abs() < 1e-6, "row {}: J_com v {} vs FD {}", i, jv[i], fd[i]);
            prop_assert!((jdv[i] - fd_jdv[i]).abs() < 1e-5 * (1.0 + fd_jdv[i].abs()), "row {}: J̇_com v {} vs FD {}", i, jdv[i], fd_jdv[i]);
        }
    }

    #[test]
    fn world_twist_round_trip((q, v, a) in state()) {
        let (m, _) = biped();
        let (lin, ang) = wbos_low::world_twist_of_base(&m, &q, &v).unwrap();
        let joints: Vec<f64> = v.rows(6, 8).iter().copied().collect();
        let v2 = wbos_low::v_from_world(&m, &q, &lin, &ang, &joints).unwrap();
        prop_assert!((&v2 - &v).amax() < 1e-12);
        // The world base acceleration against finite differences of the world base velocity along
        // q(t) = q ⊕ v t + ½ a t², v(t) = v + a t (first order in the step is enough for a central difference).
        let (acc_lin, acc_ang) = wbos_low::world_acceleration_of_base(&m, &q, &v, &a).unwrap();
        let vp = &v + &a * H;
        let vm = &v - &a * H;
        let qp = wbos_low::integrate(&m, &q, &(&v + &a * (0.5 * H)), H).unwrap();
        let qm = wbos_low::integrate(&m, &q, &(&v - &a * (0.5 * H)), -H).unwrap();
        let (lp, wp) = wbos_low::world_twist_of_base(&m, &qp, &vp).unwrap();
        let (lm, wm) = wbos_low::world_twist_of_base(&m, &qm, &vm).unwrap();
        prop_assert!(((lp - lm) / (2.0 * H) - acc_lin).norm() < 1e-5, "p̈ {} vs FD {}", acc_lin, (lp - lm) / (2.0 * H));
        prop_assert!(((wp - wm) / (2.0 * H) - acc_ang).norm() < 1e-5);
        let mut a2 = DVector::zeros(14);
        a2.rows_mut(6, 8).copy_from(&a.rows(6, 8));
        wbos_low::set_base_acceleration_from_world(&m, &q, &v, &acc_lin, &acc_ang, &mut a2).unwrap();
        prop_assert!((&a2 - &a).amax() < 1e-12);
    }
}

#[test]
fn bad_lengths_and_quaternion_are_errors_not_panics() {
    let (m, _) = biped();
    let mut d = DynamicsData::new(&m);
    let short = DVector::zeros(3);
    assert!(wbos_low::crba(&m, &mut d, &short).is_err());
    let mut q = m.neutral_q();
    q[6] = 0.0;
    assert!(matches!(
        wbos_low::crba(&m, &mut d, &q),
        Err(wbos_low::DynamicsError::InvalidQuaternion { .. })
    ));
    let q = m.neutral_q();
    assert!(wbos_low::rnea(&m, &mut d, &q, &short, &short).is_err());
    let mut j = DMatrix::zeros(6, 3);
    assert!(wbos_low::point_jacobian(&m, &d, LinkId(0), &Vector3::zeros(), &mut j).is_err());
    let mut j = DMatrix::zeros(6, 14);
    assert!(wbos_low::point_jacobian(&m, &d, LinkId(99), &Vector3::zeros(), &mut j).is_err());
}
