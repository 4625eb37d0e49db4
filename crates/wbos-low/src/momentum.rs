//! The centre of mass, its Jacobian and its `J̇ v` read off the base rows of the dynamics, which a tick has
//! already computed: no pass over the tree of its own.
//!
//! **Why it holds.** The base's velocity is a twist in base coordinates, so the base rows of `A v` are the
//! whole robot's spatial momentum about the base origin in base axes, and its linear part is the linear
//! momentum `p_b = R_world_baseᵀ m ċ`, whatever the reference point. Hence
//! `J_com = R_world_base A[0..3, :] / m`. The base rows of `A v̇ + C` are that momentum's rate in the
//! moving base frame, `ṗ_b + ω_b × p_b = R_world_baseᵀ m c̈`, so with `v̇ = 0`,
//! `J̇_com v = R_world_base C[0..3] / m`. The tick's bias holds `C + g` with gravity folded in, and the
//! linear base rows of `g` are the robot's weight in base axes, `m R_world_baseᵀ (−g_world)`:
//! `J̇_com v = R_world_base b[0..3] / m + g_world`. The CoM itself is the first moment of the root's
//! composite inertia, `c = p_base + R_world_base h₀ / m`.
//!
//! [`crate::dynamics::com_jacobian`] computes the same three quantities from subtree sums of the model
//! (an independent route; the test `tests/com_routes.rs` compares the two).

use nalgebra::Vector3;

use crate::dynamics::DynamicsData;
use crate::model::RobotModel;

/// Fills the CoM [m], the CoM Jacobian (3 × nv, world axes) and `J̇_com v` [m/s²] of `data` from the root's
/// composite inertia, the base rows of the mass matrix and the bias `b + g` (module docs). Call after the
/// CRBA and the bias pass at the same `(q, v)`.
pub(crate) fn com_from_base_rows(model: &RobotModel, data: &mut DynamicsData) {
    let nv = model.nv();
    let root = &data.composite[0];
    let inv_m = 1.0 / root.mass;
    let base = &data.world[0];
    data.com = base.trans + base.rot * (root.h * inv_m);
    let b = &data.bias;
    data.com_drift = base.rot * (Vector3::new(b[0], b[1], b[2]) * inv_m) + model.gravity();
    let r_over_m = base.rot * inv_m;
    let a = data.mass_matrix.as_slice();
    let jc = data.com_jacobian.as_mut_slice();
    // Both column-major: column c of A starts at c nv, column c of J_com at 3 c.
    for (col_j, col_a) in jc.chunks_exact_mut(3).zip(a.chunks_exact(nv)) {
        let x = r_over_m * Vector3::new(col_a[0], col_a[1], col_a[2]);
        col_j.copy_from_slice(x.as_slice());
    }
}
