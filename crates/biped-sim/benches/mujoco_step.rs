//! One 1 ms step of the MuJoCo plant (feature `mujoco`), standing with both feet in contact, next
//! to the same step of the rapier plant in the same process (same robot, same holding PD).
//!
//! `cargo bench -p biped-sim --features mujoco --bench mujoco_step -- --warm-up-time 1 --measurement-time 3`

use std::time::{Duration, Instant};

use biped_sim::{InitialState, MujocoBiped, Plant, RapierBiped, SimSettings, World};
use criterion::{Criterion, criterion_group, criterion_main};

fn urdf() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf")
}

/// Joint PD holding the actuated joints at the initial angles.
fn hold<P: Plant>(p: &P, q_ref: &[f64], tau: &mut Vec<f64>) {
    let s = p.sensed();
    tau.clear();
    for (i, j) in p.joint_info().iter().enumerate() {
        if j.actuated {
            tau.push(2000.0 * (q_ref[i] - s.joint_positions[i]) - 40.0 * s.joint_velocities[i]);
        }
    }
}

/// Times `set_torques` + `step` over `iters` steps, 300 per fresh robot after 200 settling steps.
fn time_steps<P: Plant>(iters: u64, make: &dyn Fn() -> P) -> Duration
where
    P::Error: std::fmt::Debug,
{
    let q_ref = InitialState::biped_standing().joint_positions;
    let mut tau = Vec::with_capacity(6);
    let (mut total, mut done) = (Duration::ZERO, 0);
    while done < iters {
        let mut p = make();
        for _ in 0..200 {
            hold(&p, &q_ref, &mut tau);
            p.set_torques(&tau).expect("torques");
            p.step().expect("steps");
        }
        let n = (iters - done).min(300);
        for _ in 0..n {
            hold(&p, &q_ref, &mut tau);
            let start = Instant::now();
            p.set_torques(&tau).expect("torques");
            p.step().expect("steps");
            total += start.elapsed();
            assert!(
                p.sensed().feet.iter().all(|f| f.in_contact),
                "a foot lost contact"
            );
        }
        done += n;
    }
    total
}

fn bench(c: &mut Criterion) {
    let init = InitialState::biped_standing();
    let mj = || {
        MujocoBiped::from_urdf_path(&urdf(), SimSettings::default(), &World::default(), &init)
            .expect("builds")
    };
    let rp = || {
        RapierBiped::from_urdf_path(&urdf(), SimSettings::default(), &World::default(), &init)
            .expect("builds")
    };
    c.bench_function("mujoco_step_1ms_double_support", |b| {
        b.iter_custom(|iters| time_steps(iters, &mj))
    });
    c.bench_function("rapier_step_1ms_double_support", |b| {
        b.iter_custom(|iters| time_steps(iters, &rp))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
