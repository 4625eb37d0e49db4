//! MJCF text for the robot of a [`RobotSpec`] in a [`World`]: pure string building, no MuJoCo
//! needed (the plant that loads it is behind the `mujoco` feature).
//!
//! What is written, and why it is the rapier plant's robot:
//! - one `<body>` per link, nested as the URDF tree, each body frame the link's URDF frame at
//!   q = 0 (`pos`/`quat` = the joint `<origin>`), so MuJoCo's joint order is the plant's
//!   (depth-first pre-order) and body poses are link poses;
//! - `<inertial pos mass fullinertia>`: the URDF mass, centre of mass and rotational inertia about
//!   it in link axes (`inertiafromgeom="false"`: geoms carry no mass);
//! - `<joint type="hinge">` with the URDF axis and range, `damping` = URDF damping +
//!   [`SimSettings::extra_joint_damping`], `frictionloss` = URDF friction, `armature="0"`,
//!   `stiffness="0"`: nothing hidden. The passive ankles' swing spring is not a joint spring (it
//!   acts on the foot's world pitch and only in swing, [`crate::AnkleSpring`]); the plant applies
//!   it each step as in rapier;
//! - a `<freejoint>` on the torso (none with a fixed base);
//! - `<motor>` per actuated joint, `gear="1"`, `ctrlrange` = `forcerange` = ± the URDF effort;
//! - contact geoms from [`super::geoms::robot_geoms`] (the rapier plant's shapes: the sole line
//!   capsule by default); robot geoms collide only with the world (`contype`/`conaffinity`), like
//!   rapier's collision groups;
//! - friction: rapier combines the robot's coefficient 1 with the ground's by the average; MuJoCo
//!   takes the larger of two geoms' coefficients, so every geom gets the average
//!   `(1 + ground_friction) / 2` and the pairs see rapier's value. `condim="3"`: sliding friction
//!   only, no torsional or rolling friction (rapier's contacts have none either), unless
//!   [`SimSettings::torsional_friction_m`] is set: then the robot's geoms get `condim="4"` with that
//!   torsional coefficient (MuJoCo takes the larger condim and coefficient of a pair), and the rapier
//!   plant adds the same bound as an explicit torque;
//! - `<option timestep integrator="Euler" cone="elliptic">`. MuJoCo's Euler is a semi-implicit
//!   step like rapier's (velocity first, the position with the new velocity; joint damping
//!   implicit); its acceleration is the model's `M⁻¹(τ − b)` at the step's start, which is what the
//!   model-vs-simulator residual test checks. RK4 would differ from rapier's step by more than
//!   rapier's integrator differs from the exact flow, and `implicitfast` only adds implicit
//!   damping, which is zero here but for the URDF's. The elliptic cone is Coulomb's circular
//!   friction cone (the pyramidal default approximates it);
//! - contact softness: every geom has `solref` = [`CONTACT_TIMECONST_S`], critically damped (rapier's
//!   contact against a fixed body has natural frequency 60 Hz, MuJoCo's default time constant 0.02 s
//!   is 7.5× softer), and the option `impratio` = [`IMPRATIO`] (rapier's friction rows are not
//!   softened, MuJoCo's share the normal's impedance unless `impratio` > 1). `solimp` is MuJoCo's
//!   default (0.9–0.95). With MuJoCo's defaults `unknown_obstacle` and `indoor_walk` fell
//!   (docs/biped-sim.md, "The two plants side by side");
//! - `noslip_iterations` = [`NOSLIP_ITERATIONS`] (0: MuJoCo's noslip post-solver is off). With
//!   MuJoCo's default `impratio` 1 the soft friction let a loaded sole creep, and the robot (no hip
//!   yaw; its heading is held only by the two contact points of the sole line) turned 2.3 rad in the
//!   20 s of `walk_forward`; 10 noslip iterations took that to 0.17 rad. Since `impratio` = 10 holds
//!   the friction by itself, the post-solver only changed the creep from 0.008 to 0.003 rad in
//!   `walk_forward` (rapier: 0.018 rad) while costing 22 % of every step (its solve and the
//!   constraint-space inverse `efc_AR` it needs), so it is off (docs/biped-sim.md, speed pass 4);
//! - `<flag island="disable"/>`: MuJoCo's constraint islands split the constraint solve into
//!   independent groups of DoFs; the robot is one kinematic tree, so there is one island and the
//!   split only adds work (6 % of a step); the closed-loop logs are the same to their printed
//!   precision without it.

use std::fmt::Write as _;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use super::geoms::{GeomShape, RobotGeom, robot_geoms};
use crate::error::BuildError;
use crate::robot::RobotSpec;
use crate::settings::SimSettings;
use crate::world::World;

/// Iterations of MuJoCo's noslip post-solver: none, `IMPRATIO` holds the friction (see the module docs
/// for what the post-solver changed and what it cost).
pub const NOSLIP_ITERATIONS: usize = 0;

/// Time constant of MuJoCo's contact constraint `[s]` (`solref` = this, damping ratio 1): the
/// reciprocal of rapier 0.36's natural frequency for contacts with a fixed body
/// (`SpringCoefficients::contact_static_defaults`, 60 Hz), 1 / (2π · 60 Hz) = 2.65 ms. Rapier's
/// damping ratio (10) cannot be carried over: MuJoCo's natural frequency is 1 / (timeconst ·
/// dampratio), so it would need a time constant of 0.27 ms, below the 2 · dt MuJoCo clamps to.
/// MuJoCo also clamps this one to 2 · dt when dt > 1.33 ms.
pub const CONTACT_TIMECONST_S: f64 = 1.0 / (2.0 * std::f64::consts::PI * 60.0);

/// MuJoCo's `impratio`: the friction rows' impedance over the normal's, > 1 makes friction stiffer
/// than the normal (only with the elliptic cone). Rapier solves friction as an unsoftened velocity
/// constraint; with MuJoCo's default 1 a loaded sole creeps in yaw (`walk_forward` turned 0.23 rad,
/// `indoor_walk` 2.9 rad before it fell; with 10 and [`CONTACT_TIMECONST_S`]: 0.003 rad and
/// −0.05 rad, rapier 0.018 rad and −0.11 rad).
pub const IMPRATIO: f64 = 10.0;

/// The MJCF of a robot in a world, and the geoms the plant must find again by name.
#[derive(Debug, Clone, PartialEq)]
pub struct Mjcf {
    /// The MJCF document.
    pub xml: String,
    /// The robot's contact geoms, in the order written.
    pub geoms: Vec<RobotGeom>,
    /// Link index of each foot, in the order of [`SimSettings::foot_links`].
    pub feet: Vec<usize>,
}

/// Friction coefficient every geom gets: the rapier plant's combined coefficient, the average of
/// the robot's 1 and the ground's.
pub fn combined_friction(settings: &SimSettings) -> f64 {
    0.5 * (1.0 + settings.ground_friction)
}

/// Link index of each foot named in the settings.
///
/// # Errors
/// [`BuildError::UnknownLink`] or [`BuildError::FootWithoutCollision`] naming the foot.
pub fn resolve_feet(spec: &RobotSpec, settings: &SimSettings) -> Result<Vec<usize>, BuildError> {
    settings
        .foot_links
        .iter()
        .map(|name| {
            let i = spec
                .link_index(name)
                .ok_or_else(|| BuildError::UnknownLink { name: name.clone() })?;
            if spec.links[i].collisions.is_empty() {
                return Err(BuildError::FootWithoutCollision { link: name.clone() });
            }
            Ok(i)
        })
        .collect()
}

/// Writes the MJCF of `spec` in `world` with the plant settings (see the module docs for what
/// each element carries). `fixed_base` welds the torso to the world.
///
/// # Errors
/// A [`BuildError`] for bad settings, a bad world or an unknown foot.
pub fn write_mjcf(
    spec: &RobotSpec,
    settings: &SimSettings,
    world: &World,
    fixed_base: bool,
) -> Result<Mjcf, BuildError> {
    settings.validate()?;
    world.validate()?;
    let feet = resolve_feet(spec, settings)?;
    let geoms = robot_geoms(spec, settings, &feet);
    let mu = combined_friction(settings);
    let mut x = String::with_capacity(8192);
    // `write!` into a String cannot fail.
    let _ = writeln!(x, "<mujoco model=\"{}\">", esc(&spec.name));
    x.push_str(
        "  <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\" \
         balanceinertia=\"false\" boundmass=\"0\" boundinertia=\"0\"/>\n",
    );
    let _ = writeln!(
        x,
        "  <option timestep=\"{}\" gravity=\"0 0 {}\" integrator=\"Euler\" cone=\"elliptic\" \
         impratio=\"{IMPRATIO}\" noslip_iterations=\"{NOSLIP_ITERATIONS}\">\n    \
         <flag island=\"disable\"/>\n  </option>",
        settings.dt, settings.gravity_z
    );
    x.push_str("  <worldbody>\n");
    if let Some(h) = world.ground_height {
        let _ = writeln!(
            x,
            "    <geom name=\"ground\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 {h}\" {}/>",
            world_contact(mu)
        );
    }
    for (i, o) in world.obstacles.iter().enumerate() {
        let half = o.size / 2.0;
        let _ = writeln!(
            x,
            "    <geom name=\"obstacle{i}\" type=\"box\" size=\"{}\" {} {}/>",
            v3(&half),
            pose(&o.iso_world_box),
            world_contact(mu)
        );
    }
    let ctx = BodyContext {
        spec,
        geoms: &geoms,
        mu,
        torsion: settings.torsional_friction_m,
        extra_damping: settings.extra_joint_damping,
        fixed_base,
    };
    write_body(&mut x, &ctx, 0, 2);
    x.push_str("  </worldbody>\n  <actuator>\n");
    for joint in spec.joints.iter().filter(|j| j.is_actuated()) {
        let e = joint.effort;
        let _ = writeln!(
            x,
            "    <motor name=\"{n}\" joint=\"{n}\" gear=\"1\" ctrlrange=\"{lo} {e}\" forcerange=\"{lo} {e}\"/>",
            n = esc(&joint.name),
            lo = -e
        );
    }
    x.push_str("  </actuator>\n</mujoco>\n");
    Ok(Mjcf {
        xml: x,
        geoms,
        feet,
    })
}

/// What every body of the tree needs.
struct BodyContext<'a> {
    spec: &'a RobotSpec,
    geoms: &'a [RobotGeom],
    /// Friction coefficient of every geom.
    mu: f64,
    /// [`SimSettings::torsional_friction_m`] `[m]` (0: condim 3).
    torsion: f64,
    /// [`SimSettings::extra_joint_damping`] `[N·m·s/rad]`.
    extra_damping: f64,
    fixed_base: bool,
}

fn write_body(x: &mut String, ctx: &BodyContext<'_>, link: usize, indent: usize) {
    let BodyContext {
        spec,
        geoms,
        mu,
        torsion,
        extra_damping,
        fixed_base,
    } = *ctx;
    let pad = " ".repeat(2 * indent);
    let l = &spec.links[link];
    let parent_joint = spec.joints.iter().find(|j| j.child == link);
    let at = parent_joint.map_or_else(Isometry3::identity, |j| j.iso_parent_child0);
    let _ = writeln!(x, "{pad}<body name=\"{}\" {}>", esc(&l.name), pose(&at));
    let i = &l.inertia_link;
    let _ = writeln!(
        x,
        "{pad}  <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{} {} {} {} {} {}\"/>",
        v3(&l.p_link_com),
        l.mass,
        i[(0, 0)],
        i[(1, 1)],
        i[(2, 2)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 2)]
    );
    match parent_joint {
        None if !fixed_base => {
            let _ = writeln!(x, "{pad}  <freejoint name=\"root\"/>");
        }
        None => {}
        Some(j) => {
            let range = j
                .limits
                .map_or_else(String::new, |(lo, hi)| format!(" range=\"{lo} {hi}\""));
            let _ = writeln!(
                x,
                "{pad}  <joint name=\"{}\" type=\"hinge\" pos=\"0 0 0\" axis=\"{}\"{range} \
                 damping=\"{}\" frictionloss=\"{}\" armature=\"0\" stiffness=\"0\"/>",
                esc(&j.name),
                v3(&j.axis),
                j.damping + extra_damping,
                j.friction
            );
        }
    }
    let condim = if torsion > 0.0 { 4 } else { 3 };
    for g in geoms.iter().filter(|g| g.link == link) {
        let _ = writeln!(
            x,
            "{pad}  <geom name=\"{}\" {} {} contype=\"1\" conaffinity=\"0\" condim=\"{condim}\" friction=\"{mu} {torsion} 0\" {}/>",
            g.name,
            shape(&g.shape),
            pose(&g.iso_link_geom),
            solref()
        );
    }
    for j in spec.joints.iter().filter(|j| j.parent == link) {
        write_body(x, ctx, j.child, indent + 1);
    }
    let _ = writeln!(x, "{pad}</body>");
}

/// A world geom: meets only robot geoms.
fn world_contact(mu: f64) -> String {
    format!(
        "contype=\"0\" conaffinity=\"1\" condim=\"3\" friction=\"{mu} 0 0\" {}",
        solref()
    )
}

/// The contact softness every geom carries ([`CONTACT_TIMECONST_S`], critically damped); both
/// geoms of a pair have the same, so MuJoCo's mix of the two is this.
fn solref() -> String {
    format!("solref=\"{CONTACT_TIMECONST_S} 1\"")
}

fn shape(s: &GeomShape) -> String {
    match *s {
        GeomShape::Box { half } => format!("type=\"box\" size=\"{}\"", v3(&half)),
        GeomShape::Capsule {
            radius,
            half_length,
        } => format!("type=\"capsule\" size=\"{radius} {half_length}\""),
        GeomShape::Cylinder {
            radius,
            half_length,
        } => format!("type=\"cylinder\" size=\"{radius} {half_length}\""),
        GeomShape::Sphere { radius } => format!("type=\"sphere\" size=\"{radius}\""),
    }
}

/// `pos="x y z" quat="w x y z"` (MuJoCo's quaternion order is scalar first). Rust's `{}` for f64
/// is the shortest text that reads back to the same number, so nothing is rounded.
fn pose(iso: &Isometry3<f64>) -> String {
    format!(
        "pos=\"{}\" quat=\"{}\"",
        v3(&iso.translation.vector),
        quat(&iso.rotation)
    )
}

fn v3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

fn quat(q: &UnitQuaternion<f64>) -> String {
    format!("{} {} {} {}", q.w, q.i, q.j, q.k)
}

/// XML attribute escaping.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::FootShape;

    fn biped() -> RobotSpec {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        RobotSpec::from_urdf_path(&path).expect("urdf")
    }

    fn count(x: &str, pat: &str) -> usize {
        x.matches(pat).count()
    }

    #[test]
    fn the_mjcf_has_one_body_per_link_a_motor_per_actuated_joint_and_no_hidden_terms() {
        let spec = biped();
        let m = write_mjcf(&spec, &SimSettings::default(), &World::default(), false).expect("mjcf");
        let x = &m.xml;
        assert_eq!(count(x, "<body "), spec.links.len());
        assert_eq!(count(x, "<inertial "), spec.links.len());
        assert_eq!(count(x, "type=\"hinge\""), spec.joints.len());
        assert_eq!(count(x, "<freejoint"), 1);
        // Six motors (hips and knees), none on the passive ankles.
        assert_eq!(count(x, "<motor "), 6);
        assert!(!x.contains("<motor name=\"left_ankle"), "{x}");
        assert!(x.contains("ctrlrange=\"-"), "effort limits missing");
        assert_eq!(count(x, "armature=\"0\""), spec.joints.len());
        assert_eq!(count(x, "stiffness=\"0\""), spec.joints.len());
        // The URDF has no joint damping: every joint damping is 0.
        assert_eq!(count(x, "damping=\"0\""), spec.joints.len());
        // Feet: sole line capsules; torso: its box; ground: a plane.
        // 3 cm − 5 mm in floating point: 0.024999999999999998.
        assert_eq!(count(x, "type=\"capsule\" size=\"0.005 0.02499"), 2, "{x}");
        assert_eq!(count(x, "type=\"box\" size=\"0.09 0.15 0.25\""), 1);
        assert_eq!(count(x, "type=\"plane\""), 1);
        assert_eq!(m.feet, vec![4, 8]);
    }

    #[test]
    fn settings_reach_the_mjcf() {
        // Friction: rapier's average of the robot's 1 and the ground's 0.4 is 0.7 on every geom;
        // extra damping on every joint; no torso geom without body collisions; a fixed base has no
        // free joint; a box obstacle is written with its half sizes.
        let spec = biped();
        let settings = SimSettings {
            ground_friction: 0.4,
            extra_joint_damping: 0.25,
            body_collisions: false,
            foot_shape: FootShape::SolePoint,
            dt: 5e-4,
            ..Default::default()
        };
        let mut world = World::default();
        world.obstacles.push(crate::BoxObstacle {
            iso_world_box: Isometry3::translation(1.0, 0.0, 0.05),
            size: Vector3::new(0.2, 1.0, 0.1),
        });
        let m = write_mjcf(&spec, &settings, &world, true).expect("mjcf");
        let x = &m.xml;
        assert_eq!(count(x, "friction=\"0.7 0 0\""), 2 + 2, "{x}");
        assert_eq!(count(x, "damping=\"0.25\""), spec.joints.len());
        assert_eq!(count(x, "type=\"sphere\" size=\"0.005\""), 2);
        assert_eq!(count(x, "type=\"box\" size=\"0.09 0.15 0.25\""), 0);
        assert_eq!(count(x, "<freejoint"), 0);
        assert!(
            x.contains("type=\"box\" size=\"0.1 0.5 0.05\" pos=\"1 0 0.05\""),
            "{x}"
        );
        assert!(x.contains("timestep=\"0.0005\""));
        assert!(x.contains("noslip_iterations=\"0\""));
        assert!(x.contains("<flag island=\"disable\"/>"), "{x}");
        assert!(x.contains("impratio=\"10\""), "{x}");
        // Every geom (2 feet, the ground and the box) carries the contact softness.
        let solref = format!("solref=\"{CONTACT_TIMECONST_S} 1\"");
        assert_eq!(count(x, &solref), 2 + 2, "{x}");
        assert_eq!(count(x, "<geom "), 2 + 2, "{x}");
        assert!((CONTACT_TIMECONST_S - 0.00265).abs() < 1e-5);
    }

    /// With a torsional coefficient the robot's geoms get condim 4 and carry it as their second friction
    /// coefficient; the world's geoms keep condim 3 (MuJoCo takes the larger of a pair). Without one (the
    /// default) no geom has condim 4.
    #[test]
    fn torsional_friction_gives_the_robot_geoms_condim_4() {
        let spec = biped();
        let plain =
            write_mjcf(&spec, &SimSettings::default(), &World::default(), false).expect("mjcf");
        assert_eq!(count(&plain.xml, "condim=\"4\""), 0, "{}", plain.xml);
        let settings = SimSettings {
            torsional_friction_m: 0.01,
            ..Default::default()
        };
        let m = write_mjcf(&spec, &settings, &World::default(), false).expect("mjcf");
        let robot_geoms = m.geoms.len();
        assert!(robot_geoms > 0);
        assert_eq!(
            count(&m.xml, "condim=\"4\" friction=\"1 0.01 0\""),
            robot_geoms,
            "{}",
            m.xml
        );
        assert_eq!(
            count(&m.xml, "condim=\"3\""),
            1,
            "the ground only: {}",
            m.xml
        );
    }

    #[test]
    fn bad_input_is_an_error_naming_it() {
        let spec = biped();
        let settings = SimSettings {
            foot_links: vec!["left_foot".into(), "no_such_foot".into()],
            ..Default::default()
        };
        assert_eq!(
            write_mjcf(&spec, &settings, &World::default(), false),
            Err(BuildError::UnknownLink {
                name: "no_such_foot".into()
            })
        );
        let settings = SimSettings {
            foot_links: vec!["left_shank".into()],
            ..Default::default()
        };
        assert_eq!(
            write_mjcf(&spec, &settings, &World::default(), false),
            Err(BuildError::FootWithoutCollision {
                link: "left_shank".into()
            })
        );
    }

    #[test]
    fn names_are_escaped() {
        assert_eq!(esc("a<b&\"c\">"), "a&lt;b&amp;&quot;c&quot;&gt;");
    }
}
