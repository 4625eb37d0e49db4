//! Real-time factor of the closed loop (controller + plant) on each plant, and where the time goes.
//!
//! `cargo bench -p runner --bench closed_loop -- --warm-up-time 1 --measurement-time 3` (rapier), and with
//! `--features mujoco` also the MuJoCo plant (issue 17 target: ≥ 50× real time). One iteration = 100 ticks
//! (0.1 s simulated) of `stepping_in_place` from a fresh start after 0.5 s of stepping; the real-time
//! factor is 0.1 s divided by the time per iteration. The controller / plant split is printed from the loop's own per-tick timing (means, and medians after the standing phase, which the
//! preemption spikes of a shared machine do not move).

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use runner::closed_loop::ClosedLoop;

fn scenario_path() -> PathBuf {
    runner::workspace_root().join("scenarios/stepping_in_place.toml")
}

fn bench(c: &mut Criterion) {
    bench_plant(c, runner::plant_choice::PlantKind::Rapier);
    #[cfg(feature = "mujoco")]
    bench_plant(c, runner::plant_choice::PlantKind::Mujoco);
}

/// The criterion figure and the loop's own split for one plant.
fn bench_plant(c: &mut Criterion, plant: runner::plant_choice::PlantKind) {
    let path = scenario_path();
    let mut scenario = runner::Scenario::load(&path).expect("scenario");
    scenario.plant = plant;
    let fresh = || {
        let mut l = ClosedLoop::new(&scenario, &path).expect("setup");
        l.run_ticks(500);
        l
    };
    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(10);
    let name = format!("{} 100 ticks (0.1 s simulated)", plant.name());
    group.bench_function(name.as_str(), |b| {
        b.iter_batched_ref(
            fresh,
            |l| black_box(l.run_ticks(100)),
            criterion::BatchSize::LargeInput,
        )
    });
    group.finish();
    // The split, from the loop's own timers over 2 s of stepping.
    let mut l = ClosedLoop::new(&scenario, &path).expect("setup");
    l.run_ticks(2000);
    let n = l.rows.len().max(1) as f64;
    let ctrl = l.rows.iter().map(|r| r.controller_us).sum::<f64>() / n;
    let step = l.rows.iter().map(|r| r.plant_us).sum::<f64>() / n;
    eprintln!(
        "{}: closed loop over {} ticks: controller {ctrl:.1} µs, plant {step:.1} µs per tick, real-time factor {:.1} (stopped: {:?})",
        plant.name(),
        l.rows.len(),
        1000.0 / (ctrl + step),
        l.stop
    );
    // Medians after the standing phase: robust to the preemption spikes of a shared machine.
    let median = |f: fn(&runner::TickRow) -> f64| {
        let mut v: Vec<f64> = l.rows.iter().skip(500).map(f).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let (mc, mp) = (median(|r| r.controller_us), median(|r| r.plant_us));
    eprintln!(
        "{}: medians after 0.5 s: controller {mc:.2} µs, plant {mp:.2} µs, real-time factor {:.1}",
        plant.name(),
        1000.0 / (mc + mp)
    );
}

// No criterion plots: its plotters backend finds no system font here (FontUnavailable).
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
