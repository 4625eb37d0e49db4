//! `WbosController::prepare` + `compute_prepared` is `compute` split in two: same torques, same status, and
//! the prepared data describe the given state; the second half refuses to run on a state it was not given.

use biped_core::Support;
use std::path::Path;

use nalgebra::{DVector, Vector3};
use wbos_low::controller::{WbosController, WbosSettings};
use wbos_low::projection::{FailReason, SolveStatus};
use wbos_low::tasks::{PointTarget, ScalarTarget, TaskTargets};
use wbos_low::{DynamicsData, RobotModel, center_of_mass};

fn setup() -> (RobotModel, DVector<f64>, DVector<f64>, TaskTargets) {
    let model = RobotModel::from_urdf_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf"),
    )
    .expect("loads");
    let mut q = model.neutral_q();
    q[2] = 0.78;
    for (i, x) in [0.04, -0.4, 0.75, -0.35, -0.06, -0.3, 0.6, -0.3]
        .iter()
        .enumerate()
    {
        q[7 + i] = *x;
    }
    let v = DVector::from_fn(model.nv(), |i, _| 0.03 * (i as f64 - 6.0));
    let targets = TaskTargets {
        com_height: ScalarTarget::hold(0.79),
        swing_foot: PointTarget {
            pos: Vector3::new(0.12, -0.1, 0.04),
            ..PointTarget::default()
        },
        ..TaskTargets::default()
    };
    (model, q, v, targets)
}

/// Both routes run the same arithmetic on the same inputs, so the torques must agree to the bit.
#[test]
fn prepare_then_compute_prepared_equals_compute() {
    let (model, q, v, targets) = setup();
    let mut whole = WbosController::new(&model, WbosSettings::default()).expect("controller");
    let mut split = whole.clone();
    for stance in [Support::Left, Support::Right, Support::Double] {
        let a = whole.compute(&q, &v, stance, &targets).clone();
        let com = split.prepare(&q, &v).expect("finite state").com();
        let b = split.compute_prepared(&v, stance, &targets);
        assert_eq!(a.tau, b.tau, "{stance:?}: torques differ");
        assert_eq!(a.status, b.status, "{stance:?}: status differs");
        // The prepared data are those of (q, v): the CoM against an independent evaluation.
        let mut d = DynamicsData::new(&model);
        let c = center_of_mass(&model, &mut d, &q).expect("com");
        assert!(
            (com - c).norm() < 1e-12,
            "prepared CoM {com:?}, direct {c:?}"
        );
    }
}

/// Without a fresh `prepare` the second half fails with `NotPrepared` and keeps the last torques; a
/// non-finite state is refused by `prepare` itself.
#[test]
fn compute_prepared_needs_a_fresh_prepare() {
    let (model, q, v, targets) = setup();
    let mut c = WbosController::new(&model, WbosSettings::default()).expect("controller");
    let fresh = c.compute_prepared(&v, Support::Left, &targets).status.solve;
    assert_eq!(fresh, SolveStatus::Failed(FailReason::NotPrepared));
    c.prepare(&q, &v).expect("finite state");
    let tau = c.compute_prepared(&v, Support::Left, &targets).tau.clone();
    let again = c.compute_prepared(&v, Support::Left, &targets);
    assert_eq!(
        again.status.solve,
        SolveStatus::Failed(FailReason::NotPrepared)
    );
    assert_eq!(again.tau, tau, "torques must be kept on failure");
    let mut bad = q.clone();
    bad[8] = f64::NAN;
    assert_eq!(c.prepare(&bad, &v).err(), Some(FailReason::NonFinite));
    let after_bad = c.compute_prepared(&v, Support::Left, &targets).status.solve;
    assert_eq!(after_bad, SolveStatus::Failed(FailReason::NotPrepared));
}
