//! `plant = "rapier" | "mujoco"`: which simulator a scenario runs on, and [`ScenarioPlant`], the
//! plant of either kind behind one type (so the closed loop, the sweeps and the tests need no
//! second instantiation).

use biped_sim::{IndexMask, JointInfo, Plant, Push, RapierBiped, Sensed, SimError, StepEvents};
use serde::{Deserialize, Serialize};

/// The scenario key `plant`: the simulator. Default rapier.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// biped-sim's rapier3d-f64 plant ([`RapierBiped`]).
    #[default]
    Rapier,
    /// biped-sim's MuJoCo 3.17 plant (`MujocoBiped`, cargo feature `mujoco`).
    Mujoco,
}

impl PlantKind {
    /// The name in scenario files and `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rapier => "rapier",
            Self::Mujoco => "mujoco",
        }
    }

    /// Is this plant compiled into this build?
    pub fn available(self) -> bool {
        match self {
            Self::Rapier => true,
            Self::Mujoco => cfg!(feature = "mujoco"),
        }
    }

    /// Reads `rapier` or `mujoco` (the CLI's `--plant`).
    ///
    /// # Errors
    /// The unknown name.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name {
            "rapier" => Ok(Self::Rapier),
            "mujoco" => Ok(Self::Mujoco),
            other => Err(format!("unknown plant `{other}` (known: rapier, mujoco)")),
        }
    }
}

/// Why a MuJoCo scenario cannot run in this build, and how to make one that can.
pub const MUJOCO_DISABLED: &str = "this build has no MuJoCo plant: build with `--features mujoco` \
    (MUJOCO_DYNAMIC_LINK_DIR set to a folder with libmujoco.so 3.17.0 from the PyPI wheel \
    mujoco==3.17.0, and LD_LIBRARY_PATH at run time; see the README)";

/// The plant of a scenario: rapier or MuJoCo.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)] // One plant per run, never moved in a hot path.
pub enum ScenarioPlant {
    /// The rapier plant.
    Rapier(RapierBiped),
    /// The MuJoCo plant.
    #[cfg(feature = "mujoco")]
    Mujoco(biped_sim::MujocoBiped),
}

impl ScenarioPlant {
    /// Which kind it is.
    pub fn kind(&self) -> PlantKind {
        match self {
            Self::Rapier(_) => PlantKind::Rapier,
            #[cfg(feature = "mujoco")]
            Self::Mujoco(_) => PlantKind::Mujoco,
        }
    }

    /// Total mass of the simulated robot `[kg]` (with the scenario's model error).
    pub fn total_mass(&self) -> f64 {
        match self {
            Self::Rapier(p) => p.total_mass(),
            #[cfg(feature = "mujoco")]
            Self::Mujoco(p) => p.total_mass(),
        }
    }
}

/// Forwards a call to the plant inside.
macro_rules! each {
    ($self:expr, $p:ident => $e:expr) => {
        match $self {
            ScenarioPlant::Rapier($p) => $e,
            #[cfg(feature = "mujoco")]
            ScenarioPlant::Mujoco($p) => $e,
        }
    };
}

impl Plant for ScenarioPlant {
    type Error = SimError;

    fn sensed(&self) -> &Sensed {
        each!(self, p => p.sensed())
    }
    fn joint_info(&self) -> &[JointInfo] {
        each!(self, p => p.joint_info())
    }
    fn set_torques(&mut self, tau: &[f64]) -> Result<IndexMask, SimError> {
        each!(self, p => p.set_torques(tau))
    }
    fn step(&mut self) -> Result<StepEvents, SimError> {
        each!(self, p => p.step())
    }
    fn push(&mut self, push: &Push) -> Result<(), SimError> {
        each!(self, p => p.push(push))
    }
    fn time(&self) -> f64 {
        each!(self, p => p.time())
    }
    fn dt(&self) -> f64 {
        each!(self, p => p.dt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plant_names_round_trip_and_unknown_names_are_refused() {
        for k in [PlantKind::Rapier, PlantKind::Mujoco] {
            assert_eq!(PlantKind::parse(k.name()), Ok(k));
        }
        let e = PlantKind::parse("bullet").expect_err("unknown");
        assert!(e.contains("bullet") && e.contains("mujoco"), "{e}");
        assert!(PlantKind::Rapier.available());
        assert_eq!(PlantKind::Mujoco.available(), cfg!(feature = "mujoco"));
    }

    #[test]
    fn a_mujoco_scenario_loads_only_in_a_build_with_the_feature() {
        let path = crate::workspace_root().join("scenarios/stepping_in_place.toml");
        let text = std::fs::read_to_string(&path).expect("scenario file");
        // Without the key: rapier (every existing scenario's behaviour is unchanged).
        let s = crate::Scenario::from_toml_str(&text, &path).expect("loads");
        assert_eq!(s.plant, PlantKind::Rapier);
        let mj = format!("plant = \"mujoco\"\n{text}");
        let r = crate::Scenario::from_toml_str(&mj, &path);
        if cfg!(feature = "mujoco") {
            assert_eq!(r.expect("loads").plant, PlantKind::Mujoco);
        } else {
            match r {
                Err(crate::ScenarioError::Invalid { field, reason, .. }) => {
                    assert_eq!(field, "plant");
                    assert!(reason.contains("--features mujoco"), "{reason}");
                }
                other => panic!("expected the plant refused, got {other:?}"),
            }
        }
        let bad = format!("plant = \"bullet\"\n{text}");
        assert!(crate::Scenario::from_toml_str(&bad, &path).is_err());
    }
}
