//! The constrained LIPM MPC solved by a warm-started dual active-set method (Goldfarb–Idnani), written for
//! the condensed QP of [`crate::mpc_qp`]: `min ½UᵀHU + fᵀU` s.t. `lo ≤ D U ≤ hi`, `D = [P_u; I]`.
//!
//! Model (once, [`ConstrainedMpcModel::new`]): `H⁻¹` from a Cholesky factor of the constant Hessian, the
//! columns `W = H⁻¹Dᵀ` (N × 2N) and the constant dual matrix `M = D H⁻¹ Dᵀ` (2N × 2N). Everything a solve needs
//! is then a column of M:
//! - unconstrained optimum `U⁰ = Q H⁻¹P_uᵀ e` (`e = P^ref − P_x x̂`), so `D U⁰ = Q M[:, 0..N] e`;
//! - with active set A (normals `n_j = σ_j D_{i_j}ᵀ`, σ = +1 lower bound, −1 upper bound) and multipliers
//!   `λ ≥ 0`: `U = U⁰ + Σ λ_j σ_j W[:, i_j]`, `D U = D U⁰ + Σ λ_j σ_j M[:, i_j]`;
//! - the Schur complement of the active set `S = N_Aᵀ H⁻¹ N_A` is a signed sub-matrix of M, kept as a Cholesky
//!   factor updated by one row per added constraint (rank-one update per dropped one).
//!
//! Goldfarb–Idnani: start from the unconstrained optimum (or a warm start, below); repeatedly add the most
//! violated constraint p (violation scaled by `√M_pp`), stepping along the primal direction
//! `z = H⁻¹(n_p − N_A r)`, `r = S⁻¹N_AᵀH⁻¹n_p`, and the dual direction `[−r; 1]`, dropping an active
//! constraint whose multiplier reaches zero first. Each iteration costs O(N·|A|), the primal never needs to be
//! formed until the end. If p is linearly dependent on A and no multiplier can decrease, the QP is infeasible.
//!
//! Warm start: the previous active set (optionally shifted by the samples elapsed) is refactored, its
//! multipliers solved from `S λ = −s_A`, and constraints with negative multipliers dropped until `λ ≥ 0`; that is
//! a valid Goldfarb–Idnani starting point (primal optimal on its active set, dual feasible), so the iterations
//! continue from it and the result is the same optimum as a cold solve. Without a previous active set (first
//! solve, or after [`ConstrainedMpc::clear_warm_start`]) the guess is the set of constraints the unconstrained
//! optimum violates ("crash start").

use std::sync::Arc;

use biped_core::Range;
use nalgebra::DMatrix;

use crate::error::SettingsError;
use crate::mpc::{
    AxisState, MpcConstraint, MpcError, MpcSettings, MpcSolveInfo, MpcStatus, check_inputs,
};
use crate::mpc_qp::{CondensedQp, MpcBounds};

/// Largest horizon of the constrained MPC: M is 2N × 2N (N = 400: 5 MB).
pub const MAX_CONSTRAINED_HORIZON: usize = 400;

/// A new constraint is linearly dependent on the active ones when its Schur pivot
/// `M_pp − vᵀS⁻¹v` is below this fraction of `M_pp`.
const DEPENDENCY_TOL: f64 = 1e-8;

/// Violation accepted as satisfied: `1e-9 m` on a CoP, `1e-9 j_max` on a jerk.
const FEAS_TOL: f64 = 1e-9;

/// The constant part of the dual active-set MPC (Model): shared by the x and y axes, which are two independent
/// QPs with the same matrices.
#[derive(Clone)]
pub struct ConstrainedMpcModel {
    settings: MpcSettings,
    bounds: MpcBounds,
    qp: CondensedQp,
    /// `M = D H⁻¹ Dᵀ`, 2N × 2N, symmetric (column j = row j), column-major.
    m: Vec<f64>,
    /// `W = H⁻¹ Dᵀ`, N × 2N, column-major (column j = `H⁻¹ D_jᵀ`).
    w: Vec<f64>,
    /// `1/√M_jj`: turns a violation into an H-norm distance, for choosing which constraint to add.
    inv_norm: Vec<f64>,
    /// Satisfaction tolerance per row of D (`[m]` for CoPs, `[m/s³]` for jerks).
    tol: Vec<f64>,
}

impl ConstrainedMpcModel {
    /// Builds `H`, its inverse, `W` and `M` once.
    ///
    /// # Errors
    /// [`SettingsError`] for bad settings or bounds, a horizon above [`MAX_CONSTRAINED_HORIZON`], or a Hessian
    /// that is not positive definite.
    pub fn new(settings: MpcSettings, bounds: MpcBounds) -> Result<Self, SettingsError> {
        settings.validate()?;
        bounds.validate()?;
        let n = settings.horizon;
        Range::closed(2.0, MAX_CONSTRAINED_HORIZON as f64)
            .check("mpc.horizon (constrained MPC)", n as f64)?;
        let qp = CondensedQp::new(&settings);
        let h = DMatrix::from_column_slice(n, n, &qp.hess);
        let chol = h.cholesky().ok_or(SettingsError::Singular {
            what: "constrained-MPC Hessian Q P_uᵀP_u + R I",
        })?;
        let hinv = chol.inverse();
        let pu = DMatrix::from_fn(n, n, |i, j| if j <= i { qp.pu_col[i - j] } else { 0.0 });
        // W = H⁻¹ [P_uᵀ, I]; M = [P_u; I] W.
        let w_cop = &hinv * pu.transpose();
        let mut w = vec![0.0; n * 2 * n];
        w[..n * n].copy_from_slice(w_cop.as_slice());
        w[n * n..].copy_from_slice(hinv.as_slice());
        let m_top_left = &pu * &w_cop;
        let m_top_right = &pu * &hinv;
        let nn = 2 * n;
        let mut m = vec![0.0; nn * nn];
        for c in 0..n {
            for r in 0..n {
                m[c * nn + r] = m_top_left[(r, c)];
                m[(n + c) * nn + r] = m_top_right[(r, c)];
                m[c * nn + n + r] = m_top_right[(c, r)];
                m[(n + c) * nn + n + r] = hinv[(r, c)];
            }
        }
        let inv_norm = (0..nn).map(|j| 1.0 / m[j * nn + j].sqrt()).collect();
        let tol = (0..nn)
            .map(|j| {
                if j < n {
                    FEAS_TOL
                } else {
                    FEAS_TOL * bounds.jerk_max
                }
            })
            .collect();
        Ok(Self {
            settings,
            bounds,
            qp,
            m,
            w,
            inv_norm,
            tol,
        })
    }
    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }
    /// The bounds.
    pub fn bounds(&self) -> &MpcBounds {
        &self.bounds
    }
    fn mcol(&self, j: usize) -> &[f64] {
        let nn = 2 * self.qp.n;
        &self.m[j * nn..(j + 1) * nn]
    }
}

impl std::fmt::Debug for ConstrainedMpcModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConstrainedMpcModel")
            .field("settings", &self.settings)
            .field("bounds", &self.bounds)
            .finish_non_exhaustive()
    }
}

/// One active constraint: row `row` of D, lower (`sign` = +1) or upper (−1) bound, multiplier `lambda ≥ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Active {
    row: usize,
    sign: f64,
    lambda: f64,
}

/// The constrained MPC of Eq. (3) (CoP inside a box around the planned foothold, `|u| ≤ j_max`), one axis,
/// solved by the dual active-set method of this module. The per-solve buffers are allocated once; a solve
/// allocates nothing and never panics on numerical failure.
#[derive(Clone)]
pub struct ConstrainedMpc {
    model: Arc<ConstrainedMpcModel>,
    /// Bounds on D U for the current problem: CoP rows shifted by `P_x x̂`, then the jerk bounds.
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// `D U` at the current iterate.
    du: Vec<f64>,
    /// `Q e`, the coefficients of `U⁰` on the CoP columns of W.
    qe: Vec<f64>,
    active: Vec<Active>,
    is_active: Vec<bool>,
    /// Lower Cholesky factor of S, row-major with stride N.
    chol: Vec<f64>,
    v: Vec<f64>,
    r: Vec<f64>,
    dz: Vec<f64>,
    x_rank: Vec<f64>,
    /// The warm start for the next solve (the last solution's active set, possibly shifted).
    warm: Vec<Active>,
    /// The crash-start guess (scratch).
    crash: Vec<Active>,
    /// The active set of the last successful solve, as reported.
    last_active: Vec<Active>,
    jerks: Vec<f64>,
    cops: Vec<f64>,
    jerk: f64,
}

impl ConstrainedMpc {
    /// Builds the model and the buffers.
    ///
    /// # Errors
    /// As [`ConstrainedMpcModel::new`].
    pub fn new(settings: MpcSettings, bounds: MpcBounds) -> Result<Self, SettingsError> {
        Ok(Self::with_model(Arc::new(ConstrainedMpcModel::new(
            settings, bounds,
        )?)))
    }
    /// A solver on an existing model (e.g. the second axis).
    pub fn with_model(model: Arc<ConstrainedMpcModel>) -> Self {
        let n = model.qp.n;
        let nn = 2 * n;
        Self {
            lo: vec![0.0; nn],
            hi: vec![0.0; nn],
            du: vec![0.0; nn],
            qe: vec![0.0; n],
            active: Vec::with_capacity(n),
            is_active: vec![false; nn],
            chol: vec![0.0; n * n],
            v: vec![0.0; n],
            r: vec![0.0; n],
            dz: vec![0.0; nn],
            x_rank: vec![0.0; n],
            warm: Vec::with_capacity(n),
            crash: Vec::with_capacity(n),
            last_active: Vec::with_capacity(n),
            jerks: vec![0.0; n],
            cops: vec![0.0; n],
            jerk: 0.0,
            model,
        }
    }
    /// The shared model.
    pub fn model(&self) -> &Arc<ConstrainedMpcModel> {
        &self.model
    }
    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.model.settings
    }

    /// Solves the QP for state `x0`, references `p_ref` and CoP boxes `[lo_i, hi_i]` `[m]` (each of length N;
    /// index i applies to sample k+1+i), warm-started from the active set of the previous solve (see
    /// [`Self::shift_warm_start`]), or, when there is none, from the constraints the unconstrained optimum
    /// violates. The family's solve ([`JerkMpc::solve`](crate::JerkMpc::solve)); on error the previous solution (jerks, predicted CoPs,
    /// active set) is kept.
    ///
    /// # Errors
    /// [`MpcError`]: bad lengths, non-finite inputs, an empty box, an infeasible QP, non-finite intermediate
    /// values, or too many iterations (20N).
    pub fn solve(
        &mut self,
        x0: &AxisState,
        p_ref: &[f64],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<MpcSolveInfo, MpcError> {
        self.solve_inner(x0, p_ref, lo, hi, true)
    }
    /// As [`Self::solve`] but the plain Goldfarb–Idnani iteration from the unconstrained optimum, with no
    /// guessed active set.
    ///
    /// # Errors
    /// As [`Self::solve`].
    pub fn solve_cold(
        &mut self,
        x0: &AxisState,
        p_ref: &[f64],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<MpcSolveInfo, MpcError> {
        self.solve_inner(x0, p_ref, lo, hi, false)
    }
    /// Moves the stored warm start `samples` samples earlier in the horizon (receding horizon: after one MPC
    /// step the constraint of sample i becomes that of sample i−1); constraints falling off the front are
    /// forgotten.
    pub fn shift_warm_start(&mut self, samples: usize) {
        let n = self.model.qp.n;
        self.warm.retain_mut(|a| {
            let (base, idx) = if a.row < n {
                (0, a.row)
            } else {
                (n, a.row - n)
            };
            if idx < samples {
                false
            } else {
                a.row = base + idx - samples;
                true
            }
        });
    }
    /// Forgets the warm start.
    pub fn clear_warm_start(&mut self) {
        self.warm.clear();
    }
    /// The first jerk `[m/s³]` of the last successful solve.
    pub fn jerk(&self) -> f64 {
        self.jerk
    }
    /// The whole jerk sequence `U_k` of the last successful solve `[m/s³]`.
    pub fn jerks(&self) -> &[f64] {
        &self.jerks
    }
    /// The predicted CoPs `p_{k+1} … p_{k+N}` `[m]` of the last successful solve (Eq. 2).
    pub fn predicted_cops(&self) -> &[f64] {
        &self.cops
    }
    /// The constraints active at the last successful solve, each with its side (+1: lower bound, −1: upper
    /// bound) and its multiplier λ ≥ 0 (KKT: `∇J(U) = Σ λ_j σ_j D_jᵀ`, J the Eq. 3 cost with the 1/2 factors;
    /// units of J per unit of the constraint, `[1/m]` for a CoP, `[s³/m]` for a jerk).
    pub fn active_constraints(&self) -> impl Iterator<Item = (MpcConstraint, f64, f64)> + '_ {
        let n = self.model.qp.n;
        self.last_active.iter().map(move |a| {
            let c = if a.row < n {
                MpcConstraint::Cop(a.row)
            } else {
                MpcConstraint::Jerk(a.row - n)
            };
            (c, a.sign, a.lambda)
        })
    }

    fn solve_inner(
        &mut self,
        x0: &AxisState,
        p_ref: &[f64],
        lo: &[f64],
        hi: &[f64],
        warm: bool,
    ) -> Result<MpcSolveInfo, MpcError> {
        let model = Arc::clone(&self.model);
        let n = model.qp.n;
        let nn = 2 * n;
        check_inputs(n, x0, p_ref, lo, hi)?;
        let jmax = model.bounds.jerk_max;
        for i in 0..n {
            let f = model.qp.free_cop(x0, i);
            self.lo[i] = lo[i] - f;
            self.hi[i] = hi[i] - f;
            self.qe[i] = model.qp.q * (p_ref[i] - f);
            self.lo[n + i] = -jmax;
            self.hi[n + i] = jmax;
        }
        // D U⁰ = M[:, 0..N] (Q e).
        self.du.fill(0.0);
        axpy_many(
            &mut self.du,
            self.qe.iter().enumerate().map(|(c, &k)| (k, model.mcol(c))),
        );
        self.active.clear();
        self.is_active.fill(false);
        let mut warm_kept = 0;
        let crash = warm && self.warm.is_empty();
        self.crash.clear();
        if crash {
            // Crash start: no previous active set, so guess the constraints the unconstrained optimum violates
            // (at most N of them; the warm start drops the dependent ones and those with negative multipliers).
            for j in 0..nn {
                if self.crash.len() == n {
                    break;
                }
                if self.du[j] < self.lo[j] - model.tol[j] {
                    self.crash.push(Active {
                        row: j,
                        sign: 1.0,
                        lambda: 0.0,
                    });
                } else if self.du[j] > self.hi[j] + model.tol[j] {
                    self.crash.push(Active {
                        row: j,
                        sign: -1.0,
                        lambda: 0.0,
                    });
                }
            }
        }
        if warm {
            warm_kept = self.warm_start(&model, crash);
        }
        let max_iter = 10 * nn;
        let mut iterations = 0;
        'outer: loop {
            // The most violated constraint, by H-norm distance.
            let mut best: Option<(usize, f64)> = None;
            let mut best_v = 0.0;
            for j in 0..nn {
                if self.is_active[j] {
                    continue;
                }
                let (viol, sign) = if self.du[j] < self.lo[j] - model.tol[j] {
                    (self.lo[j] - self.du[j], 1.0)
                } else if self.du[j] > self.hi[j] + model.tol[j] {
                    (self.du[j] - self.hi[j], -1.0)
                } else {
                    continue;
                };
                let v = viol * model.inv_norm[j];
                if v > best_v {
                    best_v = v;
                    best = Some((j, sign));
                }
            }
            let Some((p, sp)) = best else { break };
            let mut lambda_p = 0.0;
            loop {
                iterations += 1;
                if iterations > max_iter {
                    return Err(MpcError::MaxIterations { iterations });
                }
                let m_p = model.mcol(p);
                let ma = self.active.len();
                // v = N_Aᵀ H⁻¹ n_p; l = L⁻¹ v (kept in v); r = L⁻ᵀ l.
                for (k, a) in self.active.iter().enumerate() {
                    self.v[k] = a.sign * sp * m_p[a.row];
                }
                forward_solve(&self.chol, n, ma, &mut self.v);
                self.r[..ma].copy_from_slice(&self.v[..ma]);
                backward_solve(&self.chol, n, ma, &mut self.r);
                let m_pp = m_p[p];
                let pivot = m_pp - dot(&self.v[..ma], &self.v[..ma]);
                let dependent = pivot <= DEPENDENCY_TOL * m_pp || ma == n;
                // Partial step: the first active multiplier to reach zero.
                let mut t1 = f64::INFINITY;
                let mut drop = None;
                for (k, a) in self.active.iter().enumerate() {
                    if self.r[k] > 0.0 {
                        let t = a.lambda / self.r[k];
                        if t < t1 {
                            t1 = t;
                            drop = Some(k);
                        }
                    }
                }
                let s_p = if sp > 0.0 {
                    self.du[p] - self.lo[p]
                } else {
                    self.hi[p] - self.du[p]
                };
                let t2 = if dependent {
                    f64::INFINITY
                } else {
                    (-s_p / pivot).max(0.0)
                };
                if t1.is_infinite() && t2.is_infinite() {
                    return Err(MpcError::Infeasible {
                        constraint: Some(if p < n {
                            MpcConstraint::Cop(p)
                        } else {
                            MpcConstraint::Jerk(p - n)
                        }),
                    });
                }
                let t = t1.min(t2);
                // The primal moves by t z even in the (numerically) dependent case, where z is ~0: D U stays
                // exactly the D U⁰ + Σ λ σ M[:, i] of the multipliers, whatever the dependency threshold decided.
                if t > 0.0 {
                    // D z = σ_p M[:, p] − Σ σ_j r_j M[:, i_j].
                    self.dz.copy_from_slice(m_p);
                    if sp < 0.0 {
                        self.dz.iter_mut().for_each(|x| *x = -*x);
                    }
                    axpy_many(
                        &mut self.dz,
                        (self.active.iter().zip(&self.r))
                            .map(|(a, r)| (-a.sign * r, model.mcol(a.row))),
                    );
                    axpy(&mut self.du, t, &self.dz);
                }
                for (k, a) in self.active.iter_mut().enumerate() {
                    a.lambda -= t * self.r[k];
                }
                lambda_p += t;
                if t2 <= t1 {
                    // Full step: p joins the active set; its Cholesky row is l = v, pivot √(M_pp − lᵀl).
                    let row = &mut self.chol[ma * n..ma * n + ma + 1];
                    row[..ma].copy_from_slice(&self.v[..ma]);
                    row[ma] = pivot.sqrt();
                    self.active.push(Active {
                        row: p,
                        sign: sp,
                        lambda: lambda_p,
                    });
                    self.is_active[p] = true;
                    continue 'outer;
                }
                // t1 < t2 implies a constraint to drop, unless a NaN got in.
                let Some(k) = drop else {
                    return Err(MpcError::Numerical { iterations });
                };
                self.drop_active(k);
            }
        }
        // U = U⁰ + Σ λ_j σ_j W[:, i_j]; CoPs = P_x x̂ + (D U)[0..N]; both into the scratch `dz` (jerks, then
        // CoPs), so that a numerical failure keeps the last solution.
        let (jerks, cops) = self.dz.split_at_mut(n);
        jerks.fill(0.0);
        let wcol = |j: usize| &model.w[j * n..(j + 1) * n];
        axpy_many(
            jerks,
            (self.qe.iter().enumerate().map(|(c, &k)| (k, wcol(c))))
                .chain(self.active.iter().map(|a| (a.lambda * a.sign, wcol(a.row)))),
        );
        for i in 0..n {
            cops[i] = self.du[i] + model.qp.free_cop(x0, i);
        }
        if !(jerks.iter().chain(cops.iter())).all(|v| v.is_finite()) {
            return Err(MpcError::Numerical { iterations });
        }
        self.jerks.copy_from_slice(jerks);
        self.cops.copy_from_slice(cops);
        self.jerk = self.jerks[0];
        self.warm.clear();
        self.warm.extend_from_slice(&self.active);
        self.last_active.clear();
        self.last_active.extend_from_slice(&self.active);
        Ok(MpcSolveInfo {
            status: MpcStatus::Solved,
            jerk: self.jerk,
            iterations,
            active: self.active.len(),
            warm_kept,
        })
    }

    /// Installs the warm start (`self.warm`, or `self.crash` if `crash`); returns how many constraints it kept.
    fn warm_start(&mut self, model: &ConstrainedMpcModel, crash: bool) -> usize {
        let n = model.qp.n;
        // Factor S row by row, skipping dependent rows.
        let count = if crash {
            self.crash.len()
        } else {
            self.warm.len()
        };
        for wi in 0..count {
            let cand = if crash { self.crash[wi] } else { self.warm[wi] };
            let ma = self.active.len();
            if ma == n || self.is_active[cand.row] {
                continue;
            }
            let m_p = model.mcol(cand.row);
            for (k, a) in self.active.iter().enumerate() {
                self.v[k] = a.sign * cand.sign * m_p[a.row];
            }
            forward_solve(&self.chol, n, ma, &mut self.v);
            let pivot = m_p[cand.row] - dot(&self.v[..ma], &self.v[..ma]);
            if pivot <= DEPENDENCY_TOL * m_p[cand.row] {
                continue;
            }
            let row = &mut self.chol[ma * n..ma * n + ma + 1];
            row[..ma].copy_from_slice(&self.v[..ma]);
            row[ma] = pivot.sqrt();
            self.active.push(Active {
                lambda: 0.0,
                ..cand
            });
            self.is_active[cand.row] = true;
        }
        // λ = S⁻¹(−s_A), dropping the most negative multiplier until all are ≥ 0.
        loop {
            let ma = self.active.len();
            if ma == 0 {
                return 0;
            }
            for (k, a) in self.active.iter().enumerate() {
                let s = if a.sign > 0.0 {
                    self.du[a.row] - self.lo[a.row]
                } else {
                    self.hi[a.row] - self.du[a.row]
                };
                self.r[k] = -s;
            }
            forward_solve(&self.chol, n, ma, &mut self.r);
            backward_solve(&self.chol, n, ma, &mut self.r);
            let (kmin, lmin) =
                self.r[..ma]
                    .iter()
                    .copied()
                    .enumerate()
                    .fold(
                        (0, f64::INFINITY),
                        |b, (k, l)| if l < b.1 { (k, l) } else { b },
                    );
            if lmin >= 0.0 {
                break;
            }
            self.drop_active(kmin);
        }
        let ma = self.active.len();
        for (a, &l) in self.active.iter_mut().zip(&self.r) {
            a.lambda = l;
        }
        axpy_many(
            &mut self.du,
            self.active
                .iter()
                .map(|a| (a.lambda * a.sign, model.mcol(a.row))),
        );
        ma
    }

    /// Removes active constraint k: delete row and column k of S's Cholesky factor, then restore the trailing
    /// block by a rank-one update with the deleted column.
    fn drop_active(&mut self, k: usize) {
        let n = self.model.qp.n;
        let ma = self.active.len();
        let row = self.active.remove(k).row;
        self.is_active[row] = false;
        let l = &mut self.chol;
        for i in k + 1..ma {
            self.x_rank[i - 1] = l[i * n + k];
            for c in 0..i {
                let src = if c < k { c } else { c + 1 };
                l[(i - 1) * n + c] = l[i * n + src];
            }
        }
        // Rank-one update of the trailing (ma−1−k) block: L₂L₂ᵀ + x xᵀ.
        for j in k..ma - 1 {
            let ljj = l[j * n + j];
            let xj = self.x_rank[j];
            let rr = ljj.hypot(xj);
            let (c, s) = (rr / ljj, xj / ljj);
            l[j * n + j] = rr;
            for i in j + 1..ma - 1 {
                let lij = (l[i * n + j] + s * self.x_rank[i]) / c;
                self.x_rank[i] = c * self.x_rank[i] - s * lij;
                l[i * n + j] = lij;
            }
        }
    }
}

crate::mpc::impl_jerk_mpc!(ConstrainedMpc);

impl std::fmt::Debug for ConstrainedMpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConstrainedMpc")
            .field("model", &self.model)
            .field("jerk", &self.jerk)
            .field("active", &self.last_active.len())
            .finish_non_exhaustive()
    }
}

fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// `y += Σ a_k x_k`, four columns per pass over y (one load and store of y per four columns); zero
/// coefficients are skipped.
fn axpy_many<'a>(y: &mut [f64], terms: impl Iterator<Item = (f64, &'a [f64])>) {
    let empty: &[f64] = &[];
    let mut buf = [(0.0, empty); 4];
    let mut k = 0;
    for t in terms.filter(|t| t.0 != 0.0) {
        buf[k] = t;
        k += 1;
        if k == 4 {
            let n = y.len();
            let (x0, x1, x2, x3) = (
                &buf[0].1[..n],
                &buf[1].1[..n],
                &buf[2].1[..n],
                &buf[3].1[..n],
            );
            let (a0, a1, a2, a3) = (buf[0].0, buf[1].0, buf[2].0, buf[3].0);
            for i in 0..n {
                y[i] += a0 * x0[i] + a1 * x1[i] + a2 * x2[i] + a3 * x3[i];
            }
            k = 0;
        }
    }
    for &(a, x) in &buf[..k] {
        axpy(y, a, x);
    }
}

/// Dot product with four independent partial sums (the adds pipeline instead of waiting on one another).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut s = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        s[0] += x[0] * y[0];
        s[1] += x[1] * y[1];
        s[2] += x[2] * y[2];
        s[3] += x[3] * y[3];
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

/// Solves `L y = b` in place for the leading m × m block of the row-major (stride `ld`) lower factor.
fn forward_solve(l: &[f64], ld: usize, m: usize, b: &mut [f64]) {
    for i in 0..m {
        let row = &l[i * ld..i * ld + i];
        let s = b[i] - dot(row, &b[..i]);
        b[i] = s / l[i * ld + i];
    }
}

/// Solves `Lᵀ y = b` in place for the leading m × m block.
fn backward_solve(l: &[f64], ld: usize, m: usize, b: &mut [f64]) {
    for i in (0..m).rev() {
        let bi = b[i] / l[i * ld + i];
        b[i] = bi;
        for k in 0..i {
            b[k] -= l[i * ld + k] * bi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Factor S of the active rows from scratch (row by row, as `warm_start`).
    fn refactor(mpc: &mut ConstrainedMpc) {
        let model = Arc::clone(&mpc.model);
        let n = model.qp.n;
        let act = mpc.active.clone();
        mpc.active.clear();
        for cand in act {
            let ma = mpc.active.len();
            let m_p = model.mcol(cand.row);
            for (k, a) in mpc.active.iter().enumerate() {
                mpc.v[k] = a.sign * cand.sign * m_p[a.row];
            }
            forward_solve(&mpc.chol, n, ma, &mut mpc.v);
            let pivot = m_p[cand.row] - dot(&mpc.v[..ma], &mpc.v[..ma]);
            let row = &mut mpc.chol[ma * n..ma * n + ma + 1];
            row[..ma].copy_from_slice(&mpc.v[..ma]);
            row[ma] = pivot.sqrt();
            mpc.active.push(cand);
        }
    }

    /// Deleting constraint k by the rank-one update gives the factor of S without row/column k.
    #[test]
    fn drop_active_equals_refactorisation() {
        let s = MpcSettings {
            horizon: 16,
            ..MpcSettings::default()
        };
        let mut mpc = ConstrainedMpc::new(s, MpcBounds { jerk_max: 50.0 }).unwrap();
        let rows = [
            (2, 1.0),
            (20, -1.0),
            (5, -1.0),
            (9, 1.0),
            (17, 1.0),
            (14, -1.0),
            (26, 1.0),
        ];
        for k in 0..rows.len() {
            mpc.active = rows
                .iter()
                .map(|&(row, sign)| Active {
                    row,
                    sign,
                    lambda: 1.0,
                })
                .collect();
            refactor(&mut mpc);
            mpc.drop_active(k);
            let n = 16;
            let ma = mpc.active.len();
            let dropped: Vec<f64> = (0..ma)
                .flat_map(|i| mpc.chol[i * n..i * n + i + 1].to_vec())
                .collect();
            refactor(&mut mpc);
            let fresh: Vec<f64> = (0..ma)
                .flat_map(|i| mpc.chol[i * n..i * n + i + 1].to_vec())
                .collect();
            for (a, b) in dropped.iter().zip(&fresh) {
                // Givens rotations on a well-conditioned 6 × 6 factor: 1e-12 relative.
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "drop {k}: {dropped:?} vs {fresh:?}"
                );
            }
        }
    }
}
