//! Speed of the dynamics (issue 2 target: CRBA + RNEA + both foot Jacobians + CoM Jacobian ≤ 3 µs), of one
//! WBOS tick (issue 6 target ≤ 10 µs), and of 14 × 14 Cholesky: ours vs faer vs nalgebra.

use biped_core::Support;
use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector, Vector3};
use wbos_low::tasks::{PointTarget, ScalarTarget, TaskTargets};
use wbos_low::{DynamicsData, RobotModel, WbosController, WbosSettings};

fn setup() -> (RobotModel, DVector<f64>, DVector<f64>) {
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
    (model, q, v)
}

fn dynamics(c: &mut Criterion) {
    let (model, q, v) = setup();
    let mut d = DynamicsData::new(&model);
    let a = DVector::from_fn(model.nv(), |i, _| 0.3 * i as f64);
    let lf = model.link_id("left_foot").unwrap();
    let rf = model.link_id("right_foot").unwrap();
    let mut jl = DMatrix::zeros(6, model.nv());
    let mut jr = DMatrix::zeros(6, model.nv());
    let p = Vector3::zeros();
    c.bench_function("crba", |b| {
        b.iter(|| black_box(wbos_low::crba(&model, &mut d, black_box(&q)).unwrap()[(0, 0)]))
    });
    c.bench_function("rnea", |b| {
        b.iter(|| black_box(wbos_low::rnea(&model, &mut d, &q, &v, black_box(&a)).unwrap()[0]))
    });
    c.bench_function("foot_jacobians_x2", |b| {
        b.iter(|| {
            wbos_low::point_jacobian(&model, &d, lf, &p, &mut jl).unwrap();
            wbos_low::point_jacobian(&model, &d, rf, &p, &mut jr).unwrap();
            black_box(jl[(0, 0)] + jr[(0, 0)])
        })
    });
    c.bench_function("com_jacobian", |b| {
        b.iter(|| black_box(wbos_low::com_jacobian(&model, &mut d, &q, &v).unwrap().1))
    });
    // The issue-2 budget: CRBA + RNEA + two foot Jacobians (+ J̇v) + CoM Jacobian, from scratch at (q, v).
    c.bench_function("crba+rnea+2 foot J+com J (issue 2 target 3 us)", |b| {
        b.iter(|| {
            wbos_low::crba(&model, &mut d, black_box(&q)).unwrap();
            wbos_low::rnea(&model, &mut d, &q, &v, &a).unwrap();
            let (_, jdv) = wbos_low::com_jacobian(&model, &mut d, &q, &v).unwrap();
            wbos_low::point_jacobian(&model, &d, lf, &p, &mut jl).unwrap();
            wbos_low::point_jacobian(&model, &d, rf, &p, &mut jr).unwrap();
            black_box(jdv.x + jl[(0, 0)] + jr[(0, 0)])
        })
    });
    c.bench_function("compute_all_terms+2 foot J", |b| {
        b.iter(|| {
            wbos_low::compute_all_terms(&model, &mut d, black_box(&q), &v).unwrap();
            wbos_low::point_jacobian(&model, &d, lf, &p, &mut jl).unwrap();
            wbos_low::point_jacobian(&model, &d, rf, &p, &mut jr).unwrap();
            black_box(jl[(0, 0)] + jr[(0, 0)])
        })
    });
}

fn cholesky(c: &mut Criterion) {
    let (model, q, _) = setup();
    let mut d = DynamicsData::new(&model);
    let a = wbos_low::crba(&model, &mut d, &q).unwrap().clone();
    let n = a.nrows();
    let mut work = a.clone();
    c.bench_function("cholesky14 ours (in place)", |b| {
        b.iter(|| {
            work.copy_from(black_box(&a));
            black_box(wbos_low::linalg::cholesky_in_place(&mut work, n))
        })
    });
    c.bench_function("cholesky14 nalgebra (Cholesky::new, allocates)", |b| {
        b.iter(|| {
            black_box(nalgebra::Cholesky::new(black_box(&a).clone()).map(|c| c.l_dirty()[(0, 0)]))
        })
    });
    let fa = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let mut fwork = fa.clone();
    let par = faer::Par::Seq;
    let scratch_req = faer::linalg::cholesky::llt::factor::cholesky_in_place_scratch::<f64>(
        n,
        par,
        Default::default(),
    );
    let mut buf = faer::dyn_stack::MemBuffer::new(scratch_req);
    c.bench_function("cholesky14 faer (llt in place)", |b| {
        b.iter(|| {
            fwork.copy_from(black_box(&fa));
            let stack = faer::dyn_stack::MemStack::new(&mut buf);
            black_box(
                faer::linalg::cholesky::llt::factor::cholesky_in_place(
                    fwork.as_mut(),
                    Default::default(),
                    par,
                    stack,
                    Default::default(),
                )
                .is_ok(),
            )
        })
    });
}

fn controller(c: &mut Criterion) {
    let (model, q, v) = setup();
    let mut ctl = WbosController::new(&model, WbosSettings::default()).unwrap();
    let targets = TaskTargets {
        com_height: ScalarTarget::hold(0.8),
        swing_foot: PointTarget {
            pos: Vector3::new(0.1, -0.1, 0.05),
            ..PointTarget::default()
        },
        ..TaskTargets::default()
    };
    c.bench_function("wbos tick single support (issue 6 target 10 us)", |b| {
        b.iter(|| black_box(ctl.compute(black_box(&q), &v, Support::Left, &targets).tau[0]))
    });
    c.bench_function("wbos tick double support", |b| {
        b.iter(|| {
            black_box(
                ctl.compute(black_box(&q), &v, Support::Double, &targets)
                    .tau[0],
            )
        })
    });
}

criterion_group!(benches, dynamics, cholesky, controller);
criterion_main!(benches);
