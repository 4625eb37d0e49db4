//! Rigid-body algorithms on a [`RobotModel`] with a [`DynamicsData`] workspace: forward kinematics, CRBA
//! (mass matrix `A(q)`), RNEA (`τ = RNEA(q, v, a)`, bias `b + g`, gravity `g`), point and CoM Jacobians and
//! their `J̇ v`. Recursions run in body coordinates with the fixed-size types of [`crate::spatial`]; nothing
//! allocates after [`DynamicsData::new`].
//!
//! Jacobians are **world-aligned** (Pinocchio's `LOCAL_WORLD_ALIGNED`): rows 0–2 are the linear velocity
//! of the point [m/s] and rows 3–5 the angular velocity of its link [rad/s], both in world axes, so
//! `[ṗ_world_point; ω_world_link] = J v`. `J̇ v` is the classical acceleration of the point (and the angular
//! acceleration of the link) when `a = v̇ = 0`, so `[p̈; ω̇] = J a + J̇ v`.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3, Vector6};

use crate::axis_rotation::{AxisRotation, LocalPose};
use crate::config::{base_rotation, check_len};
use crate::error::DynamicsError;
use crate::model::{JointKind, LinkId, RobotModel};
use crate::spatial::{Force, Motion, Pose, SpatialInertia, axis_angle, skew};

/// Workspace of the dynamics algorithms, sized for one model. Results are read through the accessors or the
/// references the algorithms return.
#[derive(Debug, Clone)]
pub struct DynamicsData {
    /// `X_parent_body` at the current `q`.
    pub(crate) local: Vec<Pose>,
    /// The rotation of `local` in its cheap form, when the joint turns about a coordinate axis.
    pub(crate) local_rot: Vec<AxisRotation>,
    /// `X_world_body` at the current `q`.
    pub(crate) world: Vec<Pose>,
    /// `X_world_link` for every link (filled by [`forward_kinematics`]).
    link_world: Vec<Pose>,
    /// Body twists in body coordinates.
    pub(crate) vel: Vec<Motion>,
    /// Spatial accelerations at `a = 0` without gravity (body coordinates): the `J̇ v` terms.
    pub(crate) drift: Vec<Motion>,
    /// Gravity as a fictitious base acceleration, propagated (body coordinates).
    grav_acc: Vec<Motion>,
    acc: Vec<Motion>,
    force: Vec<Force>,
    force_g: Vec<Force>,
    pub(crate) composite: Vec<SpatialInertia>,
    pub(crate) mass_matrix: DMatrix<f64>,
    tau: DVector<f64>,
    pub(crate) bias: DVector<f64>,
    gravity: DVector<f64>,
    jacobian: DMatrix<f64>,
    pub(crate) com: Vector3<f64>,
    pub(crate) com_jacobian: DMatrix<f64>,
    pub(crate) com_drift: Vector3<f64>,
    subtree_moment: Vec<Vector3<f64>>,
    subtree_mass: Vec<f64>,
}

impl DynamicsData {
    /// Allocates every buffer for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let nb = model.n_bodies();
        let nv = model.nv();
        Self {
            local: vec![Pose::identity(); nb],
            local_rot: vec![AxisRotation::general(); nb],
            world: vec![Pose::identity(); nb],
            link_world: vec![Pose::identity(); model.link_names().len()],
            vel: vec![Motion::zero(); nb],
            drift: vec![Motion::zero(); nb],
            grav_acc: vec![Motion::zero(); nb],
            acc: vec![Motion::zero(); nb],
            force: vec![Force::zero(); nb],
            force_g: vec![Force::zero(); nb],
            composite: vec![SpatialInertia::zero(); nb],
            mass_matrix: DMatrix::zeros(nv, nv),
            tau: DVector::zeros(nv),
            bias: DVector::zeros(nv),
            gravity: DVector::zeros(nv),
            jacobian: DMatrix::zeros(6, nv),
            com: Vector3::zeros(),
            com_jacobian: DMatrix::zeros(3, nv),
            com_drift: Vector3::zeros(),
            subtree_moment: vec![Vector3::zeros(); nb],
            subtree_mass: vec![0.0; nb],
        }
    }

    /// `X_parent_body` of body `b` with its rotation's cheap form.
    #[inline]
    pub(crate) fn local_pose(&self, b: usize) -> LocalPose<'_> {
        LocalPose::at(&self.local, &self.local_rot, b)
    }

    /// Mass matrix `A(q)` from the last [`crba`] or [`compute_all_terms`] [kg, kg·m, kg·m²].
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// `b + g` from the last [`bias_forces`] or [`compute_all_terms`] [N, N·m].
    pub fn bias(&self) -> &DVector<f64> {
        &self.bias
    }

    /// `g(q)` from the last [`gravity_forces`] or [`compute_all_terms`] [N, N·m] (a controller tick refreshes it
    /// only when it takes the general route, see `WbosController::dynamics`).
    pub fn gravity(&self) -> &DVector<f64> {
        &self.gravity
    }

    /// CoM position in the world `[m]` from the last [`center_of_mass`] or [`compute_all_terms`].
    pub fn com(&self) -> Vector3<f64> {
        self.com
    }

    /// CoM Jacobian (3 × nv, world axes) from the last [`com_jacobian`] or [`compute_all_terms`].
    pub fn com_jacobian(&self) -> &DMatrix<f64> {
        &self.com_jacobian
    }

    /// CoM `J̇ v` [m/s²] from the last [`com_jacobian`] or [`compute_all_terms`] (needs velocities).
    pub fn com_drift(&self) -> Vector3<f64> {
        self.com_drift
    }

    /// World pose of a link from the last kinematics call.
    pub fn link_pose(&self, model: &RobotModel, link: LinkId) -> Option<Isometry3<f64>> {
        let info = model.links.get(link.0)?;
        Some(self.world[info.body].compose(&info.offset).to_isometry())
    }

    /// World pose of the base body (the root link) from the last kinematics call.
    pub fn base_pose(&self) -> &Pose {
        &self.world[0]
    }
}

fn joint_motion(kind: JointKind, axis: &Vector3<f64>, qd: f64) -> Motion {
    match kind {
        JointKind::Prismatic => Motion {
            ang: Vector3::zeros(),
            lin: axis * qd,
        },
        _ => Motion {
            ang: axis * qd,
            lin: Vector3::zeros(),
        },
    }
}

fn joint_project(kind: JointKind, axis: &Vector3<f64>, f: &Force) -> f64 {
    match kind {
        JointKind::Prismatic => axis.dot(&f.lin),
        _ => axis.dot(&f.ang),
    }
}

/// Body poses only (no link poses): the common first step.
fn poses(
    model: &RobotModel,
    data: &mut DynamicsData,
    q: &DVector<f64>,
) -> Result<(), DynamicsError> {
    let r = base_rotation(model, q)?;
    let base = Pose {
        rot: *r.to_rotation_matrix().matrix(),
        trans: Vector3::new(q[0], q[1], q[2]),
    };
    data.local[0] = base;
    data.world[0] = base;
    for (j, joint) in model.joints().iter().enumerate() {
        let b = j + 1;
        let body = &model.bodies[b];
        let qj = q[7 + j];
        let pl = &body.placement;
        let general = AxisRotation::general();
        let (local, rot) = match (joint.kind, body.unrotated, body.coord_axis) {
            // The placement's rotation is the identity: a turn by 0 about any axis.
            (JointKind::Prismatic, true, _) => (
                Pose {
                    rot: pl.rot,
                    trans: pl.trans + joint.axis * qj,
                },
                AxisRotation {
                    axis: 0,
                    c: 1.0,
                    s: 0.0,
                },
            ),
            (JointKind::Prismatic, false, _) => (
                Pose {
                    rot: pl.rot,
                    trans: pl.trans + pl.rot * (joint.axis * qj),
                },
                general,
            ),
            (_, true, Some((axis, sign))) => {
                let (s, c) = qj.sin_cos();
                let rot = AxisRotation {
                    axis,
                    c,
                    s: sign * s,
                };
                (
                    Pose {
                        rot: rot.matrix(),
                        trans: pl.trans,
                    },
                    rot,
                )
            }
            (_, true, None) => (
                Pose {
                    rot: axis_angle(&joint.axis, qj),
                    trans: pl.trans,
                },
                general,
            ),
            (_, false, _) => (
                Pose {
                    rot: pl.rot * axis_angle(&joint.axis, qj),
                    trans: pl.trans,
                },
                general,
            ),
        };
        let parent = body.parent.unwrap_or(0);
        let pw = &data.world[parent];
        data.world[b] = if rot.is_axis() {
            Pose {
                rot: rot.after(&pw.rot),
                trans: pw.transform_point(&local.trans),
            }
        } else {
            pw.compose(&local)
        };
        data.local[b] = local;
        data.local_rot[b] = rot;
    }
    Ok(())
}

/// Forward kinematics: world poses of every body and every link frame at `q`. Returns the link poses
/// `X_world_link`, indexed by [`LinkId`].
pub fn forward_kinematics<'a>(
    model: &RobotModel,
    data: &'a mut DynamicsData,
    q: &DVector<f64>,
) -> Result<&'a [Pose], DynamicsError> {
    poses(model, data, q)?;
    for (l, info) in model.links.iter().enumerate() {
        data.link_world[l] = data.world[info.body].compose(&info.offset);
    }
    Ok(&data.link_world)
}

/// Forward kinematics with velocities: body poses, body twists and the drift accelerations used by `J̇ v`.
/// Call before [`point_jacobian_dot_v`]; [`point_jacobian`] needs only the poses.
pub fn kinematics(
    model: &RobotModel,
    data: &mut DynamicsData,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(), DynamicsError> {
    check_len("v", model.nv(), v.len())?;
    poses(model, data, q)?;
    velocities(model, data, v);
    Ok(())
}

fn velocities(model: &RobotModel, data: &mut DynamicsData, v: &DVector<f64>) {
    data.vel[0] = Motion {
        ang: Vector3::new(v[3], v[4], v[5]),
        lin: Vector3::new(v[0], v[1], v[2]),
    };
    data.drift[0] = Motion::zero();
    for (j, joint) in model.joints().iter().enumerate() {
        let b = j + 1;
        let parent = model.bodies[b].parent.unwrap_or(0);
        let s_qd = joint_motion(joint.kind, &joint.axis, v[6 + j]);
        let x = data.local_pose(b);
        let vb = data.vel[parent].parent_to_child_local(x).add(&s_qd);
        data.drift[b] = data.drift[parent]
            .parent_to_child_local(x)
            .add(&vb.cross_motion(&s_qd));
        data.vel[b] = vb;
    }
}

fn check_v_a(model: &RobotModel, v: &DVector<f64>, a: &DVector<f64>) -> Result<(), DynamicsError> {
    check_len("v", model.nv(), v.len())?;
    check_len("a", model.nv(), a.len())
}

/// Writes a base force (body 0) and the joint projections into `out`.
fn write_generalized(model: &RobotModel, forces: &[Force], out: &mut DVector<f64>) {
    let f0 = &forces[0];
    for i in 0..3 {
        out[i] = f0.lin[i];
        out[3 + i] = f0.ang[i];
    }
    for (j, joint) in model.joints().iter().enumerate() {
        out[6 + j] = joint_project(joint.kind, &joint.axis, &forces[j + 1]);
    }
}

/// Accumulates body forces from the leaves to the base.
fn backward_forces(model: &RobotModel, local: (&[Pose], &[AxisRotation]), forces: &mut [Force]) {
    for b in (1..model.n_bodies()).rev() {
        let parent = model.bodies[b].parent.unwrap_or(0);
        let fp = forces[b].child_to_parent_local(LocalPose::at(local.0, local.1, b));
        forces[parent] = forces[parent].add(&fp);
    }
}

/// Recursive Newton–Euler inverse dynamics: `τ = A(q) a + b(q, v) + g(q)` [N, N·m], with gravity.
pub fn rnea<'a>(
    model: &RobotModel,
    data: &'a mut DynamicsData,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> Result<&'a DVector<f64>, DynamicsError> {
    check_v_a(model, v, a)?;
    poses(model, data, q)?;
    let g_base = data.world[0].rot.transpose() * (-model.gravity());
    data.vel[0] = Motion {
        ang: Vector3::new(v[3], v[4], v[5]),
        lin: Vector3::new(v[0], v[1], v[2]),
    };
    data.acc[0] = Motion {
        ang: Vector3::new(a[3], a[4], a[5]),
        lin: Vector3::new(a[0], a[1], a[2]) + g_base,
    };
    let i0 = &model.bodies[0].inertia;
    data.force[0] = i0
        .mul_motion(&data.acc[0])
        .add(&data.vel[0].cross_force(&i0.mul_motion(&data.vel[0])));
    for (j, joint) in model.joints().iter().enumerate() {
        let b = j + 1;
        let parent = model.bodies[b].parent.unwrap_or(0);
        let s_qd = joint_motion(joint.kind, &joint.axis, v[6 + j]);
        let x = data.local_pose(b);
        let vb = data.vel[parent].parent_to_child_local(x).add(&s_qd);
        let ab = data.acc[parent]
            .parent_to_child_local(x)
            .add(&joint_motion(joint.kind, &joint.axis, a[6 + j]))
            .add(&vb.cross_motion(&s_qd));
        let ib = &model.bodies[b].inertia;
        data.force[b] = ib.mul_motion(&ab).add(&vb.cross_force(&ib.mul_motion(&vb)));
        data.vel[b] = vb;
        data.acc[b] = ab;
    }
    backward_forces(model, (&data.local, &data.local_rot), &mut data.force);
    write_generalized(model, &data.force, &mut data.tau);
    Ok(&data.tau)
}

/// Bias and gravity from velocity data already in `data` (poses, `vel`, `drift`).
fn bias_and_gravity(model: &RobotModel, data: &mut DynamicsData) {
    bias_only(model, data);
    refresh_gravity(model, data);
}

/// Bias `b + g` from velocity data already in `data` (poses, `vel`, `drift`); leaves the gravity
/// accelerations in `grav_acc` for [`refresh_gravity`]. Each body's force is
/// `I (a_drift + a_g) + v ×* I v`: gravity as a fictitious base acceleration, one inertia product.
fn bias_only(model: &RobotModel, data: &mut DynamicsData) {
    let up = -model.gravity();
    for b in 0..model.n_bodies() {
        // The base's fictitious acceleration −g, a pure translation, seen in body b: `R_world_bᵀ (−g)`
        // (what propagating it through the tree gives, without the chain of transforms).
        data.grav_acc[b] = Motion {
            ang: Vector3::zeros(),
            lin: data.world[b].rot.transpose() * up,
        };
        let ib = &model.bodies[b].inertia;
        let vb = &data.vel[b];
        data.force[b] = ib
            .mul_motion(&data.drift[b].add(&data.grav_acc[b]))
            .add(&vb.cross_force(&ib.mul_motion(vb)));
    }
    backward_forces(model, (&data.local, &data.local_rot), &mut data.force);
    write_generalized(model, &data.force, &mut data.bias);
}

/// Fills [`DynamicsData::gravity`], `g(q)`, from the gravity accelerations that [`bias_only`] left in
/// `data` (after [`compute_tick_terms`] or a bias pass at the same `q`).
pub(crate) fn refresh_gravity(model: &RobotModel, data: &mut DynamicsData) {
    for b in 0..model.n_bodies() {
        data.force_g[b] = model.bodies[b].inertia.mul_motion(&data.grav_acc[b]);
    }
    backward_forces(model, (&data.local, &data.local_rot), &mut data.force_g);
    write_generalized(model, &data.force_g, &mut data.gravity);
}

/// Bias `b(q, v) + g(q) = RNEA(q, v, 0)` [N, N·m] (also refreshes `g(q)`).
pub fn bias_forces<'a>(
    model: &RobotModel,
    data: &'a mut DynamicsData,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<&'a DVector<f64>, DynamicsError> {
    kinematics(model, data, q, v)?;
    bias_and_gravity(model, data);
    Ok(&data.bias)
}

/// Gravity term `g(q) = RNEA(q, 0, 0)` [N, N·m].
pub fn gravity_forces<'a>(
    model: &RobotModel,
    data: &'a mut DynamicsData,
    q: &DVector<f64>,
) -> Result<&'a DVector<f64>, DynamicsError> {
    poses(model, data, q)?;
    for b in 0..model.n_bodies() {
        data.vel[b] = Motion::zero();
        data.drift[b] = Motion::zero();
    }
    bias_and_gravity(model, data);
    Ok(&data.gravity)
}

/// Composite-rigid-body algorithm: the mass matrix `A(q)` (nv × nv, symmetric) from poses in `data`.
fn crba_impl(model: &RobotModel, data: &mut DynamicsData) {
    let nb = model.n_bodies();
    for b in 0..nb {
        data.composite[b] = model.bodies[b].inertia;
    }
    for b in (1..nb).rev() {
        let parent = model.bodies[b].parent.unwrap_or(0);
        let ip = data.composite[b].child_to_parent_local(data.local_pose(b));
        data.composite[parent] = data.composite[parent].add(&ip);
    }
    let nv = model.nv();
    // Entries between joints on different branches are never written: they keep the zeros of
    // `DynamicsData::new`, so no per-call fill. Column-major writes into the raw buffer.
    let m = data.mass_matrix.as_mut_slice();
    assert_eq!(m.len(), nv * nv, "mass matrix buffer sized for the model");
    let mut set = |r: usize, c: usize, x: f64| {
        m[r + c * nv] = x;
        m[c + r * nv] = x;
    };
    let joints = model.joints();
    for b in 1..nb {
        let j = b - 1;
        let d = 6 + j;
        let s = joint_motion(joints[j].kind, &joints[j].axis, 1.0);
        let mut f = data.composite[b].mul_motion(&s);
        set(d, d, f.dot(&s));
        let mut k = b;
        loop {
            f = f.child_to_parent_local(LocalPose::at(&data.local, &data.local_rot, k));
            k = model.bodies[k].parent.unwrap_or(0);
            if k == 0 {
                for i in 0..3 {
                    set(i, d, f.lin[i]);
                    set(3 + i, d, f.ang[i]);
                }
                break;
            }
            let dk = 6 + k - 1;
            set(
                dk,
                d,
                joint_project(joints[k - 1].kind, &joints[k - 1].axis, &f),
            );
        }
    }
    let c = &data.composite[0];
    let hx = skew(&c.h);
    for r in 0..3 {
        for col in 0..3 {
            m[r + col * nv] = if r == col { c.mass } else { 0.0 };
            m[r + (3 + col) * nv] = -hx[(r, col)];
            m[3 + r + col * nv] = hx[(r, col)];
            m[3 + r + (3 + col) * nv] = c.i_o[(r, col)];
        }
    }
}

/// Mass matrix `A(q)` by the composite-rigid-body algorithm [kg, kg·m, kg·m²].
pub fn crba<'a>(
    model: &RobotModel,
    data: &'a mut DynamicsData,
    q: &DVector<f64>,
) -> Result<&'a DMatrix<f64>, DynamicsError> {
    poses(model, data, q)?;
    crba_impl(model, data);
    Ok(&data.mass_matrix)
}

/// Everything a controller tick needs, in one pass: poses, twists, drift accelerations, `A(q)`, `b + g`,
/// `g`, CoM, CoM Jacobian and its `J̇ v`. Afterwards [`point_jacobian`] and [`point_jacobian_dot_v`] may be
/// called for any point.
pub fn compute_all_terms(
    model: &RobotModel,
    data: &mut DynamicsData,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(), DynamicsError> {
    compute_tick_terms(model, data, q, v)?;
    refresh_gravity(model, data);
    Ok(())
}

/// [`compute_all_terms`] without the gravity vector, which a controller tick needs only on the general
/// route of the projection: afterwards [`DynamicsData::gravity`] is stale until [`refresh_gravity`].
pub(crate) fn compute_tick_terms(
    model: &RobotModel,
    data: &mut DynamicsData,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(), DynamicsError> {
    kinematics(model, data, q, v)?;
    crba_impl(model, data);
    bias_only(model, data);
    crate::momentum::com_from_base_rows(model, data);
    Ok(())
}

fn check_link(model: &RobotModel, link: LinkId) -> Result<(usize, Pose), DynamicsError> {
    let info = model.links.get(link.0).ok_or(DynamicsError::UnknownLink {
        index: link.0,
        n_links: model.link_names().len(),
    })?;
    Ok((info.body, info.offset))
}

/// World-aligned 6 × nv Jacobian of the point `p_link` `[m]` (link frame) on `link`: rows 0–2 the point's
/// linear velocity, rows 3–5 the link's angular velocity, world axes. Needs the poses of a previous
/// kinematics call (any of them). Writes into `out` (6 × nv).
pub fn point_jacobian(
    model: &RobotModel,
    data: &DynamicsData,
    link: LinkId,
    p_link: &Vector3<f64>,
    out: &mut DMatrix<f64>,
) -> Result<(), DynamicsError> {
    let (body, offset) = check_link(model, link)?;
    if out.nrows() != 6 || out.ncols() != model.nv() {
        return Err(DynamicsError::DimensionMismatch {
            what: "jacobian (6 × nv)",
            expected: 6 * model.nv(),
            got: out.len(),
        });
    }
    // Column-major 6 × nv: column c is `o[6 c..6 c + 6]`. Columns of joints off the link's path stay 0.
    let o = out.as_mut_slice();
    o[36..].fill(0.0);
    point_jacobian_columns(model, data, body, &offset, p_link, |c, lin, ang| {
        let col = &mut o[6 * c..6 * c + 6];
        col[..3].copy_from_slice(lin);
        col[3..].copy_from_slice(ang);
    });
    Ok(())
}

/// The linear rows of [`point_jacobian`] (the world velocity of the point), written into rows
/// `row0..row0 + 3` of `out` (any number of rows ≥ `row0 + 3`, nv columns): what a controller's task or
/// contact rows need, without the angular rows and without a copy.
pub fn point_jacobian_linear_into(
    model: &RobotModel,
    data: &DynamicsData,
    link: LinkId,
    p_link: &Vector3<f64>,
    out: &mut DMatrix<f64>,
    row0: usize,
) -> Result<(), DynamicsError> {
    let (body, offset) = check_link(model, link)?;
    let ld = out.nrows();
    if row0 + 3 > ld || out.ncols() != model.nv() {
        return Err(DynamicsError::DimensionMismatch {
            what: "linear jacobian rows (row0 + 3 ≤ rows, nv columns)",
            expected: (row0 + 3) * model.nv(),
            got: out.len(),
        });
    }
    let o = out.as_mut_slice();
    for col in o[6 * ld..].chunks_exact_mut(ld) {
        col[row0..row0 + 3].copy_from_slice(&[0.0; 3]);
    }
    point_jacobian_columns(model, data, body, &offset, p_link, |c, lin, _| {
        o[c * ld + row0..c * ld + row0 + 3].copy_from_slice(lin);
    });
    Ok(())
}

/// The columns of the world-aligned point Jacobian that are not identically zero, as `put(column, linear
/// [3], angular [3])`: the joints on the path from `body` to the base, then the six base columns.
fn point_jacobian_columns(
    model: &RobotModel,
    data: &DynamicsData,
    body: usize,
    offset: &Pose,
    p_link: &Vector3<f64>,
    mut put: impl FnMut(usize, &[f64], &[f64]),
) {
    let p_world = data.world[body].transform_point(&offset.transform_point(p_link));
    let joints = model.joints();
    let mut b = body;
    while b != 0 {
        let j = b - 1;
        let w = &data.world[b];
        let axis_w = w.rot * joints[j].axis;
        let (lin, ang) = match joints[j].kind {
            JointKind::Prismatic => (axis_w, Vector3::zeros()),
            _ => (axis_w.cross(&(p_world - w.trans)), axis_w),
        };
        put(6 + j, lin.as_slice(), ang.as_slice());
        b = model.bodies[b].parent.unwrap_or(0);
    }
    let base = &data.world[0];
    let r = base.rot;
    let lin_w = -skew(&(p_world - base.trans)) * r;
    let (rs, ls) = (r.as_slice(), lin_w.as_slice());
    for c in 0..3 {
        // Base translation (column c) and base rotation (column 3 + c), body-frame velocities.
        put(c, &rs[3 * c..3 * c + 3], &[0.0; 3]);
        put(3 + c, &ls[3 * c..3 * c + 3], &rs[3 * c..3 * c + 3]);
    }
}

/// World-aligned Jacobian into the workspace's own 6 × nv buffer (convenience form of [`point_jacobian`]).
pub fn point_jacobian_in_data<'a>(
    model: &RobotModel,
    data: &'a mut DynamicsData,
    link: LinkId,
    p_link: &Vector3<f64>,
) -> Result<&'a DMatrix<f64>, DynamicsError> {
    let mut jac = std::mem::replace(&mut data.jacobian, DMatrix::zeros(0, 0));
    let res = point_jacobian(model, data, link, p_link, &mut jac);
    data.jacobian = jac;
    res.map(|()| &data.jacobian)
}

/// `J̇ v` of the world-aligned point Jacobian: `[p̈_point; ω̇_link]` at `a = 0` [m/s², rad/s²]. Needs
/// [`kinematics`] (or [`compute_all_terms`]) at the current `(q, v)`.
pub fn point_jacobian_dot_v(
    model: &RobotModel,
    data: &DynamicsData,
    link: LinkId,
    p_link: &Vector3<f64>,
) -> Result<Vector6<f64>, DynamicsError> {
    let (body, offset) = check_link(model, link)?;
    let r = offset.transform_point(p_link);
    let v = &data.vel[body];
    let a = &data.drift[body];
    let lin_b = a.lin + a.ang.cross(&r) + v.ang.cross(&(v.lin + v.ang.cross(&r)));
    let rot = &data.world[body].rot;
    let lin = rot * lin_b;
    let ang = rot * a.ang;
    Ok(Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z))
}

/// Position of a point of a link in the world `[m]`, from the poses of the last kinematics call.
pub fn point_position(
    model: &RobotModel,
    data: &DynamicsData,
    link: LinkId,
    p_link: &Vector3<f64>,
) -> Result<Vector3<f64>, DynamicsError> {
    let (body, offset) = check_link(model, link)?;
    Ok(data.world[body].transform_point(&offset.transform_point(p_link)))
}

/// World velocity of a point of a link [m/s], from the last [`kinematics`] call.
pub fn point_velocity(
    model: &RobotModel,
    data: &DynamicsData,
    link: LinkId,
    p_link: &Vector3<f64>,
) -> Result<Vector3<f64>, DynamicsError> {
    let (body, offset) = check_link(model, link)?;
    let r = offset.transform_point(p_link);
    let v = &data.vel[body];
    Ok(data.world[body].rot * (v.lin + v.ang.cross(&r)))
}

/// World rotation of a link (`R_world_link`) from the last kinematics call.
pub fn link_rotation(
    model: &RobotModel,
    data: &DynamicsData,
    link: LinkId,
) -> Result<Matrix3<f64>, DynamicsError> {
    let (body, offset) = check_link(model, link)?;
    Ok(data.world[body].rot * offset.rot)
}

fn com_impl(model: &RobotModel, data: &mut DynamicsData, with_drift: bool) {
    let nb = model.n_bodies();
    let total = model.total_mass();
    let mut drift = Vector3::zeros();
    for b in 0..nb {
        let inertia = &model.bodies[b].inertia;
        let w = &data.world[b];
        data.subtree_mass[b] = inertia.mass;
        data.subtree_moment[b] = inertia.mass * w.trans + w.rot * inertia.h;
        if with_drift && inertia.mass > 0.0 {
            let c = inertia.h / inertia.mass;
            let v = &data.vel[b];
            let a = &data.drift[b];
            let acc_b = a.lin + a.ang.cross(&c) + v.ang.cross(&(v.lin + v.ang.cross(&c)));
            drift += inertia.mass * (w.rot * acc_b);
        }
    }
    for b in (1..nb).rev() {
        let parent = model.bodies[b].parent.unwrap_or(0);
        let (m, h) = (data.subtree_mass[b], data.subtree_moment[b]);
        data.subtree_mass[parent] += m;
        data.subtree_moment[parent] += h;
    }
    let com = data.subtree_moment[0] / total;
    data.com = com;
    data.com_drift = if with_drift {
        drift / total
    } else {
        Vector3::zeros()
    };
    let jc = &mut data.com_jacobian;
    let joints = model.joints();
    for b in 1..nb {
        let j = b - 1;
        let w = &data.world[b];
        let axis_w = w.rot * joints[j].axis;
        let col = match joints[j].kind {
            JointKind::Prismatic => axis_w * (data.subtree_mass[b] / total),
            _ => axis_w.cross(&(data.subtree_moment[b] - data.subtree_mass[b] * w.trans)) / total,
        };
        for i in 0..3 {
            jc[(i, 6 + j)] = col[i];
        }
    }
    let base = &data.world[0];
    let lin_w = -skew(&(com - base.trans)) * base.rot;
    for i in 0..3 {
        for c in 0..3 {
            jc[(i, c)] = base.rot[(i, c)];
            jc[(i, 3 + c)] = lin_w[(i, c)];
        }
    }
}

/// Centre of mass in the world `[m]` at `q`.
pub fn center_of_mass(
    model: &RobotModel,
    data: &mut DynamicsData,
    q: &DVector<f64>,
) -> Result<Vector3<f64>, DynamicsError> {
    poses(model, data, q)?;
    com_impl(model, data, false);
    Ok(data.com)
}

/// CoM Jacobian (3 × nv, world axes: `ċ = J_com v`) and its `J̇ v` [m/s²] at `(q, v)`.
pub fn com_jacobian<'a>(
    model: &RobotModel,
    data: &'a mut DynamicsData,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(&'a DMatrix<f64>, Vector3<f64>), DynamicsError> {
    kinematics(model, data, q, v)?;
    com_impl(model, data, true);
    Ok((&data.com_jacobian, data.com_drift))
}
