//! The direct route's substitution of the first contact's force (module `direct`) on synthetic systems:
//! whatever the path (the first three forces substituted by the base's linear rows, or every force column
//! eliminated), the solution must meet the equations it solves, which are checked here from the inputs
//! alone: `A q̈ + h = Sᵀ τ + J_cᵀ f`, `J_c q̈ = −J̇_c v`, `J q̈ = u − J̇ v`.
//!
//! Tolerance: the elimination is backward stable with pivoting, so on these well-conditioned systems
//! (`A = M Mᵀ + nv I`, entries O(1), size ≤ 12) the residuals are a few tens of ε ≈ 2.2e-16 of the
//! equations' scale; 1e-11 leaves three orders of magnitude.

// Only the generator of the shared helpers is needed here.
#[allow(dead_code)]
mod common;

use common::Rng;
use nalgebra::{DMatrix, DVector, UnitQuaternion};
use wbos_low::direct::DirectSolve;
use wbos_low::projection::ProjectionInput;

const TOL: f64 = 1e-11;

/// A random system: nv = 9 (a floating base and three joints), `actuated`, `k` contact rows whose
/// base-translation block is a rotation (a point's world velocity) and `m = 3` tasks.
struct System {
    a: DMatrix<f64>,
    h: DVector<f64>,
    jc: DMatrix<f64>,
    jcd: DVector<f64>,
    jt: DMatrix<f64>,
    jtd: DVector<f64>,
    u: DVector<f64>,
}

const NV: usize = 9;

fn system(r: &mut Rng, k: usize) -> System {
    let m = DMatrix::from_fn(NV, NV, |_, _| r.sym(1.0));
    let a = &m * m.transpose() + DMatrix::identity(NV, NV) * NV as f64;
    let rot = UnitQuaternion::from_euler_angles(r.sym(3.0), r.sym(1.5), r.sym(3.0));
    let rm = rot.to_rotation_matrix();
    let mut jc = DMatrix::from_fn(k, NV, |_, _| r.sym(1.0));
    for p in 0..k.min(3) {
        for c in 0..3 {
            jc[(p, c)] = if k >= 3 { rm[(p, c)] } else { jc[(p, c)] };
        }
    }
    System {
        a,
        h: DVector::from_fn(NV, |_, _| r.sym(10.0)),
        jc,
        jcd: DVector::from_fn(k, |_, _| r.sym(1.0)),
        jt: DMatrix::from_fn(3, NV, |_, _| r.sym(1.0)),
        jtd: DVector::from_fn(3, |_, _| r.sym(1.0)),
        u: DVector::from_fn(3, |_, _| r.sym(2.0)),
    }
}

fn input<'a>(s: &'a System, g: &'a DVector<f64>) -> ProjectionInput<'a> {
    ProjectionInput {
        mass_matrix: &s.a,
        bias: &s.h,
        gravity: g,
        jc: &s.jc,
        jc_dot_v: &s.jcd,
        k: s.jc.nrows(),
        jt: &s.jt,
        jt_dot_v: &s.jtd,
        u: &s.u,
        m: 3,
    }
}

/// Solves and returns the largest residual of the three equations, relative to their scale; `None` when
/// the route declines.
fn residual(s: &System, actuated: &[usize]) -> Option<f64> {
    let k = s.jc.nrows();
    let g = DVector::zeros(NV);
    let inp = input(s, &g);
    let mut solver = DirectSolve::new(NV, actuated, 6);
    let (mut tau, mut qdd, mut f) = (vec![0.0; actuated.len()], vec![0.0; NV], vec![0.0; k]);
    solver.solve(&inp, NV, actuated, 1e-4, &mut tau, &mut qdd, &mut f)?;
    let (qdd, f) = (DVector::from_vec(qdd), DVector::from_vec(f));
    let mut st = DVector::zeros(NV);
    for (t, &d) in tau.iter().zip(actuated) {
        st[d] = *t;
    }
    let jcf = s.jc.transpose() * &f;
    let aq = &s.a * &qdd;
    let scale = aq
        .amax()
        .max(s.h.amax())
        .max(st.amax())
        .max(jcf.amax())
        .max(1.0);
    let dynamics = (aq + &s.h - st - jcf).amax() / scale;
    let contact = (&s.jc * &qdd + &s.jcd).amax() / scale;
    let tasks = (&s.jt * &qdd - (&s.u - &s.jtd)).amax() / scale;
    Some(dynamics.max(contact).max(tasks))
}

#[test]
fn both_paths_meet_the_equations() {
    let mut r = Rng(0xD1_2EC7);
    let mut worst = [0.0f64; 2];
    for _ in 0..200 {
        // The base's linear rows unactuated and a point contact: the substitution path.
        let s = system(&mut r, 3);
        let e = residual(&s, &[6, 7, 8]).expect("a well-conditioned system solves");
        worst[0] = worst[0].max(e);
        // Two contact rows (no point's three): every force column eliminated.
        let s = system(&mut r, 2);
        let e = residual(&s, &[6, 7, 8]).expect("a well-conditioned system solves");
        worst[1] = worst[1].max(e);
    }
    println!(
        "worst residual: substituted {:e}, eliminated {:e}",
        worst[0], worst[1]
    );
    assert!(worst[0] < TOL && worst[1] < TOL, "residuals {worst:?}");
}

/// A first contact whose base-translation block is singular (not a point's velocity) declines; the same
/// system with the rotation back solves (the control).
#[test]
fn a_singular_first_contact_block_declines() {
    let mut r = Rng(99);
    let mut s = system(&mut r, 3);
    assert!(residual(&s, &[6, 7, 8]).is_some_and(|e| e < TOL));
    for c in 0..3 {
        s.jc[(2, c)] = s.jc[(0, c)] + s.jc[(1, c)];
    }
    assert_eq!(residual(&s, &[6, 7, 8]), None);
}
