//! One 1 ms step of the standing biped with both feet in contact (target ≤ 40 µs on one core).
//!
//! `cargo bench -p biped-sim --bench step -- --warm-up-time 1 --measurement-time 3`

use std::time::{Duration, Instant};

use biped_sim::{InitialState, Plant, RapierBiped, SimSettings, World};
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

/// A fresh standing robot after a 0.2 s landing transient.
fn standing(settings: &SimSettings) -> (RapierBiped, Vec<f64>) {
    let init = InitialState::biped_standing();
    let mut plant =
        RapierBiped::from_urdf_path(&urdf(), settings.clone(), &World::default(), &init)
            .expect("builds");
    let mut tau = Vec::with_capacity(6);
    for _ in 0..200 {
        hold(&plant, &init.joint_positions, &mut tau);
        plant.set_torques(&tau).expect("torques");
        plant.step().expect("steps");
    }
    (plant, init.joint_positions)
}

fn bench_step(c: &mut Criterion) {
    for iterations in [1usize, 2, 4] {
        let settings = SimSettings {
            solver_iterations: iterations,
            ..Default::default()
        };
        c.bench_function(
            &format!("step_1ms_double_support_{iterations}_iterations"),
            |b| {
                b.iter_custom(|iters| {
                    // The passive-ankle robot slowly tips over: time at most 300 steps per fresh
                    // robot, all of them with both feet in contact.
                    let mut total = Duration::ZERO;
                    let mut done = 0;
                    let mut tau = Vec::with_capacity(6);
                    while done < iters {
                        let (mut plant, q_ref) = standing(&settings);
                        let n = (iters - done).min(300);
                        for _ in 0..n {
                            hold(&plant, &q_ref, &mut tau);
                            let start = Instant::now();
                            plant.set_torques(&tau).expect("torques");
                            plant.step().expect("steps");
                            total += start.elapsed();
                            assert!(
                                plant.sensed().feet.iter().all(|f| f.in_contact),
                                "a foot lost contact"
                            );
                        }
                        done += n;
                    }
                    total
                });
            },
        );
    }
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
