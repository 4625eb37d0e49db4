//! The constrained LIPM MPC solved by clarabel (interior point): the reference for [`crate::ConstrainedMpc`].
//!
//! Two formulations of the same QP (Eq. 3 with the CoP box and the jerk bounds), chosen by [`QpForm`]:
//! - [`QpForm::Sparse`]: variables `z = [u_0 … u_{N−1}, x̂_1 … x̂_N]` (4N), Eq. (1) as 3N equalities, objective
//!   `½R Σ u_i² + ½Q Σ (C x̂_i − p^ref_i)²`, inequalities `lo_i ≤ C x̂_i ≤ hi_i`, `|u_i| ≤ j_max`;
//! - [`QpForm::Condensed`]: the jerks only (N), the dense Hessian `H = Q P_uᵀP_u + R I` and the rows
//!   `±P_u`, `±I` of [`crate::mpc_qp`].
//!
//! The structure and the symbolic factorisation are set up once; each solve only updates q and b.

use biped_core::Range;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};

use crate::error::SettingsError;
use crate::mpc::{AxisState, MpcError, MpcSettings, MpcSolveInfo, MpcStatus, check_inputs};
use crate::mpc_qp::{CondensedQp, MpcBounds};

/// Which QP clarabel is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpForm {
    /// States as variables, Eq. (1) as equality constraints (banded, 4N variables).
    Sparse,
    /// Jerks only, dense N × N Hessian and dense CoP rows.
    Condensed,
}

/// The constrained MPC of Eq. (3) solved by clarabel, one axis.
pub struct ClarabelMpc {
    settings: MpcSettings,
    form: QpForm,
    qp: CondensedQp,
    solver: DefaultSolver<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    jerk: f64,
    jerks: Vec<f64>,
    cops: Vec<f64>,
}

impl ClarabelMpc {
    /// Sets the QP up with interior-point tolerances 1e-8 (clarabel's defaults).
    ///
    /// # Errors
    /// [`SettingsError`] for bad settings or bounds, or a solver setup failure.
    pub fn new(
        settings: MpcSettings,
        bounds: MpcBounds,
        form: QpForm,
    ) -> Result<Self, SettingsError> {
        Self::with_tolerance(settings, bounds, form, 1e-8)
    }

    /// Sets the QP up with gap and feasibility tolerances `tol` (in [1e-12, 1e-3]).
    ///
    /// # Errors
    /// [`SettingsError`] for bad settings, bounds or tolerance, or a solver setup failure.
    pub fn with_tolerance(
        settings: MpcSettings,
        bounds: MpcBounds,
        form: QpForm,
        tol: f64,
    ) -> Result<Self, SettingsError> {
        settings.validate()?;
        bounds.validate()?;
        Range::closed(1e-12, 1e-3).check("tol", tol)?;
        let qp = CondensedQp::new(&settings);
        let (p, a, b, cones, nz) = match form {
            QpForm::Sparse => sparse_problem(&settings, bounds),
            QpForm::Condensed => condensed_problem(&qp, bounds),
        };
        let q = vec![0.0; nz];
        let st = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .max_iter(50)
            .build()
            .map_err(|e| SettingsError::Solver {
                reason: format!("{e:?}"),
            })?;
        let solver =
            DefaultSolver::new(&p, &q, &a, &b, &cones, st).map_err(|e| SettingsError::Solver {
                reason: format!("{e:?}"),
            })?;
        Ok(Self {
            settings,
            form,
            qp,
            solver,
            q,
            b,
            jerk: 0.0,
            jerks: vec![0.0; settings.horizon],
            cops: vec![0.0; settings.horizon],
        })
    }

    /// Solves the QP for state `x0`, references `p_ref` and CoP boxes `[lo_i, hi_i]` `[m]` (each of length N;
    /// index i applies to sample k+1+i): the family's solve ([`JerkMpc::solve`](crate::JerkMpc::solve)). `active` counts the
    /// inequalities whose multiplier exceeds their slack at the interior-point solution. On error the previous
    /// solution is kept.
    ///
    /// # Errors
    /// [`MpcError`]: bad lengths, non-finite inputs or an empty box (checked before clarabel runs), an
    /// infeasible QP ([`MpcError::Infeasible`] without a constraint: clarabel's certificate), numerical failure
    /// or no progress, the iteration limit (50), or another stop of clarabel.
    pub fn solve(
        &mut self,
        x0: &AxisState,
        p_ref: &[f64],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<MpcSolveInfo, MpcError> {
        let n = self.settings.horizon;
        check_inputs(n, x0, p_ref, lo, hi)?;
        let s = &self.settings;
        match self.form {
            QpForm::Sparse => {
                let (t, h) = (s.period, s.com_height / s.gravity);
                let c = [1.0, 0.0, -h];
                for i in 0..n {
                    for (k, ck) in c.iter().enumerate() {
                        self.q[n + 3 * i + k] = -s.q * ck * p_ref[i];
                    }
                }
                self.b[..3].copy_from_slice(&[
                    x0[0] + t * x0[1] + t * t / 2.0 * x0[2],
                    x0[1] + t * x0[2],
                    x0[2],
                ]);
                let eq = 3 * n;
                for i in 0..n {
                    self.b[eq + 2 * i] = hi[i];
                    self.b[eq + 2 * i + 1] = -lo[i];
                }
            }
            QpForm::Condensed => {
                // q = −Q P_uᵀ e with e = P^ref − P_x x̂; rows [P_u; −P_u] bound by hi − P_x x̂, −(lo − P_x x̂).
                let pu = &self.qp.pu_col;
                for j in 0..n {
                    let mut acc = 0.0;
                    for i in j..n {
                        acc += pu[i - j] * (p_ref[i] - self.qp.free_cop(x0, i));
                    }
                    self.q[j] = -s.q * acc;
                }
                for i in 0..n {
                    let f = self.qp.free_cop(x0, i);
                    self.b[i] = hi[i] - f;
                    self.b[n + i] = f - lo[i];
                }
            }
        }
        if self.solver.update_q(&self.q).is_err() || self.solver.update_b(&self.b).is_err() {
            return Err(MpcError::Solver {
                reason: "clarabel rejected the updated data",
                iterations: 0,
            });
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        let iterations = sol.iterations as usize;
        let status = match sol.status {
            SolverStatus::Solved => MpcStatus::Solved,
            SolverStatus::AlmostSolved => MpcStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(MpcError::Infeasible { constraint: None });
            }
            SolverStatus::MaxIterations => return Err(MpcError::MaxIterations { iterations }),
            SolverStatus::NumericalError | SolverStatus::InsufficientProgress => {
                return Err(MpcError::Numerical { iterations });
            }
            other => {
                return Err(MpcError::Solver {
                    reason: match other {
                        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                            "dual infeasible"
                        }
                        SolverStatus::MaxTime => "time limit",
                        SolverStatus::CallbackTerminated => "stopped by a callback",
                        _ => "not solved",
                    },
                    iterations,
                });
            }
        };
        // Inequality rows: after the 3N equalities of the sparse form, all rows of the condensed one.
        let first = match self.form {
            QpForm::Sparse => 3 * n,
            QpForm::Condensed => 0,
        };
        let active = (sol.z[first..].iter().zip(&sol.s[first..]))
            .filter(|(z, s)| z > s)
            .count();
        self.jerks.copy_from_slice(&sol.x[..n]);
        self.jerk = self.jerks[0];
        // Predicted CoPs (Eq. 2): P_x x̂ + P_u U.
        self.qp.pu_times(&self.jerks, &mut self.cops);
        for (i, c) in self.cops.iter_mut().enumerate() {
            *c += self.qp.free_cop(x0, i);
        }
        Ok(MpcSolveInfo {
            status,
            jerk: self.jerk,
            iterations,
            active,
            warm_kept: 0,
        })
    }
    /// The first jerk `[m/s³]` of the last successful solve.
    pub fn jerk(&self) -> f64 {
        self.jerk
    }
    /// The whole jerk sequence `U_k` of the last successful solve `[m/s³]`.
    pub fn jerks(&self) -> &[f64] {
        &self.jerks
    }
    /// The predicted CoPs `p_{k+1} … p_{k+N}` `[m]` of the last successful solve (Eq. 2 applied to
    /// [`Self::jerks`]).
    pub fn predicted_cops(&self) -> &[f64] {
        &self.cops
    }
    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }
}

crate::mpc::impl_jerk_mpc!(ClarabelMpc);

impl std::fmt::Debug for ClarabelMpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelMpc")
            .field("settings", &self.settings)
            .field("form", &self.form)
            .field("jerk", &self.jerk)
            .finish_non_exhaustive()
    }
}

type Problem = (
    CscMatrix<f64>,
    CscMatrix<f64>,
    Vec<f64>,
    Vec<SupportedConeT<f64>>,
    usize,
);

/// The sparse form: P, A, b (CoP rows filled per solve), cones, number of variables.
fn sparse_problem(settings: &MpcSettings, bounds: MpcBounds) -> Problem {
    let n = settings.horizon;
    let (t, h) = (settings.period, settings.com_height / settings.gravity);
    let nz = 4 * n;
    let xi = |i: usize| n + 3 * i; // column of x̂_{i+1}
    let c = [1.0, 0.0, -h];
    // Objective P (upper triangle): R on u, Q CᵀC on each x̂ block.
    let mut p_trip: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, settings.r)).collect();
    for i in 0..n {
        for a in 0..3 {
            for bb in a..3 {
                p_trip.push((xi(i) + a, xi(i) + bb, settings.q * c[a] * c[bb]));
            }
        }
    }
    let a_mat = [[1.0, t, t * t / 2.0], [0.0, 1.0, t], [0.0, 0.0, 1.0]];
    let b_vec = [t * t * t / 6.0, t * t / 2.0, t];
    let mut a_trip: Vec<(usize, usize, f64)> = Vec::new();
    for i in 0..n {
        for r in 0..3 {
            let row = 3 * i + r;
            a_trip.push((row, xi(i) + r, 1.0));
            a_trip.push((row, i, -b_vec[r]));
            if i > 0 {
                for (cc, &v) in a_mat[r].iter().enumerate() {
                    if v != 0.0 {
                        a_trip.push((row, xi(i - 1) + cc, -v));
                    }
                }
            }
        }
    }
    let eq = 3 * n;
    for i in 0..n {
        for (cc, &v) in c.iter().enumerate() {
            if v != 0.0 {
                a_trip.push((eq + 2 * i, xi(i) + cc, v));
                a_trip.push((eq + 2 * i + 1, xi(i) + cc, -v));
            }
        }
    }
    let jr = eq + 2 * n;
    for i in 0..n {
        a_trip.push((jr + 2 * i, i, 1.0));
        a_trip.push((jr + 2 * i + 1, i, -1.0));
    }
    let m = jr + 2 * n;
    let mut b = vec![0.0; m];
    for i in 0..n {
        b[eq + 2 * i] = 1e3;
        b[eq + 2 * i + 1] = 1e3;
        b[jr + 2 * i] = bounds.jerk_max;
        b[jr + 2 * i + 1] = bounds.jerk_max;
    }
    let cones = vec![ZeroConeT(eq), NonnegativeConeT(4 * n)];
    (
        csc_from_triplets(nz, nz, &p_trip),
        csc_from_triplets(m, nz, &a_trip),
        b,
        cones,
        nz,
    )
}

/// The condensed form: P = H (upper triangle), A = [P_u; −P_u; I; −I], b (CoP rows filled per solve).
fn condensed_problem(qp: &CondensedQp, bounds: MpcBounds) -> Problem {
    let n = qp.n;
    let mut p_trip = Vec::with_capacity(n * (n + 1) / 2);
    for b in 0..n {
        for a in 0..=b {
            p_trip.push((a, b, qp.hess[a * n + b]));
        }
    }
    let mut a_trip = Vec::with_capacity(n * (n + 1) + 2 * n);
    for i in 0..n {
        for j in 0..=i {
            a_trip.push((i, j, qp.pu_col[i - j]));
            a_trip.push((n + i, j, -qp.pu_col[i - j]));
        }
        a_trip.push((2 * n + i, i, 1.0));
        a_trip.push((3 * n + i, i, -1.0));
    }
    let mut b = vec![1e3; 4 * n];
    b[2 * n..].fill(bounds.jerk_max);
    (
        csc_from_triplets(n, n, &p_trip),
        csc_from_triplets(4 * n, n, &a_trip),
        b,
        vec![NonnegativeConeT(4 * n)],
        n,
    )
}

/// A CSC matrix from (row, col, value) triplets (duplicates summed).
pub(crate) fn csc_from_triplets(
    m: usize,
    n: usize,
    trip: &[(usize, usize, f64)],
) -> CscMatrix<f64> {
    let mut t = trip.to_vec();
    t.sort_by_key(|e| (e.1, e.0));
    let mut colptr = vec![0usize; n + 1];
    let mut rowval = Vec::with_capacity(t.len());
    let mut nzval: Vec<f64> = Vec::with_capacity(t.len());
    let mut last: Option<(usize, usize)> = None;
    for &(r, c, v) in &t {
        if last == Some((r, c)) {
            *nzval.last_mut().expect("a previous entry exists") += v;
            continue;
        }
        rowval.push(r);
        nzval.push(v);
        colptr[c + 1] += 1;
        last = Some((r, c));
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}
