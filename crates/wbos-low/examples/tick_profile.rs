//! Runs WBOS ticks in a loop at the bench state, for a profiler (callgrind, perf):
//! `tick_profile single|double|terms N`; `tick_profile dump N` prints the outputs of N perturbed states in
//! each stance (for a before/after comparison of an optimisation); `tick_profile min-single|min-double|min-terms
//! N` prints the smallest mean wall time per tick [µs] over 2000 batches of N ticks, which stays close to the
//! unloaded figure on a shared machine (a batch that no other process interrupted).

use biped_core::Support;
use std::hint::black_box;
use std::path::Path;

use nalgebra::{DVector, Vector3};
use wbos_low::tasks::{PointTarget, ScalarTarget, TaskTargets};
use wbos_low::{DynamicsData, RobotModel, WbosController, WbosSettings};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("single");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let model = RobotModel::from_urdf_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf"),
    )
    .expect("loads");
    let mut q = model.neutral_q();
    q[2] = 0.78;
    for (i, x) in [0.05, -0.35, 0.7, -0.35, -0.05, -0.3, 0.65, -0.35]
        .iter()
        .enumerate()
    {
        q[7 + i] = *x;
    }
    let v = DVector::from_fn(model.nv(), |i, _| 0.1 * (i as f64 - 7.0));
    let mut ctl = WbosController::new(&model, WbosSettings::default()).unwrap();
    let targets = TaskTargets {
        com_height: ScalarTarget::hold(0.8),
        swing_foot: PointTarget {
            pos: Vector3::new(0.1, -0.1, 0.05),
            ..PointTarget::default()
        },
        ..TaskTargets::default()
    };
    if which == "dump" {
        dump(&mut ctl, &q, &v, &targets, n);
        return;
    }
    let mut d = DynamicsData::new(&model);
    if let Some(mode) = which.strip_prefix("min-") {
        let mut best = f64::INFINITY;
        let mut acc = 0.0;
        for _ in 0..2000 {
            let t0 = std::time::Instant::now();
            for _ in 0..n {
                acc += tick(mode, &mut ctl, &model, &mut d, &q, &v, &targets);
            }
            best = best.min(t0.elapsed().as_secs_f64() / n as f64);
        }
        println!("{mode} {:.3} us/tick ({acc:.1})", best * 1e6);
        return;
    }
    let mut acc = 0.0;
    for _ in 0..n {
        acc += match which {
            "double" => {
                ctl.compute(black_box(&q), &v, Support::Double, &targets)
                    .tau[0]
            }
            "terms" => {
                wbos_low::compute_all_terms(&model, &mut d, black_box(&q), &v).unwrap();
                d.mass_matrix()[(0, 0)]
            }
            _ => ctl.compute(black_box(&q), &v, Support::Left, &targets).tau[0],
        };
    }
    println!("{acc}");
}

/// One tick of `mode` (single, double, terms); returns an output to keep it from being optimised away.
fn tick(
    mode: &str,
    ctl: &mut WbosController,
    model: &RobotModel,
    d: &mut DynamicsData,
    q: &DVector<f64>,
    v: &DVector<f64>,
    targets: &TaskTargets,
) -> f64 {
    match mode {
        "double" => ctl.compute(black_box(q), v, Support::Double, targets).tau[0],
        "terms" => {
            wbos_low::compute_all_terms(model, d, black_box(q), v).unwrap();
            d.mass_matrix()[(0, 0)]
        }
        _ => ctl.compute(black_box(q), v, Support::Left, targets).tau[0],
    }
}

/// Prints τ, q̈ and the contact force of `n` states near (q, v) in each stance, one line per state.
fn dump(ctl: &mut WbosController, q: &DVector<f64>, v: &DVector<f64>, t: &TaskTargets, n: usize) {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for i in 0..n {
        let mut q = q.clone();
        let mut v = v.clone();
        for j in 7..q.len() {
            q[j] += 0.4 * rnd();
        }
        for j in 0..v.len() {
            v[j] += 2.0 * rnd();
        }
        for stance in [Support::Left, Support::Right, Support::Double] {
            let out = ctl.compute(&q, &v, stance, t);
            let vals: Vec<String> = out
                .tau
                .iter()
                .chain(out.qdd.iter())
                .chain(out.contact_force.iter())
                .map(|x| format!("{x:.17e}"))
                .collect();
            println!("{i} {stance:?} {:?} {}", out.status.solve, vals.join(" "));
        }
    }
}
