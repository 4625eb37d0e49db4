//! Speed of the high level: `cargo bench -p planner-high -- --warm-up-time 1 --measurement-time 3`.
//! Targets (issue): depot inflation + A* + footholds + CoM ≤ 50 ms; A* on 2000 × 2000 reported;
//! closed-form MPC step ≤ 1 µs; constrained MPC solve ≤ 200 µs.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use planner_high::astar::astar;
use planner_high::{
    ConstrainedMpc, FootstepPlanner, LipmMpc, MpcBounds, MpcSettings, MpcStatus, OccupancyGrid,
    PlanStart, Planner, PlannerSettings, Side,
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
    let p_ref: Vec<f64> = (0..s.horizon)
        .map(|i| if (i / 14) % 2 == 0 { 0.1 } else { -0.1 })
        .collect();
    c.bench_function("MPC closed form (Eq. 4), one step", |b| {
        b.iter(|| black_box(cf.step(black_box(&[0.01, 0.2, 0.0]), black_box(&p_ref))))
    });
    // A feasible case (jerk bound 200 m/s³): with 20 m/s³ the boxes cannot be followed and the solver reports
    // infeasibility (status Failed), which is not the case to time.
    let mut qp = ConstrainedMpc::new(s, MpcBounds { jerk_max: 200.0 }).expect("settings");
    let lo: Vec<f64> = p_ref.iter().map(|p| p - 0.03).collect();
    let hi: Vec<f64> = p_ref.iter().map(|p| p + 0.03).collect();
    let status = qp.solve(&[0.01, 0.2, 0.0], &p_ref, &lo, &hi);
    assert_eq!(status, MpcStatus::Solved, "bench QP must be solvable");
    c.bench_function("MPC constrained (clarabel), one solve", |b| {
        b.iter(|| black_box(qp.solve(black_box(&[0.01, 0.2, 0.0]), &p_ref, &lo, &hi)))
    });
    // The same problem on a 16-sample (0.4 s) horizon, for the size dependence of the solve.
    let s16 = MpcSettings { horizon: 16, ..s };
    let mut qp16 = ConstrainedMpc::new(s16, MpcBounds { jerk_max: 200.0 }).expect("settings");
    let (r16, lo16, hi16) = (&p_ref[..16], &lo[..16], &hi[..16]);
    c.bench_function("MPC constrained (clarabel), N = 16, one solve", |b| {
        b.iter(|| black_box(qp16.solve(black_box(&[0.01, 0.2, 0.0]), r16, lo16, hi16)))
    });
}

criterion_group!(benches, depot, astar_2000, mpc);
criterion_main!(benches);
