//! The CoM reference: the closed-form MPC of Eq. (4) run over the whole plan on both axes, the reference CoP
//! being the supporting foothold (Eq. 1–4).

use crate::Point2;
use crate::mpc::{AxisState, LipmMpc, lipm_cop};
use crate::walkplan::{ComSample, Foothold};

/// The reference CoP `[m]` at time `t` `[s]`: `before` until the first touchdown, then the supporting foothold,
/// and from the last touchdown on the midpoint of the last two footholds (double support at the goal).
pub fn cop_reference(footholds: &[Foothold], before: Point2, t: f64) -> Point2 {
    let k = footholds.partition_point(|f| f.t <= t);
    match k {
        0 => before,
        k if k == footholds.len() && k >= 2 => {
            let (a, b) = (&footholds[k - 2], &footholds[k - 1]);
            [0.5 * (a.x + b.x), 0.5 * (a.y + b.y)]
        }
        k => footholds[k - 1].p_world(),
    }
}

/// Rolls the MPC out from `(com_x, com_y)` at t = 0 to `t_end` `[s]`, one sample per period.
pub fn com_reference(
    mpc: &LipmMpc,
    footholds: &[Foothold],
    before: Point2,
    com_x: AxisState,
    com_y: AxisState,
    t_end: f64,
) -> Vec<ComSample> {
    let s = mpc.settings();
    let (dt, n) = (s.period, s.horizon);
    let k_end = (t_end / dt).ceil().max(0.0) as usize;
    let refs: Vec<Point2> = (0..=k_end + n)
        .map(|k| cop_reference(footholds, before, k as f64 * dt))
        .collect();
    let rx: Vec<f64> = refs.iter().map(|p| p[0]).collect();
    let ry: Vec<f64> = refs.iter().map(|p| p[1]).collect();
    let (mut x, mut y) = (com_x, com_y);
    let mut out = Vec::with_capacity(k_end + 1);
    for k in 0..=k_end {
        out.push(ComSample {
            t: k as f64 * dt,
            x: x[0],
            vx: x[1],
            ax: x[2],
            y: y[0],
            vy: y[1],
            ay: y[2],
            cop_x: lipm_cop(&x, s.com_height, s.gravity),
            cop_y: lipm_cop(&y, s.com_height, s.gravity),
            cop_ref_x: rx[k],
            cop_ref_y: ry[k],
        });
        x = mpc.step(&x, &rx[k + 1..k + 1 + n]).0;
        y = mpc.step(&y, &ry[k + 1..k + 1 + n]).0;
    }
    out
}
