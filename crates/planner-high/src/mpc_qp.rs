//! The constrained LIPM MPC as a condensed QP (Eq. 2–3 plus bounds), shared by both solvers.
//!
//! Per axis, with `e = P^ref − P_x x̂_k` and `H = Q P_uᵀP_u + R I` (constant):
//!
//! `min_U ½ Uᵀ H U − Q eᵀ P_u U` subject to `lo_i − (P_x x̂_k)_i ≤ (P_u U)_i ≤ hi_i − (P_x x̂_k)_i` (CoP box,
//! Eq. 2) and `−j_max ≤ U_i ≤ j_max`. The jerks are the only variables; both constraint families are rows of
//! `D = [P_u; I]` (2N × N) with two-sided bounds. The x and y axes are two independent QPs of this form.

use biped_core::Range;

use crate::error::SettingsError;
use crate::mpc::{AxisState, MpcSettings, lipm_cop, lipm_step};

/// Bounds of the constrained MPC (Eq. 3 with `|u_i| ≤ j_max`; the CoP boxes are given per solve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpcBounds {
    /// Largest jerk magnitude `j_max` `[m/s³]`, in (0, ∞) (finite).
    pub jerk_max: f64,
}

impl MpcBounds {
    /// Checks the range of `jerk_max`, (0, ∞).
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming `jerk_max`.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::open(0.0, f64::INFINITY).check("jerk_max", self.jerk_max)?;
        Ok(())
    }
}

/// The constant data of the condensed QP (Model): Eq. (2)'s `P_x` rows and `P_u` (lower-triangular Toeplitz,
/// stored as its first column) and the Hessian `H = Q P_uᵀP_u + R I`.
#[derive(Debug, Clone)]
pub(crate) struct CondensedQp {
    pub(crate) n: usize,
    pub(crate) q: f64,
    /// Rows of `P_x`.
    pub(crate) px: Vec<[f64; 3]>,
    /// First column of `P_u`: `P_u[i][j] = pu_col[i − j]`.
    pub(crate) pu_col: Vec<f64>,
    /// `H`, column-major N × N.
    pub(crate) hess: Vec<f64>,
}

impl CondensedQp {
    pub(crate) fn new(s: &MpcSettings) -> Self {
        let (t, n, h) = (s.period, s.horizon, s.com_height / s.gravity);
        let px = (1..=n)
            .map(|i| {
                let i = i as f64;
                [1.0, i * t, i * i * t * t / 2.0 - h]
            })
            .collect();
        let pu_col: Vec<f64> = (0..n)
            .map(|d| {
                let d = d as f64;
                (1.0 + 3.0 * d + 3.0 * d * d) * t * t * t / 6.0 - t * h
            })
            .collect();
        // H[a][b] = Q Σ_{i ≥ max(a,b)} P_u[i][a] P_u[i][b] + R δ_ab.
        let mut hess = vec![0.0; n * n];
        for a in 0..n {
            for b in a..n {
                let mut acc = 0.0;
                for i in b..n {
                    acc += pu_col[i - a] * pu_col[i - b];
                }
                let v = s.q * acc + if a == b { s.r } else { 0.0 };
                hess[a * n + b] = v;
                hess[b * n + a] = v;
            }
        }
        Self {
            n,
            q: s.q,
            px,
            pu_col,
            hess,
        }
    }

    /// `(P_x x̂)_i` `[m]`: the CoP at sample k+1+i with zero jerk.
    pub(crate) fn free_cop(&self, x0: &AxisState, i: usize) -> f64 {
        let r = &self.px[i];
        r[0] * x0[0] + r[1] * x0[1] + r[2] * x0[2]
    }

    /// `out = P_u u` (O(N²/2)).
    pub(crate) fn pu_times(&self, u: &[f64], out: &mut [f64]) {
        for i in 0..self.n {
            let mut acc = 0.0;
            for j in 0..=i {
                acc += self.pu_col[i - j] * u[j];
            }
            out[i] = acc;
        }
    }
}

/// Eq. (3)'s cost `½Q Σ (p_{k+i} − p^ref_i)² + ½R Σ u_i²` of a jerk sequence, by rolling Eq. (1) forward
/// from `x0` (independent of the prediction matrices). Used to compare solvers.
pub fn eq3_cost(s: &MpcSettings, x0: &AxisState, p_ref: &[f64], jerks: &[f64]) -> f64 {
    let mut x = *x0;
    let mut cost = 0.0;
    for (u, r) in jerks.iter().zip(p_ref) {
        x = lipm_step(&x, *u, s.period);
        let e = lipm_cop(&x, s.com_height, s.gravity) - r;
        cost += 0.5 * s.q * e * e + 0.5 * s.r * u * u;
    }
    cost
}
