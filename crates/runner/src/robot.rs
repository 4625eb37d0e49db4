//! The robot description (`robots/<name>.toml`): what the controller and the simulator need to know about a
//! point-foot biped beyond its URDF — which links are the feet and the torso, where each foot touches the
//! ground, which joints play which part in a leg, the standing pose, the nominal CoM height, the leg's reach,
//! and optional default task gains. No level names a link of a particular robot; the runner hands these names
//! to each level's settings (docs/robot.md, "Bring your own robot").

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use biped_core::Side;
use biped_sim::{InitialState, RobotSpec, ShapeSpec};
use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};
use wbos_low::TaskGains;

/// One foot: the link that touches the ground and the point on it that the controller places.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FootDescription {
    /// The foot link (for a robot without ankles, the shank whose end touches the ground).
    pub link: String,
    /// The controlled contact point in the foot link's frame `[m]`: the ankle axis for a foot with a passive
    /// ankle, the centre of the end sphere for a bare point foot. Default the link origin.
    #[serde(default)]
    pub contact_point_m: [f64; 3],
}

/// The joints of one leg, by role (URDF joint names). Hip yaw and ankle are optional: a leg without an ankle
/// ends in a point foot at the shank's end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegDescription {
    /// Hip yaw (about the torso's z axis), if the leg has one.
    #[serde(default)]
    pub hip_yaw: Option<String>,
    /// Hip roll (about x).
    pub hip_roll: String,
    /// Hip pitch (about y).
    pub hip_pitch: String,
    /// Knee (pitch).
    pub knee: String,
    /// Ankle (pitch; passive or actuated), if the leg has one.
    #[serde(default)]
    pub ankle: Option<String>,
}

impl LegDescription {
    /// The joints of the leg with their roles, hip to foot.
    pub fn roles(&self) -> Vec<(&'static str, &str)> {
        let mut out = Vec::with_capacity(5);
        if let Some(j) = &self.hip_yaw {
            out.push(("hip_yaw", j.as_str()));
        }
        out.push(("hip_roll", self.hip_roll.as_str()));
        out.push(("hip_pitch", self.hip_pitch.as_str()));
        out.push(("knee", self.knee.as_str()));
        if let Some(j) = &self.ankle {
            out.push(("ankle", j.as_str()));
        }
        out
    }
}

/// A pair of left and right values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeftRight<T> {
    /// The left one.
    pub left: T,
    /// The right one.
    pub right: T,
}

/// The standing pose the robot starts in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Standing {
    /// Joint angles by URDF joint name `[rad]`; joints not named stand at 0.
    #[serde(default)]
    pub joint_positions_rad: BTreeMap<String, f64>,
}

/// The contents of `robots/<name>.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    /// Name of the robot (default the file stem).
    #[serde(default)]
    pub name: String,
    /// The URDF, relative to the description file.
    pub urdf: PathBuf,
    /// The floating base, which the torso tasks control and pushes hit by default; the URDF's root link.
    pub torso_link: String,
    /// The feet.
    pub feet: LeftRight<FootDescription>,
    /// The legs' joints by role.
    pub legs: LeftRight<LegDescription>,
    /// The standing pose.
    pub standing: Standing,
    /// Nominal CoM height above the ground while walking `[m]` (the scenario's `walking.com_height_m` should
    /// be near it; the scaling rules of docs/robot.md start from it).
    pub com_height_m: f64,
    /// Leg reach: hip pitch axis to the contact point with the knee straight `[m]`; the CoM height must stay
    /// below the torso-to-ground distance it allows.
    pub leg_length_m: f64,
    /// Default task gains of the WBOS (Eq. 44) when a scenario has no `[gains]` (docs/robot.md, scaling rules).
    #[serde(default)]
    pub gains: Option<TaskGains>,
}

impl RobotDescription {
    /// Both legs name a hip-yaw joint (the robot can turn its torso against its stance foot).
    pub fn has_hip_yaw(&self) -> bool {
        self.legs.left.hip_yaw.is_some() && self.legs.right.hip_yaw.is_some()
    }
}

/// A robot description that cannot be used; names the file and the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {field}: {reason}", path.display())]
pub struct DescriptionError {
    /// The description file.
    pub path: PathBuf,
    /// The field (`feet.left.link`, `standing.joint_positions_rad.left_knee`) or `file`.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

/// A description with its URDF, loaded and checked against each other.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The description file.
    pub path: PathBuf,
    /// The URDF it names, resolved.
    pub urdf_path: PathBuf,
    /// Its contents.
    pub description: RobotDescription,
    /// The URDF as the simulator reads it.
    pub spec: RobotSpec,
}

impl Robot {
    /// Reads a robot description (`.toml`) and its URDF, and checks each name against the URDF.
    ///
    /// # Errors
    /// [`DescriptionError`] naming the file and the field.
    pub fn load(path: &Path) -> Result<Self, DescriptionError> {
        let err = |field: &str, reason: String| DescriptionError {
            path: path.to_path_buf(),
            field: field.to_owned(),
            reason,
        };
        let text =
            std::fs::read_to_string(path).map_err(|e| err("file", format!("cannot read: {e}")))?;
        let mut description: RobotDescription =
            toml::from_str(&text).map_err(|e| err("file", e.to_string()))?;
        if description.name.is_empty() {
            description.name = path
                .file_stem()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        let urdf_path = path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&description.urdf);
        let spec = RobotSpec::from_urdf_path(&urdf_path)
            .map_err(|e| err("urdf", format!("{}: {e}", urdf_path.display())))?;
        let robot = Self {
            path: path.to_path_buf(),
            urdf_path,
            description,
            spec,
        };
        robot
            .check()
            .map_err(|(field, reason)| err(&field, reason))?;
        Ok(robot)
    }

    /// Every name exists in the URDF, each joint has one role, each foot hangs below its leg's knee, the numbers
    /// are finite and in range.
    fn check(&self) -> Result<(), (String, String)> {
        let d = &self.description;
        let spec = &self.spec;
        let root = spec.links.iter().position(|l| l.parent.is_none());
        match spec.link_index(&d.torso_link) {
            None => return Err(("torso_link".into(), self.no_link(&d.torso_link))),
            Some(i) if Some(i) != root => {
                return Err((
                    "torso_link".into(),
                    format!(
                        "`{}` is not the URDF's root link (the floating base)",
                        d.torso_link
                    ),
                ));
            }
            Some(_) => {}
        }
        let mut seen: BTreeMap<&str, String> = BTreeMap::new();
        let mut depths = [0.0; 2];
        for (k, (side, s, leg, foot)) in [
            ("left", Side::Left, &d.legs.left, &d.feet.left),
            ("right", Side::Right, &d.legs.right, &d.feet.right),
        ]
        .into_iter()
        .enumerate()
        {
            for (role, joint) in leg.roles() {
                let field = format!("legs.{side}.{role}");
                if self.joint_index(joint).is_none() {
                    return Err((field, self.no_joint(joint)));
                }
                if let Some(other) = seen.insert(joint, field.clone()) {
                    return Err((
                        field,
                        format!("joint `{joint}` already has the role {other}"),
                    ));
                }
            }
            let field = format!("feet.{side}.link");
            let Some(f) = spec.link_index(&foot.link) else {
                return Err((field, self.no_link(&foot.link)));
            };
            let knee = &spec.joints[self.joint_index(&leg.knee).unwrap_or_default()];
            if !self.is_at_or_below(f, knee.child) {
                return Err((
                    field,
                    format!(
                        "`{}` does not hang below the knee `{}`",
                        foot.link, leg.knee
                    ),
                ));
            }
            if !foot.contact_point_m.iter().all(|x| x.is_finite()) {
                return Err((format!("feet.{side}.contact_point_m"), "not finite".into()));
            }
            depths[k] = self.sole_depth(s).map_err(|r| (field.clone(), r))?;
        }
        // The WBOS controls one contact point per foot frame and the height stage one sole depth.
        if d.feet.left.contact_point_m != d.feet.right.contact_point_m {
            return Err((
                "feet.right.contact_point_m".into(),
                "must equal feet.left.contact_point_m (one contact point in each foot's frame)"
                    .into(),
            ));
        }
        let [l, r] = depths;
        if (l - r).abs() > 1e-9 {
            return Err((
                "feet.right.link".into(),
                format!("its sole lies {r:.4} m below the contact point, the left one's {l:.4} m"),
            ));
        }
        for (name, q) in &d.standing.joint_positions_rad {
            let field = format!("standing.joint_positions_rad.{name}");
            let Some(j) = self.joint_index(name) else {
                return Err((field, self.no_joint(name)));
            };
            if !q.is_finite() {
                return Err((field, "not finite".into()));
            }
            if let Some((lo, hi)) = spec.joints[j].limits
                && !(lo..=hi).contains(q)
            {
                return Err((
                    field,
                    format!("{q} rad is outside the URDF's limits [{lo}, {hi}]"),
                ));
            }
        }
        if !(d.leg_length_m.is_finite() && d.leg_length_m > 0.0 && d.leg_length_m <= 10.0) {
            return Err(("leg_length_m".into(), "must be in (0, 10] m".into()));
        }
        if !(d.com_height_m.is_finite()
            && d.com_height_m > 0.0
            && d.com_height_m <= 2.0 * d.leg_length_m)
        {
            return Err((
                "com_height_m".into(),
                format!(
                    "must be in (0, 2·leg_length_m = {}] m",
                    2.0 * d.leg_length_m
                ),
            ));
        }
        if let Some(g) = &d.gains {
            g.validate()
                .map_err(|e| ("gains".to_owned(), e.to_string()))?;
        }
        Ok(())
    }

    fn joint_index(&self, name: &str) -> Option<usize> {
        self.spec.joints.iter().position(|j| j.name == name)
    }

    /// Is link `l` the link `ancestor` or one of its descendants?
    fn is_at_or_below(&self, mut l: usize, ancestor: usize) -> bool {
        loop {
            if l == ancestor {
                return true;
            }
            match self.spec.links[l].parent {
                Some(p) => l = p,
                None => return false,
            }
        }
    }

    fn no_link(&self, name: &str) -> String {
        let names: Vec<&str> = self.spec.links.iter().map(|l| l.name.as_str()).collect();
        format!(
            "the URDF has no link `{name}` (links: {})",
            names.join(", ")
        )
    }

    fn no_joint(&self, name: &str) -> String {
        let names: Vec<&str> = self.spec.joints.iter().map(|j| j.name.as_str()).collect();
        format!(
            "the URDF has no moving joint `{name}` (joints: {})",
            names.join(", ")
        )
    }

    /// The foot of a side.
    fn foot(&self, side: Side) -> &FootDescription {
        match side {
            Side::Left => &self.description.feet.left,
            Side::Right => &self.description.feet.right,
        }
    }

    /// Height of the contact point above the lowest point of its foot link's collision shapes, with the link
    /// upright `[m]` (the controller places the contact point, the ground meets the sole): a box's bottom face,
    /// a sphere's or an upright cylinder's lowest point. Shapes must be axis-aligned in the link frame.
    ///
    /// # Errors
    /// The reason, when the foot link has no collision shape or the contact point lies below its sole.
    pub fn sole_depth(&self, side: Side) -> Result<f64, String> {
        let foot = self.foot(side);
        let link = self
            .spec
            .link_index(&foot.link)
            .ok_or_else(|| self.no_link(&foot.link))?;
        let lowest = self.spec.links[link]
            .collisions
            .iter()
            .map(|c| {
                let z = c.iso_link_shape.translation.vector.z;
                match c.shape {
                    ShapeSpec::Box { size } => z - 0.5 * size.z,
                    ShapeSpec::Sphere { radius } => z - radius,
                    ShapeSpec::Cylinder { length, .. } => z - 0.5 * length,
                }
            })
            .reduce(f64::min)
            .ok_or_else(|| format!("the foot link `{}` has no collision shape", foot.link))?;
        let depth = foot.contact_point_m[2] - lowest;
        if depth < 0.0 {
            return Err(format!(
                "the contact point of `{}` lies {:.4} m below its sole",
                foot.link, -depth
            ));
        }
        Ok(depth)
    }

    /// The standing pose at a torso pose, with the feet lowered onto the ground, in the plant's joint order.
    pub fn standing(&self, iso_world_torso: Isometry3<f64>) -> InitialState {
        let pose = &self.description.standing.joint_positions_rad;
        InitialState {
            iso_world_torso,
            joint_positions: self
                .spec
                .joints
                .iter()
                .map(|j| pose.get(&j.name).copied().unwrap_or(0.0))
                .collect(),
            feet_on_ground: true,
            fixed_base: false,
            v_world_torso: Vector3::zeros(),
            w_world_torso: Vector3::zeros(),
            joint_velocities: Vec::new(),
        }
    }

    /// The foot links, left then right (biped-sim's `foot_links`).
    pub fn foot_links(&self) -> Vec<String> {
        let f = &self.description.feet;
        vec![f.left.link.clone(), f.right.link.clone()]
    }
}

#[cfg(test)]
mod tests;
