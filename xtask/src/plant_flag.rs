//! `--plant rapier|mujoco`: overrides a scenario's `plant` (run-scenario, push-sweep).

/// Sets `scenario.plant` from the flag's value, if given.
///
/// # Errors
/// An unknown name, or `mujoco` in a build without the feature (the message says how to enable it).
pub fn apply(scenario: &mut runner::Scenario, plant: Option<&str>) -> Result<(), String> {
    let Some(name) = plant else {
        return Ok(());
    };
    let kind = runner::plant_choice::PlantKind::parse(name).map_err(|e| format!("--plant: {e}"))?;
    if !kind.available() {
        return Err(format!(
            "--plant {name}: {}",
            runner::plant_choice::MUJOCO_DISABLED
        ));
    }
    scenario.plant = kind;
    Ok(())
}
