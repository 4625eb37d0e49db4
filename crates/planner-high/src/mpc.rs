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
