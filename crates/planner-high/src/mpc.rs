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
//! The constrained variant (CoP boxes, jerk bounds) is in [`crate::mpc_qp`] (the condensed QP),
//! [`crate::mpc_dual`] (the dual active-set solver) and [`crate::mpc_clarabel`] (the clarabel reference).
//!
//! One result for the whole family (in the manner of clarabel's `SolverStatus` and solution): every solver
//! implements [`JerkMpc`], whose `solve(x̂_k, P^ref, lo, hi)` returns `Result<`[`MpcSolveInfo`]`, `[`MpcError`]`>`
//! (status, first jerk, iterations, active constraints) and keeps the jerk sequence and the predicted CoPs of
//! the last successful solve. Swapping [`LipmMpc`] for [`crate::ConstrainedMpc`] changes the line that builds
//! the solver, nothing else.

use biped_core::Range;
use nalgebra::{DMatrix, DVector};

use crate::error::SettingsError;

/// Parameters of the LIPM MPC (part of [`crate::PlannerSettings`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MpcSettings {
    /// Sampling period T of Eq. (1) `[s]`, in [1e-4, 1].
    pub period: f64,
    /// Preview horizon N of Eq. (2) `[samples]`, in [2, 2000].
    pub horizon: usize,
    /// Weight Q on the CoP tracking error (Eq. 3) `[1/m²]`, in [1e-12, 1e12].
    pub q: f64,
    /// Weight R on the jerk (Eq. 3) `[s⁶/m²]`, in [1e-15, 1e12].
    pub r: f64,
    /// CoM height z_c of the LIPM (Eq. 1) `[m]`, in [0.05, 5].
    pub com_height: f64,
    /// Gravity g (Eq. 1) `[m/s²]`, in [0.1, 100].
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
            gravity: biped_core::GRAVITY,
        }
    }
}

impl MpcSettings {
    /// Range of [`Self::period`] `[s]` (and of `PlannerSettings::mpc_period`).
    pub(crate) const PERIOD_RANGE: Range = Range::closed(1e-4, 1.0);
    /// Range of [`Self::horizon`] `[samples]` (and of `PlannerSettings::mpc_horizon`).
    pub(crate) const HORIZON_RANGE: Range = Range::closed(2.0, 2000.0);
    /// Range of [`Self::q`] `[1/m²]` (and of `PlannerSettings::mpc_q`).
    pub(crate) const Q_RANGE: Range = Range::closed(1e-12, 1e12);
    /// Range of [`Self::r`] `[s⁶/m²]` (and of `PlannerSettings::mpc_r`).
    pub(crate) const R_RANGE: Range = Range::closed(1e-15, 1e12);
    /// Range of [`Self::com_height`] `[m]` (and of `PlannerSettings::com_height`).
    pub(crate) const COM_HEIGHT_RANGE: Range = Range::closed(0.05, 5.0);
    /// Range of [`Self::gravity`] `[m/s²]` (and of `PlannerSettings::gravity`).
    pub(crate) const GRAVITY_RANGE: Range = Range::closed(0.1, 100.0);

    /// Checks the range of every field (each field's doc comment states it).
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first bad field (`mpc.period`, …).
    pub fn validate(&self) -> Result<(), SettingsError> {
        Self::PERIOD_RANGE.check("mpc.period", self.period)?;
        Self::HORIZON_RANGE.check("mpc.horizon", self.horizon as f64)?;
        Self::Q_RANGE.check("mpc.q", self.q)?;
        Self::R_RANGE.check("mpc.r", self.r)?;
        Self::COM_HEIGHT_RANGE.check("mpc.com_height", self.com_height)?;
        Self::GRAVITY_RANGE.check("mpc.gravity", self.gravity)?;
        Ok(())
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

/// How a successful solve finished (clarabel's `SolverStatus` reduced to its successes; the failures are
/// [`MpcError`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MpcStatus {
    /// Solved: exactly ([`LipmMpc`], Eq. 4), to round-off ([`crate::ConstrainedMpc`]) or to the interior-point
    /// tolerances ([`crate::ClarabelMpc`]).
    Solved,
    /// Solved to reduced accuracy (clarabel's `AlmostSolved`).
    AlmostSolved,
}

/// What a successful solve of the MPC gave: the same fields from every solver of the family ([`JerkMpc`]).
/// The whole jerk sequence `U_k` and the predicted CoPs are [`JerkMpc::jerks`] and [`JerkMpc::predicted_cops`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpcSolveInfo {
    /// How the solve finished.
    pub status: MpcStatus,
    /// The first jerk `u_k` `[m/s³]` of the optimal sequence: the input applied through Eq. (1) (Eq. 4 for
    /// [`LipmMpc`]).
    pub jerk: f64,
    /// Iterations: none for the closed form (0), active-set iterations for [`crate::ConstrainedMpc`]
    /// (constraints added plus constraints dropped, warm-start set-up excluded), interior-point iterations for
    /// [`crate::ClarabelMpc`].
    pub iterations: usize,
    /// Constraints (CoP bounds and jerk bounds) active at the solution: 0 for the closed form (it has none), the
    /// final active set for [`crate::ConstrainedMpc`], the inequalities whose multiplier exceeds their slack for
    /// [`crate::ClarabelMpc`].
    pub active: usize,
    /// Constraints kept from the warm start ([`crate::ConstrainedMpc`]; 0 for the others).
    pub warm_kept: usize,
}

/// Which family a constraint of the constrained MPC belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MpcConstraint {
    /// The CoP box at horizon sample `i` (0-based: sample k+1+i).
    Cop(usize),
    /// The jerk bound on `u_{k+i}`.
    Jerk(usize),
}

impl std::fmt::Display for MpcConstraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Cop(i) => write!(f, "CoP box at horizon sample {i}"),
            Self::Jerk(i) => write!(f, "jerk bound on u[{i}]"),
        }
    }
}

/// Errors of a solve of the MPC family (the previous solution is kept).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MpcError {
    /// An input slice has the wrong length.
    #[error("`{what}` has length {len}, expected the horizon N = {expected}")]
    WrongLength {
        /// Which input.
        what: &'static str,
        /// Its length.
        len: usize,
        /// N.
        expected: usize,
    },
    /// An input is NaN or infinite.
    #[error("`{what}`[{index}] = {value} is not finite")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// Index of the bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A CoP box is empty.
    #[error("CoP box at horizon sample {sample} is empty: lo = {lo} > hi = {hi} [m]")]
    EmptyBox {
        /// Horizon sample.
        sample: usize,
        /// Lower bound `[m]`.
        lo: f64,
        /// Upper bound `[m]`.
        hi: f64,
    },
    /// The constraints cannot all hold.
    #[error("the QP is infeasible{}", Infeasibility(*.constraint))]
    Infeasible {
        /// The constraint found unsatisfiable together with those already active ([`crate::ConstrainedMpc`]);
        /// `None` when the solver proves infeasibility without naming one ([`crate::ClarabelMpc`]).
        constraint: Option<MpcConstraint>,
    },
    /// Non-finite intermediate values or no numerical progress (e.g. inputs so large that products overflow).
    #[error(
        "numerical failure after {iterations} iterations (non-finite values or no progress; inputs too large?)"
    )]
    Numerical {
        /// Iterations done.
        iterations: usize,
    },
    /// The iterations did not finish.
    #[error("no solution after {iterations} iterations")]
    MaxIterations {
        /// Iterations done.
        iterations: usize,
    },
    /// The QP solver stopped for another reason (clarabel: time limit, callback, dual infeasibility, rejected
    /// data).
    #[error("the QP solver failed: {reason} (after {iterations} iterations)")]
    Solver {
        /// What the solver reported.
        reason: &'static str,
        /// Iterations done.
        iterations: usize,
    },
}

/// The detail of [`MpcError::Infeasible`]'s message.
struct Infeasibility(Option<MpcConstraint>);

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(c) => write!(
                f,
                ": the {c} cannot be met with the other active constraints"
            ),
            None => write!(f, " (the interior-point solver's certificate)"),
        }
    }
}

/// Checks the solve inputs: lengths N, finite values, non-empty boxes.
pub(crate) fn check_inputs(
    n: usize,
    x0: &AxisState,
    p_ref: &[f64],
    lo: &[f64],
    hi: &[f64],
) -> Result<(), MpcError> {
    for (what, v) in [("p_ref", p_ref), ("lo", lo), ("hi", hi)] {
        if v.len() != n {
            return Err(MpcError::WrongLength {
                what,
                len: v.len(),
                expected: n,
            });
        }
    }
    for (what, v) in [("x0", &x0[..]), ("p_ref", p_ref), ("lo", lo), ("hi", hi)] {
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(MpcError::NotFinite { what, index, value });
        }
    }
    if let Some(sample) = (0..n).find(|&i| lo[i] > hi[i]) {
        return Err(MpcError::EmptyBox {
            sample,
            lo: lo[sample],
            hi: hi[sample],
        });
    }
    Ok(())
}

/// The LIPM jerk MPC family, one axis (Eq. 1–4): [`LipmMpc`] (Eq. 4, unconstrained), [`crate::ConstrainedMpc`]
/// (Eq. 3 with CoP boxes and jerk bounds, dual active set) and [`crate::ClarabelMpc`] (the same QP by clarabel).
/// A caller written against this trait, or against one solver's inherent methods of the same names, swaps
/// solvers by changing the line that builds it.
pub trait JerkMpc {
    /// The settings of Eq. (1)–(3).
    fn settings(&self) -> &MpcSettings;
    /// Solves Eq. (3) for the state `x0` `[m, m/s, m/s²]`, the reference CoPs `p_ref` and the CoP boxes
    /// `[lo_i, hi_i]` `[m]` (each of length N; index i applies to sample k+1+i). On success the jerk sequence
    /// and the predicted CoPs are kept ([`Self::jerks`], [`Self::predicted_cops`]); on error the previous
    /// ones are.
    ///
    /// # Errors
    /// [`MpcError`]: bad lengths, non-finite inputs or an empty box (all solvers, the same error for the same
    /// input); an infeasible QP, numerical failure or too many iterations (the constrained solvers).
    fn solve(
        &mut self,
        x0: &AxisState,
        p_ref: &[f64],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<MpcSolveInfo, MpcError>;
    /// The jerk sequence `U_k = [u_k … u_{k+N−1}]` `[m/s³]` of the last successful solve (zeros before the
    /// first).
    fn jerks(&self) -> &[f64];
    /// The predicted CoPs `p_{k+1} … p_{k+N}` `[m]` of the last successful solve (Eq. 2 applied to
    /// [`Self::jerks`]; zeros before the first).
    fn predicted_cops(&self) -> &[f64];
}

/// The closed-form MPC of Eq. (4): constant gains computed once from the settings.
///
/// Two ways to use it: [`Self::jerk`] and [`Self::step`] are the cheap path (`&self`, O(N), no input checks,
/// allocation-free; the planner's CoM reference runs on it), and [`Self::solve`] is the family's call
/// ([`JerkMpc`]): the same first jerk bit for bit, plus the whole unconstrained optimum `U_k` of Eq. (3) and
/// its predicted CoPs (O(N²), allocation-free). The CoP boxes given to `solve` are checked like those of
/// the constrained solvers but not enforced.
#[derive(Debug, Clone)]
pub struct LipmMpc {
    settings: MpcSettings,
    /// Gains on the reference, N × N row-major: row i is `e_iᵀ (P_uᵀP_u + R/Q I)⁻¹ P_uᵀ`, the gain of
    /// `u_{k+i}`; row 0 is the gain row `K` of Eq. (4).
    gain_ref: Vec<f64>,
    /// Gains on the state: row i is (row i of `gain_ref`) `P_x`; row 0 is `K P_x` of Eq. (4).
    gain_state: Vec<[f64; 3]>,
    /// The last successful solve's jerks `[m/s³]` and predicted CoPs `[m]`.
    jerks: Vec<f64>,
    cops: Vec<f64>,
    /// Scratch of a solve, swapped with `jerks`/`cops` once it succeeded.
    next_jerks: Vec<f64>,
    next_cops: Vec<f64>,
}

impl LipmMpc {
    /// Computes the gains of Eq. (4) (and those of the later jerks of the sequence, for [`Self::solve`]).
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
        // All rows: G = H⁻¹ P_uᵀ (row i: the gain of u_{k+i}), G P_x; row 0 is replaced by K, K P_x as computed
        // above, so that `solve`'s first jerk is `jerk`'s bit for bit.
        let g = chol.solve(&pu.transpose());
        let gs = &g * &px;
        let mut gain_ref = vec![0.0; n * n];
        let mut gain_state = vec![[0.0; 3]; n];
        for i in 0..n {
            for j in 0..n {
                gain_ref[i * n + j] = if i == 0 { k[j] } else { g[(i, j)] };
            }
            gain_state[i] = if i == 0 {
                [ks[0], ks[1], ks[2]]
            } else {
                [gs[(i, 0)], gs[(i, 1)], gs[(i, 2)]]
            };
        }
        Ok(Self {
            settings,
            gain_ref,
            gain_state,
            jerks: vec![0.0; n],
            cops: vec![0.0; n],
            next_jerks: vec![0.0; n],
            next_cops: vec![0.0; n],
        })
    }
    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }
    /// The gain row `K` on the reference CoPs (Eq. 4), length N.
    pub fn gain_ref(&self) -> &[f64] {
        &self.gain_ref[..self.settings.horizon]
    }
    /// Eq. (4): the optimal jerk `[m/s³]` for state `x` and the next N reference CoPs `p_ref` `[m]`
    /// (`p_ref[i]` is the reference at sample k+1+i). A shorter `p_ref` is extended by its last value.
    /// Allocation-free, O(N), no input checks (the cheap path; [`Self::solve`] is the checked one).
    pub fn jerk(&self, x: &AxisState, p_ref: &[f64]) -> f64 {
        self.sequence_jerk(0, x, p_ref)
    }
    /// One MPC step: the jerk of Eq. (4) applied through Eq. (1). Returns the new state and the jerk.
    pub fn step(&self, x: &AxisState, p_ref: &[f64]) -> (AxisState, f64) {
        let u = self.jerk(x, p_ref);
        (lipm_step(x, u, self.settings.period), u)
    }
    /// Jerk `u_{k+row}` `[m/s³]` of the unconstrained optimum of Eq. (3) (row 0: Eq. 4).
    fn sequence_jerk(&self, row: usize, x: &AxisState, p_ref: &[f64]) -> f64 {
        let n = self.settings.horizon;
        let g = &self.gain_state[row];
        let mut u = -(g[0] * x[0] + g[1] * x[1] + g[2] * x[2]);
        let last = p_ref.last().copied().unwrap_or(0.0);
        for (i, k) in self.gain_ref[row * n..(row + 1) * n].iter().enumerate() {
            u += k * p_ref.get(i).copied().unwrap_or(last);
        }
        u
    }

    /// The family's solve ([`JerkMpc::solve`]): the unconstrained optimum `U_k` of Eq. (3) for state `x0` and
    /// the reference CoPs `p_ref` `[m]` (length N), its first jerk being Eq. (4)'s ([`Self::jerk`], bit for
    /// bit), and the predicted CoPs (Eq. 2, by rolling Eq. 1 forward). The boxes `lo`, `hi` `[m]` are checked
    /// (length N, finite, non-empty) but not enforced: the closed form has no constraints (`active` = 0).
    /// Allocation-free, O(N²). On error the previous solution is kept.
    ///
    /// # Errors
    /// [`MpcError`]: bad lengths, non-finite inputs, an empty box, or non-finite results (inputs so large that
    /// products overflow).
    pub fn solve(
        &mut self,
        x0: &AxisState,
        p_ref: &[f64],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<MpcSolveInfo, MpcError> {
        let s = self.settings;
        let n = s.horizon;
        check_inputs(n, x0, p_ref, lo, hi)?;
        let mut x = *x0;
        for i in 0..n {
            let u = self.sequence_jerk(i, x0, p_ref);
            x = lipm_step(&x, u, s.period);
            self.next_jerks[i] = u;
            self.next_cops[i] = lipm_cop(&x, s.com_height, s.gravity);
        }
        if !(self.next_jerks.iter().chain(&self.next_cops)).all(|v| v.is_finite()) {
            return Err(MpcError::Numerical { iterations: 0 });
        }
        std::mem::swap(&mut self.jerks, &mut self.next_jerks);
        std::mem::swap(&mut self.cops, &mut self.next_cops);
        Ok(MpcSolveInfo {
            status: MpcStatus::Solved,
            jerk: self.jerks[0],
            iterations: 0,
            active: 0,
            warm_kept: 0,
        })
    }
    /// The jerk sequence `U_k` `[m/s³]` of the last successful [`Self::solve`] (zeros before the first).
    pub fn jerks(&self) -> &[f64] {
        &self.jerks
    }
    /// The predicted CoPs `p_{k+1} … p_{k+N}` `[m]` of the last successful [`Self::solve`] (Eq. 2).
    pub fn predicted_cops(&self) -> &[f64] {
        &self.cops
    }
}

/// Implements [`JerkMpc`] for a solver type by its inherent methods of the same names (the three solvers of
/// the family keep those as inherent methods, so a caller needs no trait import).
macro_rules! impl_jerk_mpc {
    ($t:ty) => {
        impl $crate::mpc::JerkMpc for $t {
            fn settings(&self) -> &$crate::mpc::MpcSettings {
                <$t>::settings(self)
            }
            fn solve(
                &mut self,
                x0: &$crate::mpc::AxisState,
                p_ref: &[f64],
                lo: &[f64],
                hi: &[f64],
            ) -> Result<$crate::mpc::MpcSolveInfo, $crate::mpc::MpcError> {
                <$t>::solve(self, x0, p_ref, lo, hi)
            }
            fn jerks(&self) -> &[f64] {
                <$t>::jerks(self)
            }
            fn predicted_cops(&self) -> &[f64] {
                <$t>::predicted_cops(self)
            }
        }
    };
}
pub(crate) use impl_jerk_mpc;

impl_jerk_mpc!(LipmMpc);
