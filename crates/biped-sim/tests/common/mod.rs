//! Helpers shared by the plant tests.
#![allow(dead_code)]

use biped_sim::{InitialState, Plant, RapierBiped, SimSettings, World};

pub fn urdf_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf")
}

pub fn biped(settings: SimSettings, world: &World, initial: &InitialState) -> RapierBiped {
    RapierBiped::from_urdf_path(&urdf_path(), settings, world, initial).expect("biped builds")
}

/// Joint-space PD holding the actuated joints at `q_ref` (stiff enough that the legs act rigid).
pub fn hold_torques<P: Plant>(plant: &P, q_ref: &[f64]) -> Vec<f64> {
    let s = plant.sensed();
    plant
        .joint_info()
        .iter()
        .enumerate()
        .filter(|(_, j)| j.actuated)
        .map(|(i, _)| 2000.0 * (q_ref[i] - s.joint_positions[i]) - 40.0 * s.joint_velocities[i])
        .collect()
}

/// Standing stance with the hips pitched by `delta` (feet kept flat: ankle −(hip + knee)).
pub fn stance(delta: f64) -> InitialState {
    let mut init = InitialState::biped_standing();
    for leg in [0, 4] {
        init.joint_positions[leg + 1] = -0.35 + delta;
        init.joint_positions[leg + 3] =
            -(init.joint_positions[leg + 1] + init.joint_positions[leg + 2]);
    }
    init
}

/// Horizontal (x) offset of the whole-body centre of mass from the ankle axes `[m]`.
pub fn com_ahead_of_ankles(plant: &RapierBiped) -> f64 {
    let ankle = plant
        .iso_world_link_named("left_foot")
        .expect("left_foot")
        .translation
        .vector
        .x;
    plant.p_world_com().x - ankle
}

/// A standing stance whose centre of mass is above the ankle axes (secant iterations on the hip
/// pitch), so that the passive-ankle robot is in (unstable) balance.
pub fn balanced_stance(settings: &SimSettings) -> InitialState {
    let offset =
        |d: f64| com_ahead_of_ankles(&biped(settings.clone(), &World::default(), &stance(d)));
    let (mut d0, mut d1) = (0.0, 0.02);
    let (mut f0, mut f1) = (offset(d0), offset(d1));
    for _ in 0..6 {
        if f1.abs() < 1e-12 || f1 == f0 {
            break;
        }
        let d2 = d1 - f1 * (d1 - d0) / (f1 - f0);
        (d0, f0) = (d1, f1);
        d1 = d2;
        f1 = offset(d1);
    }
    stance(d1)
}
