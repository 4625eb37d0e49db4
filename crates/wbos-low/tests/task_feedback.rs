//! The WBOS task feedback of Eq. 43–44, `u = ẍ_des + K_p e + K_d ė`, checked against an independent model of
//! the documented task coordinates (module docs of `wbos_low::tasks`): for random states, targets and gains,
//! and each stance, the controller's `task_error`, `task_error_rate` and `u` equal values computed here from
//! the model's forward kinematics only (`center_of_mass`, `point_position`, `link_rotation`), with the torso
//! errors from nalgebra's quaternion log, and the rates from central finite differences along
//! `integrate(q, v, ±h)`. None of the controller's task code (`tasks::torso_orientation_error`,
//! `roll_pitch_yaw`, `Pd::feedback`, the task Jacobians) is used here.
//!
//! A negative control shows that the comparison rejects a wrong model of the feedback (one task error or rate
//! with the wrong sign, or the torso error taken as `log(R_torso R_desᵀ)`) by a margin far above its
//! tolerance.

#![allow(clippy::needless_range_loop)]

use biped_core::Support;
use std::cell::RefCell;
use std::f64::consts::{PI, TAU};
use std::path::Path;

use nalgebra::{DVector, Matrix3, Rotation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRng, TestRunner};
use wbos_low::controller::{WbosController, WbosOutput, WbosSettings};
use wbos_low::tasks::{Pd, PointTarget, ScalarTarget, TaskGains, TaskTargets};
use wbos_low::{DynamicsData, LinkId, RobotModel};

/// Step of the central differences `[s]` (see [`Tolerance`]).
const H: f64 = 1e-5;
/// Upper bound on the distance from the torso origin of every point whose position enters a task, over all
/// joint angles `[m]`: the chain offsets of robots/biped.urdf add up to 0.1 (hip) + 0.4 (thigh) + 0.4 (shank) =
/// 0.9 to the foot origin (the contact point), 0.905 to the foot's CoM; the torso's CoM is 0.25 above.
const L_MAX: f64 = 1.0;
/// Number of rounding errors of size `ε · magnitude` allowed for one computed position or angle: forward
/// kinematics composes at most 5 bodies (each a 3 × 3 product and a translation, ~10 flops per entry), the CoM
/// adds a 13-body weighted sum, and `integrate` adds a few more. 100 is a generous count.
const K_ROUND: f64 = 100.0;

fn biped() -> RobotModel {
    RobotModel::from_urdf_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf"),
    )
    .expect("loads")
}

/// One random test case.
#[derive(Debug, Clone)]
struct Case {
    q: DVector<f64>,
    v: DVector<f64>,
    targets: TaskTargets,
    gains: TaskGains,
    /// Numbers in [−1, 1] from which the negative control builds its targets.
    offsets: Vec<f64>,
}

/// Random state: base anywhere in a 2 m square at 0.6–1.0 m height, any yaw, roll and pitch within ±0.3 rad,
/// joints uniform within their URDF limits; base velocity ±0.5 m/s, base angular velocity ±0.6 rad/s per axis
/// (base frame), joint rates ±1 rad/s. Targets: positions, rates and accelerations spread around the state
/// (see `targets_of`); gains log-uniform over K_p ∈ [1, 1e4], K_d ∈ [1, 200], each task its own.
fn case(model: &RobotModel) -> impl Strategy<Value = Case> {
    let limits: Vec<(f64, f64)> = model.joints().iter().map(|j| (j.lower, j.upper)).collect();
    let n = limits.len();
    let model = model.clone();
    (
        (
            prop::collection::vec(-1.0..1.0f64, 2),
            0.6..1.0f64,
            prop::collection::vec(-0.3..0.3f64, 2),
            -PI..PI,
            prop::collection::vec(0.0..=1.0f64, n),
        ),
        (
            prop::collection::vec(-0.5..0.5f64, 3),
            prop::collection::vec(-0.6..0.6f64, 3),
            prop::collection::vec(-1.0..1.0f64, n),
        ),
        prop::collection::vec(-1.0..=1.0f64, 24),
        prop::collection::vec(0.0..=1.0f64, 12),
        prop::collection::vec(-1.0..=1.0f64, 16),
    )
        .prop_map(
            move |((xy, z, rp, yaw, frac), (vl, w, qd), t, g, offsets)| {
                let joints: Vec<f64> = frac
                    .iter()
                    .zip(&limits)
                    .map(|(f, (lo, up))| lo + f * (up - lo))
                    .collect();
                let rot = UnitQuaternion::from_euler_angles(rp[0], rp[1], yaw);
                let iso = nalgebra::Isometry3::from_parts(
                    nalgebra::Translation3::new(xy[0], xy[1], z),
                    rot,
                );
                let q = wbos_low::q_from_world(&model, &iso, &joints).expect("q");
                let mut v = DVector::zeros(model.nv());
                for i in 0..3 {
                    v[i] = vl[i];
                    v[3 + i] = w[i];
                }
                for i in 0..n {
                    v[6 + i] = qd[i];
                }
                let pd = |k: usize| Pd::new(10f64.powf(4.0 * g[2 * k]), 200f64.powf(g[2 * k + 1]));
                let gains = TaskGains {
                    com_height: pd(0),
                    torso_roll: pd(1),
                    torso_pitch: pd(2),
                    torso_yaw: pd(3),
                    com_lateral: pd(4),
                    swing_foot: pd(5),
                    ..TaskGains::default()
                };
                Case {
                    targets: targets_of(&t, xy[0], xy[1]),
                    q,
                    v,
                    gains,
                    offsets,
                }
            },
        )
}

/// Targets from 24 numbers in [−1, 1]: CoM height 0.5–1.0 m, torso pitch and roll ±0.4 rad, swing foot within
/// ±0.5 m of the base in x, y and 0–0.2 m high, yaw anywhere in ±π (the wrap is exercised), CoM lateral
/// ±1.5 m; rates ±0.5–1 and accelerations ±5–20 in the task's units.
fn targets_of(t: &[f64], x_base: f64, y_base: f64) -> TaskTargets {
    TaskTargets {
        com_height: ScalarTarget {
            pos: 0.75 + 0.25 * t[0],
            vel: 0.5 * t[1],
            acc: 5.0 * t[2],
        },
        torso_pitch: ScalarTarget {
            pos: 0.4 * t[3],
            vel: t[4],
            acc: 10.0 * t[5],
        },
        torso_roll: ScalarTarget {
            pos: 0.4 * t[6],
            vel: t[7],
            acc: 10.0 * t[8],
        },
        swing_foot: PointTarget {
            pos: Vector3::new(x_base + 0.5 * t[9], y_base + 0.5 * t[10], 0.1 + 0.1 * t[11]),
            vel: Vector3::new(t[12], t[13], t[14]),
            acc: Vector3::new(t[15], t[16], t[17]) * 20.0,
        },
        torso_yaw: ScalarTarget {
            pos: PI * t[18],
            vel: t[19],
            acc: 10.0 * t[20],
        },
        com_lateral: ScalarTarget {
            pos: 1.5 * t[21],
            vel: 0.5 * t[22],
            acc: 5.0 * t[23],
        },
        ..TaskTargets::default()
    }
}

/// Positions and the torso rotation at one `q`, from the public forward kinematics.
struct Pose {
    com: Vector3<f64>,
    /// Contact points of the left and right foot.
    feet: [Vector3<f64>; 2],
    torso: UnitQuaternion<f64>,
}

fn pose_at(model: &RobotModel, q: &DVector<f64>, contact_point: &Vector3<f64>) -> Pose {
    let mut d = DynamicsData::new(model);
    let com = wbos_low::center_of_mass(model, &mut d, q).expect("com");
    wbos_low::forward_kinematics(model, &mut d, q).expect("fk");
    let link = |name: &str| -> LinkId { model.link_id(name).expect("link") };
    let foot = |name: &str| {
        wbos_low::point_position(model, &d, link(name), contact_point).expect("foot position")
    };
    let r: Matrix3<f64> = wbos_low::link_rotation(model, &d, link("torso")).expect("torso");
    Pose {
        com,
        feet: [foot("left_foot"), foot("right_foot")],
        torso: UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    }
}

/// What the documented task coordinates measure at `(q, v)`, computed without the controller.
struct Measured {
    at: Pose,
    /// `ċ` [m/s], world.
    com_rate: Vector3<f64>,
    /// Velocities of the feet's contact points [m/s], world, left then right.
    feet_rate: [Vector3<f64>; 2],
    /// Torso angular velocity [rad/s], world axes.
    omega_world: Vector3<f64>,
    /// Torso ZYX yaw `[rad]`.
    yaw: f64,
    /// The heading frame: world turned by `yaw` about z.
    heading: UnitQuaternion<f64>,
}

fn measure(model: &RobotModel, q: &DVector<f64>, v: &DVector<f64>, cp: &Vector3<f64>) -> Measured {
    let at = pose_at(model, q, cp);
    let plus = pose_at(model, &wbos_low::integrate(model, q, v, H).expect("q+"), cp);
    let minus = pose_at(
        model,
        &wbos_low::integrate(model, q, v, -H).expect("q−"),
        cp,
    );
    let diff = |a: Vector3<f64>, b: Vector3<f64>| (a - b) / (2.0 * H);
    // `integrate` turns the base by R(±h) = R exp(±h [ω_base]×), so R₊ R₋ᵀ = exp(2h [R ω_base]×) exactly: its
    // log over 2h is the world angular velocity, with rounding as the only error. The quaternion log
    // (atan2 of |imag| and w) keeps full precision at the tiny angle 2h|ω|.
    let omega_world = (plus.torso * minus.torso.inverse()).scaled_axis() / (2.0 * H);
    let r = at.torso.to_rotation_matrix();
    // ZYX yaw of R = R_z(ψ) R_y(θ) R_x(φ): R₁₀ = sin ψ cos θ, R₀₀ = cos ψ cos θ, cos θ > 0 for |θ| < π/2.
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    Measured {
        com_rate: diff(plus.com, minus.com),
        feet_rate: [
            diff(plus.feet[0], minus.feet[0]),
            diff(plus.feet[1], minus.feet[1]),
        ],
        omega_world,
        yaw,
        heading: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        at,
    }
}

/// Tolerances of one case, derived from the state (none is fitted to observed differences).
///
/// - Errors `e` (positions, angles): the controller and this test compute the same quantity by different
///   rounding paths; each is off by at most `K_ROUND · ε · X`, where `X = |p_base| + L_MAX + 2π` bounds every
///   magnitude involved (positions within `|p_base| + L_MAX`, angles within 2π). The controller's torso error goes through
///   `Rotation3::scaled_axis`, whose angle is `acos((tr R − 1)/2)`: a rounding `δ` of the argument moves the
///   angle θ by `δ / sin θ`, at most `√(2δ)` when θ is tiny — that term is added for the torso rows.
/// - Rates `ė`: the central difference of a smooth `x(t)` errs by `h² |x'''| / 6` plus rounding `δ / h`. Along
///   `integrate(q, v, t)` the base turns at the constant body rate ω and every joint at its constant rate, so
///   every link rotation is a product of exponentials whose n-th derivative is bounded by `Ωⁿ`, with
///   `Ω = |ω| + Σ|q̇_j|`; a point at distance ≤ L_MAX from the base origin thus has
///   `|x'''| ≤ Ω³ L_MAX + Ω² |v_lin|` (the second term from the base origin's own path,
///   `p''' = R exp(t[ω]×) [ω]×² v_lin`). The CoM, a weighted mean of such points, obeys the same bound. The
///   torso angular velocity has no truncation error (see `measure`).
/// - Commands `u = a + K_p e + K_d ė`: `K_p tol_e + K_d tol_ė`, plus 4 ε of the summed magnitudes.
#[derive(Debug, Clone, Copy)]
struct Tolerance {
    pos: f64,
    rate: f64,
    /// Rounding `δ` of the controller's acos argument (see above).
    acos_arg: f64,
}

fn tolerance(q: &DVector<f64>, v: &DVector<f64>) -> Tolerance {
    let eps = f64::EPSILON;
    let x = Vector3::new(q[0], q[1], q[2]).norm() + L_MAX + TAU;
    let v_lin = Vector3::new(v[0], v[1], v[2]).norm();
    let omega = Vector3::new(v[3], v[4], v[5]).norm() + v.rows(6, v.len() - 6).abs().sum();
    let pos = K_ROUND * eps * x;
    let truncation = H * H / 6.0 * (omega.powi(3) * L_MAX + omega.powi(2) * v_lin);
    Tolerance {
        pos,
        rate: truncation + pos / H,
        acos_arg: K_ROUND * eps,
    }
}

/// A model of the feedback: the documented one, or one with a deliberate mistake (negative control).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Model {
    Documented,
    /// Task error of row `i` with the wrong sign.
    FlipError(usize),
    /// Task rate error of row `i` with the wrong sign.
    FlipRate(usize),
    /// Torso error taken as `log(R_torso R_desᵀ)` instead of `log(R_des R_torsoᵀ)`.
    TorsoInverted,
}

/// The expected values of one task row.
#[derive(Debug, Clone, Copy)]
struct Row {
    name: &'static str,
    acc: f64,
    pd: Pd,
    e: f64,
    e_dot: f64,
    u: f64,
    tol_e: f64,
    tol_e_dot: f64,
    tol_u: f64,
}

fn row(
    name: &'static str,
    e: f64,
    e_dot: f64,
    acc: f64,
    pd: Pd,
    tol_e: f64,
    tol: &Tolerance,
) -> Row {
    let tol_e_dot = tol.rate;
    let u = acc + pd.kp * e + pd.kd * e_dot;
    let sum = acc.abs() + (pd.kp * e).abs() + (pd.kd * e_dot).abs();
    Row {
        name,
        acc,
        pd,
        e,
        e_dot,
        u,
        tol_e,
        tol_e_dot,
        tol_u: pd.kp * tol_e + pd.kd * tol_e_dot + 4.0 * f64::EPSILON * sum,
    }
}

/// The task rows of `stance` in the documented order, under `model`.
fn expected(
    m: &Measured,
    stance: Support,
    t: &TaskTargets,
    g: &TaskGains,
    tol: &Tolerance,
    model: Model,
) -> Vec<Row> {
    let hinv = m.heading.inverse();
    // Torso: R_des = R_z(ψ) R_y(θ_des) R_x(φ_des) with the torso's own yaw ψ, error log(R_des R_torsoᵀ) in world
    // axes, then its components on the heading frame's axes.
    let r_des = m.heading
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), t.torso_pitch.pos)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), t.torso_roll.pos);
    let e_world = if model == Model::TorsoInverted {
        (m.at.torso * r_des.inverse()).scaled_axis()
    } else {
        (r_des * m.at.torso.inverse()).scaled_axis()
    };
    let e_heading = hinv * e_world;
    let omega_heading = hinv * m.omega_world;
    let theta = e_world.norm();
    let d = tol.acos_arg;
    let tol_angle = tol.pos + d / theta.sin().max((d / 2.0).sqrt());
    let mut rows = vec![
        row(
            "CoM height",
            t.com_height.pos - m.at.com.z,
            t.com_height.vel - m.com_rate.z,
            t.com_height.acc,
            g.com_height,
            tol.pos,
            tol,
        ),
        row(
            "torso pitch",
            e_heading.y,
            t.torso_pitch.vel - omega_heading.y,
            t.torso_pitch.acc,
            g.torso_pitch,
            tol_angle,
            tol,
        ),
        row(
            "torso roll",
            e_heading.x,
            t.torso_roll.vel - omega_heading.x,
            t.torso_roll.acc,
            g.torso_roll,
            tol_angle,
            tol,
        ),
    ];
    match stance {
        Support::Left | Support::Right => {
            let k = if stance == Support::Left { 1 } else { 0 };
            let (p, pd) = (m.at.feet[k], m.feet_rate[k]);
            let sf = &t.swing_foot;
            for (i, name) in ["swing foot x", "swing foot y", "swing foot z"]
                .into_iter()
                .enumerate()
            {
                rows.push(row(
                    name,
                    sf.pos[i] - p[i],
                    sf.vel[i] - pd[i],
                    sf.acc[i],
                    g.swing_foot,
                    tol.pos,
                    tol,
                ));
            }
        }
        Support::Double => {
            let dy = t.torso_yaw.pos - m.yaw;
            rows.push(row(
                "torso yaw",
                dy.sin().atan2(dy.cos()),
                t.torso_yaw.vel - m.omega_world.z,
                t.torso_yaw.acc,
                g.torso_yaw,
                tol.pos,
                tol,
            ));
            let c = hinv * m.at.com;
            let cd = hinv * m.com_rate;
            rows.push(row(
                "CoM lateral",
                t.com_lateral.pos - c.y,
                t.com_lateral.vel - cd.y,
                t.com_lateral.acc,
                g.com_lateral,
                tol.pos,
                tol,
            ));
        }
    }
    match model {
        Model::FlipError(i) => {
            let r = rows[i];
            rows[i] = row(r.name, -r.e, r.e_dot, r.acc, r.pd, r.tol_e, tol);
        }
        Model::FlipRate(i) => {
            let r = rows[i];
            rows[i] = row(r.name, r.e, -r.e_dot, r.acc, r.pd, r.tol_e, tol);
        }
        Model::Documented | Model::TorsoInverted => {}
    }
    rows
}

/// The largest `|observed − expected| / tolerance` over the rows' `e`, `ė` and `u`, and a description of it.
fn mismatch(out: &WbosOutput, rows: &[Row]) -> (f64, String) {
    mismatch_of(out, rows, false)
}

/// [`mismatch`] over the rows' `e`, `ė` and `u`, or over `u` alone.
fn mismatch_of(out: &WbosOutput, rows: &[Row], u_only: bool) -> (f64, String) {
    let mut worst = (0.0f64, String::new());
    for (i, r) in rows.iter().enumerate() {
        for (what, obs, exp, tol) in [
            ("e", out.task_error[i], r.e, r.tol_e),
            ("ė", out.task_error_rate[i], r.e_dot, r.tol_e_dot),
            ("u", out.u[i], r.u, r.tol_u),
        ] {
            if u_only && what != "u" {
                continue;
            }
            // A non-finite value counts as an infinite mismatch.
            let ratio = if obs.is_finite() && exp.is_finite() {
                (obs - exp).abs() / tol
            } else {
                f64::INFINITY
            };
            if ratio > worst.0 {
                worst = (
                    ratio,
                    format!(
                        "row {i} ({}) {what}: observed {obs:.15e}, expected {exp:.15e}, \
                         |diff| {:.3e}, tolerance {tol:.3e}",
                        r.name,
                        (obs - exp).abs()
                    ),
                );
            }
        }
    }
    worst
}

fn table(out: &WbosOutput, rows: &[Row]) -> String {
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            format!(
                "  {i} {:<13} e {:+.12e} (exp {:+.12e})  ė {:+.12e} (exp {:+.12e})  u {:+.12e} (exp {:+.12e})\n",
                r.name, out.task_error[i], r.e, out.task_error_rate[i], r.e_dot, out.u[i], r.u
            )
        })
        .collect()
}

const STANCES: [Support; 3] = [Support::Left, Support::Right, Support::Double];

fn check_documented(model: &RobotModel, c: &Case) -> Result<(), TestCaseError> {
    let mut ctrl = WbosController::new(
        model,
        WbosSettings {
            gains: c.gains,
            ..WbosSettings::default()
        },
    )
    .expect("controller");
    let cp = ctrl.settings().contact_point;
    let m = measure(model, &c.q, &c.v, &cp);
    let tol = tolerance(&c.q, &c.v);
    for stance in STANCES {
        let out = ctrl.compute(&c.q, &c.v, stance, &c.targets).clone();
        let rows = expected(&m, stance, &c.targets, &c.gains, &tol, Model::Documented);
        prop_assert_eq!(out.stance, stance);
        prop_assert_eq!(out.n_tasks, rows.len(), "{:?}: number of task rows", stance);
        let (ratio, what) = mismatch(&out, &rows);
        prop_assert!(
            ratio <= 1.0,
            "{:?}: {} ({:.3}× tolerance)\n{}",
            stance,
            what,
            ratio,
            table(&out, &rows)
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// No case is filtered: every random state, target set and gain set is checked in all three stances.
    #[test]
    fn eq44_task_feedback_matches_the_documented_task_coordinates(c in case(&biped())) {
        check_documented(&biped(), &c)?;
    }
}

/// Targets whose every error and rate error is bounded away from zero: the documented coordinates measured
/// here plus offsets of magnitude 0.05–0.2 (either sign). Position and rate rows then have |e| and |ė| equal
/// to the offsets; the torso errors, to first order in the offsets (δθ, δφ) of the ZYX pitch and roll, are
/// `e_heading ≈ (δφ cos θ, δθ)` with |θ| ≤ 0.3 (cos θ ≥ 0.95); the second-order (BCH) term
/// ½ δθ δφ (ŷ × (cos θ, 0, −sin θ)) adds at most ½|δθ δφ| sin θ ≤ 0.006 to the x component and nothing to y,
/// the third-order terms below 1e-3: both components stay above 0.04 in magnitude.
fn offset_targets(m: &Measured, stance: Support, c: &Case) -> TaskTargets {
    let o = |i: usize| c.offsets[i].signum() * (0.05 + 0.15 * c.offsets[i].abs());
    let r = m.at.torso.to_rotation_matrix();
    let pitch = (-r[(2, 0)]).asin();
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let hinv = m.heading.inverse();
    let w_h = hinv * m.omega_world;
    let k = if stance == Support::Left { 1 } else { 0 };
    let (p, pd) = (m.at.feet[k], m.feet_rate[k]);
    let c_h = hinv * m.at.com;
    let cd_h = hinv * m.com_rate;
    let t = &c.targets;
    TaskTargets {
        com_height: ScalarTarget {
            pos: m.at.com.z + o(0),
            vel: m.com_rate.z + o(1),
            acc: t.com_height.acc,
        },
        torso_pitch: ScalarTarget {
            pos: pitch + o(2),
            vel: w_h.y + o(3),
            acc: t.torso_pitch.acc,
        },
        torso_roll: ScalarTarget {
            pos: roll + o(4),
            vel: w_h.x + o(5),
            acc: t.torso_roll.acc,
        },
        swing_foot: PointTarget {
            pos: p + Vector3::new(o(6), o(7), o(8)),
            vel: pd + Vector3::new(o(9), o(10), o(11)),
            acc: t.swing_foot.acc,
        },
        torso_yaw: ScalarTarget {
            pos: m.yaw + o(12),
            vel: m.omega_world.z + o(13),
            acc: t.torso_yaw.acc,
        },
        com_lateral: ScalarTarget {
            pos: c_h.y + o(14),
            vel: cd_h.y + o(15),
            acc: t.com_lateral.acc,
        },
        ..TaskTargets::default()
    }
}

/// The smallest mismatch ratio a wrong model must reach on every case.
///
/// A flipped error changes that row's `u` by `2 K_p |e| ≥ 2 · 1 · 0.04` (see `offset_targets`); a flipped rate
/// by `2 K_d |ė| ≥ 2 · 1 · 0.05`. With this strategy's bounds (|p_base| ≤ 1.5 m, Ω ≤ 1.04 + 8 rad/s,
/// |v_lin| ≤ 0.87 m/s) `tolerance` gives tol_e ≲ 2e-13 (+ 5e-13 for the torso's acos term at θ ≥ 0.04) and
/// tol_ė ≲ 1.4e-8 + 2e-8, so a row's `u` tolerance is at most `1e4 · 7e-13 + 200 · 3.4e-8 ≈ 1e-5`: the margin
/// is at least 8e3 in the worst corner of the gains (K_p = 1 with K_d = 200) and far above in general.
const NEGATIVE_MARGIN: f64 = 1e3;

/// Negative control: on the same kind of random cases (with targets offset from the measured task values, so
/// no error vanishes), the documented model passes and every wrong model is rejected by the very comparison
/// the main test uses — and by the comparison of the commands `u` alone — by at least `NEGATIVE_MARGIN`
/// tolerances. Deterministic runner: the same 64 cases on every run.
#[test]
fn negative_control_wrong_signs_are_rejected_far_above_the_tolerance() {
    let model = biped();
    let config = Config {
        cases: 64,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(
        config.clone(),
        TestRng::deterministic_rng(config.rng_algorithm),
    );
    // Smallest ratio seen per kind of wrong model (flipped error, flipped rate, inverted torso log), over
    // e, ė and u [0] and over u alone [1].
    let least = RefCell::new([[f64::INFINITY; 3]; 2]);
    let documented_worst = RefCell::new(0.0f64);
    let result = runner.run(&case(&model), |c| {
        let mut ctrl = WbosController::new(
            &model,
            WbosSettings {
                gains: c.gains,
                ..WbosSettings::default()
            },
        )
        .expect("controller");
        let cp = ctrl.settings().contact_point;
        let m = measure(&model, &c.q, &c.v, &cp);
        let tol = tolerance(&c.q, &c.v);
        for stance in STANCES {
            let targets = offset_targets(&m, stance, &c);
            let out = ctrl.compute(&c.q, &c.v, stance, &targets).clone();
            let rows = expected(&m, stance, &targets, &c.gains, &tol, Model::Documented);
            let (ok, what) = mismatch(&out, &rows);
            prop_assert!(
                ok <= 1.0,
                "{:?}, documented model: {} ({:.3}× tolerance)",
                stance,
                what,
                ok
            );
            {
                let mut doc = documented_worst.borrow_mut();
                *doc = doc.max(ok);
            }
            let mut wrong = vec![(2usize, Model::TorsoInverted)];
            for i in 0..rows.len() {
                wrong.push((0, Model::FlipError(i)));
                wrong.push((1, Model::FlipRate(i)));
            }
            for (kind, w) in wrong {
                let rows_w = expected(&m, stance, &targets, &c.gains, &tol, w);
                for (n, u_only) in [(0usize, false), (1, true)] {
                    let (ratio, what) = mismatch_of(&out, &rows_w, u_only);
                    prop_assert!(
                        ratio >= NEGATIVE_MARGIN,
                        "{:?}, wrong model {:?} passed or nearly (u only: {}): worst {} ({:.3e}× tolerance, \
                         needs ≥ {:.0e})",
                        stance,
                        w,
                        u_only,
                        what,
                        ratio,
                        NEGATIVE_MARGIN
                    );
                    let mut l = least.borrow_mut();
                    l[n][kind] = l[n][kind].min(ratio);
                }
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let l = least.into_inner();
    eprintln!(
        "negative control, 64 cases × 3 stances: documented model worst {:.3e}× tolerance; wrong models \
         rejected by at least (e, ė, u) {:.3e}× / (u alone) {:.3e}× [flipped error], {:.3e}× / {:.3e}× \
         [flipped rate], {:.3e}× / {:.3e}× [log(R_torso R_desᵀ)]",
        documented_worst.into_inner(),
        l[0][0],
        l[1][0],
        l[0][1],
        l[1][1],
        l[0][2],
        l[1][2]
    );
}
