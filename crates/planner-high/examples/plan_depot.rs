//! Plans a walk across the depot map and prints a summary: run with
//! `cargo run -p planner-high --example plan_depot [-- X0,Y0 X1,Y1 [MAP.yaml]]` (default: maps/depot.yaml).

use biped_core::Side;
use std::path::PathBuf;
use std::time::Instant;

use planner_high::{FootstepPlanner, OccupancyGrid, PlanStart, Planner, PlannerSettings};

fn parse(arg: Option<String>, default: [f64; 2]) -> [f64; 2] {
    arg.and_then(|a| {
        let v: Vec<f64> = a.split(',').filter_map(|s| s.trim().parse().ok()).collect();
        (v.len() == 2).then(|| [v[0], v[1]])
    })
    .unwrap_or(default)
}

fn main() {
    let maps = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../maps");
    let mut args = std::env::args().skip(1);
    let start = parse(args.next(), [2.0, 7.5]);
    let goal = parse(args.next(), [27.0, 2.5]);
    let map_file = args
        .next()
        .map_or_else(|| maps.join("depot.yaml"), PathBuf::from);
    let map = match OccupancyGrid::load_yaml(&map_file) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let t0 = Instant::now();
    let planner =
        Planner::new(&map, PlannerSettings::default()).expect("default settings are valid");
    let t1 = Instant::now();
    match planner.plan(
        &PlanStart::Standstill {
            p_world: start,
            first_stance: Side::Left,
        },
        goal,
    ) {
        Ok(plan) => {
            let t2 = Instant::now();
            println!(
                "{} {start:?} -> {goal:?}: path {:.2} m, {} vertices, {} arcs, {} footholds, {} turn windows ({} solved), {:.1} s of walking",
                map_file.display(),
                plan.path_length,
                plan.path.len(),
                plan.arcs().count(),
                plan.num_footholds(),
                plan.turn_windows.len(),
                plan.turn_windows.iter().filter(|w| w.solved).count(),
                plan.duration()
            );
            println!(
                "setup (inflation, MPC gains) {:.1} ms, plan {:.1} ms",
                (t1 - t0).as_secs_f64() * 1e3,
                (t2 - t1).as_secs_f64() * 1e3
            );
            if let Some(c) = plan.com.last() {
                println!(
                    "final CoM ({:.3}, {:.3}), speed {:.2e} m/s",
                    c.x,
                    c.y,
                    c.vx.hypot(c.vy)
                );
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
