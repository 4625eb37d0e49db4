//! Footholds along the path: constant step length on straight parts, CoPs alternating at ± half the step width,
//! midpoints (Eq. 5), and the turning footholds of Eq. (6), posed as a convex QP (see `docs/planner.md`).

use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};

use crate::Point2;
use crate::inflate::InflatedGrid;
use crate::mpc_clarabel::csc_from_triplets;
use crate::path::Path;
use crate::settings::PlannerSettings;
use biped_core::Side;

use crate::walkplan::TurnWindow;

/// Path stations `[m]` of the footholds: `0`, then `ramp_up` growing steps `ℓ'·k/(ramp_up+1)`, constant steps
/// `ℓ' ≤ step_length`, `ramp_down` shrinking steps, and a closing step of length 0 (feet side by side at the
/// goal). `ℓ'` is the largest value ≤ `step_length` that makes the stations end exactly at `length`.
pub fn stations(length: f64, step_length: f64, ramp_up: usize, ramp_down: usize) -> Vec<f64> {
    let ramps = (ramp_up + ramp_down) as f64 / 2.0;
    let n_mid = ((length / step_length - ramps - 1e-9).ceil()).max(0.0) as usize;
    let denom = ramps + n_mid as f64;
    let l = if denom > 0.0 { length / denom } else { 0.0 };
    let mut out = vec![0.0];
    let mut s = 0.0;
    let mut push = |d: f64, out: &mut Vec<f64>| {
        s += d;
        out.push(s);
    };
    for k in 1..=ramp_up {
        push(l * k as f64 / (ramp_up + 1) as f64, &mut out);
    }
    for _ in 0..n_mid {
        push(l, &mut out);
    }
    for k in 1..=ramp_down {
        push(
            l * (ramp_down + 1 - k) as f64 / (ramp_down + 1) as f64,
            &mut out,
        );
    }
    // Closing step (side by side), snapped to the end.
    if let Some(last) = out.last_mut() {
        *last = length;
    }
    out.push(length);
    out
}

/// Left normal of a unit tangent.
pub fn left_normal(t: Point2) -> Point2 {
    [-t[1], t[0]]
}

/// The nominal foothold at station `s` on `side`: `P(s) + side·(W/2)·n(s)`.
pub fn nominal_foothold(path: &Path, s: f64, side: Side, width: f64) -> Point2 {
    let (p, t) = path.point_tangent(s);
    let n = left_normal(t);
    let o = side.sign() * 0.5 * width;
    [p[0] + o * n[0], p[1] + o * n[1]]
}

/// The frame of step `j` (from foothold j−1 to j): the path tangent at the station of the midpoint between
/// them, `(σ_{j−1} + σ_j)/2`. This is the reference direction ŵ of Eq. (6).
pub fn step_frame(path: &Path, s_prev: f64, s_this: f64) -> (Point2, Point2) {
    let (_, t) = path.point_tangent(0.5 * (s_prev + s_this));
    (t, left_normal(t))
}

/// Forward and lateral components `[m]` of the step `p_prev → p` in the frame `(t, n)`, the lateral one signed
/// so that it is positive towards the side of `p`.
pub fn step_components(p_prev: Point2, p: Point2, side: Side, t: Point2, n: Point2) -> (f64, f64) {
    let c = [p[0] - p_prev[0], p[1] - p_prev[1]];
    (
        c[0] * t[0] + c[1] * t[1],
        side.sign() * (c[0] * n[0] + c[1] * n[1]),
    )
}

/// The largest half-size `[m]` of a box around `p` whose every point lies in a free cell of `grid`:
/// clearance is 1-Lipschitz, and a point is within `res/√2` of its cell centre.
pub fn free_box_half(grid: &InflatedGrid, p: Point2) -> f64 {
    let rho = grid.clearance_world(p)
        - grid.radius()
        - std::f64::consts::SQRT_2 * grid.resolution()
        - 1e-9;
    (rho / std::f64::consts::SQRT_2).max(0.0)
}

/// Foothold windows to optimise: indices whose station lies within one step length of a turn span, excluding
/// index 0 (the stance foot) and the last one (the closing foot). Contiguous indices form one window.
pub fn turn_windows(
    stations: &[f64],
    spans: &[(f64, f64)],
    step_length: f64,
    extra: &[usize],
) -> Vec<(usize, usize)> {
    let n = stations.len();
    let mut mark = vec![false; n];
    for (j, &s) in stations.iter().enumerate() {
        mark[j] = spans
            .iter()
            .any(|&(a, b)| s >= a - step_length && s <= b + step_length);
    }
    for &j in extra {
        if j < n {
            mark[j] = true;
        }
    }
    let mut out = Vec::new();
    let mut j = 1;
    while j + 1 < n {
        if mark[j] {
            let a = j;
            while j + 2 < n && mark[j + 1] {
                j += 1;
            }
            out.push((a, j));
        }
        j += 1;
    }
    out
}

/// Eq. (6), well posed: optimises footholds `a..=b` (others fixed) in place.
///
/// Variables: `p_a … p_b ∈ R²`. With `ŵ_j, n̂_j` the frame of step j ([`step_frame`]) and
/// `ĉ_j = (σ_j − σ_{j−1}) ŵ_j + side_j W n̂_j` the straight-gait step in that frame:
///
/// minimise `Σ_j q_c ‖(p_j − p_{j−1}) − ĉ_j‖² + Σ_i q_m ‖(p_i + p_{i+1})/2 − P((σ_i + σ_{i+1})/2)‖²`
///
/// (the first term drives the angle θ_j between w and c to its straight-walking value, linearised about the
/// reference ŵ; the second keeps the midpoints of Eq. 5 on the path), subject to
/// `0 ≤ ŵ_j·c_j ≤ ℓ_max` (step length), `W_min ≤ side_j n̂_j·c_j ≤ W_max` (step width, no crossing), and
/// `‖p_j − p̂_j‖_∞ ≤ h_j` (free space: a box around the nominal foothold inside the free cells).
///
/// Returns whether the QP solved; on failure the footholds are left unchanged.
#[allow(clippy::too_many_arguments)]
pub fn optimise_turn(
    feet: &mut [Point2],
    sides: &[Side],
    sigma: &[f64],
    path: &Path,
    grid: &InflatedGrid,
    st: &PlannerSettings,
    a: usize,
    b: usize,
) -> bool {
    let n = feet.len();
    let nv = 2 * (b - a + 1);
    let var = |j: usize| (a..=b).contains(&j).then(|| 2 * (j - a));
    // Dense Hessian and gradient of the objective (small).
    let mut hess = vec![0.0; nv * nv];
    let mut grad = vec![0.0; nv];
    // Adds w·‖Σ coef_k p_{idx_k} − target‖² to the objective.
    let mut add_term = |terms: &[(usize, f64)], target: Point2, w: f64| {
        for d in 0..2 {
            let mut cst = -target[d];
            let mut lin: Vec<(usize, f64)> = Vec::with_capacity(2);
            for &(j, c) in terms {
                match var(j) {
                    Some(v) => lin.push((v + d, c)),
                    None => cst += c * feet[j][d],
                }
            }
            for &(u, cu) in &lin {
                grad[u] += 2.0 * w * cu * cst;
                for &(v, cv) in &lin {
                    hess[u * nv + v] += 2.0 * w * cu * cv;
                }
            }
        }
    };
    let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    // Step terms and constraints, steps j = a ..= b+1.
    for j in a..=(b + 1).min(n - 1) {
        let (t, nn) = step_frame(path, sigma[j - 1], sigma[j]);
        let len = sigma[j] - sigma[j - 1];
        let sg = sides[j].sign();
        let chat = [
            len * t[0] + sg * st.step_width * nn[0],
            len * t[1] + sg * st.step_width * nn[1],
        ];
        add_term(&[(j, 1.0), (j - 1, -1.0)], chat, st.turn_weight_step);
        // Linear forms: f = t·(p_j − p_{j−1}), lat = sg n·(p_j − p_{j−1}).
        for (dir, lo, hi) in [
            (t, 0.0, st.max_step_length),
            (
                [sg * nn[0], sg * nn[1]],
                st.min_step_width,
                st.max_step_width,
            ),
        ] {
            let mut lin = Vec::new();
            let mut cst = 0.0;
            for (jj, c) in [(j, 1.0), (j - 1, -1.0)] {
                for d in 0..2 {
                    match var(jj) {
                        Some(v) => lin.push((v + d, c * dir[d])),
                        None => cst += c * dir[d] * feet[jj][d],
                    }
                }
            }
            // lin·z + cst ≤ hi  →  lin·z + s = hi − cst
            rows.push((lin.clone(), hi - cst));
            // −(lin·z + cst) ≤ −lo
            rows.push((lin.iter().map(|&(v, c)| (v, -c)).collect(), cst - lo));
        }
    }
    // Midpoint terms i = a−1 ..= b (Eq. 5 on the path).
    for i in (a - 1)..=b.min(n - 2) {
        let (m, _) = path.point_tangent(0.5 * (sigma[i] + sigma[i + 1]));
        add_term(&[(i, 0.5), (i + 1, 0.5)], m, st.turn_weight_midpoint);
    }
    // Free-space boxes and a tiny pull to the nominal (strict convexity).
    for j in a..=b {
        let v = var(j).unwrap_or(0);
        let h = free_box_half(grid, feet[j]).min(st.step_length);
        for d in 0..2 {
            rows.push((vec![(v + d, 1.0)], feet[j][d] + h));
            rows.push((vec![(v + d, -1.0)], h - feet[j][d]));
            hess[(v + d) * nv + v + d] += 2e-6;
            grad[v + d] -= 2e-6 * feet[j][d];
        }
    }
    let mut p_trip = Vec::new();
    for u in 0..nv {
        for v in u..nv {
            if hess[u * nv + v] != 0.0 {
                p_trip.push((u, v, hess[u * nv + v]));
            }
        }
    }
    let mut a_trip = Vec::new();
    let mut bvec = Vec::with_capacity(rows.len());
    for (r, (lin, rhs)) in rows.iter().enumerate() {
        for &(v, c) in lin {
            a_trip.push((r, v, c));
        }
        bvec.push(*rhs);
    }
    let p = csc_from_triplets(nv, nv, &p_trip);
    let am = csc_from_triplets(rows.len(), nv, &a_trip);
    let Ok(settings) = DefaultSettingsBuilder::default().verbose(false).build() else {
        return false;
    };
    let Ok(mut solver) = DefaultSolver::new(
        &p,
        &grad,
        &am,
        &bvec,
        &[NonnegativeConeT(rows.len())],
        settings,
    ) else {
        return false;
    };
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return false;
    }
    let x = &solver.solution.x;
    let mut cand: Vec<Point2> = feet.to_vec();
    for j in a..=b {
        let v = 2 * (j - a);
        cand[j] = [x[v], x[v + 1]];
    }
    // Accept only if every moved foothold is free (the boxes guarantee it up to solver tolerance).
    if (a..=b).all(|j| grid.is_free_world(cand[j])) {
        feet.copy_from_slice(&cand);
        true
    } else {
        false
    }
}

/// Optimises every window, returning one [`TurnWindow`] per window.
#[allow(clippy::too_many_arguments)]
pub fn optimise_turns(
    feet: &mut [Point2],
    sides: &[Side],
    sigma: &[f64],
    path: &Path,
    grid: &InflatedGrid,
    st: &PlannerSettings,
    windows: &[(usize, usize)],
) -> Vec<TurnWindow> {
    windows
        .iter()
        .map(|&(a, b)| TurnWindow {
            first: a,
            last: b,
            solved: optimise_turn(feet, sides, sigma, path, grid, st, a, b),
        })
        .collect()
}
