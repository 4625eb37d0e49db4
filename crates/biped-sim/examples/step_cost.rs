//! Cost of one plant step on a loaded machine: the standing robot (both feet in contact), on one
//! foot (the left leg lifted) and in the air (no contact: the multibody part alone), timed in
//! batches of 100 steps; prints the median and the fastest batch mean. The fastest batch is the
//! best estimate of the quiet-machine figure when other processes share the cores; the criterion
//! bench (`benches/step.rs`) is the reference measurement. Also the binary to profile:
//!
//! `cargo run --release -p biped-sim --example step_cost -- [solver_iterations] [batches] [box|line|point]`
//! `perf record -g target/release/examples/step_cost 1 400`
//!
//! The third argument is the foot contact shape ([`FootShape`]); default: the plant's default.

use std::time::Instant;

use biped_sim::{FootShape, InitialState, Plant, RapierBiped, SimSettings, World};

fn urdf() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf")
}

/// PD hold of the actuated joints (the legs act rigid; the passive ankles stay free).
fn hold(plant: &RapierBiped, q_ref: &[f64], tau: &mut Vec<f64>) {
    let s = plant.sensed();
    tau.clear();
    for (i, j) in plant.joint_info().iter().enumerate() {
        if j.actuated {
            tau.push(2000.0 * (q_ref[i] - s.joint_positions[i]) - 40.0 * s.joint_velocities[i]);
        }
    }
}

/// Per-step times `[µs]` of `batches` batches of 100 steps, each batch on a fresh robot after a
/// 200-step settling phase.
fn batch_means(settings: &SimSettings, init: &InitialState, batches: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(batches);
    let mut tau = Vec::with_capacity(6);
    for _ in 0..batches {
        let mut plant =
            RapierBiped::from_urdf_path(&urdf(), settings.clone(), &World::default(), init)
                .expect("builds");
        for _ in 0..200 {
            hold(&plant, &init.joint_positions, &mut tau);
            plant.set_torques(&tau).expect("torques");
            plant.step().expect("steps");
        }
        let start = Instant::now();
        for _ in 0..100 {
            hold(&plant, &init.joint_positions, &mut tau);
            plant.set_torques(&tau).expect("torques");
            plant.step().expect("steps");
        }
        out.push(start.elapsed().as_secs_f64() * 1e6 / 100.0);
        if init.feet_on_ground {
            assert!(
                plant.sensed().feet[1].in_contact,
                "the right foot lost contact"
            );
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

fn main() {
    let mut args = std::env::args().skip(1);
    let iterations: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let batches: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(40);
    let mut settings = SimSettings {
        solver_iterations: iterations,
        ..Default::default()
    };
    match args.next().as_deref() {
        Some("box") => settings.foot_shape = FootShape::UrdfBox,
        Some("line") => settings.foot_shape = FootShape::SoleLine,
        Some("point") => settings.foot_shape = FootShape::SolePoint,
        Some(other) => panic!("foot shape '{other}': expected box, line or point"),
        None => {}
    }
    println!("foot shape {:?}", settings.foot_shape);
    // Single support: the left leg lifted (hip pitch −0.6, knee 1.2, ankle −0.6 rad).
    let mut one_leg = InitialState::biped_standing();
    one_leg.joint_positions[1..4].copy_from_slice(&[-0.6, 1.2, -0.6]);
    for (name, init) in [
        ("double support", InitialState::biped_standing()),
        ("single support", one_leg),
        ("in the air", InitialState::biped_in_air(3.0)),
    ] {
        let t = batch_means(&settings, &init, batches);
        println!(
            "{name:>14}, {iterations} solver iteration(s): median {:.1} µs, fastest batch {:.1} µs per step",
            t[t.len() / 2],
            t[0]
        );
    }
}
