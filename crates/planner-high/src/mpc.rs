//! The LIPM jerk MPC of the paper's Section 3.1 (Eq. 1–4), one axis (the same model serves x and y).
//!
//! Eq. (1): state `x̂ = [x, ẋ, ẍ]ᵀ`, input `u` = the CoM **jerk** (the paper's "u = ẍ" is a typo), sampling period T:
//! `x̂_{k+1} = A x̂_k + B u_k`, `p_k = C x̂_k` with `C = [1, 0, −z_c/g]`.
//!
//! Eq. (2), derived from Eq. (1) by iterating it (the paper's matrices are garbled): with
//! `U_k = [u_k … u_{k+N−1}]ᵀ` (N jerks) and `P_{k+1} = [p_{k+1} … p_{k+N}]ᵀ`,
//! `P_{k+1} = P_x x̂_k + P_u U_k`, row i (1-based) of `P_x` = `[1, iT, i²T²/2 − z_c/g]`, and
//! `P_u[i][j] = (1 + 3(i−j) + 3(i−j)²) T³/6 − T z_c/g` for `j ≤ i`, 0 above the diagonal.
//!
//! Eq. (3)–(4): minimising `½Q‖P_{k+1} − P^ref‖² + ½R‖U_k‖²` gives
//! `u_k = −eᵀ (P_uᵀP_u + (R/Q) I)⁻¹ P_uᵀ (P_x x̂_k − P^ref)`; its gain row is computed once ([`LipmMpc::new`]).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use nalgebra::{DMatrix, DVector};

use crate::settings::SettingsError;

/// Parameters of the LIPM MPC (part of [`crate::PlannerSettings`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MpcSettings {
    /// Sampling period T `[s]`, in (0, 1].
    pub period: f64,
    /// Preview horizon N `[samples]`, in [2, 2000].
    pub horizon: usize,
    /// Weight Q on the CoP tracking error `[1/m²]`, > 0.
    pub q: f64,
    /// Weight R on the jerk `[s⁶/m²]`, > 0.
    pub r: f64,
    /// CoM height z_c `[m]`, > 0.
    pub com_height: f64,
    /// Gravity g `[m/s²]`, > 0.
    pub gravity: f64,
}

impl Default for MpcSettings {
    fn default() -> Self {
        Self {
            period: 0.025,
            horizon: 64,
            q: 1.0,
            r: 1e-6,
            com_height: 0.79,
            gravity: 9.81,
        }
    }
}

impl MpcSettings {
    /// Checks ranges.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let chk = |name: &'static str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(SettingsError::OutOfRange {
                    name,
                    value: v,
                    lo,
                    hi,
                })
            }
        };
        chk("mpc.period", self.period, 1e-4, 1.0)?;
        chk("mpc.horizon", self.horizon as f64, 2.0, 2000.0)?;
        chk("mpc.q", self.q, 1e-12, 1e12)?;
        chk("mpc.r", self.r, 1e-15, 1e12)?;
        chk("mpc.com_height", self.com_height, 0.05, 5.0)?;
        chk("mpc.gravity", self.gravity, 0.1, 100.0)
    }
}

/// One axis state `[x, ẋ, ẍ]` in `[m, m/s, m/s²]`.
pub type AxisState = [f64; 3];

/// Eq. (1): one step of the discrete LIPM with jerk `u` `[m/s³]` over period `t` `[s]`.
pub fn lipm_step(x: &AxisState, u: f64, t: f64) -> AxisState {
    [
        x[0] + t * x[1] + 0.5 * t * t * x[2] + t * t * t / 6.0 * u,
        x[1] + t * x[2] + 0.5 * t * t * u,
        x[2] + t * u,
    ]
}

/// Eq. (1), output: the CoP `p = x − (z_c/g) ẍ` `[m]`.
pub fn lipm_cop(x: &AxisState, com_height: f64, gravity: f64) -> f64 {
    x[0] - com_height / gravity * x[2]
}

/// The prediction matrices of Eq. (2), `(P_x (N×3), P_u (N×N))`.
pub fn prediction_matrices(s: &MpcSettings) -> (DMatrix<f64>, DMatrix<f64>) {
    let (t, n, h) = (s.period, s.horizon, s.com_height / s.gravity);
    let px = DMatrix::from_fn(n, 3, |i, j| {
        let i = (i + 1) as f64;
        [1.0, i * t, i * i * t * t / 2.0 - h][j]
    });
    let pu = DMatrix::from_fn(n, n, |i, j| {
        if j > i {
            0.0
        } else {
            let d = (i - j) as f64;
            (1.0 + 3.0 * d + 3.0 * d * d) * t * t * t / 6.0 - t * h
        }
    });
    (px, pu)
}

/// The closed-form MPC of Eq. (4): constant gains computed once from the settings.
#[derive(Debug, Clone)]
pub struct LipmMpc {
    settings: MpcSettings,
    /// Gain on the reference, `K = eᵀ (P_uᵀP_u + R/Q I)⁻¹ P_uᵀ` (length N).
    gain_ref: Vec<f64>,
    /// Gain on the state, `K P_x` (length 3).
    gain_state: [f64; 3],
}

impl LipmMpc {
    /// Computes the gains of Eq. (4).
    ///
    /// # Errors
    /// [`SettingsError`] for settings out of range or a Hessian that is not positive definite.
    pub fn new(settings: MpcSettings) -> Result<Self, SettingsError> {
        settings.validate()?;
        let (px, pu) = prediction_matrices(&settings);
        let n = settings.horizon;
        let hess = pu.transpose() * &pu + DMatrix::identity(n, n) * (settings.r / settings.q);
        let chol = hess.cholesky().ok_or(SettingsError::Singular {
            what: "MPC Hessian P_uᵀP_u + R/Q·I",
        })?;
        // K = e₁ᵀ H⁻¹ P_uᵀ = (P_u H⁻¹ e₁)ᵀ since H is symmetric.
        let mut e1 = DVector::zeros(n);
        e1[0] = 1.0;
        let v = chol.solve(&e1);
        let k = &pu * v;
        let ks = k.transpose() * &px;
        Ok(Self {
            settings,
            gain_ref: k.iter().copied().collect(),
            gain_state: [ks[0], ks[1], ks[2]],
        })
    }
    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }
    /// The gain row on the reference CoPs (Eq. 4).
    pub fn gain_ref(&self) -> &[f64] {
        &self.gain_ref
    }
    /// Eq. (4): the optimal jerk `[m/s³]` for state `x` and the next N reference CoPs `p_ref` `[m]`
    /// (`p_ref[i]` is the reference at sample k+1+i). A shorter `p_ref` is extended by its last value.
    /// Allocation-free.
    pub fn jerk(&self, x: &AxisState, p_ref: &[f64]) -> f64 {
        let g = &self.gain_state;
        let mut u = -(g[0] * x[0] + g[1] * x[1] + g[2] * x[2]);
        let last = p_ref.last().copied().unwrap_or(0.0);
        for (i, k) in self.gain_ref.iter().enumerate() {
            u += k * p_ref.get(i).copied().unwrap_or(last);
        }
        u
    }
    /// One MPC step: the jerk of Eq. (4) applied through Eq. (1). Returns the new state and the jerk.
    pub fn step(&self, x: &AxisState, p_ref: &[f64]) -> (AxisState, f64) {
        let u = self.jerk(x, p_ref);
        (lipm_step(x, u, self.settings.period), u)
    }
}

/// Bounds of the constrained MPC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpcBounds {
    /// Largest jerk magnitude `[m/s³]`, > 0.
    pub jerk_max: f64,
}

/// Status of a constrained solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MpcStatus {
    /// Solved to the solver's tolerance.
    Solved,
    /// Solved to reduced accuracy.
    AlmostSolved,
    /// Infeasible or failed: the previous jerk is kept.
    Failed,
}

/// The constrained MPC: Eq. (3) with the CoP inside a box around the planned foothold and jerk bounds, solved
/// by clarabel on the sparse (state-as-variable) form, whose structure is set up once.
///
/// QP (per axis): variables `z = [u_0 … u_{N−1}, x̂_1 … x̂_N]`;
/// objective `½R Σ u_i² + ½Q Σ (C x̂_i − p^ref_i)²`;
/// equalities `x̂_1 − B u_0 = A x̂_0`, `x̂_{i+1} − A x̂_i − B u_i = 0` (Eq. 1);
/// inequalities `lo_i ≤ C x̂_i ≤ hi_i` (CoP box), `−j_max ≤ u_i ≤ j_max`.
pub struct ConstrainedMpc {
    settings: MpcSettings,
    solver: DefaultSolver<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    jerk: f64,
}

impl ConstrainedMpc {
    /// Sets the QP up (matrices and symbolic factorisation, once).
    ///
    /// # Errors
    /// [`SettingsError`] for bad settings or bounds, or a solver setup failure.
    pub fn new(settings: MpcSettings, bounds: MpcBounds) -> Result<Self, SettingsError> {
        settings.validate()?;
        if !(bounds.jerk_max.is_finite() && bounds.jerk_max > 0.0) {
            return Err(SettingsError::OutOfRange {
                name: "jerk_max",
                value: bounds.jerk_max,
                lo: 0.0,
                hi: f64::INFINITY,
            });
        }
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
        // Constraint rows.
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
        let p = csc_from_triplets(nz, nz, &p_trip);
        let a = csc_from_triplets(m, nz, &a_trip);
        let mut b = vec![0.0; m];
        for i in 0..n {
            b[eq + 2 * i] = 1e3;
            b[eq + 2 * i + 1] = 1e3;
            b[jr + 2 * i] = bounds.jerk_max;
            b[jr + 2 * i + 1] = bounds.jerk_max;
        }
        let q = vec![0.0; nz];
        let cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(eq), NonnegativeConeT(4 * n)];
        let st = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            // 1e-8 (clarabel's own default) leaves the closed-form equivalence at 1e-6 with margin; the
            // earlier 1e-10 only added iterations.
            .tol_gap_abs(1e-8)
            .tol_gap_rel(1e-8)
            .tol_feas(1e-8)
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
            solver,
            q,
            b,
            jerk: 0.0,
        })
    }

    /// Solves the QP for state `x0`, references `p_ref` and CoP boxes `[lo_i, hi_i]` `[m]` (each of length N;
    /// `p_ref[i]`, `lo[i]`, `hi[i]` apply to sample k+1+i). On failure the previous jerk is kept and
    /// [`MpcStatus::Failed`] is returned; wrong lengths also give `Failed`.
    pub fn solve(&mut self, x0: &AxisState, p_ref: &[f64], lo: &[f64], hi: &[f64]) -> MpcStatus {
        let n = self.settings.horizon;
        if p_ref.len() != n || lo.len() != n || hi.len() != n {
            return MpcStatus::Failed;
        }
        let s = &self.settings;
        let (t, h) = (s.period, s.com_height / s.gravity);
        let c = [1.0, 0.0, -h];
        for i in 0..n {
            for (k, ck) in c.iter().enumerate() {
                self.q[n + 3 * i + k] = -s.q * ck * p_ref[i];
            }
        }
        let ax0 = [
            x0[0] + t * x0[1] + t * t / 2.0 * x0[2],
            x0[1] + t * x0[2],
            x0[2],
        ];
        self.b[..3].copy_from_slice(&ax0);
        let eq = 3 * n;
        for i in 0..n {
            self.b[eq + 2 * i] = hi[i];
            self.b[eq + 2 * i + 1] = -lo[i];
        }
        if self.solver.update_q(&self.q).is_err() || self.solver.update_b(&self.b).is_err() {
            return MpcStatus::Failed;
        }
        self.solver.solve();
        let status = match self.solver.solution.status {
            SolverStatus::Solved => MpcStatus::Solved,
            SolverStatus::AlmostSolved => MpcStatus::AlmostSolved,
            _ => return MpcStatus::Failed,
        };
        self.jerk = self.solver.solution.x[0];
        status
    }
    /// Interior-point iterations of the last solve.
    pub fn iterations(&self) -> u32 {
        self.solver.info.iterations
    }
    /// The first jerk `[m/s³]` of the last successful solve.
    pub fn jerk(&self) -> f64 {
        self.jerk
    }
    /// The whole jerk sequence `U_k` of the last solve `[m/s³]`.
    pub fn jerks(&self) -> &[f64] {
        &self.solver.solution.x[..self.settings.horizon]
    }
    /// The predicted CoPs `C x̂_{k+1} … C x̂_{k+N}` `[m]` of the last solve.
    pub fn predicted_cops(&self) -> Vec<f64> {
        let n = self.settings.horizon;
        let h = self.settings.com_height / self.settings.gravity;
        let x = &self.solver.solution.x;
        (0..n)
            .map(|i| x[n + 3 * i] - h * x[n + 3 * i + 2])
            .collect()
    }
}

impl std::fmt::Debug for ConstrainedMpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConstrainedMpc")
            .field("settings", &self.settings)
            .field("jerk", &self.jerk)
            .finish_non_exhaustive()
    }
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
