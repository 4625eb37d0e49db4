//! The robot held up by its torso (fixed base), driven by wbos-low's gravity-compensation torques
//! g(q) computed every tick from the sensed state, keeps its joints still.

use biped_sim::{InitialState, Plant, RapierBiped, SimSettings, World};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use runner::convert::{actuated_torques_into, sensed_to_qv_into};
use wbos_low::{DynamicsData, RobotModel};

const Q_START: [f64; 8] = [0.15, -0.35, 0.7, -0.35, -0.1, -0.5, 0.9, -0.4];

/// Runs 5 s with τ = `scale` · g(q) on the actuated joints; returns the largest actuated-joint
/// excursion from the start `[rad]` and the final ankle angles.
fn hold(scale: f64) -> (f64, [f64; 2]) {
    let urdf = runner::workspace_root().join("robots/biped.urdf");
    let init = InitialState {
        iso_world_torso: Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 1.5),
            UnitQuaternion::identity(),
        ),
        joint_positions: Q_START.to_vec(),
        feet_on_ground: false,
        fixed_base: true,
        v_world_torso: Vector3::zeros(),
        w_world_torso: Vector3::zeros(),
        joint_velocities: Vec::new(),
    };
    let settings = SimSettings::default();
    let dt = settings.dt;
    let mut plant =
        RapierBiped::from_urdf_path(&urdf, settings, &World::empty(), &init).expect("plant");
    let model = RobotModel::from_urdf_path(&urdf).expect("model");
    let mut data = DynamicsData::new(&model);
    let actuated: Vec<bool> = plant.joint_info().iter().map(|j| j.actuated).collect();
    let mut q = nalgebra::DVector::zeros(model.nq());
    let mut v = nalgebra::DVector::zeros(model.nv());
    let mut tau = vec![0.0; 6];
    let steps = (5.0 / dt).round() as usize;
    let mut max_drift: f64 = 0.0;
    for _ in 0..steps {
        sensed_to_qv_into(plant.sensed(), &mut q, &mut v).expect("sizes");
        let g = wbos_low::gravity_forces(&model, &mut data, &q).expect("gravity");
        actuated_torques_into(&g.as_slice()[6..], &actuated, &mut tau).expect("sizes");
        tau.iter_mut().for_each(|t| *t *= scale);
        plant.set_torques(&tau).expect("torques");
        plant.step().expect("steps");
        for (j, (&qj, &q0)) in plant
            .sensed()
            .joint_positions
            .iter()
            .zip(&Q_START)
            .enumerate()
        {
            if actuated[j] {
                max_drift = max_drift.max((qj - q0).abs());
            }
        }
    }
    let s = plant.sensed();
    (max_drift, [s.joint_positions[3], s.joint_positions[7]])
}

#[test]
fn gravity_compensation_holds_a_hung_robot_still_for_5_s() {
    let (drift, ankles) = hold(1.0);
    println!("max actuated joint drift over 5 s: {drift:e} rad");
    // Open-loop gravity compensation is only neutrally stable, so a model-vs-simulator mismatch in
    // g(q) shows up as drift growing like t². We measure 0: the residual accelerations are so
    // small that the per-step motion stays below half an ulp of q. Bound: 10⁻⁴ rad over 5 s for
    // the six actuated joints. (The passive ankles are held level by the swing spring; their
    // gravity torque vanishes with the feet level.)
    assert!(
        drift < 1e-4,
        "actuated joint drift {drift} rad over 5 s, bound 1e-4 rad"
    );
    for (a, a0) in ankles.iter().zip([Q_START[3], Q_START[7]]) {
        assert!((a - a0).abs() < 1e-2, "ankle {a} rad, started at {a0} rad");
    }
}

#[test]
fn one_percent_too_little_gravity_compensation_visibly_drifts() {
    // The other side of the bound: a 1 % torque error (as a 1 % mass error would give) moves the
    // joints far beyond it, so the hold test can fail for a wrong model.
    let (drift, _) = hold(0.99);
    assert!(
        drift > 1e-2,
        "drift {drift} rad with 99 % compensation, expected > 1e-2 rad"
    );
}
