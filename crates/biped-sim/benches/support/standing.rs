//! The standing robot the step bench (`benches/step.rs`) and the step-cost example
//! (`examples/step_cost.rs`) both time: the URDF, a stiff PD hold of the actuated joints, the one-leg
//! stance, and a fresh robot settled in a stance. Included by `#[path]` in both.

use biped_sim::{InitialState, Plant, RapierBiped, SimSettings, World};

/// The robot file of the workspace.
pub fn urdf() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf")
}

/// PD hold of the actuated joints (the legs act rigid; the passive ankles stay free).
pub fn hold(plant: &RapierBiped, q_ref: &[f64], tau: &mut Vec<f64>) {
    let s = plant.sensed();
    tau.clear();
    for (i, j) in plant.joint_info().iter().enumerate() {
        if j.actuated {
            tau.push(2000.0 * (q_ref[i] - s.joint_positions[i]) - 40.0 * s.joint_velocities[i]);
        }
    }
}

/// One held step: the PD torques, then the plant step.
pub fn held_step(plant: &mut RapierBiped, q_ref: &[f64], tau: &mut Vec<f64>) {
    hold(plant, q_ref, tau);
    plant.set_torques(tau).expect("torques");
    plant.step().expect("steps");
}

/// The stance with the left leg lifted: hip pitch −0.6, knee 1.2, ankle −0.6 rad (foot level,
/// about 6 cm above the ground, the right foot standing).
pub fn one_leg_stance() -> InitialState {
    let mut init = InitialState::biped_standing();
    init.joint_positions[1] = -0.6;
    init.joint_positions[2] = 1.2;
    init.joint_positions[3] = -0.6;
    init
}

/// A fresh robot in `init`, held for `settle` steps (the landing transient).
pub fn settled(settings: &SimSettings, init: &InitialState, settle: usize) -> RapierBiped {
    let mut plant = RapierBiped::from_urdf_path(&urdf(), settings.clone(), &World::default(), init)
        .expect("builds");
    let mut tau = Vec::with_capacity(6);
    for _ in 0..settle {
        held_step(&mut plant, &init.joint_positions, &mut tau);
    }
    plant
}
