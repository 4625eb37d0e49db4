//! One 1 ms step of the standing biped with both feet in contact (target ≤ 40 µs on one core),
//! and one with a single foot in contact (the left leg lifted, the swing-phase contact load).
//!
//! `cargo bench -p biped-sim --bench step -- --warm-up-time 1 --measurement-time 3`

use std::time::{Duration, Instant};

use biped_sim::{FootShape, InitialState, Plant, SimSettings};
use criterion::{Criterion, criterion_group, criterion_main};

#[path = "support/standing.rs"]
mod standing;
use standing::{hold, one_leg_stance, settled};

/// Times `set_torques` + `step` of a robot held in `init`, at most `window` steps per fresh robot
/// (the passive-ankle robot slowly tips over), checking the feet in contact after every step.
fn time_steps(
    iters: u64,
    settings: &SimSettings,
    init: &InitialState,
    settle: usize,
    window: u64,
    contact: [bool; 2],
) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    let mut tau = Vec::with_capacity(6);
    while done < iters {
        let mut plant = settled(settings, init, settle);
        let n = (iters - done).min(window);
        for _ in 0..n {
            hold(&plant, &init.joint_positions, &mut tau);
            let start = Instant::now();
            plant.set_torques(&tau).expect("torques");
            plant.step().expect("steps");
            total += start.elapsed();
            let feet = &plant.sensed().feet;
            assert!(
                feet[0].in_contact == contact[0] && feet[1].in_contact == contact[1],
                "contacts (left, right) = ({}, {}), expected {contact:?}",
                feet[0].in_contact,
                feet[1].in_contact
            );
        }
        done += n;
    }
    total
}

fn bench_step(c: &mut Criterion) {
    for iterations in [1usize, 2, 4] {
        let settings = SimSettings {
            solver_iterations: iterations,
            ..Default::default()
        };
        let init = InitialState::biped_standing();
        c.bench_function(
            &format!("step_1ms_double_support_{iterations}_iterations"),
            |b| b.iter_custom(|iters| time_steps(iters, &settings, &init, 200, 300, [true, true])),
        );
    }
    // The URDF's 4-point box feet, for comparison with the default 2-point sole line.
    let box_feet = SimSettings {
        foot_shape: FootShape::UrdfBox,
        ..Default::default()
    };
    let init = InitialState::biped_standing();
    c.bench_function("step_1ms_double_support_1_iterations_box_feet", |b| {
        b.iter_custom(|iters| time_steps(iters, &box_feet, &init, 200, 300, [true, true]))
    });
    for iterations in [1usize, 2] {
        let settings = SimSettings {
            solver_iterations: iterations,
            ..Default::default()
        };
        let init = one_leg_stance();
        c.bench_function(
            &format!("step_1ms_single_support_{iterations}_iterations"),
            |b| b.iter_custom(|iters| time_steps(iters, &settings, &init, 50, 250, [false, true])),
        );
    }
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
