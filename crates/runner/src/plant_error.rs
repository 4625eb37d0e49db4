//! The plant the controller does not know exactly: `[model_error]` perturbs the simulated robot's links
//! against the URDF the controller reads (masses with their inertias, centres of mass), and `[ground]` sets
//! the ground's friction. The defaults leave the plant equal to the controller's model.

use std::collections::BTreeMap;

use biped_core::Range;
use biped_sim::RobotSpec;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The scenario table `[model_error]`: how the plant's links differ from the controller's URDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelError {
    /// Every link's mass and rotational inertia scaled by this factor (so the link's radius of gyration is
    /// kept), in [0.5, 2]. Default 1.
    pub mass_scale: f64,
    /// Per-link factors on top of `mass_scale`, by URDF link name, each in [0.5, 2]. Default none.
    pub link_mass_scale: BTreeMap<String, f64>,
    /// Added to every link's centre of mass, in its own link frame `[m]`, each in [−0.05, 0.05]. Default 0.
    pub com_offset_m: [f64; 3],
}

impl Default for ModelError {
    fn default() -> Self {
        Self {
            mass_scale: 1.0,
            link_mass_scale: BTreeMap::new(),
            com_offset_m: [0.0; 3],
        }
    }
}

/// The scenario table `[ground]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ground {
    /// Coulomb friction coefficient of the ground and obstacles (biped-sim's `SimSettings::ground_friction`),
    /// in [0, 5]. Default 1.
    pub friction: f64,
    /// Torsional friction of the feet's contacts `[m]`: a contact carries a yaw moment up to this times its
    /// normal force (biped-sim's `SimSettings::torsional_friction_m`, MuJoCo's torsional coefficient), in
    /// [0, 0.1]. Default 0 (none). A point foot without hip yaw needs it to hold its heading (docs/robot.md).
    pub torsional_friction_m: f64,
}

impl Default for Ground {
    fn default() -> Self {
        Self {
            friction: 1.0,
            torsional_friction_m: 0.0,
        }
    }
}

impl ModelError {
    /// Checks the documented ranges; the name is the field (`link_mass_scale.<link>` for a link's factor).
    ///
    /// # Errors
    /// The field and the problem.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let r = |name: &'static str, range: Range, v: f64| {
            range
                .check(name, v)
                .map_err(|e| (name.to_owned(), e.to_string()))
        };
        r("mass_scale", Range::closed(0.5, 2.0), self.mass_scale)?;
        for (link, &k) in &self.link_mass_scale {
            Range::closed(0.5, 2.0)
                .check("link_mass_scale", k)
                .map_err(|e| (format!("link_mass_scale.{link}"), e.to_string()))?;
        }
        for &c in &self.com_offset_m {
            r("com_offset_m", Range::closed(-0.05, 0.05), c)?;
        }
        Ok(())
    }

    /// Whether the plant equals the controller's model.
    pub fn is_none(&self) -> bool {
        self.mass_scale == 1.0 && self.link_mass_scale.is_empty() && self.com_offset_m == [0.0; 3]
    }

    /// Applies the perturbation to a robot description.
    ///
    /// # Errors
    /// The name of a link in `link_mass_scale` that the robot does not have.
    pub fn apply(&self, spec: &mut RobotSpec) -> Result<(), String> {
        if self.is_none() {
            return Ok(());
        }
        if let Some(unknown) = self
            .link_mass_scale
            .keys()
            .find(|n| spec.link_index(n).is_none())
        {
            return Err(unknown.clone());
        }
        let offset = Vector3::from(self.com_offset_m);
        for link in &mut spec.links {
            let k = self.mass_scale * self.link_mass_scale.get(&link.name).copied().unwrap_or(1.0);
            link.mass *= k;
            link.inertia_link *= k;
            link.p_link_com += offset;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> RobotSpec {
        RobotSpec::from_urdf_path(&crate::workspace_root().join("robots/biped.urdf")).expect("urdf")
    }

    /// The scales multiply mass and inertia (link by link, global times per link), the offset moves every
    /// centre of mass; the default changes nothing.
    #[test]
    fn the_perturbation_scales_masses_and_moves_centres_of_mass() {
        let base = spec();
        let mut same = spec();
        ModelError::default().apply(&mut same).expect("applies");
        assert_eq!(same, base);
        let e = ModelError {
            mass_scale: 1.1,
            link_mass_scale: [("torso".to_owned(), 1.5)].into_iter().collect(),
            com_offset_m: [0.01, 0.0, -0.01],
        };
        let mut p = spec();
        e.apply(&mut p).expect("applies");
        for (a, b) in base.links.iter().zip(&p.links) {
            let k = if a.name == "torso" { 1.65 } else { 1.1 };
            assert!(
                (b.mass - k * a.mass).abs() < 1e-12,
                "{}: {} vs {}",
                a.name,
                b.mass,
                k * a.mass
            );
            assert!((b.inertia_link - a.inertia_link * k).norm() < 1e-12);
            assert!((b.p_link_com - a.p_link_com - Vector3::new(0.01, 0.0, -0.01)).norm() < 1e-15);
        }
        let unknown = ModelError {
            link_mass_scale: [("nose".to_owned(), 1.2)].into_iter().collect(),
            ..ModelError::default()
        };
        assert_eq!(unknown.apply(&mut spec()), Err("nose".to_owned()));
        assert!(
            ModelError {
                mass_scale: 3.0,
                ..ModelError::default()
            }
            .validate()
            .is_err()
        );
        assert!(e.validate().is_ok() && !e.is_none() && ModelError::default().is_none());
    }
}
