//! The LIPM jerk MPC (Eq. 1–4): prediction matrices against iterating Eq. (1), steady state, closed form
//! against the QP (both solvers), the constraints of the constrained variant, and the family's one result
//! (`JerkMpc::solve`: the same info and the same errors from every solver). The dual active-set solver
//! against clarabel on random constrained problems is in `mpc_constrained.rs`.

use biped_core::{OutOfRange, Range};
use planner_high::mpc::{lipm_cop, lipm_step, prediction_matrices};
use planner_high::{
    AxisState, ClarabelMpc, ConstrainedMpc, JerkMpc, LipmMpc, MpcBounds, MpcError, MpcSettings,
    MpcSolveInfo, MpcStatus, QpForm, SettingsError,
};
use proptest::prelude::*;

fn settings() -> MpcSettings {
    MpcSettings::default()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// Eq. (2) equals N iterations of Eq. (1): two independent routes to the predicted CoPs.
    #[test]
    fn eq2_prediction_equals_iterated_eq1(
        x0 in prop::array::uniform3(-1.0f64..1.0),
        u in prop::collection::vec(-50.0f64..50.0, 64),
    ) {
        let s = settings();
        let (px, pu) = prediction_matrices(&s);
        let xv = nalgebra::DVector::from_column_slice(&x0);
        let uv = nalgebra::DVector::from_column_slice(&u);
        let pred = &px * xv + &pu * uv;
        let mut x = x0;
        for i in 0..s.horizon {
            x = lipm_step(&x, u[i], s.period);
            let p = lipm_cop(&x, s.com_height, s.gravity);
            // Sums of ~64 terms of size ≤ 50·T³ + 1: 1e-10 is far above round-off and far below any index error.
            prop_assert!((pred[i] - p).abs() < 1e-10, "sample {}: Eq. 2 {} vs Eq. 1 {}", i + 1, pred[i], p);
        }
    }

    /// The closed form of Eq. (4) equals the unconstrained QP of Eq. (3), solved by clarabel (both
    /// formulations) and by the dual active-set solver (which then adds no constraint).
    #[test]
    fn eq4_closed_form_equals_qp_without_active_constraints(
        x0 in prop::array::uniform3(-0.3f64..0.3),
        p0 in -0.2f64..0.2, p1 in -0.2f64..0.2, switch in 5usize..40,
    ) {
        let s = settings();
        let mut cf = LipmMpc::new(s).unwrap();
        let bounds = MpcBounds { jerk_max: 1e4 };
        let p_ref: Vec<f64> = (0..s.horizon).map(|i| if i < switch { p0 } else { p1 }).collect();
        let wide = vec![100.0; s.horizon];
        let lo: Vec<f64> = wide.iter().map(|w| -w).collect();
        let u_cf = cf.jerk(&x0, &p_ref);
        // The family's solve of the closed form: Eq. (4)'s jerk bit for bit, and the whole sequence.
        let info_cf = cf.solve(&x0, &p_ref, &lo, &wide).unwrap();
        prop_assert_eq!(info_cf.jerk.to_bits(), u_cf.to_bits());
        prop_assert_eq!(cf.jerks()[0].to_bits(), u_cf.to_bits());
        prop_assert_eq!((info_cf.status, info_cf.iterations, info_cf.active), (MpcStatus::Solved, 0, 0));
        let u_cf_all = cf.jerks().to_vec();
        let scale = u_cf_all.iter().map(|u| u.abs()).fold(1.0, f64::max);
        for form in [QpForm::Sparse, QpForm::Condensed] {
            let mut qp = ClarabelMpc::new(s, bounds, form).unwrap();
            let info = qp.solve(&x0, &p_ref, &lo, &wide);
            prop_assert!(matches!(info, Ok(MpcSolveInfo { status: MpcStatus::Solved, active: 0, .. })),
                "{:?}: {:?}", form, info);
            let u_qp = qp.jerk();
            prop_assert_eq!(info.unwrap().jerk, u_qp);
            // Interior-point tolerances 1e-8 on a well-scaled problem: 1e-6 (relative to the jerk) holds
            // with margin.
            prop_assert!((u_cf - u_qp).abs() <= 1e-6 * u_cf.abs().max(1.0),
                "{:?}: closed form {} vs QP {}", form, u_cf, u_qp);
            // The whole sequence, relative to its largest jerk.
            for (i, (a, b)) in u_cf_all.iter().zip(qp.jerks()).enumerate() {
                prop_assert!((a - b).abs() <= 1e-6 * scale, "{:?}: u[{}] closed form {} vs QP {}", form, i, a, b);
            }
        }
        let mut dual = ConstrainedMpc::new(s, bounds).unwrap();
        let info = dual.solve(&x0, &p_ref, &lo, &wide).unwrap();
        prop_assert_eq!(info.active, 0);
        prop_assert_eq!(info.jerk, dual.jerk());
        // No active constraint: the dual solver returns U⁰ = Q H⁻¹P_uᵀe from an explicit H⁻¹ (condition
        // number ~1e7 here), against the closed form's Cholesky solve: 1e-6 relative as for clarabel.
        prop_assert!((u_cf - dual.jerk()).abs() <= 1e-6 * u_cf.abs().max(1.0),
            "closed form {} vs dual active set {}", u_cf, dual.jerk());
        for (i, (a, b)) in u_cf_all.iter().zip(dual.jerks()).enumerate() {
            prop_assert!((a - b).abs() <= 1e-6 * scale, "u[{}] closed form {} vs dual {}", i, a, b);
        }
        // The predicted CoPs of the closed form are Eq. (2) applied to its jerks.
        let (px, pu) = prediction_matrices(&s);
        let pred = &px * nalgebra::DVector::from_column_slice(&x0)
            + &pu * nalgebra::DVector::from_column_slice(&u_cf_all);
        for i in 0..s.horizon {
            prop_assert!((pred[i] - cf.predicted_cops()[i]).abs() < 1e-10,
                "sample {}: Eq. 2 {} vs reported {}", i + 1, pred[i], cf.predicted_cops()[i]);
        }
    }
}

#[test]
fn eq4_steady_state_under_constant_cop_reference() {
    let s = settings();
    let mpc = LipmMpc::new(s).unwrap();
    // At rest on the reference: zero jerk (Σ K_i = (K P_x)_0 because P_x's first column is all ones).
    let p = 0.37;
    let u = mpc.jerk(&[p, 0.0, 0.0], &vec![p; s.horizon]);
    assert!(u.abs() < 1e-9, "jerk at rest on the reference: {u}");
    // From rest elsewhere, the CoM converges to the reference and stops.
    let mut x = [0.0, 0.0, 0.0];
    for _ in 0..400 {
        x = mpc.step(&x, &vec![p; s.horizon]).0;
    }
    assert!(
        (x[0] - p).abs() < 1e-4 && x[1].abs() < 1e-4 && x[2].abs() < 1e-3,
        "after 10 s: state {x:?}, expected [{p}, 0, 0]"
    );
    let cop = lipm_cop(&x, s.com_height, s.gravity);
    assert!((cop - p).abs() < 1e-4, "CoP {cop} vs reference {p}");
}

#[test]
fn eq4_tracks_a_step_of_the_reference_with_preview() {
    let s = settings();
    let mpc = LipmMpc::new(s).unwrap();
    // The reference jumps by 0.1 m at sample 20: the CoM starts moving before the jump (preview).
    let mut x = [0.0, 0.0, 0.0];
    let mut moved_before = 0.0;
    for k in 0..20 {
        let r: Vec<f64> = (0..s.horizon)
            .map(|i| if k + 1 + i >= 20 { 0.1 } else { 0.0 })
            .collect();
        x = mpc.step(&x, &r).0;
        moved_before = x[0];
    }
    assert!(
        moved_before > 0.005 && moved_before < 0.1,
        "CoM at the jump: {moved_before} (in (0.005, 0.1))"
    );
}

/// Checks the CoP box and the jerk bound hold and are both active; `cops`, `jerks` from the solver.
fn check_active_box_and_jerk(what: &str, cops: &[f64], jerks: &[f64], jerk_max: f64) {
    let max_cop = cops.iter().copied().fold(f64::MIN, f64::max);
    let min_cop = cops.iter().copied().fold(f64::MAX, f64::min);
    // Solver feasibility tolerance 1e-8 on scaled data (clarabel), 1e-9 m (active set): 1e-6 m is safe.
    assert!(
        max_cop <= 0.05 + 1e-6 && min_cop >= -0.05 - 1e-6,
        "{what}: CoPs in [{min_cop}, {max_cop}], box [−0.05, 0.05]"
    );
    assert!(
        max_cop > 0.05 - 1e-4,
        "{what}: the upper CoP bound must be active: max {max_cop}"
    );
    let jmax = jerks.iter().map(|u| u.abs()).fold(0.0, f64::max);
    assert!(
        jmax <= jerk_max + 1e-6,
        "{what}: largest jerk {jmax} > bound {jerk_max}"
    );
    assert!(
        jmax > jerk_max - 1e-3,
        "{what}: the jerk bound must be active: {jmax}"
    );
}

#[test]
fn constrained_mpc_satisfies_active_constraints() {
    let s = settings();
    let jerk_max = 5.0;
    let bounds = MpcBounds { jerk_max };
    // The reference asks for a CoP at 0.3 m, the box allows only [−0.05, 0.05] around the foothold at 0:
    // the CoP constraint and the jerk bound must both become active and hold.
    let p_ref = vec![0.3; s.horizon];
    let lo = vec![-0.05; s.horizon];
    let hi = vec![0.05; s.horizon];
    let x0 = [0.0; 3];
    let mut dual = ConstrainedMpc::new(s, bounds).unwrap();
    let info = dual.solve(&x0, &p_ref, &lo, &hi).expect("feasible");
    check_active_box_and_jerk(
        "dual active set",
        dual.predicted_cops(),
        dual.jerks(),
        jerk_max,
    );
    assert!(info.active > 0, "active constraints: {}", info.active);
    for form in [QpForm::Sparse, QpForm::Condensed] {
        let mut qp = ClarabelMpc::new(s, bounds, form).unwrap();
        let info_qp = qp.solve(&x0, &p_ref, &lo, &hi).expect("feasible");
        assert!(
            matches!(info_qp.status, MpcStatus::Solved | MpcStatus::AlmostSolved),
            "{form:?}: {info_qp:?}"
        );
        check_active_box_and_jerk(
            &format!("clarabel {form:?}"),
            qp.predicted_cops(),
            qp.jerks(),
            jerk_max,
        );
        // The same active set, found from complementarity instead of by the active-set iterations.
        assert_eq!(
            info_qp.active, info.active,
            "{form:?}: clarabel {info_qp:?} vs dual {info:?}"
        );
    }
    // The closed form ignores the box: it would leave it.
    let mut cf = LipmMpc::new(s).unwrap();
    let u_cf = cf.jerk(&[0.0; 3], &p_ref);
    assert!(
        u_cf > jerk_max,
        "unconstrained jerk {u_cf} must exceed the bound, else the test proves nothing"
    );
    let info_cf = cf.solve(&x0, &p_ref, &lo, &hi).expect("valid inputs");
    assert_eq!(info_cf.active, 0, "the closed form has no constraints");
    let max_cop = cf.predicted_cops().iter().copied().fold(f64::MIN, f64::max);
    assert!(
        max_cop > 0.05 + 0.01,
        "closed-form CoPs reach {max_cop}, the box ends at 0.05"
    );
}

/// A receding-horizon loop written once against `JerkMpc`: `solve`, apply `info.jerk` through Eq. (1).
fn closed_loop(
    mpc: &mut dyn JerkMpc,
    x0: AxisState,
    ticks: usize,
    box_half_width: f64,
) -> Vec<AxisState> {
    let s = *mpc.settings();
    let n = s.horizon;
    let foothold = |k: usize| {
        if (k / 14).is_multiple_of(2) {
            0.1
        } else {
            -0.1
        }
    };
    let mut x = x0;
    (0..ticks)
        .map(|k| {
            let r: Vec<f64> = (0..n).map(|i| foothold(k + 1 + i)).collect();
            let lo: Vec<f64> = r.iter().map(|p| p - box_half_width).collect();
            let hi: Vec<f64> = r.iter().map(|p| p + box_half_width).collect();
            let info = mpc.solve(&x, &r, &lo, &hi).expect("feasible tick");
            assert_eq!(
                info.jerk,
                mpc.jerks()[0],
                "tick {k}: info.jerk is the first jerk"
            );
            x = lipm_step(&x, info.jerk, s.period);
            x
        })
        .collect()
}

/// Swapping the closed form for a constrained solver changes only the line that builds it: with boxes that
/// never bite, the three solvers give the same closed loop, and the closed form's loop through `solve` is the
/// loop of its cheap `step` (the CoM reference's) bit for bit.
#[test]
fn the_family_is_interchangeable_through_jerk_mpc() {
    let s = settings();
    let bounds = MpcBounds { jerk_max: 1e4 };
    let x0 = [0.01, 0.2, 0.0];
    let ticks = 56;
    let by_step = {
        let cf = LipmMpc::new(s).unwrap();
        let foothold = |k: usize| {
            if (k / 14).is_multiple_of(2) {
                0.1
            } else {
                -0.1
            }
        };
        let mut x = x0;
        (0..ticks)
            .map(|k| {
                let r: Vec<f64> = (0..s.horizon).map(|i| foothold(k + 1 + i)).collect();
                x = cf.step(&x, &r).0;
                x
            })
            .collect::<Vec<_>>()
    };
    let closed = closed_loop(&mut LipmMpc::new(s).unwrap(), x0, ticks, 10.0);
    assert_eq!(
        closed, by_step,
        "solve and step give the same closed loop, bit for bit"
    );
    let solvers: [(&str, Box<dyn JerkMpc>); 2] = [
        ("dual", Box::new(ConstrainedMpc::new(s, bounds).unwrap())),
        (
            "clarabel",
            Box::new(ClarabelMpc::new(s, bounds, QpForm::Condensed).unwrap()),
        ),
    ];
    for (name, mut mpc) in solvers {
        let other = closed_loop(mpc.as_mut(), x0, ticks, 10.0);
        for (k, (a, b)) in closed.iter().zip(&other).enumerate() {
            // 1e-6 relative per jerk (see above), integrated over ≤ 56 ticks of 25 ms: far below 1e-6 m.
            assert!(
                (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-5,
                "{name}, tick {k}: closed form {a:?} vs {b:?}"
            );
        }
    }
    // The same loop with boxes that bite (±0.02 m): the constrained solver keeps every predicted CoP of the
    // last tick inside its box.
    let mut dual = ConstrainedMpc::new(s, MpcBounds { jerk_max: 200.0 }).unwrap();
    closed_loop(&mut dual, x0, ticks, 0.02);
    let last = ticks - 1;
    for (i, c) in dual.predicted_cops().iter().enumerate() {
        let r = if ((last + 1 + i) / 14).is_multiple_of(2) {
            0.1
        } else {
            -0.1
        };
        assert!(
            (c - r).abs() <= 0.02 + 1e-6,
            "sample {i}: CoP {c}, box {r} ± 0.02"
        );
    }
}

/// The inputs of one solve: `x0`, `p_ref`, `lo`, `hi`.
type SolveInputs<'a> = (&'a AxisState, &'a [f64], &'a [f64], &'a [f64]);

#[test]
fn constrained_mpc_reports_bad_inputs_and_keeps_last_jerk() {
    let s = settings();
    let n = s.horizon;
    let bounds = MpcBounds { jerk_max: 100.0 };
    let mut qp = ClarabelMpc::new(s, bounds, QpForm::Sparse).unwrap();
    assert_eq!(
        qp.solve(&[0.0; 3], &[0.0; 3], &[0.0; 3], &[0.0; 3]),
        Err(MpcError::WrongLength {
            what: "p_ref",
            len: 3,
            expected: n
        })
    );
    assert_eq!(qp.jerk(), 0.0);
    assert!(ClarabelMpc::new(s, MpcBounds { jerk_max: f64::NAN }, QpForm::Sparse).is_err());
    let e = ConstrainedMpc::new(s, MpcBounds { jerk_max: -1.0 }).unwrap_err();
    assert!(
        matches!(
            e,
            SettingsError::OutOfRange(OutOfRange {
                name: "jerk_max",
                value: -1.0,
                ..
            })
        ),
        "{e}"
    );
    let e = ClarabelMpc::with_tolerance(s, bounds, QpForm::Sparse, 0.1).unwrap_err();
    assert!(e.to_string().contains("`tol` = 0.1"), "{e}");

    let mut dual = ConstrainedMpc::new(s, bounds).unwrap();
    let (r, lo, hi) = (vec![0.1; n], vec![-0.2; n], vec![0.2; n]);
    dual.solve_cold(&[0.0; 3], &r, &lo, &hi).expect("feasible");
    let u_before = dual.jerk();
    assert!(
        u_before > 0.0,
        "the reference at 0.1 m pulls forward: {u_before}"
    );
    let e = dual.solve(&[0.0; 3], &r[..3], &lo, &hi).unwrap_err();
    assert_eq!(
        e,
        MpcError::WrongLength {
            what: "p_ref",
            len: 3,
            expected: n
        }
    );
    let mut bad = hi.clone();
    bad[7] = f64::NAN;
    let e = dual.solve(&[0.0; 3], &r, &lo, &bad).unwrap_err();
    assert!(
        matches!(
            e,
            MpcError::NotFinite {
                what: "hi",
                index: 7,
                ..
            }
        ),
        "{e}"
    );
    let e = dual
        .solve(&[0.0, f64::INFINITY, 0.0], &r, &lo, &hi)
        .unwrap_err();
    assert!(
        matches!(
            e,
            MpcError::NotFinite {
                what: "x0",
                index: 1,
                ..
            }
        ),
        "{e}"
    );
    let mut empty = lo.clone();
    empty[3] = 0.5;
    let e = dual.solve(&[0.0; 3], &r, &empty, &hi).unwrap_err();
    assert!(matches!(e, MpcError::EmptyBox { sample: 3, .. }), "{e}");
    assert!(e.to_string().contains("sample 3"), "{e}");
    // Finite but absurd inputs (products overflow): an error, never a panic or a NaN answer.
    let huge = vec![1e300; n];
    let neg_huge: Vec<f64> = huge.iter().map(|v| -v).collect();
    for x0 in [[1e300, 0.0, 0.0], [0.0, -1e300, 1e300]] {
        let r = dual.solve(&x0, &huge, &neg_huge, &huge);
        if let Ok(info) = r {
            assert!(
                dual.jerks().iter().all(|u| u.is_finite()),
                "Ok({info:?}) with non-finite jerks"
            );
        }
    }
    // Every solver of the family reports the same error for the same bad input, and keeps its solution.
    let mut family: [(&str, Box<dyn JerkMpc>); 3] = [
        ("closed form", Box::new(LipmMpc::new(s).unwrap())),
        ("dual", Box::new(ConstrainedMpc::new(s, bounds).unwrap())),
        ("clarabel", Box::new(qp)),
    ];
    for (name, mpc) in &mut family {
        mpc.solve(&[0.0; 3], &r, &lo, &hi).expect("feasible");
        let before = mpc.jerks().to_vec();
        assert!(before[0] > 0.0, "{name}: {before:?}");
        let cases: [SolveInputs; 4] = [
            (&[0.0; 3], &r[..3], &lo, &hi),
            (&[0.0; 3], &r, &lo, &bad),
            (&[0.0, f64::INFINITY, 0.0], &r, &lo, &hi),
            (&[0.0; 3], &r, &empty, &hi),
        ];
        for (x0, p, l, h) in cases {
            let want = dual.solve(x0, p, l, h).unwrap_err();
            let got = mpc.solve(x0, p, l, h).unwrap_err();
            // Compared by their Debug text: a NaN value is not equal to itself.
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "{name}");
            assert_eq!(
                mpc.jerks(),
                &before[..],
                "{name}: {want} keeps the last solution"
            );
        }
        // Finite but absurd inputs: an error or finite jerks, never a panic or a NaN answer.
        let (huge, neg_huge) = (vec![1e300; n], vec![-1e300; n]);
        if let Ok(info) = mpc.solve(&[1e300, -1e300, 1e300], &huge, &neg_huge, &huge) {
            assert!(
                mpc.jerks()
                    .iter()
                    .chain(mpc.predicted_cops())
                    .all(|u| u.is_finite()),
                "{name}: Ok({info:?}) with non-finite results"
            );
        }
    }
    // A cold re-solve repeats the first (cold) solve operation for operation.
    dual.solve_cold(&[0.0; 3], &r, &lo, &hi).expect("feasible");
    assert_eq!(dual.jerk(), u_before, "same problem, same jerk");
    let _ = dual.solve(&[0.0; 3], &r, &empty, &hi);
    assert_eq!(dual.jerk(), u_before, "a failed solve keeps the last jerk");
}

#[test]
fn settings_validate_names_the_field() {
    let bad = MpcSettings {
        period: 0.0,
        ..settings()
    };
    let e = LipmMpc::new(bad).expect_err("period 0 is invalid");
    assert!(e.to_string().contains("mpc.period"), "{e}");
    // The workspace's one shape of a settings error: field, value and the documented range [1e-4, 1] s.
    assert_eq!(
        e,
        SettingsError::OutOfRange(OutOfRange {
            name: "mpc.period",
            value: 0.0,
            range: Range::closed(1e-4, 1.0),
        })
    );
    let bad = MpcSettings {
        horizon: 1,
        ..settings()
    };
    assert!(LipmMpc::new(bad).is_err());
}
