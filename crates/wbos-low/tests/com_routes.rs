//! The CoM, its Jacobian and its `J̇ v` by two routes on random states of the workspace's three robots:
//! `compute_all_terms` reads them off the base rows of the mass matrix and the bias (`src/momentum.rs`),
//! `com_jacobian` sums the model's subtrees body by body. Both are exact, so they agree to rounding.
//!
//! Tolerance: each route sums at most a dozen products of O(1) terms (positions ≤ 2 m, twists ≤ 3 rad/s), so
//! both carry errors of a few tens of ε ≈ 2.2e-16 of their scale; 1e-12 of the scale leaves two orders of
//! magnitude for that. The drift's scale includes |g|: the momentum route gets it as `R b / m + g`, where the
//! bias holds the weight.

mod common;

use common::{Rng, model, state};
use nalgebra::{DMatrix, Vector3};
use wbos_low::{DynamicsData, RobotModel};

const TOL: f64 = 1e-12;

/// Largest difference of (CoM, J_com, J̇_com v) between the two routes at one state of `m`, each relative
/// to its scale (1 m, 1 m/rad, 1 m/s² + |g|).
fn route_gap(
    m: &RobotModel,
    truth: &RobotModel,
    q: &nalgebra::DVector<f64>,
    v: &nalgebra::DVector<f64>,
) -> f64 {
    let mut d = DynamicsData::new(m);
    wbos_low::compute_all_terms(m, &mut d, q, v).expect("finite state");
    let (com, jac, drift) = (d.com(), d.com_jacobian().clone(), d.com_drift());
    let mut e = DynamicsData::new(truth);
    let c1 = wbos_low::center_of_mass(truth, &mut e, q).expect("finite state");
    let (j1, drift1): (DMatrix<f64>, Vector3<f64>) = {
        let (j, dv) = wbos_low::com_jacobian(truth, &mut e, q, v).expect("finite state");
        (j.clone(), dv)
    };
    let g = truth.gravity().norm();
    ((com - c1).amax())
        .max((jac - j1).amax())
        .max((drift - drift1).amax() / (1.0 + g))
}

#[test]
fn the_momentum_route_agrees_with_the_subtree_sums() {
    let mut rng = Rng(0x5eed_c0de);
    for file in ["biped.urdf", "biped_yaw.urdf", "small.urdf"] {
        let m = model(file);
        let mut worst = 0.0f64;
        for _ in 0..300 {
            let (q, v) = state(&m, &mut rng);
            worst = worst.max(route_gap(&m, &m, &q, &v));
        }
        println!("{file}: worst gap {worst:e} over 300 states");
        assert!(
            worst < TOL,
            "{file}: the two CoM routes differ by {worst:e}"
        );
    }
}

/// Negative control: the tolerance tells a model with one link 1 % heavier from the true one.
#[test]
fn a_one_percent_mass_error_is_told_apart() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
    let mut robot = urdf_rs::read_file(&path).expect("parses");
    let link = robot
        .links
        .iter_mut()
        .find(|l| l.name.contains("thigh"))
        .expect("a thigh link");
    link.inertial.mass.value *= 1.01;
    let wrong = RobotModel::from_urdf_robot(&robot).expect("loads");
    let truth = model("biped.urdf");
    let mut rng = Rng(7);
    let mut least = f64::INFINITY;
    for _ in 0..50 {
        let (q, v) = state(&truth, &mut rng);
        least = least.min(route_gap(&wrong, &truth, &q, &v));
    }
    println!("least gap with a 1 % heavier thigh: {least:e}");
    assert!(
        least > 1e3 * TOL,
        "a 1 % mass error hides in the tolerance: {least:e}"
    );
}
