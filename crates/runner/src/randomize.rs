//! `[randomize]`: uniform draws of a scenario's settings for Monte-Carlo trials.
//!
//! The table maps a setting's dotted path to a uniform range `[lo, hi]`:
//!
//! ```toml
//! [randomize]
//! "model_error.mass_scale" = [0.9, 1.1]
//! "model_error.com_offset_m.0" = [-0.01, 0.01]   # an index picks an array's element
//! "ground.friction" = [0.5, 1.0]
//! ```
//!
//! No list of known keys: a path names any real-valued (TOML float) setting of the scenario. The paths are
//! looked up in the scenario *as parsed and serialised back*, so settings left at their defaults exist too
//! (`actuation.latency_s` randomises even when the file has no `[actuation]` table). Map entries that have no
//! default (`model_error.link_mass_scale.<link>`, `height_controller.settings.<key>`) must be written in the
//! file to be randomised. A draw is applied to that value tree, which is then deserialised and validated like
//! any scenario, so a drawn value outside a setting's range is the same error as in a file. At load, the
//! scenario with every parameter at `lo` and the one with every parameter at `hi` are validated, so a range
//! reaching out of a setting's range is rejected before any trial runs.
//!
//! Draws: trial `i` of seed `S` seeds a [`SplitMix64`] with `S + i` (wrapping) and takes one number per
//! parameter, in the sorted order of the paths; parameter value `lo + (hi − lo) u`, `u` in [0, 1) from the top
//! 53 bits. So a trial depends on `S + i` and the table only, never on the other trials or on a thread.
//!
//! `run-scenario` runs the nominal scenario: it checks `[randomize]` but draws nothing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::ScenarioError;
use crate::scenario::Scenario;

/// SplitMix64 (Steele, Lea and Flood 2014; Vigna's `splitmix64.c`): a 64-bit state advanced by the golden
/// gamma `0x9E3779B97F4A7C15`, each output a bijective mix of the state. Small, fixed by its published
/// reference outputs, so a seed means the same draws on every platform and in every version of this crate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose state starts at `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1): the top 53 bits of [`Self::next_u64`] times 2⁻⁵³.
    pub fn next_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The drawn parameters of one trial: dotted path → value.
pub type Draw = BTreeMap<String, f64>;

/// A scenario with its `[randomize]` table, ready to draw trials.
#[derive(Debug, Clone)]
pub struct Randomized {
    /// The nominal scenario (the file as parsed).
    pub nominal: Scenario,
    /// The scenario file (names errors, anchors relative paths).
    pub path: PathBuf,
    /// The nominal scenario as a TOML value tree without its `[randomize]` table (defaults filled in).
    tree: toml::Value,
}

fn invalid(path: &Path, field: &str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        path: path.to_path_buf(),
        field: format!("randomize.\"{field}\""),
        reason: reason.into(),
    }
}

/// The scenario as a value tree without `[randomize]`: what the draws are applied to.
fn value_tree(s: &Scenario, path: &Path) -> Result<toml::Value, ScenarioError> {
    let mut tree = toml::Value::try_from(s).map_err(|e| ScenarioError::Parse {
        path: path.to_path_buf(),
        message: format!("cannot serialise the scenario for [randomize]: {e}"),
    })?;
    if let Some(t) = tree.as_table_mut() {
        t.remove("randomize");
    }
    Ok(tree)
}

/// The float at `dotted` in `tree` (a segment is a table key, or an index into an array).
fn lookup<'a>(tree: &'a mut toml::Value, dotted: &str) -> Result<&'a mut f64, String> {
    let mut node = tree;
    for seg in dotted.split('.') {
        node = match node {
            toml::Value::Table(t) => t.get_mut(seg).ok_or_else(|| {
                format!("no setting `{seg}` at this path (not in the scenario, nor a default)")
            })?,
            toml::Value::Array(a) => {
                let n = a.len();
                seg.parse::<usize>()
                    .ok()
                    .and_then(|i| a.get_mut(i))
                    .ok_or_else(|| format!("`{seg}` is not an index of an array of {n} elements"))?
            }
            _ => {
                return Err(format!(
                    "`{seg}` goes below a value that is not a table or an array"
                ));
            }
        };
    }
    match node {
        toml::Value::Float(v) => Ok(v),
        toml::Value::Integer(_) => {
            Err("is an integer setting; only real-valued (float) settings can be randomised".into())
        }
        toml::Value::Array(_) => {
            Err("is an array: name one element by its index (`.0`, `.1`, …)".into())
        }
        other => Err(format!("is a {}, not a number", other.type_str())),
    }
}

/// Checks the `[randomize]` table of `s` (read from `path`): finite ranges with `lo ≤ hi`, paths naming
/// real-valued settings, and the scenario valid with every parameter at `lo` and at `hi`. Errors name the path.
pub fn check(s: &Scenario, path: &Path) -> Result<(), ScenarioError> {
    if s.randomize.is_empty() {
        return Ok(());
    }
    Randomized::new(s.clone(), path).map(|_| ())
}

impl Randomized {
    /// Reads a scenario file with its `[randomize]` table and checks the table (see [`check`]).
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::new(Scenario::load(path)?, path)
    }

    /// Checks `nominal`'s `[randomize]` table (see [`check`]).
    pub fn new(nominal: Scenario, path: &Path) -> Result<Self, ScenarioError> {
        let mut tree = value_tree(&nominal, path)?;
        for (key, &[lo, hi]) in &nominal.randomize {
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(invalid(
                    path,
                    key,
                    format!("range [{lo}, {hi}] is not finite"),
                ));
            }
            if lo > hi {
                return Err(invalid(
                    path,
                    key,
                    format!("range [{lo}, {hi}] has lo > hi"),
                ));
            }
            lookup(&mut tree, key).map_err(|m| invalid(path, key, m))?;
        }
        let r = Self {
            nominal,
            path: path.to_path_buf(),
            tree,
        };
        for end in [0, 1] {
            let at: Draw = r
                .nominal
                .randomize
                .iter()
                .map(|(k, v)| (k.clone(), v[end]))
                .collect();
            r.scenario_with(&at).map_err(|e| match e {
                ScenarioError::Invalid {
                    path,
                    field,
                    reason,
                } => ScenarioError::Invalid {
                    path,
                    field: format!("randomize (every range at its {})", ["lo", "hi"][end]),
                    reason: format!("{field}: {reason}"),
                },
                other => other,
            })?;
        }
        Ok(r)
    }

    /// The ranges: dotted path → `[lo, hi]`.
    pub fn ranges(&self) -> &BTreeMap<String, [f64; 2]> {
        &self.nominal.randomize
    }

    /// The parameters of trial `trial` of seed `seed` (see the module's documentation).
    pub fn draw(&self, seed: u64, trial: u64) -> Draw {
        let mut rng = SplitMix64::new(seed.wrapping_add(trial));
        self.ranges()
            .iter()
            .map(|(k, &[lo, hi])| {
                let u = rng.next_unit();
                let v = if lo == hi { lo } else { lo + (hi - lo) * u };
                (k.clone(), v)
            })
            .collect()
    }

    /// The scenario with the parameters set to `draw` (its `[randomize]` table empty), validated.
    pub fn scenario_with(&self, draw: &Draw) -> Result<Scenario, ScenarioError> {
        let mut tree = self.tree.clone();
        for (key, &v) in draw {
            *lookup(&mut tree, key).map_err(|m| invalid(&self.path, key, m))? = v;
        }
        let s: Scenario = tree
            .try_into()
            .map_err(|e: toml::de::Error| ScenarioError::Parse {
                path: self.path.clone(),
                message: format!("the drawn scenario: {e}"),
            })?;
        s.validate(&self.path)?;
        Ok(s)
    }

    /// Trial `trial` of seed `seed`: its parameters and its scenario.
    pub fn trial(&self, seed: u64, trial: u64) -> Result<(Draw, Scenario), ScenarioError> {
        let d = self.draw(seed, trial);
        let s = self.scenario_with(&d)?;
        Ok((d, s))
    }

    /// The nominal scenario's value tree as TOML text (what the draws are applied to).
    pub fn nominal_toml(&self) -> String {
        toml::to_string(&self.tree).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = "robot = \"robots/biped.urdf\"\nduration_s = 2.0\n";

    fn load(extra: &str) -> Result<Randomized, ScenarioError> {
        let path = Path::new("scenarios/example.toml");
        Scenario::from_toml_str(&format!("{BASE}{extra}"), path)
            .and_then(|s| Randomized::new(s, path))
    }

    fn err(extra: &str) -> String {
        match load(extra) {
            Ok(r) => panic!("expected an error, got {:?}", r.ranges()),
            Err(e) => e.to_string(),
        }
    }

    /// The published outputs of splitmix64.c for seed 1234567 (Rosetta Code's "Pseudo-random numbers/
    /// Splitmix64" task lists the same five): if this fails, every recorded seed means other trials.
    #[test]
    fn splitmix64_matches_the_reference_outputs() {
        let mut g = SplitMix64::new(1234567);
        let got: Vec<u64> = (0..5).map(|_| g.next_u64()).collect();
        assert_eq!(
            got,
            [
                6457827717110365317,
                3203168211198807973,
                9817491932198370423,
                4593380528125082431,
                16408922859458223821
            ]
        );
    }

    /// Defaulted settings (no `[actuation]` or `[ground]` table in the file), array elements and per-link
    /// entries written in the file can be drawn; every draw lies in its range and reaches the scenario.
    #[test]
    fn draws_reach_defaulted_settings_and_array_elements() {
        let r = load(
            "[model_error]\nlink_mass_scale = { torso = 1.0 }\n[randomize]\n\"actuation.latency_s\" = [0.0, 0.004]\n\
             \"model_error.com_offset_m.2\" = [-0.01, 0.01]\n\"model_error.link_mass_scale.torso\" = [0.9, 1.1]\n\
             \"ground.friction\" = [0.7, 0.7]\n",
        )
        .expect("loads");
        for trial in 0..50 {
            let (d, s) = r.trial(7, trial).expect("valid trial");
            let lat = d["actuation.latency_s"];
            assert!((0.0..0.004).contains(&lat), "{lat}");
            assert_eq!(s.actuation.latency_s, lat);
            assert_eq!(
                s.model_error.com_offset_m[2],
                d["model_error.com_offset_m.2"]
            );
            assert_eq!(s.model_error.com_offset_m[0], 0.0, "other elements stay");
            assert_eq!(
                s.model_error.link_mass_scale["torso"],
                d["model_error.link_mass_scale.torso"]
            );
            assert_eq!(
                s.ground.friction, 0.7,
                "a range of width zero fixes the value"
            );
            assert!(
                s.randomize.is_empty(),
                "a trial's scenario draws nothing more"
            );
            assert_eq!(
                s.walking, r.nominal.walking,
                "what is not drawn is the nominal"
            );
        }
    }

    /// Trial i depends on S + i only: the same draw from a fresh load, different draws for other trials, and
    /// (S, i + 1) equal to (S + 1, i).
    #[test]
    fn a_trial_depends_on_seed_plus_index_only() {
        let r = load("[randomize]\n\"ground.friction\" = [0.5, 1.0]\n\"model_error.mass_scale\" = [0.9, 1.1]\n")
            .expect("loads");
        let again = load("[randomize]\n\"ground.friction\" = [0.5, 1.0]\n\"model_error.mass_scale\" = [0.9, 1.1]\n")
            .expect("loads");
        assert_eq!(r.draw(42, 17), again.draw(42, 17));
        assert_eq!(r.draw(42, 18), r.draw(43, 17));
        assert_ne!(r.draw(42, 17), r.draw(42, 18));
        // The mean of 2000 uniform draws on [0.5, 1] is 0.75 ± 0.144/√2000 = ±0.0032 (1σ); 0.015 is ~5σ.
        let mean = (0..2000)
            .map(|i| r.draw(1, i)["ground.friction"])
            .sum::<f64>()
            / 2000.0;
        assert!((mean - 0.75).abs() < 0.015, "mean {mean}");
    }

    #[test]
    fn unknown_paths_are_rejected_naming_the_path() {
        for (key, what) in [
            ("actuation.latncy_s", "latncy_s"),
            ("model_error.link_mass_scale.torso", "torso"),
            ("model_error.com_offset_m.3", "index"),
            ("model_error.com_offset_m", "array"),
            ("walking.ramp_steps", "integer"),
            ("robot", "string"),
            ("duration_s.x", "not a table"),
        ] {
            let msg = err(&format!("[randomize]\n\"{key}\" = [0.0, 1.0]\n"));
            assert!(msg.contains(key) && msg.contains(what), "{key}: {msg}");
        }
    }

    #[test]
    fn bad_ranges_are_rejected() {
        let msg = err("[randomize]\n\"ground.friction\" = [1.0, 0.5]\n");
        assert!(
            msg.contains("ground.friction") && msg.contains("lo > hi"),
            "{msg}"
        );
        let msg = err("[randomize]\n\"ground.friction\" = [0.5, nan]\n");
        assert!(
            msg.contains("ground.friction") && msg.contains("not finite"),
            "{msg}"
        );
        // friction must lie in [0, 5]: a range reaching 6 is rejected at load, naming the setting.
        let msg = err("[randomize]\n\"ground.friction\" = [0.5, 6.0]\n");
        assert!(
            msg.contains("ground.friction") && msg.contains("hi"),
            "{msg}"
        );
        assert!(
            load("[randomize]\n\"ground.friction\" = [0.5, 5.0]\n").is_ok(),
            "the limit itself is fine"
        );
    }

    /// The nominal scenario loads unchanged: `[randomize]` does not alter what `run-scenario` runs.
    #[test]
    fn the_nominal_scenario_ignores_the_table() {
        let r = load("[randomize]\n\"ground.friction\" = [0.5, 1.0]\n").expect("loads");
        let plain =
            Scenario::from_toml_str(BASE, Path::new("scenarios/example.toml")).expect("parses");
        assert_eq!(r.nominal.ground, plain.ground);
        let round = r.scenario_with(&Draw::new()).expect("valid");
        assert_eq!(
            round, plain,
            "the value tree round-trips to the same scenario"
        );
    }
}
