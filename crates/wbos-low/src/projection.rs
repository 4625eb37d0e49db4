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
use crate::linalg::{
    backward_solve, cholesky_in_place, cholesky_inverse, forward_solve, symmetric_pinv, symmetrize,
};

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
    /// A non-finite number in an input or a result.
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
}

impl Default for ProjectionSettings {
    fn default() -> Self {
        Self {
            phi_rank_tol: 1e-6,
            singular_threshold: 1e-10,
            damping: 1e-6,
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
/// **How it is computed.** With `A = L Lᵀ`, every product `Xᵀ A⁻¹ Y` of the equations above is the inner
/// product `(L⁻¹ X)ᵀ (L⁻¹ Y)` of two forward substitutions ("half solves", written `X̂`): `Ĵ_cᵀ`, `Ŝᵀ`
/// (unit vectors `e_d`, whose forward substitution starts at row `d`), `Ĵᵀ`, `ĥ`, `ĝ`. Then
/// `G = Ĵ_cᵀ Ĵ_c`, `C = J_c A⁻¹ Sᵀ = Ĵ_cᵀ Ŝ`, `Φ = Ŝᵀ Ŝ − Cᵀ Λ_c C`, `J W = Ĵᵀ Ŝ − (Ĵ_cᵀ Ĵ)ᵀ Λ_c C`, the
/// drifts `J q̈₀ = −Ĵᵀ ĥ + (Ĵ_cᵀ Ĵ)ᵀ Λ_c (Ĵ_cᵀ ĥ − J̇_c v)` and `J q̈_g = −Ĵᵀ ĝ + (Ĵ_cᵀ Ĵ)ᵀ Λ_c Ĵ_cᵀ ĝ`, and
/// the one full solve left is the prediction `q̈ = L⁻ᵀ (Ŝ τ − ĥ + Ĵ_c f)` (from `A q̈ + h = Sᵀ τ + J_cᵀ f`).
/// No `nv × nv` inverse and no `nv × n_a` matrix `W` is formed.
#[derive(Debug, Clone)]
pub struct Projection {
    nv: usize,
    actuated: Vec<usize>,
    settings: ProjectionSettings,
    l_a: DMatrix<f64>,
    /// Half solves, column-major with leading dimension `nv`: `Ĵ_c` (k columns), `Ŝ` (n_a), `Ĵ` (m).
    jc_hat: Vec<f64>,
    s_hat: Vec<f64>,
    jt_hat: Vec<f64>,
    h_hat: Vec<f64>,
    g_hat: Vec<f64>,
    g_c: DMatrix<f64>,
    /// `Λ_c` (k × k) `[kg]`.
    pub lambda_c: DMatrix<f64>,
    /// `C = Ĵ_cᵀ Ŝ` (k × n_a, leading dimension k_max), `P = Λ_c C`, `Ĵ_cᵀ Ĵ` (k × m).
    c_mat: Vec<f64>,
    p_mat: Vec<f64>,
    ct_mat: Vec<f64>,
    /// `Φ` (n_a × n_a).
    pub phi: DMatrix<f64>,
    /// `Φ⁺` (n_a × n_a).
    pub phi_pinv: DMatrix<f64>,
    scratch: DMatrix<f64>,
    vecs: DMatrix<f64>,
    deflation: DeflationWork,
    /// `(J W)ᵀ` (n_a × m) and `J*ᵀ` (n_a × m): transposed copies so that the sums run down columns.
    jwt: DMatrix<f64>,
    jst: DMatrix<f64>,
    /// `J*` (m × n_a).
    pub j_star: DMatrix<f64>,
    omega: DMatrix<f64>,
    /// `Λ*` (m × m).
    pub lambda_star: DMatrix<f64>,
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
    hc: Vec<f64>,
    gc: Vec<f64>,
    a0: Vec<f64>,
    ag: Vec<f64>,
    xdd0: DVector<f64>,
    tmpk: DVector<f64>,
    tmpm: DVector<f64>,
    /// Status of the last call.
    pub status: SolveStatus,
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
        Self {
            nv,
            actuated: actuated.to_vec(),
            settings,
            l_a: DMatrix::zeros(nv, nv),
            jc_hat: vec![0.0; nv * kk],
            s_hat: vec![0.0; nv * na],
            jt_hat: vec![0.0; nv * mm],
            h_hat: vec![0.0; nv],
            g_hat: vec![0.0; nv],
            g_c: DMatrix::zeros(kk, kk),
            lambda_c: DMatrix::zeros(kk, kk),
            c_mat: vec![0.0; kk * na],
            p_mat: vec![0.0; kk * na],
            ct_mat: vec![0.0; kk * mm],
            phi: DMatrix::zeros(na, na),
            phi_pinv: DMatrix::zeros(na, na),
            scratch: DMatrix::zeros(na.max(mm), na.max(mm)),
            vecs: DMatrix::zeros(na, na),
            deflation: DeflationWork::new(na),
            jwt: DMatrix::zeros(na, mm),
            jst: DMatrix::zeros(na, mm),
            j_star: DMatrix::zeros(mm, na),
            omega: DMatrix::zeros(mm, mm),
            lambda_star: DMatrix::zeros(mm, mm),
            mu_star: DVector::zeros(mm),
            p_star: DVector::zeros(mm),
            force: DVector::zeros(mm),
            tau: DVector::zeros(na),
            qdd: DVector::zeros(nv),
            contact_force: DVector::zeros(kk),
            hc: vec![0.0; kk],
            gc: vec![0.0; kk],
            a0: vec![0.0; kk],
            ag: vec![0.0; kk],
            xdd0: DVector::zeros(mm),
            tmpk: DVector::zeros(kk),
            tmpm: DVector::zeros(mm),
            status: SolveStatus::Exact,
        }
    }

    /// Number of actuated velocities `n_a`.
    pub fn n_actuated(&self) -> usize {
        self.actuated.len()
    }

    /// Runs Eq. 40–42 and the torque law; returns the status (also stored in `self.status`). On failure the
    /// torques are left as they were.
    pub fn solve(&mut self, inp: &ProjectionInput<'_>) -> SolveStatus {
        self.status = self.solve_inner(inp);
        self.status
    }

    fn solve_inner(&mut self, inp: &ProjectionInput<'_>) -> SolveStatus {
        let nv = self.nv;
        let na = self.actuated.len();
        let (k, m) = (inp.k, inp.m);
        let kk = self.g_c.nrows();
        // A = L Lᵀ.
        for c in 0..nv {
            for r in c..nv {
                self.l_a[(r, c)] = inp.mass_matrix[(r, c)];
            }
        }
        if cholesky_in_place(&mut self.l_a, nv).is_none() {
            return SolveStatus::Failed(FailReason::MassMatrix);
        }
        // Half solves L⁻¹ (·): contact rows, actuated unit vectors, task rows, h and g.
        let l = self.l_a.as_slice();
        half_solve_rows(l, nv, inp.jc, k, &mut self.jc_hat);
        for (c, &dof) in self.actuated.iter().enumerate() {
            let col = &mut self.s_hat[c * nv..(c + 1) * nv];
            col.fill(0.0);
            col[dof] = 1.0;
            forward_solve(l, nv, nv, col, dof);
        }
        half_solve_rows(l, nv, inp.jt, m, &mut self.jt_hat);
        self.h_hat.copy_from_slice(&inp.bias.as_slice()[..nv]);
        forward_solve(l, nv, nv, &mut self.h_hat, 0);
        self.g_hat.copy_from_slice(&inp.gravity.as_slice()[..nv]);
        forward_solve(l, nv, nv, &mut self.g_hat, 0);
        // G = J_c A⁻¹ J_cᵀ = Ĵ_cᵀ Ĵ_c; Λ_c = G⁻¹ (Eq. 40). Only the lower triangle: all the Cholesky reads.
        for j in 0..k {
            let cj = &self.jc_hat[j * nv..(j + 1) * nv];
            for i in j..k {
                self.g_c[(i, j)] = dot(&self.jc_hat[i * nv..(i + 1) * nv], cj);
            }
        }
        if k > 0 {
            if cholesky_in_place(&mut self.g_c, k).is_none() {
                return SolveStatus::Failed(FailReason::ContactSpace);
            }
            cholesky_inverse(&self.g_c, k, &mut self.lambda_c);
        }
        // C = Ĵ_cᵀ Ŝ (column c of Ŝ is zero above its dof), P = Λ_c C, Ĵ_cᵀ Ĵ.
        for (c, &dof) in self.actuated.iter().enumerate() {
            let sc = &self.s_hat[c * nv + dof..(c + 1) * nv];
            for i in 0..k {
                self.c_mat[i + c * kk] = dot(&self.jc_hat[i * nv + dof..(i + 1) * nv], sc);
            }
            for i in 0..k {
                let mut s = 0.0;
                for j in 0..k {
                    s += self.lambda_c[(i, j)] * self.c_mat[j + c * kk];
                }
                self.p_mat[i + c * kk] = s;
            }
        }
        for t in 0..m {
            let jt = &self.jt_hat[t * nv..(t + 1) * nv];
            for i in 0..k {
                self.ct_mat[i + t * kk] = dot(&self.jc_hat[i * nv..(i + 1) * nv], jt);
            }
        }
        // Φ = S W = Ŝᵀ Ŝ − Cᵀ Λ_c C (Eq. 42), lower triangle mirrored.
        for j in 0..na {
            let dj = self.actuated[j];
            for i in j..na {
                let from = dj.max(self.actuated[i]);
                let mut x = dot(
                    &self.s_hat[i * nv + from..(i + 1) * nv],
                    &self.s_hat[j * nv + from..(j + 1) * nv],
                );
                for r in 0..k {
                    x -= self.c_mat[r + i * kk] * self.p_mat[r + j * kk];
                }
                self.phi[(i, j)] = x;
                self.phi[(j, i)] = x;
            }
        }
        if !self.phi.iter().take(na * na).all(|x| x.is_finite()) {
            return SolveStatus::Failed(FailReason::NonFinite);
        }
        // Φ⁺: Cholesky when well conditioned; else rank n_a − 1 by deflation (double support) when that is
        // certain, else the eigen-decomposition pseudo-inverse.
        let mut phi_rank = na;
        for c in 0..na {
            for r in 0..na {
                self.scratch[(r, c)] = self.phi[(r, c)];
            }
        }
        let chol = cholesky_in_place(&mut self.scratch, na);
        let well =
            matches!(chol, Some((lo, hi)) if (lo / hi) * (lo / hi) > self.settings.phi_rank_tol);
        if well {
            cholesky_inverse(&self.scratch, na, &mut self.phi_pinv);
        } else if rank_one_deficient_pinv(
            &self.phi,
            na,
            self.settings.phi_rank_tol,
            &mut self.deflation,
            &mut self.phi_pinv,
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
                &mut self.phi_pinv,
            );
            if phi_rank == 0 {
                return SolveStatus::Failed(FailReason::NoActuation);
            }
        }
        // J W = Ĵᵀ Ŝ − (Ĵ_cᵀ Ĵ)ᵀ P (m × n_a), kept transposed; J* = JW Φ⁺ (Eq. 42); Ω = J* Φ J*ᵀ = JW Φ⁺ JWᵀ.
        for i in 0..m {
            let ji = &self.jt_hat[i * nv..(i + 1) * nv];
            for (c, &dof) in self.actuated.iter().enumerate() {
                let mut x = dot(&ji[dof..], &self.s_hat[c * nv + dof..(c + 1) * nv]);
                for r in 0..k {
                    x -= self.ct_mat[r + i * kk] * self.p_mat[r + c * kk];
                }
                self.jwt[(c, i)] = x;
            }
        }
        for i in 0..m {
            let jwi = col(&self.jwt, i, na);
            for c in 0..na {
                let x = dot(jwi, col(&self.phi_pinv, c, na));
                self.jst[(c, i)] = x;
                self.j_star[(i, c)] = x;
            }
        }
        for j in 0..m {
            let jwj = col(&self.jwt, j, na);
            for i in 0..m {
                self.omega[(i, j)] = dot(col(&self.jst, i, na), jwj);
            }
        }
        symmetrize(&mut self.omega, m);
        // Λ* = Ω⁻¹, damped when near singular.
        for c in 0..m {
            for r in 0..m {
                self.scratch[(r, c)] = self.omega[(r, c)];
            }
        }
        let mut status = if phi_rank < na {
            SolveStatus::PseudoInverse { rank: phi_rank }
        } else {
            SolveStatus::Exact
        };
        let chol = cholesky_in_place(&mut self.scratch, m);
        let cond = chol.map(|(lo, hi)| (lo / hi) * (lo / hi)).unwrap_or(0.0);
        if m > 0 && cond <= self.settings.singular_threshold {
            let mut dmax = 0.0f64;
            for i in 0..m {
                dmax = dmax.max(self.omega[(i, i)]);
            }
            let delta2 = self.settings.damping * dmax.max(f64::MIN_POSITIVE);
            for c in 0..m {
                for r in 0..m {
                    self.scratch[(r, c)] = self.omega[(r, c)] + if r == c { delta2 } else { 0.0 };
                }
            }
            if cholesky_in_place(&mut self.scratch, m).is_none() {
                return SolveStatus::Failed(FailReason::NonFinite);
            }
            status = SolveStatus::Damped { conditioning: cond };
        }
        cholesky_inverse(&self.scratch, m, &mut self.lambda_star);
        // Drifts: a₀ = Λ_c (Ĵ_cᵀ ĥ − J̇_c v), a_g = Λ_c Ĵ_cᵀ ĝ; then ẍ₀ = J q̈₀ + J̇ v and J q̈_g.
        for i in 0..k {
            let ci = &self.jc_hat[i * nv..(i + 1) * nv];
            self.hc[i] = dot(ci, &self.h_hat);
            self.gc[i] = dot(ci, &self.g_hat);
        }
        for i in 0..k {
            let (mut a0, mut ag) = (0.0, 0.0);
            for j in 0..k {
                let lij = self.lambda_c[(i, j)];
                a0 += lij * (self.hc[j] - inp.jc_dot_v[j]);
                ag += lij * self.gc[j];
            }
            self.a0[i] = a0;
            self.ag[i] = ag;
        }
        // ẍ₀ = J q̈₀ + J̇ v; p* = −Λ* J q̈_g; μ* = −Λ* ẍ₀ − p*; F = Λ* u + μ* + p* (Eq. 41–42).
        for t in 0..m {
            let jt = &self.jt_hat[t * nv..(t + 1) * nv];
            let mut s0 = inp.jt_dot_v[t] - dot(jt, &self.h_hat);
            let mut sg = -dot(jt, &self.g_hat);
            for i in 0..k {
                let cit = self.ct_mat[i + t * kk];
                s0 += cit * self.a0[i];
                sg += cit * self.ag[i];
            }
            self.xdd0[t] = s0;
            self.tmpm[t] = sg;
        }
        for i in 0..m {
            let (mut p, mut x0, mut lu) = (0.0, 0.0, 0.0);
            for j in 0..m {
                let l = self.lambda_star[(i, j)];
                p -= l * self.tmpm[j];
                x0 -= l * self.xdd0[j];
                lu += l * inp.u[j];
            }
            self.p_star[i] = p;
            self.mu_star[i] = x0 - p;
            self.force[i] = lu + x0;
        }
        // τ = J*ᵀ F.
        for c in 0..na {
            let mut s = 0.0;
            for i in 0..m {
                s += self.jst[(c, i)] * self.force[i];
            }
            self.tau[c] = s;
        }
        if !self.tau.iter().all(|x| x.is_finite()) {
            return SolveStatus::Failed(FailReason::NonFinite);
        }
        // Predictions: f = −Λ_c (C τ − Ĵ_cᵀ ĥ + J̇_c v); q̈ = L⁻ᵀ (Ŝ τ − ĥ + Ĵ_c f).
        for i in 0..k {
            let mut s = inp.jc_dot_v[i] - self.hc[i];
            for c in 0..na {
                s += self.c_mat[i + c * kk] * self.tau[c];
            }
            self.tmpk[i] = s;
        }
        for i in 0..k {
            let mut s = 0.0;
            for j in 0..k {
                s -= self.lambda_c[(i, j)] * self.tmpk[j];
            }
            self.contact_force[i] = s;
        }
        let qdd = &mut self.qdd.as_mut_slice()[..nv];
        for (x, &h) in qdd.iter_mut().zip(&self.h_hat) {
            *x = -h;
        }
        for (c, &dof) in self.actuated.iter().enumerate() {
            let t = self.tau[c];
            for (x, &s) in qdd[dof..]
                .iter_mut()
                .zip(&self.s_hat[c * nv + dof..(c + 1) * nv])
            {
                *x += s * t;
            }
        }
        for i in 0..k {
            let f = self.contact_force[i];
            for (x, &j) in qdd.iter_mut().zip(&self.jc_hat[i * nv..(i + 1) * nv]) {
                *x += j * f;
            }
        }
        backward_solve(self.l_a.as_slice(), nv, nv, qdd);
        status
    }
}

/// Half solves of the first `rows` rows of `a` (each a vector of length `nv`): column `i` of `out`
/// (leading dimension `nv`) becomes `L⁻¹ a[i, :]ᵀ`, the substitution starting at the row's first non-zero.
fn half_solve_rows(l: &[f64], nv: usize, a: &DMatrix<f64>, rows: usize, out: &mut [f64]) {
    let lda = a.nrows();
    let src = a.as_slice();
    for i in 0..rows {
        let col = &mut out[i * nv..(i + 1) * nv];
        let mut start = nv;
        for (r, x) in col.iter_mut().enumerate() {
            let v = src[i + r * lda];
            *x = v;
            if v != 0.0 && start == nv {
                start = r;
            }
        }
        forward_solve(l, nv, nv, col, start);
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
