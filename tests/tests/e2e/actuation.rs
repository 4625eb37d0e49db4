//! The actuate stage is in the loop: `walk_forward` with the real-world actuation of issue 15's goal (2 ms
//! latency) and a 50 Hz torque bandwidth still meets its expectations, while a latency past what the loop
//! tolerates (30 ms; the measured limit is 17 ms, docs/robustness.md) makes it fall — the negative control
//! that shows the setting reaches the plant.

#[test]
fn two_ms_latency_and_50_hz_bandwidth_walk_and_30_ms_latency_falls() {
    let sim = e2e_tests::run_scenario_with(
        "walk_forward",
        "[actuation]\nlatency_s = 0.002\nbandwidth_hz = 50.0\n",
    );
    assert!(
        sim.stop.is_none(),
        "2 ms latency, 50 Hz: stopped by {:?}",
        sim.stop
    );
    let walked = sim.rows.last().map_or(0.0, |r| r.p_world_com[0]);
    assert!(walked > 5.0, "walked {walked} m (walk_forward expects 5 m)");
    let sim = e2e_tests::run_scenario_with("walk_forward", "[actuation]\nlatency_s = 0.03\n");
    assert!(
        sim.stop.is_some(),
        "30 ms latency should make the robot fall (measured limit 17 ms); it walked {} m",
        sim.rows.last().map_or(0.0, |r| r.p_world_com[0])
    );
}
