//! Runs `scenarios/unknown_obstacle.toml` (paper Fig. 11b: walking onto a 5 cm box the controller is not told
//! about): its `[expect]` table through [`runner::run_scenario`] (the code path of `cargo xtask run-scenario
//! unknown_obstacle`), and, from the step records of the same closed loop, that the first swing landing on
//! the box ends early, on its contact event, with the new stance on the box's top.

use biped_core::Support;
use runner::StepRecord;
use runner::closed_loop::ClosedLoop;

#[test]
fn unknown_obstacle_meets_its_expectations() {
    e2e_tests::assert_scenario_meets_expectations("unknown_obstacle");
}

#[test]
fn the_swing_landing_on_the_unknown_box_ends_early_on_contact() {
    let path = e2e_tests::repo_path("scenarios/unknown_obstacle.toml");
    let scenario = runner::Scenario::load(&path).unwrap_or_else(|e| panic!("scenario: {e}"));
    let b = scenario.obstacles[0].clone();
    assert_eq!(b.yaw_rad, 0.0, "the test assumes an axis-aligned box");
    let on_box = |s: &StepRecord| {
        let [x, y] = s.p_world_touchdown;
        (x - b.position_m[0]).abs() <= 0.5 * b.size_m[0]
            && (y - b.position_m[1]).abs() <= 0.5 * b.size_m[1]
    };
    let mut sim = ClosedLoop::new(&scenario, &path).unwrap_or_else(|e| panic!("setup: {e}"));
    sim.run(&mut |_| {});
    assert!(sim.stop.is_none(), "fell: {:?}", sim.stop);
    let k = sim
        .steps
        .iter()
        .position(on_box)
        .unwrap_or_else(|| panic!("no touchdown on the box; steps: {:?}", sim.steps));
    let first = sim.steps[k];
    // Flat-ground swings before the box, without the first two (the first is a half step).
    let flat: Vec<f64> = sim.steps[2..k].iter().map(StepRecord::swing_time).collect();
    assert!(
        flat.len() >= 4,
        "enough flat steps before the box: {flat:?}"
    );
    let mean = flat.iter().sum::<f64>() / flat.len() as f64;
    let spread = flat.iter().fold(0.0f64, |m, t| m.max((t - mean).abs()));
    // On flat ground the swings are steady to a few ms (stepping_in_place: σ ≈ 1 ms); a 5 cm higher contact
    // cuts the descent of a 10 cm-apex swing short by about a fifth, so 10 % early is a margin of 3× the spread
    // bound below on either side.
    assert!(spread < 0.01, "flat swing times steady: {flat:?}");
    assert!(
        first.swing_time() < 0.9 * mean,
        "swing landing on the box lasted {:.3} s, flat swings {mean:.3} s: expected < 90 %",
        first.swing_time()
    );
    // It ended on the contact event: from the tick after touchdown the landed foot is the stance foot, and the
    // CoM-height target (constant controller: stance CoP height + z_n) sits on the box's top. 1 cm covers the
    // contact penetration and the foot's tilt at touchdown.
    let stance = Support::single(first.swing);
    let i = sim.rows.partition_point(|r| r.t <= first.t_end + 0.01);
    let row = sim.rows[i];
    assert_eq!(
        row.support, stance,
        "stance after touchdown at {}: {row:?}",
        first.t_end
    );
    let z_cop = row.z_des - scenario.walking.com_height_m;
    assert!(
        (z_cop - b.size_m[2]).abs() < 0.01,
        "stance CoP height {z_cop:.4} m after touchdown, box top {:.3} m",
        b.size_m[2]
    );
}
