//! The vocabulary at work: footholds of a walk that turns 90° left over six steps, written in each step's
//! heading frame (half a step width to the left or right of the CoM path, Eq. 5's midpoint direction) and
//! printed in the world frame, with the support sequence a state machine would see.
//!
//! `cargo run -p biped-core --example turning_steps`

use biped_core::{ContactEvents, Heading, Side, Support};
use std::f64::consts::FRAC_PI_2;

/// Step length along the path `[m]`, half the step width `[m]`, number of steps.
const STEP_LENGTH_M: f64 = 0.12;
const HALF_WIDTH_M: f64 = 0.1;
const STEPS: usize = 6;

fn main() {
    // The CoM path: a straight segment, each step turning by an equal share of 90°.
    let mut p_world_path = [0.0_f64, 0.0];
    let mut contact = [true, true];
    let mut stance = Side::Left;
    println!("step  swing  heading [deg]   foothold x [m]  y [m]   support during the swing");
    for k in 0..STEPS {
        let heading = Heading::new(FRAC_PI_2 * (k + 1) as f64 / STEPS as f64);
        let [dx, dy] = heading.to_world(STEP_LENGTH_M, 0.0);
        p_world_path = [p_world_path[0] + dx, p_world_path[1] + dy];
        // The swing foot lands half a step width to its own side of the path (left: +left).
        let swing = stance.other();
        let [ox, oy] = heading.to_world(0.0, swing.sign() * HALF_WIDTH_M);
        let foothold = [p_world_path[0] + ox, p_world_path[1] + oy];
        // Lift-off of the swing foot, then its touchdown: the contact state a plant would report.
        contact = ContactEvents {
            touchdown: [false; 2],
            liftoff: [swing == Side::Left, swing == Side::Right],
        }
        .apply(contact);
        let support = Support::single(stance);
        assert!(support.carries(stance) && !contact[swing.index()]);
        println!(
            "{k:>4}  {:<5}  {:>13.1}   {:>14.3}  {:>6.3}   {}",
            swing.name(),
            heading.yaw.to_degrees(),
            foothold[0],
            foothold[1],
            support.name()
        );
        contact = ContactEvents {
            touchdown: [swing == Side::Left, swing == Side::Right],
            liftoff: [false; 2],
        }
        .apply(contact);
        // Back in the heading frame, the foothold is beside the path by exactly half the width.
        let left = heading.left(foothold[0] - p_world_path[0], foothold[1] - p_world_path[1]);
        assert!((left - swing.sign() * HALF_WIDTH_M).abs() < 1e-12);
        stance = swing;
    }
    println!("both feet down at the end: {:?}", contact);
}
