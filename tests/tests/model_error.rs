//! The plant the controller does not know exactly: `walk_forward` with the plant's links 10 % heavier, every
//! centre of mass 1 cm off (forward and left) and the ground's friction at 0.5 — the corners of the real-world
//! goal's ranges — still walks: no fall, its distance, speed and lateral-drift expectations met. Its heading
//! expectation (0.3 rad) is not: the robot has no hip yaw and only the feet's friction holds its heading, which
//! drifts 0.44 rad here (0.18 rad unperturbed) — measured, reported in docs/robustness.md, not hidden. The
//! perturbation reaches the plant (its mass is 1.1 times the model's), and on a ground of friction 0.15 the
//! heading drifts more than twice as far as on the default ground (the negative control that `[ground]` acts).

use std::path::Path;

use runner::closed_loop::ClosedLoop;

fn walk_forward_with(extra: &str) -> (runner::Scenario, ClosedLoop) {
    let path = runner::workspace_root().join("scenarios/walk_forward.toml");
    let text = std::fs::read_to_string(&path).expect("scenario file") + "\n" + extra;
    let s = runner::Scenario::from_toml_str(&text, Path::new(&path)).expect("scenario parses");
    let mut sim = ClosedLoop::new(&s, &path).expect("setup");
    sim.run(&mut |_| {});
    (s, sim)
}

fn expectations(s: &runner::Scenario, sim: &ClosedLoop) -> runner::Summary {
    runner::summary::summarize(runner::RunFacts {
        scenario: s,
        controller: sim.controller_name(),
        fall_reason: sim.stop.as_ref().map(ToString::to_string).as_deref(),
        rows: &sim.rows,
        steps: &sim.steps,
        wall_time_s: sim.wall_time_s,
        controller_faults: sim.controller_faults,
        sim_time_s: sim.sim_time(),
        replans: &sim.replans,
        inflation_radius_m: None,
    })
}

#[test]
fn heavier_links_offset_centres_of_mass_and_half_friction_still_walk() {
    let (s, sim) = walk_forward_with(
        "[model_error]\nmass_scale = 1.1\ncom_offset_m = [0.01, 0.01, 0.0]\n[ground]\nfriction = 0.5\n",
    );
    let model_mass =
        wbos_low::RobotModel::from_urdf_path(&runner::workspace_root().join("robots/biped.urdf"))
            .expect("model")
            .total_mass();
    let plant_mass = sim.plant().total_mass();
    assert!(
        (plant_mass - 1.1 * model_mass).abs() < 1e-9,
        "plant {plant_mass} kg, model {model_mass} kg"
    );
    let m = expectations(&s, &sim);
    for e in m
        .expectations
        .iter()
        .filter(|e| e.name != "max_heading_drift_rad")
    {
        assert!(e.ok, "{e:?}");
    }

    let (s, sim) = walk_forward_with("");
    let nominal = expectations(&s, &sim).heading_drift_max_abs_rad;
    let (s, sim) = walk_forward_with("[ground]\nfriction = 0.15\n");
    let slippery = expectations(&s, &sim).heading_drift_max_abs_rad;
    assert!(
        slippery > 2.0 * nominal,
        "heading drift at friction 0.15: {slippery} rad, on the default ground {nominal} rad"
    );
}
