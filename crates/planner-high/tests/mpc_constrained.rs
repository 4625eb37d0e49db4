//! The constrained LIPM MPC (Eq. 3 with CoP boxes and jerk bounds): the dual active-set solver
//! (`ConstrainedMpc`) against clarabel (`ClarabelMpc`, sparse formulation: states as variables, an independent
//! route) on random feasible problems with active constraints; warm starts give the cold solution; infeasible
//! problems give `MpcError::Infeasible`, not a panic.

use planner_high::mpc::{lipm_cop, lipm_step, prediction_matrices};
use planner_high::mpc_qp::eq3_cost;
use planner_high::{
    AxisState, ClarabelMpc, ConstrainedMpc, MpcBounds, MpcConstraint, MpcError, MpcSettings,
    MpcSolveInfo, MpcStatus, QpForm,
};
use proptest::prelude::*;

/// One random problem.
#[derive(Debug, Clone)]
struct Case {
    s: MpcSettings,
    jerk_max: f64,
    x0: AxisState,
    p_ref: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

/// CoPs of a jerk sequence by rolling Eq. (1) forward (independent of both solvers' matrices).
fn rollout_cops(s: &MpcSettings, x0: &AxisState, jerks: &[f64]) -> Vec<f64> {
    let mut x = *x0;
    jerks
        .iter()
        .map(|u| {
            x = lipm_step(&x, *u, s.period);
            lipm_cop(&x, s.com_height, s.gravity)
        })
        .collect()
}

/// A feasible problem whose constraints bite: the reference alternates between two footholds `a`, `b` every
/// 14 samples (a 0.35 s step). A witness jerk sequence tracks a smoothed reference (blend `beta` of the
/// 14-sample moving average); its CoPs (by roll-out) are put inside the boxes (half-width `w` around the
/// reference, widened to contain the witness ± `margin`) and `jerk_max = gamma · max|witness|`, so the
/// witness is strictly feasible while the sharp reference asks for more jerk and CoPs the boxes cut off.
#[allow(clippy::too_many_arguments)]
fn feasible_case(
    n: usize,
    x0: AxisState,
    a: f64,
    b: f64,
    phase: usize,
    beta: f64,
    w: f64,
    gamma: f64,
    margin: f64,
) -> Case {
    let s = MpcSettings {
        horizon: n,
        ..MpcSettings::default()
    };
    let p_ref: Vec<f64> = (0..n)
        .map(|i| {
            if ((i + phase) / 14).is_multiple_of(2) {
                a
            } else {
                b
            }
        })
        .collect();
    let smooth: Vec<f64> = (0..n)
        .map(|i| {
            let (l, h) = (i.saturating_sub(7), (i + 7).min(n));
            let avg = p_ref[l..h].iter().sum::<f64>() / (h - l) as f64;
            (1.0 - beta) * p_ref[i] + beta * avg
        })
        .collect();
    let mut unc = ConstrainedMpc::new(s, MpcBounds { jerk_max: 1e9 }).unwrap();
    let wide = vec![1e3; n];
    let neg: Vec<f64> = wide.iter().map(|x| -x).collect();
    unc.solve(&x0, &smooth, &neg, &wide)
        .expect("unconstrained witness");
    let witness = unc.jerks().to_vec();
    let wc = rollout_cops(&s, &x0, &witness);
    let jerk_max = gamma * witness.iter().map(|u| u.abs()).fold(1e-3, f64::max);
    let lo = (0..n).map(|i| (p_ref[i] - w).min(wc[i] - margin)).collect();
    let hi = (0..n).map(|i| (p_ref[i] + w).max(wc[i] + margin)).collect();
    Case {
        s,
        jerk_max,
        x0,
        p_ref,
        lo,
        hi,
    }
}

/// A feasible problem with irregular constraints: the witness tracks a random piecewise-constant reference
/// `witness_ref`; each box is a random interval `[c − a_i, c + b_i]` around the witness CoP c; the problem's own
/// reference `p_ref` is another random sequence, and `jerk_max = gamma · max|witness|`. Active sets change in
/// irregular ways here (constraints added, then dropped again).
fn irregular_case(
    n: usize,
    x0: AxisState,
    witness_ref: &[f64],
    p_ref: &[f64],
    a: &[f64],
    b: &[f64],
    gamma: f64,
) -> Case {
    let s = MpcSettings {
        horizon: n,
        ..MpcSettings::default()
    };
    let hold = |v: &[f64]| -> Vec<f64> { (0..n).map(|i| v[i * v.len() / n]).collect() };
    let (wr, pr) = (hold(witness_ref), hold(p_ref));
    let mut unc = ConstrainedMpc::new(s, MpcBounds { jerk_max: 1e9 }).unwrap();
    let wide = vec![1e3; n];
    let neg: Vec<f64> = wide.iter().map(|x| -x).collect();
    unc.solve(&x0, &wr, &neg, &wide)
        .expect("unconstrained witness");
    let witness = unc.jerks().to_vec();
    let wc = rollout_cops(&s, &x0, &witness);
    let jerk_max = gamma * witness.iter().map(|u| u.abs()).fold(1e-3, f64::max);
    Case {
        s,
        jerk_max,
        x0,
        p_ref: pr,
        lo: (0..n).map(|i| wc[i] - a[i % a.len()]).collect(),
        hi: (0..n).map(|i| wc[i] + b[i % b.len()]).collect(),
    }
}

fn case_strategy() -> impl Strategy<Value = Case> {
    prop_oneof![regular_case_strategy(), irregular_case_strategy()]
}

fn irregular_case_strategy() -> impl Strategy<Value = Case> {
    (
        prop::sample::select(vec![16usize, 32, 64]),
        (-0.05f64..0.05, -0.4f64..0.4, -1.0f64..1.0),
        prop::collection::vec(-0.15f64..0.15, 2..8),
        prop::collection::vec(-0.15f64..0.15, 2..8),
        prop::collection::vec(1e-3f64..0.05, 1..16),
        prop::collection::vec(1e-3f64..0.05, 1..16),
        1.01f64..2.0,
    )
        .prop_map(|(n, (x, v, acc), wr, pr, a, b, gamma)| {
            irregular_case(n, [x, v, acc], &wr, &pr, &a, &b, gamma)
        })
}

fn regular_case_strategy() -> impl Strategy<Value = Case> {
    (
        prop::sample::select(vec![16usize, 32, 64]),
        (-0.05f64..0.05, -0.4f64..0.4, -1.0f64..1.0),
        (-0.15f64..0.15, -0.15f64..0.15, 0usize..14),
        (0.3f64..1.0, 0.002f64..0.04, 1.01f64..1.5, 1e-3f64..5e-3),
    )
        .prop_map(
            |(n, (x, v, acc), (a, b, phase), (beta, w, gamma, margin))| {
                feasible_case(n, [x, v, acc], a, b, phase, beta, w, gamma, margin)
            },
        )
}

/// The KKT conditions of the dual solution, from independent matrices (Eq. 2 of `prediction_matrices`):
/// stationarity `Q P_uᵀ(P − P^ref) + R U = Σ λ_j σ_j D_jᵀ`, `λ ≥ 0`, active constraints on their bound
/// (feasibility is checked by the caller). For a convex QP these are sufficient for optimality.
fn check_kkt(what: &str, c: &Case, dual: &ConstrainedMpc) -> Result<(), TestCaseError> {
    let n = c.s.horizon;
    let (_, pu) = prediction_matrices(&c.s);
    let u = dual.jerks();
    let cops = rollout_cops(&c.s, &c.x0, u);
    let mut grad: Vec<f64> = (0..n)
        .map(|j| {
            c.s.r * u[j]
                + (j..n)
                    .map(|i| c.s.q * pu[(i, j)] * (cops[i] - c.p_ref[i]))
                    .sum::<f64>()
        })
        .collect();
    // Size of the terms summed in each entry, for the round-off tolerance.
    let mut scale: Vec<f64> = (0..n)
        .map(|j| {
            c.s.r * u[j].abs()
                + (j..n)
                    .map(|i| c.s.q * pu[(i, j)].abs() * (cops[i].abs() + c.p_ref[i].abs()))
                    .sum::<f64>()
        })
        .collect();
    for (con, sign, lambda) in dual.active_constraints() {
        prop_assert!(
            lambda >= 0.0,
            "{}: {}: multiplier {} < 0",
            what,
            con,
            lambda
        );
        match con {
            MpcConstraint::Cop(i) => {
                let bound = if sign > 0.0 { c.lo[i] } else { c.hi[i] };
                prop_assert!(
                    (cops[i] - bound).abs() <= 1e-7,
                    "{}: {}: CoP {} not on its bound {}",
                    what,
                    con,
                    cops[i],
                    bound
                );
                for j in 0..=i {
                    grad[j] -= lambda * sign * pu[(i, j)];
                    scale[j] += lambda * pu[(i, j)].abs();
                }
            }
            MpcConstraint::Jerk(i) => {
                let bound = -sign * c.jerk_max;
                prop_assert!(
                    (u[i] - bound).abs() <= 1e-8 * c.jerk_max,
                    "{}: {}: u {} not on its bound {}",
                    what,
                    con,
                    u[i],
                    bound
                );
                grad[i] -= lambda * sign;
                scale[i] += lambda;
            }
        }
    }
    // Round-off of the explicit H⁻¹ (condition ~1e7 at N = 64) times ε: 1e-8 of the terms' size.
    for j in 0..n {
        prop_assert!(
            grad[j].abs() <= 1e-8 * scale[j],
            "{}: KKT stationarity residual {} at u[{}] (terms of size {})",
            what,
            grad[j],
            j,
            scale[j]
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Dual active set on feasible problems with active constraints: it satisfies every constraint (checked
    /// by rolling Eq. 1 forward) and the KKT conditions (independent matrices), and agrees with clarabel on the
    /// condensed QP (same Eq. 3 cost, same jerks) and with clarabel on the sparse QP (states as variables) in
    /// cost. clarabel occasionally stops `AlmostSolved` on these problems; it is then not used as a reference.
    #[test]
    fn dual_active_set_matches_clarabel_with_active_constraints(c in case_strategy()) {
        let bounds = MpcBounds { jerk_max: c.jerk_max };
        let mut dual = ConstrainedMpc::new(c.s, bounds).unwrap();
        let info = dual.solve(&c.x0, &c.p_ref, &c.lo, &c.hi);
        prop_assert!(info.is_ok(), "dual: {:?}", info);
        let info = info.unwrap();
        prop_assume!(info.active > 0);
        let u = dual.jerks().to_vec();
        let cops = rollout_cops(&c.s, &c.x0, &u);
        for i in 0..c.s.horizon {
            // The active set meets its constraints to 1e-9 m (FEAS_TOL) plus the round-off of an explicit H⁻¹
            // (condition ~1e7): 1e-7 m.
            prop_assert!(cops[i] >= c.lo[i] - 1e-7 && cops[i] <= c.hi[i] + 1e-7,
                "sample {}: CoP {} outside [{}, {}]", i, cops[i], c.lo[i], c.hi[i]);
            prop_assert!(u[i].abs() <= c.jerk_max * (1.0 + 1e-8),
                "u[{}] = {} beyond ±{}", i, u[i], c.jerk_max);
            // Predicted CoPs reported by the solver = roll-out (two routes, Eq. 2 vs Eq. 1).
            prop_assert!((dual.predicted_cops()[i] - cops[i]).abs() < 1e-9,
                "sample {}: reported CoP {} vs roll-out {}", i, dual.predicted_cops()[i], cops[i]);
        }
        check_kkt("dual", &c, &dual)?;
        // A failed solve (an empty box) leaves the reported solution and active set as they were.
        let before: Vec<_> = dual.active_constraints().collect();
        let mut empty = c.lo.clone();
        empty[0] = c.hi[0] + 1.0;
        prop_assert!(dual.solve(&c.x0, &c.p_ref, &empty, &c.hi).is_err());
        prop_assert_eq!(&dual.active_constraints().collect::<Vec<_>>(), &before);
        prop_assert_eq!(dual.jerks(), &u[..]);
        // The first `solve` starts from a guessed ("crash") active set; the plain iteration from the
        // unconstrained optimum must reach the same optimum (1e-8 relative: round-off of the explicit inverse).
        let mut plain = ConstrainedMpc::new(c.s, bounds).unwrap();
        prop_assert!(plain.solve_cold(&c.x0, &c.p_ref, &c.lo, &c.hi).is_ok());
        check_kkt("dual, cold", &c, &plain)?;
        let scale = u.iter().map(|x| x.abs()).fold(1.0, f64::max);
        for (i, (a, b)) in plain.jerks().iter().zip(&u).enumerate() {
            prop_assert!((a - b).abs() <= 1e-8 * scale, "u[{}]: cold {} vs crash start {}", i, a, b);
        }
        let mut reference = ClarabelMpc::with_tolerance(c.s, bounds, QpForm::Condensed, 1e-10).unwrap();
        let status = reference.solve(&c.x0, &c.p_ref, &c.lo, &c.hi);
        prop_assume!(matches!(status, Ok(MpcSolveInfo { status: MpcStatus::Solved, .. })));
        let u_ref = reference.jerks().to_vec();
        let j_ref = eq3_cost(&c.s, &c.x0, &c.p_ref, &u_ref);
        let j = eq3_cost(&c.s, &c.x0, &c.p_ref, &u);
        // The active-set solution is the exact optimum (to round-off) and feasible; clarabel's is feasible to
        // 1e-10, so its cost cannot be lower (1e-9 relative covers both round-offs).
        prop_assert!(j <= j_ref * (1.0 + 1e-9) + 1e-12,
            "dual cost {} above clarabel's {} ({} active, {} iterations)", j, j_ref, info.active, info.iterations);
        // clarabel stops within its gap tolerance (1e-10, on its equilibrated problem) but its cost can still be
        // up to ~3e-6 relative above the optimum on these problems (observed; at 1e-12 it stops AlmostSolved):
        // 1e-5 relative. The KKT check below is the sharp optimality test.
        prop_assert!(j_ref - j <= 1e-5 * j_ref + 1e-10,
            "Eq. 3 cost: dual {} vs clarabel {} ({} active, {} iterations)", j, j_ref, info.active,
            info.iterations);
        // Strong convexity (H ⪰ R I) at the optimum U* over the feasible set: J(U) − J* ≥ ½R‖U − U*‖², so
        // ‖U_clarabel − U_dual‖₂ ≤ √(2 (J_clarabel − J_dual) / R) (+1e-6 j_max for round-off).
        let du = u.iter().zip(&u_ref).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        let bound = (2.0 * (j_ref - j).max(0.0) / c.s.r).sqrt() + 1e-6 * c.jerk_max;
        prop_assert!(du <= bound,
            "jerk difference ‖ΔU‖ = {} > {} (j_max {}), dual {:?} vs clarabel {:?}", du, bound, c.jerk_max, u, u_ref);
        // The sparse form (states as variables, Eq. 1 as equalities) is an independent route (other matrices):
        // the dual cost must not be worse than its cost either.
        let mut sparse = ClarabelMpc::with_tolerance(c.s, bounds, QpForm::Sparse, 1e-10).unwrap();
        if matches!(
            sparse.solve(&c.x0, &c.p_ref, &c.lo, &c.hi),
            Ok(MpcSolveInfo { status: MpcStatus::Solved, .. })
        ) {
            let j_sparse = eq3_cost(&c.s, &c.x0, &c.p_ref, sparse.jerks());
            prop_assert!(j <= j_sparse * (1.0 + 1e-9) + 1e-12,
                "dual cost {} above the sparse clarabel cost {}", j, j_sparse);
            prop_assert!(j_sparse - j <= 1e-5 * j_sparse + 1e-10,
                "dual cost {} vs sparse clarabel {}", j, j_sparse);
        }
    }

    /// A warm start from another problem's active set, shifted or not, gives the cold solution: same jerks
    /// to round-off (the same active set is reached; 1e-8 relative covers the explicit-inverse round-off).
    #[test]
    fn warm_start_gives_the_cold_solution(c in case_strategy(), dx in -0.02f64..0.02, shift in 0usize..3) {
        let bounds = MpcBounds { jerk_max: c.jerk_max };
        let mut warm = ConstrainedMpc::new(c.s, bounds).unwrap();
        let mut cold = warm.clone();
        prop_assume!(warm.solve_cold(&c.x0, &c.p_ref, &c.lo, &c.hi).is_ok());
        // The next problem: the state moved, the boxes and reference shifted by `shift` samples.
        let n = c.s.horizon;
        let sh = |v: &[f64]| -> Vec<f64> { (0..n).map(|i| v[(i + shift).min(n - 1)]).collect() };
        let x1 = [c.x0[0] + dx, c.x0[1], c.x0[2]];
        let (r1, lo1, hi1) = (sh(&c.p_ref), sh(&c.lo), sh(&c.hi));
        warm.shift_warm_start(shift);
        let rw = warm.solve(&x1, &r1, &lo1, &hi1);
        let rc = cold.solve_cold(&x1, &r1, &lo1, &hi1);
        prop_assert_eq!(rw.is_ok(), rc.is_ok(), "warm {:?} vs cold {:?}", rw, rc);
        if rc.is_ok() {
            let c1 = Case { x0: x1, p_ref: r1.clone(), lo: lo1.clone(), hi: hi1.clone(), ..c.clone() };
            check_kkt("cold", &c1, &cold)?;
            check_kkt("warm", &c1, &warm)?;
            let scale = cold.jerks().iter().map(|u| u.abs()).fold(1.0, f64::max);
            for i in 0..n {
                prop_assert!((warm.jerks()[i] - cold.jerks()[i]).abs() <= 1e-8 * scale,
                    "u[{}]: warm {} vs cold {}", i, warm.jerks()[i], cold.jerks()[i]);
            }
        }
    }

    /// A CoP box beyond what the jerk bound can reach is infeasible: the dual solver returns
    /// `MpcError::Infeasible` naming a constraint, clarabel `MpcError::Infeasible` from its certificate, and
    /// the next feasible solve works.
    #[test]
    fn infeasible_problems_give_an_error(
        x0 in prop::array::uniform3(-0.3f64..0.3),
        sample in 0usize..6, gap in 1e-3f64..0.05, side in prop::bool::ANY, jerk_max in 1.0f64..100.0,
    ) {
        let s = MpcSettings { horizon: 32, ..MpcSettings::default() };
        let n = s.horizon;
        let (px, pu) = prediction_matrices(&s);
        // Reachable CoPs at `sample`: free response ± Σ_j |P_u[sample][j]| j_max.
        let free = (0..3).map(|k| px[(sample, k)] * x0[k]).sum::<f64>();
        let reach = (0..=sample).map(|j| pu[(sample, j)].abs()).sum::<f64>() * jerk_max;
        let mut lo = vec![-1e3; n];
        let mut hi = vec![1e3; n];
        if side {
            lo[sample] = free + reach + gap;
            hi[sample] = lo[sample] + 0.1;
        } else {
            hi[sample] = free - reach - gap;
            lo[sample] = hi[sample] - 0.1;
        }
        let p_ref = vec![0.0; n];
        let bounds = MpcBounds { jerk_max };
        let mut dual = ConstrainedMpc::new(s, bounds).unwrap();
        let r = dual.solve(&x0, &p_ref, &lo, &hi);
        prop_assert!(matches!(r, Err(MpcError::Infeasible { constraint: Some(_) })), "dual: {:?}", r);
        let msg = r.unwrap_err().to_string();
        prop_assert!(msg.contains("infeasible"), "{}", msg);
        let mut reference = ClarabelMpc::new(s, bounds, QpForm::Sparse).unwrap();
        let r = reference.solve(&x0, &p_ref, &lo, &hi);
        // clarabel certifies infeasibility without naming a constraint (1500 of 1500 random cases).
        prop_assert!(matches!(r, Err(MpcError::Infeasible { constraint: None })), "clarabel: {:?}", r);
        // Recovery: the same solver, a feasible problem (boxes wide open).
        let ok = dual.solve(&x0, &p_ref, &vec![-1e3; n], &vec![1e3; n]);
        prop_assert!(ok.is_ok(), "after infeasible: {:?}", ok);
    }
}

/// A receding-horizon run along alternating footholds: each tick warm-started from the shifted previous active
/// set gives the cold solution, and the warm start saves iterations overall.
#[test]
fn receding_horizon_warm_starts_match_cold_solves() {
    let n = 64;
    let s = MpcSettings {
        horizon: n,
        ..MpcSettings::default()
    };
    let bounds = MpcBounds { jerk_max: 200.0 };
    let foothold = |k: usize| {
        if (k / 14).is_multiple_of(2) {
            0.1
        } else {
            -0.1
        }
    };
    let mut warm = ConstrainedMpc::new(s, bounds).unwrap();
    let mut cold = warm.clone();
    let mut x: AxisState = [0.01, 0.2, 0.0];
    let (mut it_warm, mut it_cold, mut active_ticks) = (0, 0, 0);
    for k in 0..56 {
        let p_ref: Vec<f64> = (0..n).map(|i| foothold(k + 1 + i)).collect();
        let lo: Vec<f64> = p_ref.iter().map(|p| p - 0.02).collect();
        let hi: Vec<f64> = p_ref.iter().map(|p| p + 0.02).collect();
        let iw = warm.solve(&x, &p_ref, &lo, &hi).expect("feasible tick");
        let ic = cold
            .solve_cold(&x, &p_ref, &lo, &hi)
            .expect("feasible tick");
        it_warm += iw.iterations;
        it_cold += ic.iterations;
        active_ticks += usize::from(ic.active > 0);
        let scale = cold.jerks().iter().map(|u| u.abs()).fold(1.0, f64::max);
        for i in 0..n {
            assert!(
                (warm.jerks()[i] - cold.jerks()[i]).abs() <= 1e-8 * scale,
                "tick {k}, u[{i}]: warm {} vs cold {}",
                warm.jerks()[i],
                cold.jerks()[i]
            );
        }
        x = lipm_step(&x, cold.jerk(), s.period);
        warm.shift_warm_start(1);
    }
    assert!(
        active_ticks > 20,
        "constraints must bite on many ticks, else the test proves little: {active_ticks}"
    );
    assert!(
        it_warm < it_cold,
        "warm-start iterations {it_warm} vs cold {it_cold}"
    );
}
