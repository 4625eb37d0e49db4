//! One 1 ms step of the standing biped with both feet in contact (target ≤ 40 µs on one core),
//! and one with a single foot in contact (the left leg lifted, the swing-phase contact load).
//!
//! `cargo bench -p biped-sim --bench step -- --warm-up-time 1 --measurement-time 3`

use std::time::{Duration, Instant};

use biped_sim::{FootShape, InitialState, Plant, RapierBiped, SimSettings, World};
use criterion::{Criterion, criterion_group, criterion_main};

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

/// The stance with the left leg lifted: hip pitch −0.6, knee 1.2, ankle −0.6 rad (foot level,
/// about 6 cm above the ground, the right foot standing).
fn one_leg_stance() -> InitialState {
    let mut init = InitialState::biped_standing();
    init.joint_positions[1] = -0.6;
    init.joint_positions[2] = 1.2;
    init.joint_positions[3] = -0.6;
    init
}

/// A fresh robot in `init`, held for `settle` steps (the landing transient).
fn settled(settings: &SimSettings, init: &InitialState, settle: usize) -> RapierBiped {
    let mut plant = RapierBiped::from_urdf_path(&urdf(), settings.clone(), &World::default(), init)
        .expect("builds");
    let mut tau = Vec::with_capacity(6);
    for _ in 0..settle {
        hold(&plant, &init.joint_positions, &mut tau);
        plant.set_torques(&tau).expect("torques");
        plant.step().expect("steps");
    }
    plant
}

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
