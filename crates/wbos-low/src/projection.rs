//! The contact-consistent projection and the task torques of the WBOS framework (Eq. 40–42), for any number
//! of contact constraints `k` and tasks `m ≤ n_a`, without allocation after [`Projection::new`].
//!
//! With `A` the mass matrix, `h = b + g`, the contact Jacobian `J_c` (k × nv) and `S` the selection of the
//! `n_a` actuated velocities:
//!
//! - `Λ_c = (J_c A⁻¹ J_cᵀ)⁻¹`, `J̄_c = A⁻¹ J_cᵀ Λ_c`, `N_c = I − J̄_c J_c` (Eq. 40);
//! - the constrained dynamics `A q̈ + N_cᵀ h + J_cᵀ Λ_c J̇_c q̇ = (S N_c)ᵀ τ` (Eq. 40), so
//!   `q̈ = W τ + q̈₀` with `W = A⁻¹ (S N_c)ᵀ = N_c A⁻¹ Sᵀ` and `q̈₀ = −N_c A⁻¹ h − A⁻¹ J_cᵀ Λ_c J̇_c q̇`;
//! - `Φ = (S N_c) A⁻¹ (S N_c)ᵀ = S W` (Eq. 42), the dynamically consistent inverse
//!   `(S N_c)‾ = A⁻¹ (S N_c)ᵀ Φ⁺ = W Φ⁺`, and `J* = J (S N_c)‾` (Eq. 42);
//! - `Λ* = (J* Φ J*ᵀ)⁻¹`, `p* = Λ* J N_c A⁻¹ g`, `μ* = Λ* (J N_c A⁻¹ b + J A⁻¹ J_cᵀ Λ_c J̇_c q̇ − J̇ q̇)`
//!   (Eq. 42, written out: the paper's `J* Φ b` is this term mapped through the actuated space);
//! - `F = Λ* u + μ* + p*` (Eq. 41) and `τ = J*ᵀ F`.
//!
//! Then `J q̈ + J̇ q̇ = u` exactly whenever `J*` has full row rank. `Φ` is rank-deficient in double support
//! (one internal-force direction between the feet): its Moore–Penrose pseudo-inverse (Jacobi eigen-
//! decomposition, relative threshold) keeps the result exact. When `J* Φ J*ᵀ` is near singular (a straight knee
//! makes the CoM-height task singular) `Λ*` is the damped inverse `(J* Φ J*ᵀ + δ² I)⁻¹` with
//! `δ² = damping · max diag(J* Φ J*ᵀ)`, and the status says so.

use biped_core::Range;
use nalgebra::{DMatrix, DVector};

use crate::error::SettingsError;

use crate::deflation::{DeflationWork, rank_one_deficient_pinv};
use crate::direct::DirectSolve;
use crate::gram::{
    Blocks, column_ranges, contact_backward, contact_forward, forward_solve_rows, gram_upper,
    partial_cholesky,
};
use crate::linalg::{
    backward_solve_recip, cholesky_in_place_recip, cholesky_solve_rows, forward_solve_fixed,
    forward_solve_recip, symmetric_pinv,
};

/// Most tasks of the fixed-width row kernels (the controller has 6, or 8 with the yaw tasks); more tasks
/// take the column-by-column path.
const ROW_TASKS: usize = 8;

/// How the last projection was solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolveStatus {
    /// Every inverse was a regular inverse: tasks are met exactly.
    Exact,
    /// `Φ` was rank-deficient and its pseudo-inverse was used (expected in double support): still exact.
    PseudoInverse {
        /// Rank of `Φ` kept.
        rank: usize,
    },
    /// `J* Φ J*ᵀ` was near singular: `Λ*` is the damped inverse; tasks are met only approximately.
    Damped {
        /// Smallest / largest Cholesky pivot ratio squared of `J* Φ J*ᵀ` (0 when the factorisation failed).
        conditioning: f64,
    },
    /// The computation failed (mass matrix or contact space not positive definite, non-finite input).
    Failed(FailReason),
}

/// Why a projection failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailReason {
    /// `A` is not positive definite (or has non-finite entries).
    MassMatrix,
    /// `J_c A⁻¹ J_cᵀ` is singular: the contact constraints are redundant.
    ContactSpace,
    /// `Φ` is zero: no actuator acts on the constrained system.
    NoActuation,
    /// A non-finite number in an input or a result, or an input smaller than its stated size (`k`, `m`, `nv`)
    /// or than the workspace's capacity.
    NonFinite,
    /// `WbosController::compute_prepared` was called without a successful `prepare` of the tick's state.
    NotPrepared,
}

/// Settings of the numerical treatment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectionSettings {
    /// Eigenvalues of `Φ` below this fraction of the largest are treated as zero [-]. Range (0, 1e-3];
    /// default 1e-6. Why: `Φ` is computed through `A⁻¹` with cond(A) ≈ 1e6 (the 0.2 kg feet), so its entries
    /// carry ≈ 1e6 ε ≈ 2e-10 relative rounding, and the structural zero eigenvalue of double support shows up
    /// at 1e-17 … 1e-9 of the largest; inverting it (a regular tolerance of 1e-9 let one through in about
    /// 1 of 3000 random states) injects a spurious internal force and breaks the tasks. Genuine eigenvalues
    /// of random double-support states lie above 6e-3 of the largest, so 1e-6 leaves three orders of margin
    /// on both sides.
    pub phi_rank_tol: f64,
    /// If (min pivot / max pivot)² of `J* Φ J*ᵀ` is below this, `Λ*` is damped [-]. Range (0, 1e-2];
    /// default 1e-10.
    pub singular_threshold: f64,
    /// Damping `δ² / max diag(J* Φ J*ᵀ)` of the damped inverse [-]. Range (0, 1]; default 1e-6.
    pub damping: f64,
    /// Solve the square case (`m = n_a`: single support) and the case of one internal force (`m = n_a − 1`:
    /// double support) directly (module [`crate::direct`]): the same torques by one elimination on the
    /// constrained dynamics, without `Φ`, `μ*`, `p*`. Default true.
    pub direct_route: bool,
    /// The direct route declines (and the general route solves) when a scaled pivot of its
    /// elimination is below this fraction of the largest [-]. Range (0, 1e-2]; default 3e-4, chosen so that
    /// it declines every state the general route damps (test `direct_route`).
    pub direct_pivot_tol: f64,
}

impl Default for ProjectionSettings {
    fn default() -> Self {
        Self {
            phi_rank_tol: 1e-6,
            singular_threshold: 1e-10,
            damping: 1e-6,
            direct_route: true,
            direct_pivot_tol: 3e-4,
        }
    }
}

impl ProjectionSettings {
    /// Checks the ranges documented on the fields.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first field outside its range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::open_closed(0.0, 1e-3).check("phi_rank_tol", self.phi_rank_tol)?;
        Range::open_closed(0.0, 1e-2).check("singular_threshold", self.singular_threshold)?;
        Range::open_closed(0.0, 1.0).check("damping", self.damping)?;
        Range::open_closed(0.0, 1e-2).check("direct_pivot_tol", self.direct_pivot_tol)?;
        Ok(())
    }
}

/// Inputs of one projection (all from the dynamics at the current state).
#[derive(Debug, Clone, Copy)]
pub struct ProjectionInput<'a> {
    /// Mass matrix `A` (nv × nv).
    pub mass_matrix: &'a DMatrix<f64>,
    /// `b + g` (nv).
    pub bias: &'a DVector<f64>,
    /// `g` (nv).
    pub gravity: &'a DVector<f64>,
    /// Contact Jacobian, first `k` rows used (≥ k × nv).
    pub jc: &'a DMatrix<f64>,
    /// `J̇_c v`, first `k` entries.
    pub jc_dot_v: &'a DVector<f64>,
    /// Number of contact constraints `k`.
    pub k: usize,
    /// Task Jacobian, first `m` rows used.
    pub jt: &'a DMatrix<f64>,
    /// `J̇ v` of the tasks, first `m` entries.
    pub jt_dot_v: &'a DVector<f64>,
    /// Commanded task accelerations `u`, first `m` entries.
    pub u: &'a DVector<f64>,
    /// Number of tasks `m`.
    pub m: usize,
}

/// Workspace and results of the projection. Results are valid for the first `k`, `m` rows of the last call.
///
/// **How it is computed.** Every product `X A⁻¹ Yᵀ` of the equations above is an entry of the Gram matrix
/// `M = R A⁻¹ Rᵀ` of the stack `R = [J_c; J; hᵀ; gᵀ; S]`, formed by one batched forward substitution with
/// `A = L Lᵀ` (module `gram`). `k` Cholesky steps on `M` give `M' = R N_c A⁻¹ Rᵀ`, so `Φ = M'_SS`,
/// `J W = M'_JS`, `J q̈_g = −M'_Jg`, `J q̈₀ = −M'_Jh − Zᵀ L_G⁻¹ J̇_c v` (`G = J_c A⁻¹ J_cᵀ = L_G L_Gᵀ`,
/// `Z = L_G⁻¹ M_c·`), the contact force `f = −L_G⁻ᵀ (Z_S τ − Z_h + L_G⁻¹ J̇_c v)`, and the one full solve
/// left is the prediction `q̈ = L⁻ᵀ (Ŝ τ − ĥ + Ĵ_c f)` (from `A q̈ + h = Sᵀ τ + J_cᵀ f`). No `nv × nv`
/// inverse, no `nv × n_a` matrix `W` and no `Λ_c` is formed.
#[derive(Debug, Clone)]
pub struct Projection {
    nv: usize,
    actuated: Vec<usize>,
    settings: ProjectionSettings,
    l_a: DMatrix<f64>,
    /// `1 / L_ii` of `l_a`, of `L_Φ` and of the factor of `Ω` (linalg `cholesky_in_place_recip`).
    recip_a: Vec<f64>,
    recip_phi: Vec<f64>,
    recip_omega: Vec<f64>,
    /// `Y = L_Φ⁻¹ JWᵀ` row-major (n_a rows of up to [`ROW_TASKS`] tasks) on the Cholesky path.
    y_rows: Vec<[f64; ROW_TASKS]>,
    /// Right-hand sides `J q̈_g`, `ẍ₀`, `u − ẍ₀` of the three `Λ*` solves, row-major (m).
    rhs3: Vec<[f64; 3]>,
    /// Row stride of `r_hat` and `gram`: the most columns of the stack, `k_max + n_a + m_max + 2`.
    stride: usize,
    /// `R̂ = L⁻¹ Rᵀ` (nv × r, row-major).
    r_hat: Vec<f64>,
    /// Needed entries of `M`, then of its partial Cholesky factorisation (r × r, row-major upper triangle).
    gram: Vec<f64>,
    /// The needed column range of every row of `gram` (module `gram`, [`column_ranges`]).
    cols: Vec<(usize, usize)>,
    /// `L_G⁻¹ J̇_c v` (k).
    w_c: Vec<f64>,
    /// `active[i]`: actuated dofs `≤ i` when the actuated dofs are sorted, else `n_a` (module `gram`).
    active: Vec<usize>,
    /// `Φ` (n_a × n_a).
    pub phi: DMatrix<f64>,
    /// `L_Φ` (`Φ = L_Φ L_Φᵀ`) when `Φ` is well conditioned, else `Φ⁺` (n_a × n_a).
    phi_fact: DMatrix<f64>,
    scratch: DMatrix<f64>,
    vecs: DMatrix<f64>,
    deflation: DeflationWork,
    /// `(J W)ᵀ` (n_a × m), and `L_Φ⁻¹ (J W)ᵀ` or `J*ᵀ` (n_a × m): columns are tasks.
    jwt: DMatrix<f64>,
    jst: DMatrix<f64>,
    /// `Ω = J* Φ J*ᵀ` (m × m), whose inverse is `Λ*` (Eq. 42).
    omega: DMatrix<f64>,
    /// `μ*` (m).
    pub mu_star: DVector<f64>,
    /// `p*` (m).
    pub p_star: DVector<f64>,
    /// `F = Λ* u + μ* + p*` (m).
    pub force: DVector<f64>,
    /// Torques of the actuated joints (n_a) [N·m].
    pub tau: DVector<f64>,
    /// Predicted generalized acceleration `q̈` of the constrained dynamics (nv).
    pub qdd: DVector<f64>,
    /// Contact force implied, first `k` entries: `f = −Λ_c (J_c A⁻¹ (Sᵀ τ − h) + J̇_c v)` `[N]`.
    pub contact_force: DVector<f64>,
    xdd0: DVector<f64>,
    tmpk: DVector<f64>,
    tmpm: DVector<f64>,
    /// Status of the last call.
    pub status: SolveStatus,
    /// Which route the last successful call took. After [`Route::Direct`], `tau`, `qdd` and
    /// `contact_force` are that call's; `phi`, `mu_star`, `p_star` and `force` still hold the last
    /// operational-space solve's.
    pub route: Route,
    direct: DirectSolve,
}

/// The route of a projection solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// Eq. 40–42 written out: `Φ`, `J*`, `Λ*`, `μ*`, `p*`, `F`, `τ = J*ᵀ F`.
    OperationalSpace,
    /// The square case (`m = n_a`) or one internal force (`m = n_a − 1`) by one elimination on the
    /// constrained dynamics (module [`crate::direct`]): the same torques.
    Direct,
}

impl Projection {
    /// Workspace for `nv` velocities, the actuated velocity indices `actuated` (into v), and at most
    /// `max_contacts` constraints and `max_tasks` tasks.
    pub fn new(
        nv: usize,
        actuated: &[usize],
        max_contacts: usize,
        max_tasks: usize,
        settings: ProjectionSettings,
    ) -> Self {
        let na = actuated.len();
        let (kk, mm) = (max_contacts.max(1), max_tasks.max(1));
        let stride = kk + na + mm + 2;
        Self {
            nv,
            actuated: actuated.to_vec(),
            settings,
            l_a: DMatrix::zeros(nv, nv),
            recip_a: vec![0.0; nv],
            recip_phi: vec![0.0; na],
            recip_omega: vec![0.0; mm],
            rhs3: vec![[0.0; 3]; mm],
            y_rows: vec![[0.0; ROW_TASKS]; na],
            stride,
            r_hat: vec![0.0; nv * stride],
            gram: vec![0.0; stride * stride],
            cols: vec![(0, 0); stride],
            w_c: vec![0.0; kk],
            // Unsorted dofs (never from the controller) fall back to dense rows.
            active: (0..nv)
                .map(|i| {
                    if actuated.is_sorted() {
                        actuated.iter().filter(|&&d| d <= i).count()
                    } else {
                        na
                    }
                })
                .collect(),
            phi: DMatrix::zeros(na, na),
            phi_fact: DMatrix::zeros(na, na),
            scratch: DMatrix::zeros(na.max(mm), na.max(mm)),
            vecs: DMatrix::zeros(na, na),
            deflation: DeflationWork::new(na),
            jwt: DMatrix::zeros(na, mm),
            jst: DMatrix::zeros(na, mm),
            omega: DMatrix::zeros(mm, mm),
            mu_star: DVector::zeros(mm),
            p_star: DVector::zeros(mm),
            force: DVector::zeros(mm),
            tau: DVector::zeros(na),
            qdd: DVector::zeros(nv),
            contact_force: DVector::zeros(kk),
            xdd0: DVector::zeros(mm),
            tmpk: DVector::zeros(kk),
            tmpm: DVector::zeros(mm),
            status: SolveStatus::Exact,
            route: Route::OperationalSpace,
            direct: DirectSolve::new(nv, actuated, kk),
        }
    }

    /// Number of actuated velocities `n_a`.
    pub fn n_actuated(&self) -> usize {
        self.actuated.len()
    }

    /// Runs Eq. 40–42 and the torque law; returns the status (also stored in `self.status`). On failure the
    /// torques are left as they were.
    pub fn solve(&mut self, inp: &ProjectionInput<'_>) -> SolveStatus {
        match self.solve_direct(inp) {
            Some(status) => status,
            None => self.solve_general(inp),
        }
    }

    /// The direct route alone (module [`crate::direct`]), when `direct_route` is on: `Some(status)` when it
    /// solved, `None` when it declined (nothing changed then; [`Self::solve_general`] solves). It does not
    /// read `inp.gravity`.
    pub fn solve_direct(&mut self, inp: &ProjectionInput<'_>) -> Option<SolveStatus> {
        if self.settings.direct_route && self.fits(inp) {
            let na = self.actuated.len();
            if let Some(internal) = self.direct.solve(
                inp,
                self.nv,
                &self.actuated,
                self.settings.direct_pivot_tol,
                self.tau.as_mut_slice(),
                self.qdd.as_mut_slice(),
                self.contact_force.as_mut_slice(),
            ) {
                self.route = Route::Direct;
                self.status = if internal == 0 {
                    SolveStatus::Exact
                } else {
                    SolveStatus::PseudoInverse {
                        rank: na - internal,
                    }
                };
                return Some(self.status);
            }
        }
        None
    }

    /// The general (operational-space) route of Eq. 40–42 alone, whatever `direct_route` says; returns
    /// the status (also stored in `self.status`). On failure the torques are left as they were.
    pub fn solve_general(&mut self, inp: &ProjectionInput<'_>) -> SolveStatus {
        self.status = self.solve_inner(inp);
        if !matches!(self.status, SolveStatus::Failed(_)) {
            self.route = Route::OperationalSpace;
        }
        self.status
    }

    /// The input's sizes fit the workspace and are what it states (`k`, `m`, `nv`), and its vectors are
    /// long enough: otherwise a slice copy would read across a matrix's columns.
    fn fits(&self, inp: &ProjectionInput<'_>) -> bool {
        let nv = self.nv;
        let fits = |a: &DMatrix<f64>, rows: usize| a.nrows() >= rows && a.ncols() >= nv;
        inp.k <= self.w_c.len()
            && inp.m <= self.xdd0.len()
            && fits(inp.mass_matrix, nv)
            && fits(inp.jc, inp.k)
            && fits(inp.jt, inp.m)
            && inp.bias.len() >= nv
            && inp.jc_dot_v.len() >= inp.k
            && inp.jt_dot_v.len() >= inp.m
            && inp.u.len() >= inp.m
    }

    fn solve_inner(&mut self, inp: &ProjectionInput<'_>) -> SolveStatus {
        let nv = self.nv;
        let na = self.actuated.len();
        let (k, m) = (inp.k, inp.m);
        // Sizes the slice copies below rely on (a short matrix would be read across its columns).
        if !self.fits(inp) {
            return SolveStatus::Failed(FailReason::NonFinite);
        }
        // A = L Lᵀ.
        let (lda, ldm) = (self.l_a.nrows(), inp.mass_matrix.nrows());
        let (la, ma) = (self.l_a.as_mut_slice(), inp.mass_matrix.as_slice());
        for c in 0..nv {
            la[c * lda + c..c * lda + nv].copy_from_slice(&ma[c * ldm + c..c * ldm + nv]);
        }
        if cholesky_in_place_recip(&mut self.l_a, nv, &mut self.recip_a).is_none() {
            return SolveStatus::Failed(FailReason::MassMatrix);
        }
        // R̂ = L⁻¹ Rᵀ for R = [J_c; J; hᵀ; gᵀ; S], then the needed entries of M = R̂ᵀ R̂ and k Cholesky
        // steps on it (module `gram`): the trailing block is M' = R N_c A⁻¹ Rᵀ.
        let blocks = Blocks { k, na, m };
        let (st, r) = (self.stride, blocks.r());
        // Column i of J_c (of J) holds entry i of every contact (task) row, contiguously.
        let (ldc, ldt) = (inp.jc.nrows(), inp.jt.nrows());
        let (jc, jt) = (inp.jc.as_slice(), inp.jt.as_slice());
        for i in 0..nv {
            let row = &mut self.r_hat[i * st..i * st + r];
            row[..k].copy_from_slice(&jc[i * ldc..i * ldc + k]);
            row[blocks.t0()..blocks.t0() + m].copy_from_slice(&jt[i * ldt..i * ldt + m]);
            row[blocks.h()] = inp.bias[i];
            row[blocks.g()] = inp.gravity[i];
            row[blocks.s0()..r].fill(0.0);
        }
        for (c, &dof) in self.actuated.iter().enumerate() {
            self.r_hat[dof * st + blocks.s0() + c] = 1.0;
        }
        forward_solve_rows(
            &self.l_a,
            &self.recip_a,
            nv,
            &mut self.r_hat,
            st,
            blocks.s0(),
            &self.active,
        );
        column_ranges(&blocks, &mut self.cols);
        gram_upper(
            &self.r_hat,
            nv,
            &blocks,
            &self.active,
            &self.cols,
            &mut self.gram,
            st,
        );
        // G = J_c A⁻¹ J_cᵀ (Eq. 40) must be positive definite.
        if !partial_cholesky(&mut self.gram, st, &blocks, &self.cols) {
            return SolveStatus::Failed(FailReason::ContactSpace);
        }
        // Φ = S N_c A⁻¹ Sᵀ = M'_SS (Eq. 42).
        // Row s0 + j of the upper triangle, from column s0 + j on, is column j of Φ's lower triangle: copied
        // by slices into `phi` and `phi_fact`, then mirrored into `phi`'s upper triangle.
        let (ldp, ldf) = (self.phi.nrows(), self.phi_fact.nrows());
        for j in 0..na {
            let a = (blocks.s0() + j) * st + blocks.s0();
            let src = &self.gram[a + j..a + na];
            if !src.iter().all(|x| x.is_finite()) {
                return SolveStatus::Failed(FailReason::NonFinite);
            }
            self.phi.as_mut_slice()[j * ldp + j..j * ldp + na].copy_from_slice(src);
            self.phi_fact.as_mut_slice()[j * ldf + j..j * ldf + na].copy_from_slice(src);
        }
        for j in 0..na {
            for i in j + 1..na {
                self.phi[(j, i)] = self.phi[(i, j)];
            }
        }
        // Φ = L_Φ L_Φᵀ when well conditioned; else Φ⁺ (rank n_a − 1 by deflation in double support when that
        // is certain, else the eigen-decomposition pseudo-inverse). Both land in `phi_fact`.
        let mut phi_rank = na;
        let chol = cholesky_in_place_recip(&mut self.phi_fact, na, &mut self.recip_phi);
        let well =
            matches!(chol, Some((lo, hi)) if (lo / hi) * (lo / hi) > self.settings.phi_rank_tol);
        if !well {
            if rank_one_deficient_pinv(
                &self.phi,
                na,
                self.settings.phi_rank_tol,
                &mut self.deflation,
                &mut self.phi_fact,
            ) {
                phi_rank = na - 1;
            } else {
                for c in 0..na {
                    for r in 0..na {
                        self.scratch[(r, c)] = self.phi[(r, c)];
                    }
                }
                phi_rank = symmetric_pinv(
                    &mut self.scratch,
                    na,
                    self.settings.phi_rank_tol,
                    &mut self.vecs,
                    &mut self.phi_fact,
                );
                if phi_rank == 0 {
                    return SolveStatus::Failed(FailReason::NoActuation);
                }
            }
        }
        // J W = J N_c A⁻¹ Sᵀ = M'_JS (m × n_a), kept transposed. J* = JW Φ⁺ (Eq. 42) and Ω = J* Φ J*ᵀ =
        // JW Φ⁺ JWᵀ: with the Cholesky factor `jst` holds Y = L_Φ⁻¹ JWᵀ and Ω = Yᵀ Y (J*ᵀ = L_Φ⁻ᵀ Y is not
        // formed); with Φ⁺ it holds J*ᵀ = Φ⁺ JWᵀ and Ω = J* JWᵀ.
        // Up to ROW_TASKS tasks with the Cholesky factor: Y row-major on fixed-width rows, one batched
        // substitution and Ω as a sum of outer products of Y's rows (the same sums in the same order).
        let rows = well && m <= ROW_TASKS;
        if rows {
            for (c, y) in self.y_rows.iter_mut().enumerate().take(na) {
                *y = [0.0; ROW_TASKS];
                for (i, x) in y.iter_mut().enumerate().take(m) {
                    *x = self.gram[(blocks.t0() + i) * st + blocks.s0() + c];
                }
            }
            forward_solve_fixed(
                self.phi_fact.as_slice(),
                ldf,
                na,
                &self.recip_phi,
                &mut self.y_rows,
            );
            let mut om = [[0.0; ROW_TASKS]; ROW_TASKS];
            for y in &self.y_rows[..na] {
                for i in 0..m {
                    let yi = y[i];
                    for j in i..m {
                        om[i][j] += yi * y[j];
                    }
                }
            }
            for i in 0..m {
                for j in i..m {
                    self.omega[(i, j)] = om[i][j];
                    self.omega[(j, i)] = om[i][j];
                }
            }
        } else {
            for i in 0..m {
                let row = &self.gram[(blocks.t0() + i) * st..];
                for c in 0..na {
                    self.jwt[(c, i)] = row[blocks.s0() + c];
                }
            }
            let lds = self.jst.nrows();
            for i in 0..m {
                let jwi = col(&self.jwt, i, na);
                if well {
                    let yi = &mut self.jst.as_mut_slice()[i * lds..i * lds + na];
                    yi.copy_from_slice(jwi);
                    forward_solve_recip(self.phi_fact.as_slice(), ldf, na, &self.recip_phi, yi, 0);
                } else {
                    for c in 0..na {
                        self.jst[(c, i)] = dot(jwi, col(&self.phi_fact, c, na));
                    }
                }
            }
            for j in 0..m {
                let other = if well { &self.jst } else { &self.jwt };
                let oj = col(other, j, na);
                for i in j..m {
                    let x = dot(col(&self.jst, i, na), oj);
                    self.omega[(i, j)] = x;
                    self.omega[(j, i)] = x;
                }
            }
        }
        // Λ* = Ω⁻¹, damped when near singular: kept as the Cholesky factor of Ω (+ δ² I) in `scratch`.
        for c in 0..m {
            for r in c..m {
                self.scratch[(r, c)] = self.omega[(r, c)];
            }
        }
        let mut status = if phi_rank < na {
            SolveStatus::PseudoInverse { rank: phi_rank }
        } else {
            SolveStatus::Exact
        };
        let chol = cholesky_in_place_recip(&mut self.scratch, m, &mut self.recip_omega);
        let cond = chol.map(|(lo, hi)| (lo / hi) * (lo / hi)).unwrap_or(0.0);
        if m > 0 && cond <= self.settings.singular_threshold {
            let mut dmax = 0.0f64;
            for i in 0..m {
                dmax = dmax.max(self.omega[(i, i)]);
            }
            let delta2 = self.settings.damping * dmax.max(f64::MIN_POSITIVE);
            for c in 0..m {
                for r in c..m {
                    self.scratch[(r, c)] = self.omega[(r, c)] + if r == c { delta2 } else { 0.0 };
                }
            }
            if cholesky_in_place_recip(&mut self.scratch, m, &mut self.recip_omega).is_none() {
                return SolveStatus::Failed(FailReason::NonFinite);
            }
            status = SolveStatus::Damped { conditioning: cond };
        }
        // Drifts: w = L_G⁻¹ J̇_c v; J q̈₀ = −M'_Jh − Zᵀ w, so ẍ₀ = J q̈₀ + J̇ v; J q̈_g = −M'_Jg.
        let gm = &self.gram;
        self.w_c[..k].copy_from_slice(&inp.jc_dot_v.as_slice()[..k]);
        contact_forward(gm, st, k, &mut self.w_c);
        for t in 0..m {
            let a = blocks.t0() + t;
            let mut s0 = inp.jt_dot_v[t] - gm[a * st + blocks.h()];
            for p in 0..k {
                s0 -= gm[p * st + a] * self.w_c[p];
            }
            self.xdd0[t] = s0;
            self.tmpm[t] = -gm[a * st + blocks.g()];
        }
        // p* = −Λ* J q̈_g, μ* = −Λ* ẍ₀ − p*, F = Λ* u + μ* + p* = Λ* (u − ẍ₀) (Eq. 41–42), by solves.
        for i in 0..m {
            self.rhs3[i] = [self.tmpm[i], self.xdd0[i], inp.u[i] - self.xdd0[i]];
        }
        let lds = self.scratch.nrows();
        cholesky_solve_rows(
            self.scratch.as_slice(),
            lds,
            m,
            &self.recip_omega,
            &mut self.rhs3,
        );
        for i in 0..m {
            let [lq, lx, lf] = self.rhs3[i];
            self.p_star[i] = -lq;
            self.mu_star[i] = -lx - self.p_star[i];
            self.force[i] = lf;
        }
        // τ = J*ᵀ F: L_Φ⁻ᵀ (Y F) or (Φ⁺ JWᵀ) F.
        self.tau.fill(0.0);
        if rows {
            for (t, y) in self.tau.iter_mut().zip(&self.y_rows) {
                for (&yi, &f) in y.iter().zip(&self.force.as_slice()[..m]) {
                    *t += yi * f;
                }
            }
        } else {
            for i in 0..m {
                let f = self.force[i];
                for (t, &y) in self.tau.iter_mut().zip(col(&self.jst, i, na)) {
                    *t += y * f;
                }
            }
        }
        if well {
            backward_solve_recip(
                self.phi_fact.as_slice(),
                ldf,
                na,
                &self.recip_phi,
                self.tau.as_mut_slice(),
            );
        }
        if !self.tau.iter().all(|x| x.is_finite()) {
            return SolveStatus::Failed(FailReason::NonFinite);
        }
        // Predictions: f = −L_G⁻ᵀ (Z_S τ − Z_h + w); q̈ = L⁻ᵀ (Ŝ τ − ĥ + Ĵ_c f).
        let gm = &self.gram;
        for p in 0..k {
            let row = &gm[p * st..p * st + r];
            let mut s = self.w_c[p] - row[blocks.h()];
            for c in 0..na {
                s += row[blocks.s0() + c] * self.tau[c];
            }
            self.tmpk[p] = s;
        }
        contact_backward(gm, st, k, self.tmpk.as_mut_slice());
        for p in 0..k {
            self.contact_force[p] = -self.tmpk[p];
        }
        let qdd = &mut self.qdd.as_mut_slice()[..nv];
        let (tau, f) = (
            &self.tau.as_slice()[..na],
            &self.contact_force.as_slice()[..k],
        );
        for (x, row) in qdd.iter_mut().zip(self.r_hat.chunks_exact(st)) {
            let mut s = -row[blocks.h()];
            for (&rc, &t) in row[blocks.s0()..r].iter().zip(tau) {
                s += rc * t;
            }
            for (&rp, &fp) in row[..k].iter().zip(f) {
                s += rp * fp;
            }
            *x = s;
        }
        backward_solve_recip(self.l_a.as_slice(), nv, nv, &self.recip_a, qdd);
        status
    }
}

/// The first `n` entries of column `c` of a column-major matrix.
#[inline]
fn col(a: &DMatrix<f64>, c: usize, n: usize) -> &[f64] {
    let ld = a.nrows();
    &a.as_slice()[c * ld..c * ld + n]
}

/// Inner product of two equally long slices.
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A contact Jacobian with fewer rows than `k` is refused, not read across its columns; the same
    /// input with `k` within the matrix solves (the control).
    #[test]
    fn short_contact_jacobian_is_refused() {
        let nv = 4;
        let a = DMatrix::from_fn(nv, nv, |i, j| if i == j { 2.0 } else { 0.1 });
        let (h, g) = (
            DVector::from_element(nv, 0.5),
            DVector::from_element(nv, 0.3),
        );
        let jc = DMatrix::from_fn(1, nv, |_, j| 1.0 + j as f64);
        let jt = DMatrix::from_fn(1, nv, |_, j| (j as f64 - 1.5).abs());
        let (jcd, jtd, u) = (
            DVector::zeros(2),
            DVector::zeros(1),
            DVector::from_element(1, 0.2),
        );
        let mut p = Projection::new(nv, &[1, 2, 3], 2, 1, ProjectionSettings::default());
        let mut inp = ProjectionInput {
            mass_matrix: &a,
            bias: &h,
            gravity: &g,
            jc: &jc,
            jc_dot_v: &jcd,
            k: 2,
            jt: &jt,
            jt_dot_v: &jtd,
            u: &u,
            m: 1,
        };
        assert_eq!(p.solve(&inp), SolveStatus::Failed(FailReason::NonFinite));
        inp.k = 1;
        assert!(!matches!(p.solve(&inp), SolveStatus::Failed(_)));
    }
}
