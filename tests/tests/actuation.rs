//! The actuate stage is in the loop: `walk_forward` with the real-world actuation of issue 15's goal (2 ms
//! latency) and a 50 Hz torque bandwidth still meets its expectations, while a latency past what the loop
//! tolerates (30 ms; the measured limit is 17 ms, docs/robustness.md) makes it fall — the negative control
//! that shows the setting reaches the plant.

use std::path::Path;

use runner::closed_loop::ClosedLoop;

fn walk_forward_with(actuation: &str) -> ClosedLoop {
    let path = runner::workspace_root().join("scenarios/walk_forward.toml");
    let text =
        std::fs::read_to_string(&path).expect("scenario file") + "\n[actuation]\n" + actuation;
    let s = runner::Scenario::from_toml_str(&text, Path::new(&path)).expect("scenario parses");
    let mut sim = ClosedLoop::new(&s, &path).expect("setup");
    sim.run(&mut |_| {});
    sim
}

#[test]
fn two_ms_latency_and_50_hz_bandwidth_walk_and_30_ms_latency_falls() {
    let sim = walk_forward_with("latency_s = 0.002\nbandwidth_hz = 50.0\n");
    assert!(
        sim.stop.is_none(),
        "2 ms latency, 50 Hz: stopped by {:?}",
        sim.stop
    );
    let walked = sim.rows.last().map_or(0.0, |r| r.p_world_com[0]);
    assert!(walked > 5.0, "walked {walked} m (walk_forward expects 5 m)");
    let sim = walk_forward_with("latency_s = 0.03\n");
    assert!(
        sim.stop.is_some(),
        "30 ms latency should make the robot fall (measured limit 17 ms); it walked {} m",
        sim.rows.last().map_or(0.0, |r| r.p_world_com[0])
    );
}
