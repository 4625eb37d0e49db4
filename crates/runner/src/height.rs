//! The scenario's `[height_controller]` turned into a com-mid controller: com-mid's default settings of the
//! chosen kind, the scenario's nominal CoM height, then the scenario's `settings` keys on top (unknown keys
//! rejected, naming the key and the file).

use std::path::Path;

use com_mid::{AnyController, ControllerSet};

use crate::error::{RunError, ScenarioError};
use crate::scenario::Scenario;

/// Sets every `z_nominal` key in a settings tree.
fn set_z_nominal(v: &mut toml::Value, z: f64) {
    if let toml::Value::Table(t) = v {
        for (k, x) in t.iter_mut() {
            if k == "z_nominal" {
                *x = toml::Value::Float(z);
            } else {
                set_z_nominal(x, z);
            }
        }
    }
}

/// The smoothing law's gains of the closed loop: β = 20 1/s³ (com-mid: 100) and α₂ = 0.2 s⁴ (com-mid: 0.05),
/// for the smoothing controller and the hybrid's smoothing half. com-mid's defaults are those of the paper's
/// reduced model; in the 3D loop they let λ_b rise by up to 40 % in the second half of a stance, the CoM
/// leaves faster than the placement predicts, the steps widen and the robot falls within 2–5 s
/// (docs/robustness.md, the gain grid: every β ∈ {10, 20} with α₂ ∈ {0.2, 0.5} walked).
const SMOOTHING_GAINS_3D: [(&str, f64); 2] = [("beta", 20.0), ("alpha2", 0.2)];

/// Sets the closed loop's smoothing gains ([`SMOOTHING_GAINS_3D`]) in the smoothing tables of a settings tree
/// (a table is a smoothing table if it has a `beta` key).
fn set_smoothing_gains(v: &mut toml::Value) {
    if let toml::Value::Table(t) = v {
        if t.contains_key("beta") {
            for (k, x) in SMOOTHING_GAINS_3D {
                t.insert(k.to_owned(), toml::Value::Float(x));
            }
        }
        for (_, x) in t.iter_mut() {
            set_smoothing_gains(x);
        }
    }
}

/// Lowers every `band` and `amplitude` key in a settings tree to at most `max` `[m]` (the coupling's
/// `max_band_m`; an amplitude is at most its band, so it stays valid).
fn cap_band(v: &mut toml::Value, max: f64) {
    if let toml::Value::Table(t) = v {
        for (k, x) in t.iter_mut() {
            match (k.as_str(), &*x) {
                ("band" | "amplitude", toml::Value::Float(b)) if *b > max => {
                    *x = toml::Value::Float(max);
                }
                _ => cap_band(x, max),
            }
        }
    }
}

/// Overlays `user` on `base`, rejecting keys `base` does not have; `at` is the TOML path for errors.
fn overlay(
    base: &mut toml::Table,
    user: &toml::Table,
    at: &str,
    path: &Path,
) -> Result<(), ScenarioError> {
    for (k, v) in user {
        let field = format!("{at}.{k}");
        match (base.get_mut(k), v) {
            (None, _) => {
                let known: Vec<&str> = base.keys().map(String::as_str).collect();
                return Err(ScenarioError::Invalid {
                    path: path.to_path_buf(),
                    field,
                    reason: format!("unknown setting; expected one of: {}", known.join(", ")),
                });
            }
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => overlay(b, u, &field, path)?,
            (Some(slot), v) => {
                // Integers are accepted where floats are expected.
                *slot = match (&*slot, v) {
                    (toml::Value::Float(_), toml::Value::Integer(i)) => {
                        toml::Value::Float(*i as f64)
                    }
                    _ => v.clone(),
                };
            }
        }
    }
    Ok(())
}

/// Builds the scenario's height controller (validated by com-mid).
pub fn build(s: &Scenario, path: &Path) -> Result<AnyController, RunError> {
    let kind = s.height_controller.kind;
    let invalid = |reason: String| ScenarioError::Invalid {
        path: path.to_path_buf(),
        field: "height_controller.settings".into(),
        reason,
    };
    let set = ControllerSet::default();
    let mut all = toml::Value::try_from(set).map_err(|e| invalid(e.to_string()))?;
    set_z_nominal(&mut all, s.walking.com_height_m);
    set_smoothing_gains(&mut all);
    let toml::Value::Table(mut all) = all else {
        return Err(invalid("com-mid settings are not a table".into()).into());
    };
    let Some(toml::Value::Table(sub)) = all.get_mut(kind.name()) else {
        return Err(invalid(format!("com-mid has no settings for `{}`", kind.name())).into());
    };
    overlay(
        sub,
        &s.height_controller.settings,
        "height_controller.settings",
        path,
    )?;
    let mut all = toml::Value::Table(all);
    let coupling = &s.height_controller.coupling;
    cap_band(&mut all, coupling.max_band_m);
    crate::stance_load::cap_amplitude(
        &mut all,
        s.walking.step_time_s,
        coupling.blend_time_s,
        biped_core::GRAVITY,
        coupling.min_stance_load,
    );
    let set: ControllerSet = all
        .try_into()
        .map_err(|e: toml::de::Error| invalid(e.to_string()))?;
    kind.build(&set).map_err(|e| invalid(e.to_string()).into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use com_mid::HeightController;

    fn scenario(extra: &str) -> Scenario {
        Scenario::from_toml_str(
            &format!("robot = \"robots/biped.urdf\"\nduration_s = 1.0\n{extra}"),
            Path::new("h.toml"),
        )
        .expect("parses")
    }

    #[test]
    fn each_kind_builds_with_defaults() {
        for k in ["constant", "oscillation", "smoothing", "hybrid"] {
            let c = build(
                &scenario(&format!("[height_controller]\nkind = \"{k}\"\n")),
                Path::new("h.toml"),
            )
            .expect("builds");
            assert_eq!(c.name(), k);
        }
    }

    #[test]
    fn unknown_setting_is_named() {
        let s = scenario(
            "[height_controller]\nkind = \"oscillation\"\nsettings = { amplitude_typo = 0.01 }\n",
        );
        let msg = build(&s, Path::new("h.toml"))
            .expect_err("unknown key")
            .to_string();
        assert!(
            msg.contains("amplitude_typo") && msg.contains("h.toml"),
            "message: {msg}"
        );
    }

    #[test]
    fn out_of_range_setting_is_rejected_by_com_mid() {
        let s = scenario("[height_controller]\nkind = \"constant\"\nsettings = { band = -1.0 }\n");
        let msg = build(&s, Path::new("h.toml"))
            .expect_err("bad band")
            .to_string();
        assert!(msg.contains("band"), "message: {msg}");
    }
}
