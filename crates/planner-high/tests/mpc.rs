//! The LIPM jerk MPC (Eq. 1–4): prediction matrices against iterating Eq. (1), steady state, closed form
//! against the QP, and the constraints of the constrained variant.

use planner_high::mpc::{lipm_cop, lipm_step, prediction_matrices};
use planner_high::{ConstrainedMpc, LipmMpc, MpcBounds, MpcSettings, MpcStatus};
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

    /// The closed form of Eq. (4) equals the unconstrained QP of Eq. (3) solved by clarabel.
    #[test]
    fn eq4_closed_form_equals_qp_without_active_constraints(
        x0 in prop::array::uniform3(-0.3f64..0.3),
        p0 in -0.2f64..0.2, p1 in -0.2f64..0.2, switch in 5usize..40,
    ) {
        let s = settings();
        let cf = LipmMpc::new(s).unwrap();
        let mut qp = ConstrainedMpc::new(s, MpcBounds { jerk_max: 1e4 }).unwrap();
        let p_ref: Vec<f64> = (0..s.horizon).map(|i| if i < switch { p0 } else { p1 }).collect();
        let wide = vec![100.0; s.horizon];
        let lo: Vec<f64> = wide.iter().map(|w| -w).collect();
        let status = qp.solve(&x0, &p_ref, &lo, &wide);
        prop_assert_eq!(status, MpcStatus::Solved);
        let u_cf = cf.jerk(&x0, &p_ref);
        let u_qp = qp.jerk();
        // Interior-point tolerances 1e-8 on a well-scaled problem: 1e-6 (relative to the jerk) holds with margin.
        prop_assert!((u_cf - u_qp).abs() <= 1e-6 * u_cf.abs().max(1.0), "closed form {} vs QP {}", u_cf, u_qp);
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

#[test]
fn constrained_mpc_satisfies_active_constraints() {
    let s = settings();
    let jerk_max = 5.0;
    let mut qp = ConstrainedMpc::new(s, MpcBounds { jerk_max }).unwrap();
    // The reference asks for a CoP at 0.3 m, the box allows only [−0.05, 0.05] around the foothold at 0:
    // the CoP constraint and the jerk bound must both become active and hold.
    let p_ref = vec![0.3; s.horizon];
    let lo = vec![-0.05; s.horizon];
    let hi = vec![0.05; s.horizon];
    let status = qp.solve(&[0.0, 0.0, 0.0], &p_ref, &lo, &hi);
    assert!(
        matches!(status, MpcStatus::Solved | MpcStatus::AlmostSolved),
        "status {status:?}"
    );
    let cops = qp.predicted_cops();
    let max_cop = cops.iter().copied().fold(f64::MIN, f64::max);
    let min_cop = cops.iter().copied().fold(f64::MAX, f64::min);
    // Solver feasibility tolerance 1e-8 on scaled data: 1e-6 m is a safe bound.
    assert!(
        max_cop <= 0.05 + 1e-6 && min_cop >= -0.05 - 1e-6,
        "CoPs in [{min_cop}, {max_cop}], box [−0.05, 0.05]"
    );
    assert!(
        max_cop > 0.05 - 1e-4,
        "the upper CoP bound must be active: max {max_cop}"
    );
    let jmax = qp.jerks().iter().map(|u| u.abs()).fold(0.0, f64::max);
    assert!(
        jmax <= jerk_max + 1e-6,
        "largest jerk {jmax} > bound {jerk_max}"
    );
    assert!(
        jmax > jerk_max - 1e-3,
        "the jerk bound must be active: {jmax}"
    );
    // The closed form ignores the box: it would leave it.
    let u_cf = LipmMpc::new(s).unwrap().jerk(&[0.0; 3], &p_ref);
    assert!(
        u_cf > jerk_max,
        "unconstrained jerk {u_cf} must exceed the bound, else the test proves nothing"
    );
}

#[test]
fn constrained_mpc_reports_bad_lengths_and_keeps_last_jerk() {
    let s = settings();
    let mut qp = ConstrainedMpc::new(s, MpcBounds { jerk_max: 100.0 }).unwrap();
    assert_eq!(
        qp.solve(&[0.0; 3], &[0.0; 3], &[0.0; 3], &[0.0; 3]),
        MpcStatus::Failed
    );
    assert_eq!(qp.jerk(), 0.0);
    assert!(ConstrainedMpc::new(s, MpcBounds { jerk_max: f64::NAN }).is_err());
}

#[test]
fn settings_validate_names_the_field() {
    let bad = MpcSettings {
        period: 0.0,
        ..settings()
    };
    let e = LipmMpc::new(bad).expect_err("period 0 is invalid");
    assert!(e.to_string().contains("mpc.period"), "{e}");
    let bad = MpcSettings {
        horizon: 1,
        ..settings()
    };
    assert!(LipmMpc::new(bad).is_err());
}
