//! Fixed-size spatial algebra used inside the recursions (no allocation, no 6×6 products).
//!
//! A spatial motion (twist or spatial acceleration) is stored as an angular and a linear 3-vector, both
//! expressed in one frame and referred to that frame's origin; a spatial force likewise (moment about the
//! origin, force). A [`Pose`] `X_a_b` maps coordinates of frame `b` into frame `a`: `x_a = R x_b + p`.

use nalgebra::{Matrix3, Vector3};

/// Rigid transform `a ← b`: rotation `rot` [-] and translation `trans` `[m]` (origin of `b` in `a`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation matrix `R_a_b`.
    pub rot: Matrix3<f64>,
    /// Position of the origin of `b`, expressed in `a` `[m]`.
    pub trans: Vector3<f64>,
}

impl Pose {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }

    /// `self ∘ other`: if `self = X_a_b` and `other = X_b_c`, returns `X_a_c`.
    #[inline]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose {
            rot: self.rot * other.rot,
            trans: self.trans + self.rot * other.trans,
        }
    }

    /// Maps a point given in `b` into `a`.
    #[inline]
    pub fn transform_point(&self, p_b: &Vector3<f64>) -> Vector3<f64> {
        self.trans + self.rot * p_b
    }

    /// The inverse transform `b ← a`.
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            rot: rt,
            trans: -(rt * self.trans),
        }
    }

    /// As an `Isometry3` (the rotation re-orthonormalised into a unit quaternion).
    pub fn to_isometry(&self) -> nalgebra::Isometry3<f64> {
        let rot = nalgebra::Rotation3::from_matrix_unchecked(self.rot);
        nalgebra::Isometry3::from_parts(
            self.trans.into(),
            nalgebra::UnitQuaternion::from_rotation_matrix(&rot),
        )
    }
}

/// A spatial motion vector (twist [rad/s, m/s] or spatial acceleration [rad/s², m/s²]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Angular part.
    pub ang: Vector3<f64>,
    /// Linear part (of the point at the frame origin).
    pub lin: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self {
            ang: Vector3::zeros(),
            lin: Vector3::zeros(),
        }
    }

    /// Expresses a motion given in the parent frame `a` in the child frame `b`, where `x = X_a_b`.
    #[inline]
    pub fn parent_to_child(&self, x: &Pose) -> Motion {
        let rt = x.rot.transpose();
        Motion {
            ang: rt * self.ang,
            lin: rt * (self.lin + self.ang.cross(&x.trans)),
        }
    }

    /// Motion cross product `self ×ₘ other`.
    #[inline]
    pub fn cross_motion(&self, other: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&other.ang),
            lin: self.ang.cross(&other.lin) + self.lin.cross(&other.ang),
        }
    }

    /// Force cross product `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// Sum.
    #[inline]
    pub fn add(&self, o: &Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

/// A spatial force: moment about the frame origin [N·m] and force `[N]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Force {
    /// Moment about the frame origin.
    pub ang: Vector3<f64>,
    /// Force.
    pub lin: Vector3<f64>,
}

impl Force {
    /// The zero force.
    #[inline]
    pub fn zero() -> Self {
        Self {
            ang: Vector3::zeros(),
            lin: Vector3::zeros(),
        }
    }

    /// Expresses a force given in the child frame `b` in the parent frame `a`, where `x = X_a_b`.
    #[inline]
    pub fn child_to_parent(&self, x: &Pose) -> Force {
        let lin = x.rot * self.lin;
        Force {
            ang: x.rot * self.ang + x.trans.cross(&lin),
            lin,
        }
    }

    /// Sum.
    #[inline]
    pub fn add(&self, o: &Force) -> Force {
        Force {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }

    /// Dot product with a motion (power `[W]`).
    #[inline]
    pub fn dot(&self, m: &Motion) -> f64 {
        self.ang.dot(&m.ang) + self.lin.dot(&m.lin)
    }
}

/// Spatial inertia about a frame origin: mass `m` `[kg]`, first moment `h = m c` [kg·m] and rotational inertia
/// about the origin `i_o` [kg·m²], all in that frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia {
    /// Mass `[kg]`.
    pub mass: f64,
    /// First moment of mass `m c` [kg·m].
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin [kg·m²].
    pub i_o: Matrix3<f64>,
}

/// Skew-symmetric matrix `[v]×`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl SpatialInertia {
    /// The zero inertia.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            h: Vector3::zeros(),
            i_o: Matrix3::zeros(),
        }
    }

    /// From mass, centre of mass `c` and rotational inertia about the centre of mass `i_c`, in one frame.
    pub fn from_com(mass: f64, c: Vector3<f64>, i_c: Matrix3<f64>) -> Self {
        let i_o = i_c + mass * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
        Self {
            mass,
            h: mass * c,
            i_o,
        }
    }

    /// Centre of mass `[m]` (zero for a massless inertia).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// Momentum `I v` of a motion.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            ang: self.i_o * v.ang + self.h.cross(&v.lin),
            lin: self.mass * v.lin - self.h.cross(&v.ang),
        }
    }

    /// Expresses an inertia given in the child frame `b` in the parent frame `a`, where `x = X_a_b`.
    #[inline]
    pub fn child_to_parent(&self, x: &Pose) -> SpatialInertia {
        let h_r = x.rot * self.h;
        let i_r = x.rot * self.i_o * x.rot.transpose();
        self.translated(h_r, i_r, &x.trans)
    }

    /// The inertia of the same mass whose first moment and rotational inertia, already rotated into the
    /// new axes, are `h_r` and `i_r`, moved to the new origin at `p` (the parallel-axis theorem).
    #[inline]
    pub(crate) fn translated(
        &self,
        h_r: Vector3<f64>,
        i_r: Matrix3<f64>,
        p: &Vector3<f64>,
    ) -> Self {
        let pp = p * p.transpose();
        let ph = p * h_r.transpose();
        let scal = self.mass * p.norm_squared() + 2.0 * p.dot(&h_r);
        let i_o = i_r + Matrix3::identity() * scal - self.mass * pp - ph - ph.transpose();
        SpatialInertia {
            mass: self.mass,
            h: h_r + self.mass * p,
            i_o,
        }
    }

    /// Sum of two inertias expressed in the same frame.
    #[inline]
    pub fn add(&self, o: &SpatialInertia) -> SpatialInertia {
        SpatialInertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            i_o: self.i_o + o.i_o,
        }
    }
}

/// Rotation by angle `q` `[rad]` about the unit `axis` (Rodrigues' formula).
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, q: f64) -> Matrix3<f64> {
    let (s, c) = q.sin_cos();
    // I + s [a]× + (1 − c) [a]×², with [a]×² = a aᵀ − I for a unit axis, written out entry by entry.
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    let (tx, ty, tz) = (t * x, t * y, t * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    Matrix3::new(
        c + tx * x,
        tx * y - sz,
        tx * z + sy,
        tx * y + sz,
        c + ty * y,
        ty * z - sx,
        tx * z - sy,
        ty * z + sx,
        c + tz * z,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_transform_matches_parallel_axis() {
        // A point-like mass 2 kg at c in b; b translated by p and rotated: I_o in a must be m(|c_a|²1 − c_a c_aᵀ).
        let m = 2.0;
        let c = Vector3::new(0.1, -0.2, 0.3);
        let ib = SpatialInertia::from_com(m, c, Matrix3::zeros());
        let x = Pose {
            rot: axis_angle(&Vector3::new(0.0, 0.6, 0.8), 0.7),
            trans: Vector3::new(0.5, 0.4, -0.1),
        };
        let ia = ib.child_to_parent(&x);
        let ca = x.transform_point(&c);
        let expected = m * (Matrix3::identity() * ca.norm_squared() - ca * ca.transpose());
        assert!(
            (ia.i_o - expected).norm() < 1e-12,
            "got {} expected {}",
            ia.i_o,
            expected
        );
        assert!((ia.h - m * ca).norm() < 1e-12);
    }
}
