//! Speed of the high level: `cargo bench -p planner-high -- --warm-up-time 1 --measurement-time 3`.
//! Targets (issue): depot inflation + A* + footholds + CoM ≤ 50 ms; A* on 2000 × 2000 reported;
//! closed-form MPC step ≤ 1 µs; constrained MPC solve ≤ 200 µs.

use biped_core::Side;
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use planner_high::astar::astar;
use planner_high::mpc::lipm_step;
use planner_high::{
    ClarabelMpc, ConstrainedMpc, FootstepPlanner, LipmMpc, MpcBounds, MpcSettings, MpcStatus,
    OccupancyGrid, PlanStart, Planner, PlannerSettings, QpForm,
};

fn depot(c: &mut Criterion) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../maps/depot.yaml");
    let map = OccupancyGrid::load_yaml(&p).expect("depot map");
    c.bench_function("depot: inflation + A* + footholds + CoM reference", |b| {
        b.iter(|| {
            let planner = Planner::new(&map, PlannerSettings::default()).expect("settings");
            let plan = planner
                .plan(
                    &PlanStart::Standstill {
                        p_world: [3.0, 12.0],
                        first_stance: Side::Left,
                    },
                    [25.0, 4.4],
                )
                .expect("plan");
            black_box(plan.footsteps.len())
        })
    });
    let planner = Planner::new(&map, PlannerSettings::default()).expect("settings");
    c.bench_function("depot: plan only (inflation done)", |b| {
        b.iter(|| {
            let plan = planner
                .plan(
                    &PlanStart::Standstill {
                        p_world: [3.0, 12.0],
                        first_stance: Side::Left,
                    },
                    [25.0, 4.4],
                )
                .expect("plan");
            black_box(plan.footsteps.len())
        })
    });
}

fn astar_2000(c: &mut Criterion) {
    // 2000 × 2000 cells with a regular field of 20 × 20 square blocks (every 80 cells) and a few long walls.
    let (w, h) = (2000usize, 2000usize);
    let mut blocked = vec![false; w * h];
    for r in 0..h {
        for col in 0..w {
            let block = (r % 80) >= 30 && (r % 80) < 50 && (col % 80) >= 30 && (col % 80) < 50;
            let wall = (col == 700 && r < 1800) || (col == 1300 && r > 200);
            blocked[r * w + col] = block || wall;
        }
    }
    let mut g = c.benchmark_group("astar");
    g.sample_size(10);
    g.bench_function("A* 2000 x 2000, corner to corner", |b| {
        b.iter(|| black_box(astar(&blocked, w, h, (5, 5), (1994, 1994)).map(|p| p.cost)))
    });
    g.finish();
}

fn mpc(c: &mut Criterion) {
    let s = MpcSettings::default();
    let cf = LipmMpc::new(s).expect("settings");
    let foothold = |k: usize| {
        if (k / 14).is_multiple_of(2) {
            0.1
        } else {
            -0.1
        }
    };
    let p_ref: Vec<f64> = (0..s.horizon).map(foothold).collect();
    c.bench_function("MPC closed form (Eq. 4), one step", |b| {
        b.iter(|| black_box(cf.step(black_box(&[0.01, 0.2, 0.0]), black_box(&p_ref))))
    });
    // The family's solve of the closed form: the whole unconstrained sequence U_k and its CoPs (O(N²)).
    let mut cf_solve = cf.clone();
    let (wide_lo, wide_hi) = (vec![-1e3; s.horizon], vec![1e3; s.horizon]);
    c.bench_function("MPC closed form, solve (whole sequence)", |b| {
        b.iter(|| {
            black_box(cf_solve.solve(black_box(&[0.01, 0.2, 0.0]), &p_ref, &wide_lo, &wide_hi))
        })
    });
    // One constrained solve: lateral axis, CoP references alternating ±0.1 m every 14 samples (0.35 s steps),
    // CoP boxes ±w around them, jerk ≤ 200 m/s³, state [0.01 m, 0.2 m/s, 0]. w = 0.03 m activates ~2
    // constraints at N = 64, w = 0.02 m about 12 (with 20 m/s³ the QP is infeasible: not the case to time).
    let x0 = [0.01, 0.2, 0.0];
    let bounds = MpcBounds { jerk_max: 200.0 };
    // Closed-loop states of 56 ticks under the N = 64 constrained MPC, per box half-width.
    let ticks64: std::collections::HashMap<u64, Vec<[f64; 3]>> = [0.03f64, 0.02]
        .iter()
        .map(|&w| {
            let mut dual = ConstrainedMpc::new(s, bounds).expect("settings");
            let mut x = x0;
            let states = (0..56)
                .map(|k| {
                    let r: Vec<f64> = (0..s.horizon).map(|i| foothold(k + 1 + i)).collect();
                    let lo: Vec<f64> = r.iter().map(|p| p - w).collect();
                    let hi: Vec<f64> = r.iter().map(|p| p + w).collect();
                    dual.solve(&x, &r, &lo, &hi)
                        .expect("feasible tick at N = 64");
                    dual.shift_warm_start(1);
                    let here = x;
                    x = lipm_step(&x, dual.jerk(), s.period);
                    here
                })
                .collect();
            (w.to_bits(), states)
        })
        .collect();
    let mut g = c.benchmark_group("mpc constrained");
    for n in [16usize, 32, 64] {
        let sn = MpcSettings { horizon: n, ..s };
        for w in [0.03, 0.02] {
            let r = &p_ref[..n];
            let lo: Vec<f64> = r.iter().map(|p| p - w).collect();
            let hi: Vec<f64> = r.iter().map(|p| p + w).collect();
            for (name, form) in [
                ("clarabel sparse", QpForm::Sparse),
                ("clarabel condensed", QpForm::Condensed),
            ] {
                let mut qp = ClarabelMpc::new(sn, bounds, form).expect("settings");
                assert_eq!(
                    qp.solve(&x0, r, &lo, &hi).map(|info| info.status),
                    Ok(MpcStatus::Solved),
                    "bench QP must be solvable"
                );
                g.bench_function(format!("{name}, N = {n}, box ±{w}"), |b| {
                    b.iter(|| black_box(qp.solve(black_box(&x0), r, &lo, &hi)))
                });
            }
            let mut dual = ConstrainedMpc::new(sn, bounds).expect("settings");
            let info = dual
                .solve_cold(&x0, r, &lo, &hi)
                .expect("bench QP must be solvable");
            g.bench_function(
                format!(
                    "dual active set cold, N = {n}, box ±{w} ({} active)",
                    info.active
                ),
                |b| b.iter(|| black_box(dual.solve_cold(black_box(&x0), r, &lo, &hi).is_ok())),
            );
            g.bench_function(
                format!("dual active set first solve (crash start), N = {n}, box ±{w}"),
                |b| {
                    b.iter(|| {
                        dual.clear_warm_start();
                        black_box(dual.solve(black_box(&x0), r, &lo, &hi).is_ok())
                    })
                },
            );
            g.bench_function(
                format!("dual active set warm (same problem), N = {n}, box ±{w}"),
                |b| b.iter(|| black_box(dual.solve(black_box(&x0), r, &lo, &hi).is_ok())),
            );
            // Receding horizon: 56 consecutive ticks (4 steps) of the closed loop; each warm solve starts from
            // the previous tick's active set shifted by one sample. Time per iteration = 56 solves. The states
            // come from the N = 64 closed loop (feasible on every tick); a shorter horizon keeps a subset of its
            // constraints, so every tick stays feasible.
            let ticks: Vec<_> = ticks64[&w.to_bits()]
                .iter()
                .enumerate()
                .map(|(k, x)| {
                    let r: Vec<f64> = (0..n).map(|i| foothold(k + 1 + i)).collect();
                    let lo: Vec<f64> = r.iter().map(|p| p - w).collect();
                    let hi: Vec<f64> = r.iter().map(|p| p + w).collect();
                    dual.solve_cold(x, &r, &lo, &hi).expect("feasible tick");
                    (*x, r, lo, hi)
                })
                .collect();
            g.bench_function(
                format!("dual receding 56 ticks warm, N = {n}, box ±{w}"),
                |b| {
                    b.iter(|| {
                        dual.clear_warm_start();
                        for (x, r, lo, hi) in &ticks {
                            black_box(dual.solve(x, r, lo, hi).is_ok());
                            dual.shift_warm_start(1);
                        }
                    })
                },
            );
            g.bench_function(
                format!("dual receding 56 ticks cold, N = {n}, box ±{w}"),
                |b| {
                    b.iter(|| {
                        for (x, r, lo, hi) in &ticks {
                            black_box(dual.solve_cold(x, r, lo, hi).is_ok());
                        }
                    })
                },
            );
        }
    }
    // Stress: nearly every constraint active (N = 64, boxes ±5 mm / ±1 mm, larger jerk bounds: 43 / 59 of the 64
    // possible active constraints), the cost of a cold solve grows with the active set.
    for (w, jerk_max) in [(0.005, 1000.0), (0.001, 5000.0)] {
        let lo: Vec<f64> = p_ref.iter().map(|p| p - w).collect();
        let hi: Vec<f64> = p_ref.iter().map(|p| p + w).collect();
        let mut dual = ConstrainedMpc::new(s, MpcBounds { jerk_max }).expect("settings");
        let info = dual
            .solve_cold(&x0, &p_ref, &lo, &hi)
            .expect("bench QP must be solvable");
        g.bench_function(
            format!(
                "dual active set cold, stress N = 64, box ±{w}, j_max {jerk_max} ({} active)",
                info.active
            ),
            |b| b.iter(|| black_box(dual.solve_cold(black_box(&x0), &p_ref, &lo, &hi).is_ok())),
        );
        g.bench_function(
            format!("dual active set first solve (crash start), stress N = 64, box ±{w}, j_max {jerk_max}"),
            |b| {
                b.iter(|| {
                    dual.clear_warm_start();
                    black_box(dual.solve(black_box(&x0), &p_ref, &lo, &hi).is_ok())
                })
            },
        );
        g.bench_function(
            format!(
                "dual active set warm (same problem), stress N = 64, box ±{w}, j_max {jerk_max}"
            ),
            |b| b.iter(|| black_box(dual.solve(black_box(&x0), &p_ref, &lo, &hi).is_ok())),
        );
    }
    g.finish();
}

criterion_group!(benches, depot, astar_2000, mpc);
criterion_main!(benches);
