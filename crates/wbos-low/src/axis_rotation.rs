//! Joint rotations about a coordinate axis in their cheap form. Every joint of the workspace's robots turns
//! about `±x`, `±y` or `±z` of a joint frame that is not rotated against its parent, so its rotation leaves
//! one coordinate alone and turns the other two in a plane: `R v` costs 4 multiplications instead of 9, and
//! `R I Rᵀ` about 15 instead of 45. The recursions of [`crate::dynamics`] use these forms for the local
//! transforms `X_parent_body`, and the general 3 × 3 products for any other joint.

use nalgebra::{Matrix3, Vector3};

use crate::spatial::{Force, Motion, Pose, SpatialInertia};

/// A rotation about the coordinate axis `axis` (0, 1, 2 for x, y, z) by the angle whose cosine and sine are
/// `c` and `s` (a negative axis folded into the sign of `s`), or, with `axis` = [`AxisRotation::GENERAL`],
/// "use the pose's matrix".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisRotation {
    /// The fixed coordinate (0, 1, 2), or [`AxisRotation::GENERAL`].
    pub axis: usize,
    /// Cosine of the angle [-].
    pub c: f64,
    /// Sine of the angle about `+e_axis` [-].
    pub s: f64,
}

impl AxisRotation {
    /// The marker of a rotation that is not about a coordinate axis.
    pub const GENERAL: usize = 3;

    /// A rotation that is not about a coordinate axis: the pose's matrix is used.
    pub fn general() -> Self {
        Self {
            axis: Self::GENERAL,
            c: 1.0,
            s: 0.0,
        }
    }

    /// The coordinate axis of a unit `axis` (`Some((index, sign))` when it is exactly `±e_index`).
    pub fn coordinate_axis(axis: &Vector3<f64>) -> Option<(usize, f64)> {
        (0..3).find_map(|a| {
            let (i, j) = Self::plane(a);
            (axis[i] == 0.0 && axis[j] == 0.0 && axis[a].abs() == 1.0).then(|| (a, axis[a]))
        })
    }

    /// The two coordinates that turn, in the order `(i, j)` with `R e_i = c e_i + s e_j`.
    #[inline]
    fn plane(a: usize) -> (usize, usize) {
        ((a + 1) % 3, (a + 2) % 3)
    }

    /// True when this is a coordinate-axis rotation (not [`AxisRotation::GENERAL`]).
    #[inline(always)]
    pub fn is_axis(&self) -> bool {
        self.axis < Self::GENERAL
    }

    /// The matrix `R` (valid for a coordinate-axis rotation).
    pub fn matrix(&self) -> Matrix3<f64> {
        let (i, j) = Self::plane(self.axis);
        let mut r = Matrix3::zeros();
        r[(self.axis, self.axis)] = 1.0;
        r[(i, i)] = self.c;
        r[(j, j)] = self.c;
        r[(i, j)] = -self.s;
        r[(j, i)] = self.s;
        r
    }

    /// `R v`.
    #[inline(always)]
    pub fn rotate(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.turn(v, self.s)
    }

    /// `Rᵀ v`.
    #[inline(always)]
    pub fn rotate_t(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.turn(v, -self.s)
    }

    /// `v` turned by `(c, s)` in the plane of the axis. The axis is matched to constant indices so that
    /// each case compiles to straight-line arithmetic.
    #[inline(always)]
    fn turn(&self, v: &Vector3<f64>, s: f64) -> Vector3<f64> {
        match self.axis {
            0 => turn_in::<1, 2>(v, self.c, s),
            1 => turn_in::<2, 0>(v, self.c, s),
            _ => turn_in::<0, 1>(v, self.c, s),
        }
    }

    /// `R I Rᵀ` of a symmetric `I`.
    #[inline(always)]
    pub fn sandwich(&self, m: &Matrix3<f64>) -> Matrix3<f64> {
        match self.axis {
            0 => sandwich_in::<0, 1, 2>(m, self.c, self.s),
            1 => sandwich_in::<1, 2, 0>(m, self.c, self.s),
            _ => sandwich_in::<2, 0, 1>(m, self.c, self.s),
        }
    }

    /// `R_parent R`: the rotation of a body whose parent has rotation `parent` (columns `i`, `j` of the
    /// parent's matrix turned, column `axis` kept).
    #[inline(always)]
    pub fn after(&self, parent: &Matrix3<f64>) -> Matrix3<f64> {
        match self.axis {
            0 => after_in::<1, 2>(parent, self.c, self.s),
            1 => after_in::<2, 0>(parent, self.c, self.s),
            _ => after_in::<0, 1>(parent, self.c, self.s),
        }
    }
}

/// `v` with coordinates `I`, `J` turned: `(c v_I − s v_J, s v_I + c v_J)`.
#[inline(always)]
fn turn_in<const I: usize, const J: usize>(v: &Vector3<f64>, c: f64, s: f64) -> Vector3<f64> {
    let mut out = *v;
    out[I] = c * v[I] - s * v[J];
    out[J] = s * v[I] + c * v[J];
    out
}

/// `R I Rᵀ` for the rotation in the plane `(I, J)` about `A`.
#[inline(always)]
fn sandwich_in<const A: usize, const I: usize, const J: usize>(
    m: &Matrix3<f64>,
    c: f64,
    s: f64,
) -> Matrix3<f64> {
    let (ii, jj, ij) = (m[(I, I)], m[(J, J)], m[(I, J)]);
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let mut out = *m;
    let ai = c * m[(A, I)] - s * m[(A, J)];
    let aj = s * m[(A, I)] + c * m[(A, J)];
    out[(A, I)] = ai;
    out[(I, A)] = ai;
    out[(A, J)] = aj;
    out[(J, A)] = aj;
    out[(I, I)] = cc * ii - 2.0 * cs * ij + ss * jj;
    out[(J, J)] = ss * ii + 2.0 * cs * ij + cc * jj;
    let x = cs * (ii - jj) + (cc - ss) * ij;
    out[(I, J)] = x;
    out[(J, I)] = x;
    out
}

/// `parent R` for the rotation in the plane `(I, J)`: columns `I`, `J` of `parent` turned.
#[inline(always)]
fn after_in<const I: usize, const J: usize>(parent: &Matrix3<f64>, c: f64, s: f64) -> Matrix3<f64> {
    let mut out = *parent;
    for r in 0..3 {
        let (x, y) = (parent[(r, I)], parent[(r, J)]);
        out[(r, I)] = c * x + s * y;
        out[(r, J)] = c * y - s * x;
    }
    out
}

/// `X_parent_body` with its rotation's cheap form, when it has one: the local transform of the recursions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LocalPose<'a> {
    /// The pose, with the rotation as a matrix (always valid).
    pub pose: &'a Pose,
    /// The rotation about a coordinate axis, or [`AxisRotation::GENERAL`].
    pub rot: &'a AxisRotation,
}

impl<'a> LocalPose<'a> {
    /// Body `b`'s local pose from the parallel arrays of poses and their rotations' cheap forms.
    #[inline(always)]
    pub(crate) fn at(poses: &'a [Pose], rots: &'a [AxisRotation], b: usize) -> Self {
        Self {
            pose: &poses[b],
            rot: &rots[b],
        }
    }
}

impl Motion {
    /// [`Motion::parent_to_child`] through a local pose.
    #[inline(always)]
    pub(crate) fn parent_to_child_local(&self, x: LocalPose<'_>) -> Motion {
        if !x.rot.is_axis() {
            return self.parent_to_child(x.pose);
        }
        Motion {
            ang: x.rot.rotate_t(&self.ang),
            lin: x.rot.rotate_t(&(self.lin + self.ang.cross(&x.pose.trans))),
        }
    }
}

impl Force {
    /// [`Force::child_to_parent`] through a local pose.
    #[inline(always)]
    pub(crate) fn child_to_parent_local(&self, x: LocalPose<'_>) -> Force {
        if !x.rot.is_axis() {
            return self.child_to_parent(x.pose);
        }
        let lin = x.rot.rotate(&self.lin);
        Force {
            ang: x.rot.rotate(&self.ang) + x.pose.trans.cross(&lin),
            lin,
        }
    }
}

impl SpatialInertia {
    /// [`SpatialInertia::child_to_parent`] through a local pose.
    #[inline(always)]
    pub(crate) fn child_to_parent_local(&self, x: LocalPose<'_>) -> SpatialInertia {
        if !x.rot.is_axis() {
            return self.child_to_parent(x.pose);
        }
        let h_r = x.rot.rotate(&self.h);
        let i_r = x.rot.sandwich(&self.i_o);
        self.translated(h_r, i_r, &x.pose.trans)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::axis_angle;

    fn close(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    /// Every form against the general products with `axis_angle`'s matrix, for the six signed axes at
    /// angles over a full turn. The two routes round differently: 1e-14 is some tens of ε on O(1) entries.
    #[test]
    fn the_cheap_forms_match_the_matrix_products() {
        let v = Vector3::new(0.3, -1.2, 0.7);
        let m = Matrix3::new(2.0, 0.3, -0.1, 0.3, 1.5, 0.25, -0.1, 0.25, 1.1);
        let parent = axis_angle(&Vector3::new(0.6, 0.0, 0.8), 0.9);
        let p = Vector3::new(0.1, -0.05, -0.4);
        let mut worst = 0.0f64;
        for a in 0..3 {
            for sign in [1.0, -1.0] {
                let mut axis = Vector3::zeros();
                axis[a] = sign;
                assert_eq!(AxisRotation::coordinate_axis(&axis), Some((a, sign)));
                for k in 0..13 {
                    let q = -3.0 + 0.5 * k as f64;
                    let r = axis_angle(&axis, q);
                    let (s, c) = q.sin_cos();
                    let fast = AxisRotation {
                        axis: a,
                        c,
                        s: sign * s,
                    };
                    worst = worst
                        .max(close(fast.matrix().as_slice(), r.as_slice()))
                        .max(close(fast.rotate(&v).as_slice(), (r * v).as_slice()))
                        .max(close(
                            fast.rotate_t(&v).as_slice(),
                            (r.transpose() * v).as_slice(),
                        ))
                        .max(close(
                            fast.sandwich(&m).as_slice(),
                            (r * m * r.transpose()).as_slice(),
                        ))
                        .max(close(
                            fast.after(&parent).as_slice(),
                            (parent * r).as_slice(),
                        ));
                    let pose = Pose { rot: r, trans: p };
                    let x = LocalPose {
                        pose: &pose,
                        rot: &fast,
                    };
                    let mo = Motion { ang: v, lin: m * v };
                    let fo = Force { ang: m * v, lin: v };
                    let ia = SpatialInertia::from_com(2.5, p, m);
                    let (m1, m2) = (mo.parent_to_child_local(x), mo.parent_to_child(&pose));
                    let (f1, f2) = (fo.child_to_parent_local(x), fo.child_to_parent(&pose));
                    let (i1, i2) = (ia.child_to_parent_local(x), ia.child_to_parent(&pose));
                    worst = worst
                        .max(close(m1.ang.as_slice(), m2.ang.as_slice()))
                        .max(close(m1.lin.as_slice(), m2.lin.as_slice()))
                        .max(close(f1.ang.as_slice(), f2.ang.as_slice()))
                        .max(close(f1.lin.as_slice(), f2.lin.as_slice()))
                        .max(close(i1.h.as_slice(), i2.h.as_slice()))
                        .max(close(i1.i_o.as_slice(), i2.i_o.as_slice()));
                }
            }
        }
        assert!(worst < 1e-14, "worst difference {worst:e}");
    }

    /// Only exact coordinate axes take the cheap forms.
    #[test]
    fn other_axes_are_general() {
        assert_eq!(
            AxisRotation::coordinate_axis(&Vector3::new(0.6, 0.0, 0.8)),
            None
        );
        assert_eq!(
            AxisRotation::coordinate_axis(&Vector3::new(1e-17, 1.0, 0.0)),
            None
        );
    }
}
