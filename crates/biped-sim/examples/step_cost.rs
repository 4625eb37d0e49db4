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

use biped_sim::{FootShape, InitialState, Plant, SimSettings};

#[path = "../benches/support/standing.rs"]
mod standing;
use standing::{held_step, one_leg_stance, settled};

/// Per-step times `[µs]` of `batches` batches of 100 steps, each batch on a fresh robot after a
/// 200-step settling phase.
fn batch_means(settings: &SimSettings, init: &InitialState, batches: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(batches);
    let mut tau = Vec::with_capacity(6);
    for _ in 0..batches {
        let mut plant = settled(settings, init, 200);
        let start = Instant::now();
        for _ in 0..100 {
            held_step(&mut plant, &init.joint_positions, &mut tau);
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
    for (name, init) in [
        ("double support", InitialState::biped_standing()),
        ("single support", one_leg_stance()),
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
