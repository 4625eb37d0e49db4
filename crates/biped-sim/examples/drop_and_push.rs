//! The plant alone, as a user who takes only `biped-sim` would use it: drop the passive biped from
//! 1 m, push its torso sideways in the air with the paper's 4.2 N·s (2100 N for 2 ms, Fig. 12) and
//! report the change of the whole-body momentum beyond gravity's, then report when its feet touch.
//!
//! `cargo run -p biped-sim --example drop_and_push [path/to/robot.urdf]`

use biped_sim::{InitialState, Plant, Push, RapierBiped, SimSettings, World};
use nalgebra::Vector3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let urdf = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/biped.urdf").to_string()
    });
    let settings = SimSettings::default();
    let mut plant = RapierBiped::from_urdf_path(
        std::path::Path::new(&urdf),
        settings,
        &World::default(),
        &InitialState::biped_in_air(1.0),
    )?;
    let n_actuated = plant.joint_info().iter().filter(|j| j.actuated).count();
    let zero = vec![0.0; n_actuated];
    println!(
        "{} moving joints, {n_actuated} actuated, total mass {:.2} kg",
        plant.joint_info().len(),
        plant.total_mass()
    );

    // Push the torso sideways (−y, i.e. from its left) at its centre height, in the air.
    let before = plant.linear_momentum();
    let t0 = plant.time();
    plant.push(&Push {
        link: "torso".into(),
        p_link_point: Vector3::new(0.0, 0.0, 0.25),
        f_world: Vector3::new(0.0, -2100.0, 0.0),
        duration: 0.002,
    })?;
    for _ in 0..2 {
        plant.set_torques(&zero)?;
        plant.step()?;
    }
    let gravity_impulse = plant.total_mass() * plant.settings().gravity_z * (plant.time() - t0);
    let dp = plant.linear_momentum() - before - Vector3::new(0.0, 0.0, gravity_impulse);
    println!(
        "4.2 N·s push: Δp − m g Δt = ({:.4}, {:.4}, {:.4}) N·s",
        dp.x, dp.y, dp.z
    );

    // Fall on with zero joint torques until a foot reports contact.
    while !plant.sensed().feet.iter().any(|f| f.in_contact) {
        plant.set_torques(&zero)?;
        let events = plant.step()?;
        if !events.touchdown.is_empty() {
            println!("touchdown at t = {:.3} s", plant.time());
        }
        if plant.time() > 1.0 {
            return Err("no touchdown within 1 s".into());
        }
    }
    Ok(())
}
